$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  The granflow study. The shape is checked here; every parameter value is checked by
  granflow_wf.params, which names the key and what it allows.
type: object
required: [profile, profiles]
additionalProperties: false
$defs:
  geometry:
    description: a geometry's name; granflow_wf.study fills the list from granflow_wf.geometries
    enum: []
  ranks:
    description: a number of MPI ranks; granflow_wf.study sets the maximum (max_ranks)
    type: integer
    minimum: 1
  block:
    description: fixed settings, and sweeps whose product gives the runs
    type: object
    additionalProperties: false
    properties:
      fixed: {$ref: "#/$defs/settings"}
      sweep:
        description: >
          lists of values whose product gives the runs: at most 1,000 values a list (the paper's
          longest has 11), and granflow_wf.study refuses a block that plans more than 10,000 runs
          (its sweeps' product times its realisations; the precise profile plans 810 in all), so
          that a typo cannot plan millions of runs before any is checked
        type: object
        propertyNames: {pattern: "\\A[A-Za-z_][A-Za-z0-9_]*\\Z"}
        additionalProperties:
          type: array
          minItems: 1
          maxItems: 1000
          items: {type: [number, string]}
      ranks:
        description: MPI ranks of each of the block's runs (the simulate rule's `tasks` resource)
        $ref: "#/$defs/ranks"
      realisations:
        description: >
          independent realisations of each of the block's state points (seeds seed, seed + 1, ...,
          each with its own settled packing); the tables give their mean and the standard error
          from their spread; at most 100 (the precise profile asks for 9; a typo of a million
          would plan a million runs a state point before anything is checked)
        type: integer
        minimum: 1
        maximum: 100
  runs:
    description: for each geometry, a block of runs or a list of them
    type: object
    propertyNames: {$ref: "#/$defs/geometry"}
    additionalProperties:
      oneOf:
        - {$ref: "#/$defs/block"}
        - {type: array, minItems: 1, items: {$ref: "#/$defs/block"}}
  settings:
    type: object
    propertyNames: {pattern: "\\A[A-Za-z_][A-Za-z0-9_]*\\Z"}
    additionalProperties: {type: [number, string]}
properties:
  profile:
    type: string
    # \A and \Z, not ^ and $: $ also matches before a trailing newline
    pattern: "\\A[A-Za-z0-9_]+\\Z"
    description: which entry of `profiles` to run
  max_ranks:
    type: integer
    minimum: 1
    description: >
      the most MPI ranks a run may ask for (default: this machine's cores); a cluster profile
      sets it to what its nodes hold
  engine:
    enum: [lammps, liggghts]
    description: >
      the engine of every run of the study (default lammps); a study on LIGGGHTS writes to
      results/PROFILE-liggghts. A block's fixed or sweep may choose the engine of its runs.
  profiles:
    type: object
    additionalProperties:
      type: object
      additionalProperties: false
      properties:
        extends:
          type: string
          description: another profile whose entries this one takes where it gives none of its own
        realisations:
          type: integer
          minimum: 1
          maximum: 100
          description: the least number of independent realisations of every state point of the profile's runs (at most 100)
        dt_factor:
          type: number
          minimum: 1
          maximum: 4.4
          description: >
            the time step of the profile's runs in units of the paper's (1.12e-4 (d/g)^1/2, t_col/44
            at e = 0.92); a block's own dt wins. Anything but 1 needs a dt_check, whose table says
            whether the numbers hold at the larger step. granflow_wf.params refuses a step above
            t_col/10.
        dt_check:
          description: >
            one state point run at the paper's dt and at dt_factor times it, each over seeds,
            compared as statistics (validation/dt.md; a row of the summary)
          type: object
          additionalProperties: false
          required: [geometry, fixed, seeds, t_steady]
          properties:
            # compared on the Couette cell's wall stresses, h and V_x profile
            geometry: {enum: [couette]}
            fixed: {$ref: "#/$defs/settings"}
            seeds:
              type: array
              minItems: 1
              maxItems: 20
              uniqueItems: true
              items: {type: integer, minimum: 1}
            t_steady: {type: number, minimum: 0}
            errors:
              enum: [seeds, blocks, larger]
              description: >
                where each set's error comes from (default blocks): the spread of the seeds, the
                block errors of each run combined, or the larger of the two, quantity by quantity
        runs: {$ref: "#/$defs/runs"}
        walls:
          description: >
            the wall study: runs like `runs`, each wall design at the state points where the
            walls are judged; its table and figure read them, nothing else does
          $ref: "#/$defs/runs"
        spring:
          description: >
            the spring scan: stick-slip runs like `runs` with other springs (k_sp); its table and
            figure draw them beside the study's own stick-slip runs
          $ref: "#/$defs/runs"
        polydisperse:
          description: >
            the polydispersity study: runs like `runs` with grains of unequal size, at the Fig. 4
            point, along its P_xy(U) curve and in the chute; its table and figure read them
          $ref: "#/$defs/runs"
        figures:
          type: object
          additionalProperties: false
          properties:
            fig4: {type: string, description: "the run (geometry/name) that Fig. 4 shows"}
            fig1:
              type: array
              minItems: 1
              items: {type: string}
              description: the runs whose snapshots make Figs. 1a/b
            fig3:
              type: array
              minItems: 1
              maxItems: 2
              items: {type: string}
              description: the stick-slip run that Fig. 3 shows, and optionally a second one drawn in grey
            fig1c:
              type: array
              minItems: 1
              items: {type: string}
              description: the steady chute run(s) whose snapshots make Fig. 1c; its wall is the wall of the chute's theta_r in the summary
            chute_profiles:
              type: object
              description: the fixed-angle chute runs whose profiles the chute_profiles figure shows
              additionalProperties: false
              required: [e, d_w, wall_gap, theta]
              properties:
                e: {type: number}
                d_w: {type: number}
                wall_gap: {type: number, description: "the wall's actual gap (derived wall_gap), d"}
                theta:
                  type: array
                  minItems: 1
                  items: {type: number}
        mpi_check:
          description: one Couette state point run on each number of MPI ranks, compared as statistics
          type: object
          additionalProperties: false
          required: [geometry, fixed, ranks, t_steady]
          properties:
            # the ranks are compared on the Couette cell's wall stresses, h and V_x profile
            geometry: {enum: [couette]}
            fixed: {$ref: "#/$defs/settings"}
            ranks:
              type: array
              minItems: 2
              maxItems: 2
              uniqueItems: true
              items: {$ref: "#/$defs/ranks"}
            t_steady: {type: number, minimum: 0}
        validation:
          type: object
          propertyNames: {enum: [couette]}
          additionalProperties:
            type: object
            additionalProperties: false
            required: [fixed, seeds, t_steady, errors]
            properties:
              fixed: {$ref: "#/$defs/settings"}
              seeds:
                description: the seeds each engine runs, at most 100 (as a block's realisations)
                type: array
                minItems: 2
                maxItems: 100
                uniqueItems: true
                items: {type: integer, minimum: 1}
              t_steady: {type: number, minimum: 0}
              engines:
                description: the engines that run each seed (default lammps and reference)
                type: array
                minItems: 2
                uniqueItems: true
                items: {enum: [lammps, liggghts, reference]}
              errors:
                enum: [seeds, blocks, larger]
                description: >
                  error bars from the spread of the seeds (many short runs), from the block
                  averages of each run combined (a few long runs), or the larger of the two
