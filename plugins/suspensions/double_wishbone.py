"""Double-wishbone (short-long arm) front suspension: two A-arms and a tie rod.

The lower and upper A-arms are each two two-force links (front and rear legs) sharing the
outer ball joint; with the tie rod they are the five links of the dissertation's
elasto-kinematic model (Appendix B, Figure 67; Table 11 numbers the links in this order).
The steer axis is the line through the two ball joints.

Reference hardpoints: the sporty RWD coupe of Table 7 (track 1.499 m, wheel centre at the
front unsprung-mass CG height, 0.318 m). How they were chosen is in ``docs/suspension.md``
and reproduced by ``tools/fit_reference_hardpoints.py``: the ball joints are placed on
the steer axis that gives Table 10's kingpin inclination, caster, scrub radius and
mechanical trail exactly; the inner pivots and the tie-rod inner joint are then fitted
(least squares, staying close to a textbook layout) to Table 10's roll camber, roll steer,
roll-centre height and anti-dive angle. Last, the joint fit (``--joint``) moved the link
points (knuckle points within ±25 mm, body-side points within ±30 mm, clear of the
205/45 R17 wheel) and scaled the A-arm bushings (0.2-4 x Table 11) so that the same
eight kinematic coefficients stay exact and the three axle compliances are within 1 % of
Table 10: one car at the component and the subsystem level.
"""

from __future__ import annotations

from mdo_handling.plugin_api import Link, SuspensionType


class DoubleWishbone(SuspensionType):
    """Front double wishbone: lower and upper A-arms (front and rear legs) and a tie rod."""

    id = "double_wishbone"
    description = ("Double wishbone (front): lower and upper A-arms and tie rod as five "
                   "two-force links, spring and tire.")
    axle = "front"
    anti_pitch = "anti_dive"
    anti_pitch_point = "contact_patch"
    point_names = (
        "lower_front_inner", "lower_rear_inner", "lower_outer",
        "upper_front_inner", "upper_rear_inner", "upper_outer",
        "tie_rod_inner", "tie_rod_outer",
        "spring_body", "spring_carrier", "wheel_center",
    )
    links = (
        Link("lower_front", "lower_front_inner", "lower_outer", "lower A-arm, front leg"),
        Link("lower_rear", "lower_rear_inner", "lower_outer", "lower A-arm, rear leg"),
        Link("upper_front", "upper_front_inner", "upper_outer", "upper A-arm, front leg"),
        Link("upper_rear", "upper_rear_inner", "upper_outer", "upper A-arm, rear leg"),
        Link("tie_rod", "tie_rod_inner", "tie_rod_outer", "steering tie rod"),
    )
    kingpin_pairs = (("lower_front", "lower_rear"), ("upper_front", "upper_rear"))
    # REFERENCE-POINTS-BEGIN (written by tools/fit_reference_hardpoints.py)
    reference_points_mm = {
        "lower_front_inner": (170.0, 304.94, 152.341),
        "lower_rear_inner": (-178.629, 338.029, 138.747),
        "lower_outer": (10.91, 683.647, 145.0),
        "upper_front_inner": (155.302, 424.88, 462.169),
        "upper_rear_inner": (-140.316, 439.352, 401.375),
        "upper_outer": (-29.903, 615.546, 455.0),
        "tie_rod_inner": (110.0, 380.0, 179.907),
        "tie_rod_outer": (155.0, 635.0, 185.0),
        "spring_body": (-10.0, 560.0, 650.0),
        "spring_carrier": (0.804, 639.77, 199.979),
        "wheel_center": (0.0, 749.5, 318.0),
    }
    reference_spring_stiffness = 30.36
    # REFERENCE-POINTS-END
    # Joint fit (tools/fit_reference_hardpoints.py --joint), N/mm: Table 11 (reference vehicle)
    # times lower_front 0.20, lower_rear 4.00, upper_front 0.57, upper_rear 0.41;
    # the tie rod is rigid (1.0E+09).
    reference_link_stiffness = {
        "lower_front": 661.0,
        "lower_rear": 7540.0,
        "upper_front": 4431.0,
        "upper_rear": 1456.0,
        "tie_rod": 1.0e+09,
    }
    # Tire radial stiffness, N/mm: the reference vehicle file's value (an assumption
    # for a passenger-car tire, Gillespie ch. 5; Pacejka, Tire and Vehicle Dynamics,
    # 3rd ed., §9: 200-250 N/mm); the dissertation gives none. The vehicle design
    # passes the vehicle file's value, so one tire has one stiffness.
    reference_tire_stiffness = 200.0
