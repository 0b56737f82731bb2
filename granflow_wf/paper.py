"""The numbers that Thompson & Grest (1991) report, to compare ours with (SPEC.md's table).
Not inputs of the model: granflow_wf.model holds those."""

#: static yield angle from the chute, degrees (32.0 +- 0.5, independent of e)
THETA_M = 32.0
#: angle of repose from the stress at the Couette phase boundary, e = 0.92, degrees ("about 15")
THETA_R_STRESS = 15.0
#: the local normal stresses of the flow curves of Fig. 5, mg/d
FIG5_P_YY = (31.0, 26.0, 16.0)
