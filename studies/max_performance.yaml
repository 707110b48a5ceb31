# Case study 2 (Hazare 2014, §5.2): maximum-performance concepts, one per trade-off weight
# set of Table 12 (0.7 on one attribute, 0.1 on the others), on the sporty RWD coupe.
# Run:  mdo-handling run studies/max_performance.yaml [--profile fast]
schema_version: 1
kind: max_performance
name: Maximum-performance concepts for the sporty RWD coupe
description: >
  Four concepts (Sporty, Fun-to-Drive, Comfort, Safety) with the optimistic goal of every
  attribute 500 % better than the reference (out of reach), weighted by Table 12.
seed: 0
max_performance:
  market: market/autopacific_2013.yaml   # its tradeoff_weights are Table 12
  aspiration_percent: 500
  published: published/hazare2014_table13.yaml  # Table 13, compared in the report
design:
  vehicle: vehicles/rwd_coupe_reference.yaml
  redesigned_axles: [front]
  level2:
    # One level-2 element per axle (kinematics and compliance on one set of knuckle
    # points). With the dissertation's split (two elements whose copies of the knuckle
    # points are tied through level 1) the 500 % goal pulls the points 35-43 mm, and the
    # consensus of the two copies walked there by a scaled 0.03 per iteration: no concept
    # converged in 25 iterations (dual residuals 0.004-0.06), Comfort ended at 1.3795,
    # 2.4 % above the all-in-one optimum (docs/case_studies.md, "One element per axle").
    partition: axle
  # Defaults: targets start at the reference hardpoints' and bushings' coefficients
  # (initial_targets: components), and the compliance bounds that exclude them are
  # widened to hold Table 22's band about them (coefficient_bounds: recentred).
  ga:
    pop_size: 24
    # The aspiration (500 %) is out of reach, so every ATC iteration's GA still finds
    # improvements after 20 generations (fun-to-drive concept: Eq. 5 1.99 with 20,
    # 1.87 with 40); 40 generations per level-1 solve.
    max_generations: 40
    stall_generations: 50
    function_tolerance: 1.0e-3
    polish: SLSQP              # each level-1 GA solve polished (as in brand_concepts.yaml)
    polish_maxiter: 20
  atc:
    # The 500 % goal keeps pulling the targets, so the design approaches its optimum by
    # steps the penalty weights set (brand concepts converge in 3-5 iterations, these in
    # 15-40): a cap, not a budget.
    max_iter: 80
    # The cascade of issue 13 (as in brand_concepts.yaml): level 1 by blocks, initial
    # weights from the objective's sensitivity (a target's first step about 10 % of its
    # scale), beta 1.3; converged at 1 % gaps and gap change.
    weight_step: 0.1
    beta: 1.3
    tol_consistency: 1.0e-2
    tol_change: 1.0e-2
    # Stationarity: the objective changed by less than 0.1 % over the last 10 iterations,
    # and the dual residual (the targets' step times 2 w w) is below 1e-2. Measured with
    # one element per axle and 80 iterations: once the objective stops falling its
    # iteration-to-iteration scatter is about 1e-4 and the dual residual scatters between
    # 6e-4 and 1.6e-2 on the level-1 GA's fresh seeds (Fun-to-Drive, iterations 40-80),
    # so the 1e-3 of a polished GA on the analytic problems was never met twice in a row;
    # a creep of 3e-4 per iteration (Fun-to-Drive alone, iterations 18-22) fails the
    # window. docs/case_studies.md, "One element per axle".
    tol_objective: 1.0e-3
    objective_window: 10
    tol_dual: 1.0e-2
    # Weights of entries already within 1 % stop growing: measured without this (25
    # iterations), Sporty's gaps stayed below 3e-4 from iteration 18 while its dual residual
    # rose from 7e-3 to 0.13 (the weights of consistent entries kept growing on the GA's
    # scatter), and Comfort's stayed at 0.5-1.0, so neither could be declared converged.
    hold_consistent: true
profiles:
  compare:                     # the cascade beside the all-in-one yardstick (issue 13)
    design:
      all_in_one: {compare: true}
  fast:
    max_performance:
      sets: [Sporty, Comfort]
    design:
      ga:
        pop_size: 8
        max_generations: 3
        stall_generations: 3
      level2:
        maxiter: 10
      atc:
        max_iter: 2
  one_concept:                 # one concept, one ATC iteration: for studies that run this
    max_performance:           # one several times (architecture_bandwidth's fast profile)
      sets: [Sporty]
    design:
      ga:
        pop_size: 8
        max_generations: 2
        stall_generations: 2
        polish_maxiter: 5
      level2:
        pop_size: 8
        max_generations: 1
        maxiter: 5
      atc:
        max_iter: 1
