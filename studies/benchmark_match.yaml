# Case study 4 (dissertation §5.4, Tables 16-20): redesign vehicle B, the sporty RWD coupe,
# toward the handling metrics of vehicle A, a compact FWD hatchback (Table 16).
# Run:   mdo-handling run studies/benchmark_match.yaml --out runs/benchmark_match
# CI:    mdo-handling run studies/benchmark_match.yaml --profile fast --out /tmp/bm -q
# N2:    mdo-handling n2 studies/benchmark_match.yaml --out runs/benchmark_match_n2.html
schema_version: 1
kind: benchmark_match
name: Vehicle B toward vehicle A (benchmark matching)
description: >
  Steering, tires and both suspensions of the RWD coupe are design variables; only the
  wheel-side (knuckle) points and the bushings of the front double wishbone and the rear
  five-link are redesigned. Objective: sum of the normalized differences from vehicle A's
  metrics.
seed: 0
benchmark_match:
  benchmark: vehicles/benchmark_vehicle_a.yaml
  # Table 17's vehicle B and optimized vehicle B, compared in the report
  published: published/hazare2014_table17.yaml
design:
  vehicle: vehicles/rwd_coupe_reference.yaml
  redesigned_axles: [front, rear]
  suspensions: {front: double_wishbone, rear: five_link}
  free_variables:
    # Table 18: suspension (both axles), steering and tire variables
    - roll_stiffness_total
    - roll_stiffness_dist_front
    - wheel_rate_front
    - wheel_rate_rear
    - shock_damping_front
    - shock_damping_rear
    - steering_ratio
    - tire_a3
    - tire_a4
    - relaxation_length
    - pneumatic_trail
    # (the kinematic and compliance coefficients of both axles, including the steer-axis
    # geometry and the aligning-torque compliance steer, are level-2 targets and free)
  # The reference vehicle file holds its own hardpoints' and bushings' coefficients
  # (issue 13: one car bottom-up, tools/reference_coefficients.py), so the run starts
  # consistent. The cascade of issue 13 as in brand_concepts.yaml: level 1 by blocks (GA +
  # SLSQP polish over the free variables, a gradient step on the 22 coefficient targets of
  # both axles), initial weights from the objective's sensitivity, beta 1.3.
  ga: {pop_size: 24, max_generations: 40, stall_generations: 50, function_tolerance: 1.0e-3,
       polish: SLSQP, polish_maxiter: 20}
  # Convergence: 1 % gaps, gap change and objective change. Measured with the automatic
  # multiplier and dual tolerances (0.15 and 0.015 times max(1, |v|) here): the objective
  # settled at 10.60 (from 15.10) after 8 iterations and the gaps fell below 1 % after 9,
  # but the dual residual stayed at 0.4-1.3 (the level-1 GA's scatter moves the 22 targets a
  # little every iteration) and the run stopped at 15 iterations (104k evaluations)
  # unconverged; hence the first wave's bound of 2 for this problem (its objective is 10-15,
  # so a multiplier step of 2 is a term of ~1 %).
  atc: {max_iter: 15, weight_step: 0.1, beta: 1.3, tol_consistency: 1.0e-2,
        tol_change: 1.0e-2, tol_objective: 1.0e-2, tol_multiplier: 2.0, tol_dual: 2.0}
profiles:
  fast:
    design:
      ga: {pop_size: 6, max_generations: 1, stall_generations: 1, polish: SLSQP, polish_maxiter: 2}
      level2: {pop_size: 24, max_generations: 1, maxiter: 5}
      atc: {max_iter: 2}
  compare:                     # the cascade beside the all-in-one yardstick (issue 13)
    design:
      all_in_one: {compare: true}
