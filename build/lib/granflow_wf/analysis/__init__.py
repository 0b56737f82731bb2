"""The tools every geometry's analysis shares, which know no geometry: planar profiles (an
MDAnalysis analysis), statistics (blocks, correlation times, drifts), the wall series' means,
the verdict machinery of the comparisons with the paper, and plotting."""
