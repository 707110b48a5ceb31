# Reference vehicle of case study 1: the sporty RWD coupe (dissertation Tables 7 and 10).
# Run:  mdo-handling metrics studies/vehicles/rwd_coupe_reference.yaml
# Units are those of each key's declaration (mdo_handling/vehicle.py); values the
# dissertation does not give are marked "assumed" with the reason.
schema_version: 1
name: Sporty RWD coupe (reference)
description: >
  Table 7 geometry and inertia, Table 10 subsystem-level variables, 80 km/h scenarios.
vehicle:
  mass_total: 1378                  # kg, Table 7
  unsprung_mass_front: 97           # kg, Table 7 (both wheels)
  unsprung_mass_rear: 94            # kg, Table 7
  sprung_mass: 1187                 # kg, Table 7
  yaw_inertia: 1936                 # kg m2, Table 7 (whole vehicle)
  roll_inertia: 392                 # kg m2, Table 7; used as the sprung mass's about its CG
  pitch_inertia: 1946               # kg m2, Table 7 (the pitch gradient is quasi-static)
  roll_yaw_product_of_inertia: 0.0  # kg m2, assumed: Table 7 gives none
  wheelbase: 2.706                  # m, Table 7
  track_width: 1.499                # m, Table 7 (front = rear)
  vehicle_width: 1.684              # m, Table 7
  vehicle_height: 1.407             # m, Table 7
  cg_to_front_axle: 1.261           # m, Table 7
  cg_to_rear_axle: 1.445            # m, Table 7
  sprung_cg_to_front_axle: 1.250    # m, Table 7
  sprung_cg_to_rear_axle: 1.456     # m, Table 7
  cg_height: 0.500                  # m, Table 7
  sprung_cg_height: 0.550           # m, Table 7
  unsprung_cg_height_front: 0.318   # m, Table 7
  unsprung_cg_height_rear: 0.318    # m, Table 7
  drive_layout: rwd                 # Table 7's "sporty RWD coupe"
  tire_vertical_stiffness: 200      # N/mm, assumed: passenger-car tire (Gillespie ch. 5)
  friction_coefficient: 1.0         # assumed: dry asphalt (B.35's mu)
  brake_distribution_front: 0.70    # assumed: fixed front brake share of a front-engined car
  long_force_compliance_steer_front: 2.0e-5  # deg/N, assumed: toe-out per braking force
  long_force_compliance_steer_rear: 1.0e-5   # deg/N, assumed (A.5 needs them; no value given)
# Subsystem level: Table 10 in the catalogue's units (mdo_handling/variables.py). The suspension
# coefficients of both axles are those of the reference components (the plugins' reference
# hardpoints and bushings, this file's tire stiffness), evaluated bottom-up by
# `python tools/reference_coefficients.py --write`, so that the reference is one car
# (tests/test_reference_vehicle.py); they lie within 1 % of Table 10 (the rear camber
# compliance 3.6 %), docs/suspension.md.
subsystem:
  roll_stiffness_total: 1641
  roll_stiffness_dist_front: 0.653
  wheel_rate_front: 26.6
  wheel_rate_rear: 18.4
  shock_damping_front: 2420
  shock_damping_rear: 1746
  lat_force_compliance_steer_front: -9.99905e-05  # components bottom-up; Table 10: -0.000101
  lat_force_compliance_steer_rear: 5.95635e-06  # components bottom-up; Table 10: 5.9e-06
  lat_force_camber_compliance_front: 0.00011682  # components bottom-up; Table 10: 0.000118
  lat_force_camber_compliance_rear: 6.11965e-05  # components bottom-up; Table 10: 6.35e-05
  roll_camber_front: -0.619994                  # components bottom-up; Table 10: -0.62
  roll_camber_rear: -0.637009                   # components bottom-up; Table 10: -0.637
  roll_steer_front: 0.0350104                   # components bottom-up; Table 10: 0.035
  roll_steer_rear: -0.0440043                   # components bottom-up; Table 10: -0.044
  roll_center_height_front: 56.999              # components bottom-up; Table 10: 57
  roll_center_height_rear: 99.7005              # components bottom-up; Table 10: 99.7
  anti_dive_angle_front: 2.00001                # components bottom-up; Table 10: 2
  anti_squat_angle_rear: 13.9999                # components bottom-up; Table 10: 14
  steering_ratio: 16.4
  mechanical_trail: 30                          # components bottom-up; Table 10: 30
  kingpin_inclination: 12.39                    # components bottom-up; Table 10: 12.39
  caster_angle: 7.50013                         # components bottom-up; Table 10: 7.5
  scrub_radius: 33.9993                         # components bottom-up; Table 10: 34
  aligning_torque_compliance_steer_front: 0.000285832  # components bottom-up; Table 10: 0.000283
  aligning_torque_compliance_steer_rear: 0.000337322  # components bottom-up; Table 10: 0.000334
  tire_a3: 2203
  tire_a4: 11.21
  relaxation_length: 422.5
  pneumatic_trail: 27.7
scenario:
  speed: 80                 # km/h, Table 8
  lateral_accel: 0.4        # G, Appendix C step steer; steady operating point (ISO 4138 ~4 m/s2)
  accel_out_of_turn: 0.2    # G, assumed: ISO 7975's smallest longitudinal step, 2 m/s2
  bump_height: 20           # mm, assumed: Bergman's rubber strip (Fig. 56 gives no size)
  bump_length: 300          # mm, assumed
  step_ramp_time: 0.15      # s, ISO 7401 steering rise time
  step_duration: 6.0        # s
