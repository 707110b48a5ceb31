"""Five-link independent rear suspension (Appendix B, Figure 67).

Two lower links, two upper links and a toe link, each a two-force member with spherical
joints, plus spring and tire: the seven elements of Eq. B.36-B.47. The link order follows
Table 20's "Link 1-5" read like Table 11: lower front, lower rear, upper front, upper rear,
toe link (the softest, Link 5). The virtual steer axis passes through the crossing points
of the lower and of the upper link pairs (Reimpell §3.4).

Reference hardpoints: the sporty RWD coupe of Table 7 (track 1.499 m, wheel centre at the
rear unsprung-mass CG height, 0.318 m), fitted to Table 10's rear roll camber, roll steer,
roll-centre height and anti-squat angle (``docs/suspension.md``,
``tools/fit_reference_hardpoints.py``), then by the joint fit (``--joint``: link points
within ±25 mm (knuckle) / ±30 mm (body), clear of the 205/45 R17 wheel; bushings 0.2-4 x
Table 20) to the same four coefficients exactly and Table 10's three axle compliances
(lateral-force steer and aligning-torque steer within 1 %, camber within 3.6 %). The
rear axle is driven with a body-mounted final drive, so its side-view angle is an
anti-squat angle at the wheel centre.
"""

from __future__ import annotations

from mdo_handling.plugin_api import Link, SuspensionType


class FiveLink(SuspensionType):
    """Rear five-link: two lower, two upper and a toe link."""

    id = "five_link"
    description = "Five-link (rear): five two-force links, spring and tire."
    axle = "rear"
    anti_pitch = "anti_squat"
    anti_pitch_point = "wheel_center"
    point_names = (
        "lower_front_inner", "lower_front_outer", "lower_rear_inner", "lower_rear_outer",
        "upper_front_inner", "upper_front_outer", "upper_rear_inner", "upper_rear_outer",
        "toe_link_inner", "toe_link_outer", "spring_body", "spring_carrier", "wheel_center",
    )
    links = (
        Link("lower_front", "lower_front_inner", "lower_front_outer", "Link 1, lower front"),
        Link("lower_rear", "lower_rear_inner", "lower_rear_outer", "Link 2, lower rear"),
        Link("upper_front", "upper_front_inner", "upper_front_outer", "Link 3, upper front"),
        Link("upper_rear", "upper_rear_inner", "upper_rear_outer", "Link 4, upper rear"),
        Link("toe_link", "toe_link_inner", "toe_link_outer", "Link 5, toe link"),
    )
    kingpin_pairs = (("lower_front", "lower_rear"), ("upper_front", "upper_rear"))
    # REFERENCE-POINTS-BEGIN (written by tools/fit_reference_hardpoints.py)
    reference_points_mm = {
        "lower_front_inner": (270.0, 320.0, 221.14),
        "lower_front_outer": (85.0, 725.0, 155.0),
        "lower_rear_inner": (-130.0, 360.0, 143.11),
        "lower_rear_outer": (-35.0, 685.0, 145.0),
        "upper_front_inner": (180.0, 450.0, 486.474),
        "upper_front_outer": (15.0, 615.0, 455.0),
        "upper_rear_inner": (-230.0, 460.0, 371.019),
        "upper_rear_outer": (-15.0, 615.0, 445.908),
        "toe_link_inner": (-277.532, 388.885, 223.522),
        "toe_link_outer": (-165.0, 690.573, 245.0),
        "spring_body": (-60.0, 560.0, 650.0),
        "spring_carrier": (-58.605, 652.23, 218.344),
        "wheel_center": (0.0, 749.5, 318.0),
    }
    reference_spring_stiffness = 21.63
    # REFERENCE-POINTS-END
    # Joint fit (tools/fit_reference_hardpoints.py --joint), N/mm: Table 20 (Vehicle B)
    # times lower_front 0.20, lower_rear 0.40, upper_front 0.20, upper_rear 0.20, toe_link 3.77.
    reference_link_stiffness = {
        "lower_front": 2000.0,
        "lower_rear": 4047.0,
        "upper_front": 2000.0,
        "upper_rear": 2000.0,
        "toe_link": 18845.0,
    }
    # Tire radial stiffness, N/mm: the reference vehicle file's value (an assumption
    # for a passenger-car tire, Gillespie ch. 5; Pacejka, Tire and Vehicle Dynamics,
    # 3rd ed., §9: 200-250 N/mm); the dissertation gives none. The vehicle design
    # passes the vehicle file's value, so one tire has one stiffness.
    reference_tire_stiffness = 200.0
