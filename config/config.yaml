# The study. `snakemake -j2` runs the `paper` profile; `snakemake -j2 --config profile=smoke`
# runs the same DAG on tiny cells. A profile has `runs` (for each geometry, `fixed` settings and
# a `sweep` whose product gives the runs) and `validation` (state points run on each of its
# `engines`, LAMMPS, LIGGGHTS and the reference DEM, once a seed). `granflow keys GEOMETRY` lists
# every key with what it allows. `walls` and `polydisperse` are side studies, shaped like `runs`,
# each read only by its own table and figure; a side study's run with the settings of one of
# `runs` is that run, simulated once. `engine: liggghts` here would run the whole study on LIGGGHTS,
# into results/PROFILE-liggghts; `engine` in a block's `fixed` or `sweep` chooses it for its runs.
profile: paper

profiles:
  paper:
    # the time step of every run, in units of the paper's dt (t_col/44 at e = 0.92)
    dt_factor: 2
    runs:
      couette:
        # Every Couette cell has the walls the wall study chose (docs/results.md, "The walls"): a
        # touching d_w = 1 bottom wall, which held the crystal at every state point, and a d_w = 2
        # top wall with gaps of 0.5 d, pre-sheared at U = 10 for 20 (d/g)^1/2 before U, the one
        # top wall that gripped the grains at small U. The pre-shear is part of t_shear, and it is
        # never averaged.
        # Figs. 1 and 4. The grains' momentum is the slowest observable: at U = 33.5 it takes
        # 40-65 (d/g)^1/2 of shear to level off, and after 300 past the pre-shear one realisation
        # of four still grew by 6.2% over the 262 averaged (4.5 standard errors); the same
        # realisation sheared for 500 grew by 0.6% over 472 and passed (measured). So 500 at
        # U = 33.5; at U = 5 and 10 it levels off within 10, and 100 leave 90. Four
        # independent realisations: the spread of gamma_c across them is 2 to 5 times its block
        # error in one run (measured), so its error comes from their spread
        - fixed: &fig1 {<<: &fig2 {<<: &walls {N: 750, L: 30, d_w: 1, wall_gap: 0, top_d_w: 2, top_wall_gap: 0.5},
                                   U_pre: 10, t_pre: 20, t_settle: 20, t_dump: 0.5}, t_shear: 120}
          realisations: 4
          sweep:
            e: [0.92]
            P_ext: [24]
            U: [5, 10]
        - fixed: {<<: *fig1, t_shear: 520}
          realisations: 4
          sweep:
            e: [0.92]
            P_ext: [24]
            U: [33.5]
        # Figs. 2 and 5, mu(I): the wall's P_xy decorrelates within 0.05 (d/g)^1/2 and h within
        # 3.5 (measured at U = 5, 10, 33.5). The grains' momentum levels off within 15 of shear
        # up to U = 10, and within 30-65 above (measured), so 60 of shear below and 150 above,
        # after the pre-shear, leave about 10 correlation times of h and hundreds of P_xy
        - fixed: *fig2
          sweep:
            e: [0.92, 0.82]
            P_ext: [24, 12]
            U: [0.5, 1, 2, 3.5, 5, 7.5, 10]
            t_shear: [80]
        - fixed: *fig2
          sweep:
            e: [0.92]
            P_ext: [24, 12]
            U: [15, 22, 33.5]
            t_shear: [170]
        # at e = 0.82 the grains gripped by the top wall speed up for longer, 300 after the
        # pre-shear: after 150, their momentum still grew by 17% over the averaged 77 (P_ext = 21,
        # U = 33.5, measured)
        - fixed: *fig2
          sweep:
            e: [0.82]
            P_ext: [24, 12]
            U: [15, 22, 33.5]
            t_shear: [320]
        # the stick-slip cell's constant-U curve (e = 0.82, P_ext = 21): where its flat region
        # starts, against where stick-slip ends (the paper: stick-slip for U_sp in the
        # decreasing region, uniform sliding in the flat one)
        - fixed: {<<: *fig2, e: 0.82, P_ext: 21}
          sweep:
            U: [0.5, 1, 2, 3.5, 5, 7.5, 10]
            t_shear: [80]
        - fixed: {<<: *fig2, e: 0.82, P_ext: 21}
          sweep:
            U: [15, 22, 33.5]
            t_shear: [320]
      stickslip:
        # Fig. 3 and the transition: the paper's cell (k_sp = 20 mg/d, P_ext = 21 mg/d, e = 0.82)
        # with the Couette cell's walls, pre-sheared at U = 10 for 20 (d/g)^1/2 so that the stage
        # slows onto a sheared, disordered packing, then driven at U_sp for 180. The third block
        # starts from the settled crystal instead (drawn in grey in Fig. 3): is the pre-shear
        # needed?
        # Three realisations of each point up to the transition: its slips are pooled. A slip
        # lasts 7-18 (d/g)^1/2 (measured at 0.45), so a dump every 1 puts 7 or more in each: the
        # slipping zone's depth comes from them
        - fixed: &stick {<<: &spring {<<: *walls, e: 0.82, P_ext: 21, k_sp: 20, t_settle: 20, t_dump: 1},
                         t_shear: 200, t_pre: 20}
          realisations: 3
          sweep:
            U_sp: [0.45, 0.6, 0.8]
            U_pre: [10]
        # above the transition: no stick in 180 (d/g)^1/2 at U_sp = 1-10 (measured). A period
        # scales as 1/U_sp, since the spring reloads at k_sp U_sp: 24 at 0.45 (measured), so
        # about 11 at 1, and 80 of drive after the pre-shear still hold 7 or more. Three
        # realisations up to and beyond the edge of the cell's flat region (U = 1-3.5 on its
        # constant-U curve, measured on these walls), one above
        - fixed: &above {<<: *stick, t_shear: 100}
          realisations: 3
          sweep:
            U_sp: [1, 2, 3.5]
            U_pre: [10]
        - fixed: *above
          sweep:
            U_sp: [5, 10]
            U_pre: [10]
        - fixed: {<<: *spring, t_shear: 200}
          sweep:
            U_sp: [0.45]
            U_pre: [0]
      chute:
        # theta_m: the settled crystal on the touching d_w = 1 wall (Fig. 5 caption), theta
        # raised from 26 degrees at 0.2, 0.1 and 0.05 degree per (d/g)^1/2, extrapolated to a
        # zero rate. One realisation: the settled crystal hardly depends on the seed (three
        # realisations gave the same theta_m to 0.002 degree, measured). The surface has always
        # moved by 31 (measured), so each run stops at the end of its ramp, at 34
        - fixed: {N: 750, L: 30, d_w: 1, t_settle: 10, theta: 26, theta_end: 34, t_run: 40}
          sweep:
            e: [0.92, 0.82]
            t_ramp: [40]
        - fixed: {N: 750, L: 30, d_w: 1, t_settle: 10, theta: 26, theta_end: 34, t_run: 80}
          sweep:
            e: [0.92, 0.82]
            t_ramp: [80]
        - fixed: {N: 750, L: 30, d_w: 1, t_settle: 10, theta: 26, theta_end: 34, t_run: 160}
          sweep:
            e: [0.92, 0.82]
            t_ramp: [160]
        # theta_r and steady flow: fixed angles on the touching d_w = 1 wall, the one wall whose
        # base locks (the wall study: on every d_w = 2 wall the pile slides on the base as a plug,
        # V_base/V_surface = 0.16-0.68), at 1-degree steps up to 21, each reached from a flowing
        # start (35 degrees for 3, then 2 to theta_end) and held for 75. A slow lowering from 35
        # degrees does not measure theta_r: the flow it starts is too fast to stop in time
        # (measured: at 0.1 degree per (d/g)^1/2, still moving at 5 degrees).
        - fixed: {N: 750, L: 30, d_w: 1, t_settle: 10, theta: 35, t_hold: 3, t_ramp: 2, t_run: 80, t_dump: 1}
          sweep:
            e: [0.92, 0.82]
            theta_end: [12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 24]
    # beyond the paper (make beyond): the spring scan, the stick-slip cell of Fig. 3 with other
    # springs; its table and figure (tables/spring.csv) draw the study's k_sp = 20 runs beside them
    spring:
      stickslip:
        # the drive's own part: does where stick-slip ends move with the spring? A stiffer one
        # (k_sp = 80) reloads four times faster, so 80 of drive after the pre-shear hold many
        # slips; a softer one (5) four times slower, so 280 (its period of 73-96 at 0.3-0.45
        # still leaves fewer than the five slips the stick-slip rule counts). An oscillator of the
        # wall's mass alone would end at a U_sp that scales as k_sp^-1/2; one that ends when the
        # packing has no time to reorder during a stick, as k_sp^-1; the paper's edge of the flat
        # region does not depend on k_sp at all
        - fixed: &drive {<<: *walls, e: 0.82, P_ext: 21, t_settle: 20, t_dump: 1, t_pre: 20, t_shear: 100}
          realisations: 3
          sweep:
            k_sp: [80]
            U_sp: [0.45, 0.6, 0.8, 1]
            U_pre: [10]
        - fixed: {<<: *drive, t_shear: 300}
          realisations: 3
          sweep:
            k_sp: [5]
            U_sp: [0.3, 0.45, 0.6, 0.8, 1]
            U_pre: [10]
    # the wall study (docs/results.md, "The walls"): each wall design at Couette state points
    # and chute angles, 3 realisations each, judged on slip alone (analysis/walls.py). 30 (d/g)^1/2
    # of shear and 40 at a fixed angle: the slips settle within the transients of the runs above
    walls:
      couette:
        - &wall_couette
          fixed: &couette_cell {N: 750, L: 30, d_w: 2, wall_gap: 0.5, t_settle: 20, t_shear: 30, t_dump: 0.5}
          realisations: 3
          sweep: &couette_points {e: [0.92, 0.82], P_ext: [24], U: [0.5, 5, 33.5]}
        # the lighter load, where the top wall slipped at U = 33.5
        - &wall_couette_light {<<: *wall_couette, sweep: &light_points {e: [0.92], P_ext: [12], U: [33.5]}}
        - {<<: *wall_couette, fixed: &touching {<<: *couette_cell, d_w: 1, wall_gap: 0}}
        - {<<: *wall_couette_light, fixed: *touching}
        # pre-sheared at U = 10 for 20 (d/g)^1/2 before U, as the stick-slip cell is. From the
        # settled crystal every top wall tried (d_w = 1 or 2, touching or with gaps, with a
        # glued second layer) slid over the crystal's top row at U = 0.5; after the pre-shear
        # the d_w = 2 top wall dragged the top layer along (measured, one realisation each).
        # Then with the touching d_w = 1 bottom wall, the one that held the crystal everywhere
        - {<<: *wall_couette, fixed: &pre {<<: *couette_cell, t_shear: 50, U_pre: 10, t_pre: 20}}
        - {<<: *wall_couette_light, fixed: *pre}
        - {<<: *wall_couette, fixed: &pre_mixed {<<: *pre, d_w: 1, wall_gap: 0, top_d_w: 2, top_wall_gap: 0.5}}
        - {<<: *wall_couette_light, fixed: *pre_mixed}
      chute:
        - &wall_chute
          fixed: &chute_cell {N: 750, L: 30, d_w: 2, wall_gap: 0.5, t_settle: 10, theta: 35, t_hold: 3, t_ramp: 2, t_run: 40, t_dump: 1}
          realisations: 3
          sweep: {e: [0.82], theta_end: [12, 15, 18]}
        - {<<: *wall_chute, fixed: {<<: *chute_cell, d_w: 1, wall_gap: 0}}
    # beyond the paper: grains of unequal size (docs/results.md, "Polydisperse assemblies"),
    # diameters uniform over 5 classes in [1 - delta, 1 + delta], against the paper's claims that
    # the sharp phase boundary, the enhanced P_xx there and theta_m - theta_r come from the
    # monodisperse disks' triangular arrays. delta = 0 is the paper's own runs above, reused
    polydisperse:
      couette:
        # the Fig. 4 point: without a crystal the momentum levels off sooner (after 170 of shear
        # at delta = 0.2 the wall stress matched the crystal's, measured), so 300 after the pre-shear
        - fixed: {<<: *fig1, t_shear: 520}
          realisations: 4
          sweep: {e: [0.92], P_ext: [24], U: [33.5]}
        - fixed: {<<: *fig1, t_shear: 320}
          realisations: 3
          sweep: {e: [0.92], P_ext: [24], U: [33.5], polydispersity: [0.05, 0.1, 0.2]}
        # the flatness of P_xy(U) along the Fig. 4 point's curve, the same U at every delta
        - fixed: {<<: *fig2, t_shear: 80}
          sweep: {e: [0.92], P_ext: [24], U: [0.5, 2, 5, 10], polydispersity: [0, 0.1, 0.2]}
      chute:
        # theta_m as the study measures it (delta = 0: the study's own ramps from 26 degrees). A
        # disordered pile flows at 12-14 degrees, where the crystal stops (measured at delta = 0.1
        # and 0.2: raised from 14, its surface moved at once; lowered to 12, it kept flowing), so
        # its ramps start at 2 degrees and end at 20
        - fixed: &poly_ramp {N: 750, L: 30, d_w: 1, t_settle: 10, e: 0.92, theta: 26, theta_end: 34, t_ramp: 40, t_run: 40}
          sweep: {polydispersity: [0]}
        - fixed: {<<: *poly_ramp, t_ramp: 80, t_run: 80}
          sweep: {polydispersity: [0]}
        - fixed: {<<: *poly_ramp, t_ramp: 160, t_run: 160}
          sweep: {polydispersity: [0]}
        # Two realisations: a disordered packing depends on its seed, where a crystal hardly does
        - fixed: &poly_low_ramp {<<: *poly_ramp, theta: 2, theta_end: 20, t_ramp: 90, t_run: 90}
          realisations: 2
          sweep: {polydispersity: [0.1, 0.2]}
        - fixed: {<<: *poly_low_ramp, t_ramp: 180, t_run: 180}
          realisations: 2
          sweep: {polydispersity: [0.1, 0.2]}
        - fixed: {<<: *poly_low_ramp, t_ramp: 360, t_run: 360}
          realisations: 2
          sweep: {polydispersity: [0.1, 0.2]}
        # theta_r by fixed angles, as the study measures it; the disordered piles' from 3 degrees
        - fixed: &poly_angles {N: 750, L: 30, d_w: 1, t_settle: 10, e: 0.92, theta: 35, t_hold: 3, t_ramp: 2, t_run: 80, t_dump: 1}
          sweep:
            theta_end: [12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 24]
            polydispersity: [0]
        - fixed: *poly_angles
          sweep:
            theta_end: [3, 4, 5, 12, 15]
            polydispersity: [0.1, 0.2]
        # two realisations around the brackets (one stopped at 9 and 7 and went on at 10 and 8),
        # held for 155: after 75 three of the four flows at the brackets were still slowing down
        # and a fourth had not locked its base yet (measured)
        - fixed: {<<: *poly_angles, t_run: 160}
          realisations: 2
          sweep:
            theta_end: [6, 7, 8, 9, 10]
            polydispersity: [0.1, 0.2]
    # the MPI check: a cell ten times wider (7,500 grains) on 1 and on 2 ranks, the same rule.
    # h decorrelates in 3-4 (d/g)^1/2 here (measured), so 85 of steady shear give blocks of two
    # correlation times; with 25, h differed by 5.2 block errors between the ranks, with 85 by 2.9
    mpi_check:
      geometry: couette
      fixed: {N: 7500, L: 300, d_w: 2, e: 0.92, P_ext: 24, U: 10, t_settle: 20, t_shear: 100, t_dump: 1}
      ranks: [1, 2]
      t_steady: 15
    # the time step: the Fig. 4 point at the paper's dt and at the profile's dt_factor times it,
    # four seeds each, compared on the wall stresses, h and the V_x profile (validation/dt.md, a
    # row of the summary); the profile keeps its step only if they agree. Each error is the
    # larger of the seeds' spread and the runs' block errors: in the smoke cell two seeds' h
    # differed by 5 block errors
    dt_check:
      geometry: couette
      fixed: {<<: *fig2, e: 0.92, P_ext: 24, U: 33.5, t_shear: 100}
      seeds: [1, 2, 3, 4]
      t_steady: 40
      errors: larger
    figures:
      fig4: couette/e0.92_P24_U33.5
      fig1: [couette/e0.92_P24_U5, couette/e0.92_P24_U33.5]
      fig3: [stickslip/e0.82_P21_Usp0.45_U_pre10, stickslip/e0.82_P21_Usp0.45_U_pre0]
      fig1c: [chute/e0.92_d_w1_th35_theta_end18]
      chute_profiles: {e: 0.92, d_w: 1, wall_gap: 0, theta: [12, 15, 18, 21, 24]}
    validation:
      couette:
        fixed: {N: 750, L: 30, d_w: 2, e: 0.92, P_ext: 24, U: 10, t_settle: 20, t_shear: 60}
        seeds: [1, 2]
        engines: [lammps, liggghts, reference]
        t_steady: 10
        errors: blocks
  # the paper profile with 9 independent realisations of every run, for error bars that the
  # paper profile cannot afford on two cores (docs/benchmarks.md gives its cost): for a cluster,
  #   snakemake --profile workflow/profiles/slurm --config profile=precise max_ranks=64
  precise:
    extends: paper
    realisations: 9
  # theta_r on another engine: fixed angles at e = 0.82 on the d_w = 2 wall (gaps of 0.5 d), where
  # the pile slides on its base (the wall study), the same runs on LAMMPS and on LIGGGHTS. On LIGGGHTS:
  #   snakemake -j2 --config profile=chute_check engine=liggghts -- results/chute_check-liggghts/tables/angles.csv
  chute_check:
    runs:
      chute:
        fixed: {N: 750, L: 30, d_w: 2, t_settle: 10, theta: 35, t_hold: 3, t_ramp: 2, t_run: 80, t_dump: 1}
        sweep:
          e: [0.82]
          theta_end: [10, 11, 12, 13]
  smoke:
    # twice the paper's time step, with its check (dt_check) as the study's would be
    dt_factor: 2
    runs:
      couette:
        fixed: &smoke_couette {N: 150, L: 15, d_w: 2, t_settle: 2, t_shear: 3, t_dump: 0.05, t_restart: 1}
        realisations: 2
        sweep:
          e: [0.92]
          P_ext: [24]
          U: [5, 10]
      stickslip:
        fixed: {N: 60, L: 10, M_w: 10, t_settle: 1, t_shear: 6, t_pre: 2, t_dump: 1, t_restart: 1}
        sweep:
          U_sp: [0.45, 2]
          U_pre: [5]
      chute:
        - fixed: &smoke_ramp {N: 60, L: 10, d_w: 1, t_settle: 1, theta: 26, theta_end: 45, t_ramp: 4, t_run: 4, t_dump: 0.5}
          sweep:
            e: [0.92]
        - fixed: &smoke_angles {N: 60, L: 10, d_w: 2, t_settle: 1, theta: 40, t_hold: 1, t_ramp: 0.5, t_run: 4, t_dump: 0.2}
          sweep:
            e: [0.92]
            theta_end: [5, 20]
      # beyond the paper: a vertical channel, the example geometry of docs/extending.md. The flow
      # is steady after about 15 (d/g)^1/2 (measured), so 40 leave more than 20 to average
      channel:
        fixed: {N: 60, L: 10, d_w: 2, H: 12, t_run: 40, t_dump: 0.2, t_restart: 5}
        sweep:
          e: [0.92]
      # beyond the paper: a rotating drum, the second example of docs/extending.md. At Fr = 0.08
      # it is steady within 15 (d/g)^1/2 of the start of the turn (measured), so 30 leave 15 to
      # average; its settled packing is a run of its own, which the turning run starts from
      drum:
        fixed: {N: 80, R: 8, t_settle: 6, t_run: 30, t_dump: 0.2, t_restart: 5}
        sweep:
          omega: [0.1]
    spring:
      stickslip:
        fixed: {N: 60, L: 10, M_w: 10, t_settle: 1, t_shear: 6, t_pre: 2, t_dump: 1, t_restart: 1, k_sp: 80}
        sweep:
          U_sp: [0.45, 2]
          U_pre: [5]
    walls:
      couette:
        - fixed: {N: 150, L: 15, d_w: 2, t_settle: 2, t_shear: 3, t_dump: 0.05}
          sweep: {U: [5], wall_jitter: [0, 0.2]}
        - fixed: {N: 150, L: 15, d_w: 1, wall_gap: 0, top_d_w: 2, top_wall_gap: 0.5, t_settle: 2, t_shear: 3,
                  U_pre: 5, t_pre: 1, t_dump: 0.05}
          sweep: {U: [0.5], top_layers: [1, 2]}
      chute:
        fixed: {N: 60, L: 10, d_w: 2, t_settle: 1, theta: 40, t_hold: 1, t_ramp: 0.5, t_run: 4, t_dump: 0.2}
        sweep: {theta_end: [20], wall_offset: [0, 0.3]}
    # delta = 0 is the smoke study's own runs
    polydisperse:
      couette:
        fixed: *smoke_couette
        realisations: 2
        sweep: {e: [0.92], P_ext: [24], U: [5, 10], polydispersity: [0, 0.2]}
      chute:
        - fixed: *smoke_ramp
          sweep: {e: [0.92], polydispersity: [0, 0.2]}
        - fixed: *smoke_angles
          sweep: {e: [0.92], theta_end: [5, 20], polydispersity: [0, 0.2]}
    mpi_check:
      geometry: couette
      fixed: {N: 150, L: 15, d_w: 2, t_settle: 2, t_shear: 3, t_dump: 0.05, t_restart: 1}
      ranks: [1, 2]
      t_steady: 1
    dt_check:
      geometry: couette
      fixed: {N: 150, L: 15, d_w: 2, e: 0.92, P_ext: 24, U: 10, t_settle: 2, t_shear: 4, t_dump: 0.1}
      seeds: [1, 2, 3, 4]
      t_steady: 1
      errors: larger
    figures:
      fig4: couette/e0.92_P24_U10
      fig1: [couette/e0.92_P24_U5, couette/e0.92_P24_U10]
      fig3: [stickslip/e0.82_P21_Usp0.45_U_pre5]
      fig1c: [chute/e0.92_d_w2_th40_theta_end20]
      chute_profiles: {e: 0.92, d_w: 2, wall_gap: 0.5, theta: [5, 20]}
    validation:
      couette:
        fixed: {N: 60, L: 10, M_w: 10, e: 0.92, P_ext: 24, U: 5, t_settle: 2, t_shear: 4, t_dump: 0.2}
        seeds: [1, 2]
        engines: [lammps, liggghts, reference]
        t_steady: 1
        errors: blocks
