"""The studies that cut across geometries: the angles table (the chute's angles beside the
Couette cell's stress route), the wall study, the polydispersity study, the engines against each
other, and the summary that gathers every geometry's rows against the paper."""
