# Case study 1 (Hazare 2014, §5.1) on another architecture (issue 15): one chassis concept
# per brand on the FWD compact hatchback (MacPherson front, twist-beam rear), with the same
# market data as brand_concepts.yaml. The attribute targets are the market's % differences
# applied to this car's own reference attributes.
# Run:  mdo-handling run studies/fwd_brand_concepts.yaml            (full settings)
#       mdo-handling run studies/fwd_brand_concepts.yaml --profile fast   (CI budget)
# Each brand's desired attribute targets (Table 2's % differences on the reference
# attributes) and DNA weights (Table 3) make the Eq. 5 objective of one ATC run.
schema_version: 1
kind: brand_concepts
name: Brand concepts for the FWD compact hatchback
description: >
  Five concepts (BMW, MINI, Toyota, Lexus, Volvo) from one front-drive architecture:
  steering, tires (identical front and rear) and front-axle suspension may change (Table
  22's variables), the MacPherson strut's knuckle points and bushings are redesigned at
  level 2.
seed: 0
brand_concepts:
  market: market/autopacific_2013.yaml
  brands: [BMW, MINI, Toyota, Lexus, Volvo]
  # no published concepts: the dissertation has no front-drive car
design:
  vehicle: vehicles/fwd_compact_reference.yaml   # suspensions: macpherson, twist_beam
  # free_variables: the default is case study 1's 21 variables of Table 22
  #   (steering, tire, front suspension); bounds: Table 22 via the catalogue.
  redesigned_axles: [front]
  # Defaults: targets start at the reference hardpoints' and bushings' coefficients
  # (initial_targets: components), and the compliance bounds that exclude them are
  # widened to hold Table 22's band about them (coefficient_bounds: recentred).
  ga:
    pop_size: 24
    # the dissertation's extra generation limit (§3.4; its value is not given): 40, as in
    # max_performance (with 20 the Lexus concept stopped at Eq. 5 0.030, short of its
    # comfort target, and Toyota's design came out more comfortable)
    max_generations: 40
    stall_generations: 50      # §3.4: function tolerance 1e-3 over 50 stall generations
    function_tolerance: 1.0e-3
    # each level-1 GA solve of the free variables polished by SLSQP (forward differences in
    # one population run): the GA finds the basin, the polish the corner of Eq. 5's kinks
    polish: SLSQP
    polish_maxiter: 20
    # the polishes on the unit box of the bounds, and weights held within tol_consistency,
    # as in brand_concepts.yaml: measured on seeds 0-5, 2 of 30 concepts at the iteration
    # limit as with the raw polish and the classic weight rule, 60,200 evaluations per study
    # on average (62,400), Eq. 5 lower on every seed (docs/performance.md, section 13)
    polish_scaling: bounds
  level2:
    polish_scaling: bounds
  atc:
    max_iter: 15
    # The cascade of issue 13: level 1 by blocks (the GA, then SLSQP, on the free variables
    # with the targets held; an L-BFGS-B step on the coefficient targets; the knuckle points
    # in closed form) and initial weights from the objective's sensitivity, so that a
    # target's first step is about 10 % of its scale (weight_step); beta grows the weights
    # where the gaps do not shrink. Converged: gaps, their change and the objective's change
    # within 1 %, on two iterations in a row.
    weight_step: 0.1
    beta: 1.3
    tol_consistency: 1.0e-2
    tol_change: 1.0e-2
    tol_objective: 1.0e-2
    # Eq. 5 is a weighted sum of absolute deviations, never negative: a concept within 1e-4
    # of its targets is optimal whatever the multipliers do, so there only the gaps and their
    # change must be within 1 % (measured on the FWD compact without it: BMW and Volvo met
    # their targets to Eq. 5 < 5e-5 with gaps < 0.3 % from iteration 5, yet ran to the
    # 15-iteration limit, their dual residual scattering 2e-3 to 4e-2 on the GA's noise).
    objective_floor: 1.0e-4
    hold_consistent: true
profiles:
  compare:                     # the cascade beside the all-in-one yardstick (issue 13)
    design:
      all_in_one: {compare: true}
  fast:                        # CI: a tiny budget, two brands, checks the machinery
    brand_concepts:
      brands: [MINI, Lexus]
    design:
      ga:
        pop_size: 8
        max_generations: 3
        stall_generations: 3
      level2:
        maxiter: 10
      atc:
        max_iter: 2
