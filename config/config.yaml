# The study. `snakemake -j2` runs the `paper` profile; `snakemake -j2 --config profile=smoke`
# runs the same DAG on tiny cells. Each geometry has `fixed` settings and a `sweep` whose
# product gives the runs; `granflow keys GEOMETRY` lists every key with what it allows.
profile: paper

profiles:
  paper:
    couette:
      fixed: {N: 750, L: 30, d_w: 2, t_settle: 20, t_shear: 100}
      sweep:
        e: [0.92]
        P_ext: [24]
        U: [5, 10, 33.5]
  smoke:
    couette:
      fixed: {N: 150, L: 15, d_w: 2, t_settle: 2, t_shear: 2, t_dump: 0.5, t_restart: 1}
      sweep:
        e: [0.92]
        P_ext: [24]
        U: [5, 10]
