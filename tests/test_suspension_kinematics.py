"""Suspension kinematics against independent constructions written here, not in the solver."""

from __future__ import annotations

import numpy as np
import openmdao.api as om
import pytest

from components.suspension_kinematics import (
    SuspensionGeometryError,
    SuspensionKinematicsComp,
    analyze_kinematics,
)
from components.suspension_linkage import solve_poses
from mdo_handling.variables import DESIGN_VARIABLES as DV
from plugins.suspensions.double_wishbone import DoubleWishbone
from plugins.suspensions.five_link import FiveLink

DW = DoubleWishbone()
FL = FiveLink()
TRAVEL = np.linspace(-0.06, 0.06, 7)


def dw_points(**overrides) -> np.ndarray:
    """Reference double-wishbone hardpoints (P, 3) in m with some points replaced (mm)."""
    pts = dict(DW.reference_points_mm)
    pts.update(overrides)
    return np.array([pts[p] for p in DW.point_names]) * 1e-3


def line_intersection_2d(p1, p2, q1, q2):
    """Intersection of the 2-D lines p1-p2 and q1-q2 (Cramer's rule)."""
    d1, d2 = np.subtract(p2, p1), np.subtract(q2, q1)
    rhs = np.subtract(q1, p1)
    det = d1[0] * -d2[1] - d1[1] * -d2[0]
    s = (rhs[0] * -d2[1] - rhs[1] * -d2[0]) / det
    return np.asarray(p1) + s * d1


def planar_wishbone(lower_in_z=130.0, upper_in_z=440.0, lower_out_z=120.0, upper_out_z=480.0,
                    lower_in_y=330.0, upper_in_y=430.0, lower_out_y=690.0,
                    upper_out_y=640.0):
    """A double wishbone whose arms pivot about axes parallel to x (planar in front view).

    The tie rod lies in the plane x = 120 mm on the line from its outer joint to the
    front-view instant centre, so that the carrier does not steer (no bump steer).
    """
    lo, uo = (lower_out_y, lower_out_z), (upper_out_y, upper_out_z)
    ic = line_intersection_2d((lower_in_y, lower_in_z), lo, (upper_in_y, upper_in_z), uo)
    tro = np.array([680.0, 160.0])
    tri = tro + 0.55 * (ic - tro) / np.linalg.norm(ic - tro) * 600.0
    pts = {
        "lower_front_inner": (200.0, lower_in_y, lower_in_z),
        "lower_rear_inner": (-200.0, lower_in_y, lower_in_z),
        "lower_outer": (0.0, *lo),
        "upper_front_inner": (150.0, upper_in_y, upper_in_z),
        "upper_rear_inner": (-150.0, upper_in_y, upper_in_z),
        "upper_outer": (0.0, *uo),
        "tie_rod_inner": (120.0, *tri),
        "tie_rod_outer": (120.0, *tro),
        "spring_body": (0.0, 560.0, 650.0),
        "spring_carrier": (0.0, 640.0, 200.0),
        "wheel_center": (0.0, 749.5, 318.0),
    }
    return np.array([pts[p] for p in DW.point_names]) * 1e-3, ic


def test_roll_centre_equals_front_view_instant_centre_construction():
    P, ic = planar_wishbone()
    res = analyze_kinematics(DW, P[None], TRAVEL)
    assert res.status[0] == 0
    # Independent: the line from the contact patch through the instant centre meets the
    # centreline at the roll centre (Gillespie §7, Figure 7.6).
    contact = np.array([749.5, 0.0])
    h = line_intersection_2d(contact, ic, (0.0, 0.0), (0.0, 1.0))[1]
    assert res.values["roll_center_height"][0] * 1e3 == pytest.approx(h, abs=1e-6)
    assert 20.0 < h < 150.0  # a meaningful, non-trivial case
    # No first-order steer with the tie rod on the instant-centre line (Milliken §17.3);
    # what is left over the travel is second order.
    assert res.values["roll_steer"][0] == pytest.approx(0.0, abs=1e-9)
    assert 0.0 < np.max(np.abs(np.rad2deg(res.values["bump_steer"]))) < 0.05


def test_roll_camber_from_swing_arm_length():
    """Front-view swing arm: dγ/dz = -1/(y_p - y_ic) for planar arms (Milliken §17.3)."""
    P, ic = planar_wishbone(lower_in_z=110.0, upper_in_z=470.0)
    res = analyze_kinematics(DW, P[None], TRAVEL)
    fvsa = 749.5e-3 - ic[0] * 1e-3
    expected = -1.0 + 749.5e-3 / fvsa
    assert res.values["roll_camber"][0] == pytest.approx(expected, abs=1e-6)


def test_equal_length_parallel_arms_camber_follows_body_roll():
    # Arms and tie rod pivot about axes parallel to x and are equal (360 mm) and parallel
    # (horizontal) in the front view: a parallelogram, the carrier only translates.
    P = dw_points(
        lower_front_inner=(200.0, 330.0, 120.0), lower_rear_inner=(-200.0, 330.0, 120.0),
        lower_outer=(0.0, 690.0, 120.0), upper_front_inner=(150.0, 280.0, 480.0),
        upper_rear_inner=(-150.0, 280.0, 480.0), upper_outer=(0.0, 640.0, 480.0),
        tie_rod_inner=(120.0, 320.0, 160.0), tie_rod_outer=(120.0, 680.0, 160.0),
    )
    res = analyze_kinematics(DW, P[None], TRAVEL)
    # Camber to the body never changes, so camber to the ground equals (minus) body roll.
    assert res.values["roll_camber"][0] == pytest.approx(-1.0, abs=1e-9)
    np.testing.assert_allclose(res.values["bump_camber"], 0.0, atol=1e-9)
    np.testing.assert_allclose(res.values["bump_steer"], 0.0, atol=1e-9)
    # Horizontal parallel arms: the patch moves vertically, roll centre on the ground.
    assert res.values["roll_center_height"][0] == pytest.approx(0.0, abs=1e-9)


def test_steering_geometry_from_ball_joints():
    P = DW.reference_hardpoints()
    res = analyze_kinematics(DW, P[None], TRAVEL)
    lo = P[DW.point_index("lower_outer")]
    up = P[DW.point_index("upper_outer")]
    wc = P[DW.point_index("wheel_center")]
    axis = (up - lo) / np.linalg.norm(up - lo)
    # Independent: projected angles by arccos, ground point by the line's parameter.
    front = np.array([axis[1], axis[2]]) / np.hypot(axis[1], axis[2])
    side = np.array([axis[0], axis[2]]) / np.hypot(axis[0], axis[2])
    kpi = np.arccos(front[1])
    caster = np.arccos(side[1])
    ground = lo + axis * (-lo[2] / axis[2])
    v = res.values
    assert v["kingpin_inclination"][0] == pytest.approx(kpi, abs=1e-9)
    assert v["caster_angle"][0] == pytest.approx(caster, abs=1e-9)
    assert v["scrub_radius"][0] == pytest.approx(wc[1] - ground[1], abs=1e-9)
    assert v["mechanical_trail"][0] == pytest.approx(ground[0] - wc[0], abs=1e-9)


def test_reference_hardpoints_reproduce_table_10():
    for susp, ids in (
        (DW, {"roll_camber": "roll_camber_front", "roll_steer": "roll_steer_front",
              "roll_center_height": "roll_center_height_front",
              "anti_pitch_angle": "anti_dive_angle_front",
              "kingpin_inclination": "kingpin_inclination", "caster_angle": "caster_angle",
              "scrub_radius": "scrub_radius", "mechanical_trail": "mechanical_trail"}),
        (FL, {"roll_camber": "roll_camber_rear", "roll_steer": "roll_steer_rear",
              "roll_center_height": "roll_center_height_rear",
              "anti_pitch_angle": "anti_squat_angle_rear"}),
    ):
        res = analyze_kinematics(susp, susp.reference_hardpoints()[None], TRAVEL)
        for key, cid in ids.items():
            var = DV[cid]
            factor = {"deg": 180 / np.pi, "mm": 1e3}.get(var.units, 1.0)
            # Points are stored to 0.001 mm; that rounding is all that remains.
            assert res.values[key][0] * factor == pytest.approx(var.default, abs=2e-3), cid


def test_bump_curve_slopes_equal_first_order_coefficients():
    """Two routes: large-displacement positions (finite difference) and the bump twist."""
    for susp in (DW, FL):
        P = susp.reference_hardpoints()[None]
        res = analyze_kinematics(susp, P, TRAVEL)
        pts = susp.linkage_points(P)
        h = 1e-5
        poses = solve_poses(pts, np.array([-h, h]))
        contact = poses.carry(pts.contact, pts.wheel_center)[0]
        a = poses.rotation[0][:, :, 1]
        camber = np.arcsin(-a[:, 2])
        steer = np.arctan(-a[:, 0] / a[:, 1])
        dz = contact[1, 2] - contact[0, 2]
        yp = pts.contact[0, 1]
        assert res.values["roll_camber"][0] == pytest.approx(
            -1.0 - yp * (camber[1] - camber[0]) / dz, abs=1e-7)
        assert res.values["roll_steer"][0] == pytest.approx(
            yp * (steer[1] - steer[0]) / dz, abs=1e-7)
        assert res.values["roll_center_height"][0] == pytest.approx(
            yp * (contact[1, 1] - contact[0, 1]) / dz, abs=1e-8)


def test_links_keep_their_lengths_over_travel():
    for susp in (DW, FL):
        P = susp.reference_hardpoints()[None]
        pts = susp.linkage_points(P)
        travel = np.linspace(-0.08, 0.08, 9)
        poses = solve_poses(pts, travel)
        assert poses.assembled.all()
        outer = np.stack([poses.carry(pts.outer[:, i], pts.wheel_center) for i in range(5)], 2)
        lengths = np.linalg.norm(outer - pts.inner[:, None], axis=-1)
        np.testing.assert_allclose(lengths, np.broadcast_to(pts.lengths[:, None], lengths.shape),
                                   atol=1e-11)
        np.testing.assert_allclose(poses.center[0, :, 2] - pts.wheel_center[0, 2], travel,
                                   atol=1e-12)


def random_population(susp, n, seed):
    lo, hi = susp.packaging_bounds()
    rng = np.random.default_rng(seed)
    return lo + (hi - lo) * rng.random((n, *lo.shape))


def test_population_equals_one_by_one():
    for susp in (DW, FL):
        P = random_population(susp, 5, 3)
        together = analyze_kinematics(susp, P, TRAVEL)
        for i in range(5):
            alone = analyze_kinematics(susp, P[i:i + 1], TRAVEL)
            for key, val in together.values.items():
                np.testing.assert_allclose(val[i], alone.values[key][0], rtol=1e-12,
                                           atol=1e-14, err_msg=key)


def make_problem(susp, n, travel=(-40.0, 0.0, 40.0)):
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("kin", SuspensionKinematicsComp(suspension=susp, vec_size=n,
                                                             travel=list(travel)))
    prob.setup(force_alloc_complex=True)
    return prob


def test_component_outputs_catalogue_units():
    prob = make_problem(DW, 1)
    prob.run_model()
    assert prob.get_val("kin.roll_center_height_front", units="mm")[0] == pytest.approx(
        57.0, abs=0.01)
    assert prob.get_val("kin.kingpin_inclination", units="deg")[0] == pytest.approx(12.39,
                                                                                     abs=0.01)
    assert prob.get_val("kin.bump_steer_front").shape == (1, 3)
    prob = make_problem(FL, 1)
    prob.run_model()
    assert prob.get_val("kin.anti_squat_angle_rear", units="deg")[0] == pytest.approx(
        14.0, abs=0.01)
    # The rear axle's (virtual) steer-axis geometry carries the _rear suffix.
    assert np.isfinite(prob.get_val("kin.kingpin_inclination_rear", units="deg")[0])
    with pytest.raises(KeyError):
        prob.get_val("kin.kingpin_inclination")


@pytest.mark.parametrize("susp", [DW, FL], ids=lambda s: s.id)
def test_check_partials(susp):
    prob = make_problem(susp, 2)
    prob.set_val("kin.hardpoints", random_population(susp, 2, 7))
    prob.run_model()
    data = prob.check_partials(method="cs", out_stream=None)
    for comp in data.values():
        for key, d in comp.items():
            assert d["abs error"].forward < 1e-6 * max(1.0, d["magnitude"].fd), key


def test_cannot_assemble_single_design_raises_with_reason():
    # A 20 mm vertical tie rod cannot follow 40 mm of wheel travel.
    P = dw_points(tie_rod_inner=(130.0, 660.0, 140.0))
    prob = make_problem(DW, 1)
    prob.set_val("kin.hardpoints", P[None])
    with pytest.raises(SuspensionGeometryError, match=r"cannot assemble.*wheel travel"):
        prob.run_model()


def test_infeasible_designs_flagged_in_population():
    bad_assembly = dw_points(tie_rod_inner=(130.0, 660.0, 140.0))
    singular = dw_points(tie_rod_inner=DW.reference_points_mm["lower_front_inner"],
                         tie_rod_outer=DW.reference_points_mm["lower_outer"])
    nan_point = dw_points(upper_outer=(np.nan, 610.0, 480.0))
    outer = DW.reference_points_mm["tie_rod_outer"]
    short = dw_points(tie_rod_inner=(outer[0], outer[1], outer[2] + 0.2))  # a 0.2 mm tie rod
    upside_down = dw_points(upper_outer=(-33.193, 610.053, 60.0))
    P = np.stack([DW.reference_hardpoints(), bad_assembly, singular, nan_point, short,
                  upside_down])
    prob = make_problem(DW, 6)
    prob.set_val("kin.hardpoints", P)
    prob.run_model()
    comp = prob.model.kin
    np.testing.assert_array_equal(prob.get_val("kin.kinematics_infeasible_front"),
                                  [0, 1, 1, 1, 1, 1])
    np.testing.assert_array_equal(prob.get_val("kin.kinematics_status_front"),
                                  [0, 4, 3, 1, 2, 5])
    assert prob.get_val("kin.n_kinematics_infeasible_front")[0] == 5
    assert "upper above lower" in comp.reasons[5]
    assert "hardpoints[upper_outer]" in comp.reasons[3] and "nan" in comp.reasons[3]
    assert "tie_rod" in comp.reasons[4] and "mm long" in comp.reasons[4]
    assert "condition number" in comp.reasons[2]
    for name in comp._var_rel_names["output"]:
        assert np.all(np.isfinite(prob.get_val(f"kin.{name}"))), name
    assert prob.get_val("kin.roll_center_height_front", units="mm")[0] == pytest.approx(
        57.0, abs=0.01)


def test_roll_curves_slopes_equal_roll_coefficients():
    """Roll test by opposite wheel travel (finite positions) against the bump twist."""
    for susp in (DW, FL):
        P = susp.reference_hardpoints()[None]
        phi = np.deg2rad(np.array([-1e-3, 0.0, 1e-3]))
        res = analyze_kinematics(susp, P, TRAVEL, roll=phi)
        camber, steer = res.values["roll_camber_curve"][0], res.values["roll_steer_curve"][0]
        assert camber[1] == pytest.approx(0.0, abs=1e-15)
        assert (camber[2] - camber[0]) / (phi[2] - phi[0]) == pytest.approx(
            res.values["roll_camber"][0], abs=1e-6)
        assert (steer[2] - steer[0]) / (phi[2] - phi[0]) == pytest.approx(
            res.values["roll_steer"][0], abs=1e-6)
    # A parallelogram keeps the wheel parallel to the body: camber to ground = -roll.
    P = dw_points(
        lower_front_inner=(200.0, 330.0, 120.0), lower_rear_inner=(-200.0, 330.0, 120.0),
        lower_outer=(0.0, 690.0, 120.0), upper_front_inner=(150.0, 280.0, 480.0),
        upper_rear_inner=(-150.0, 280.0, 480.0), upper_outer=(0.0, 640.0, 480.0),
        tie_rod_inner=(120.0, 320.0, 160.0), tie_rod_outer=(120.0, 680.0, 160.0),
    )
    phi = np.deg2rad(np.linspace(-4.0, 4.0, 5))
    res = analyze_kinematics(DW, P[None], TRAVEL, roll=phi)
    np.testing.assert_allclose(res.values["roll_camber_curve"][0], -phi, atol=1e-12)


def test_hardpoint_assembly_feeds_both_components():
    from components.suspension_compliance import SuspensionComplianceComp
    from components.suspension_hardpoints import HardpointAssemblyComp

    n = 3
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("points", HardpointAssemblyComp(suspension=DW, vec_size=n))
    prob.model.add_subsystem("kin", SuspensionKinematicsComp(suspension=DW, vec_size=n,
                                                             travel=[-20.0, 0.0, 20.0]))
    prob.model.add_subsystem("comp", SuspensionComplianceComp(suspension=DW, vec_size=n))
    prob.model.connect("points.hardpoints", ["kin.hardpoints", "comp.hardpoints"])
    prob.setup(force_alloc_complex=True)
    D = np.broadcast_to(DW.reference_hardpoints()[[DW.point_index(p) for p in
                                                   DW.design_points()]], (n, 4, 3)).copy()
    D[1, 0, 2] += 0.010  # lower ball joint 10 mm up: inside the +-25 mm box
    D[2, 2, 0] += 0.030  # tie-rod outer joint 30 mm forward: outside
    prob.set_val("points.design_points", D)
    prob.run_model()
    np.testing.assert_allclose(prob.get_val("points.packaging_violation", units="mm"),
                               [0.0, 0.0, 5.0], atol=1e-9)
    assert prob.get_val("points.n_packaging_violations")[0] == 1
    P = prob.get_val("kin.hardpoints")
    assert P[1, DW.point_index("lower_outer"), 2] == pytest.approx(
        DW.reference_points_mm["lower_outer"][2] * 1e-3 + 0.010)
    rc = prob.get_val("kin.roll_center_height_front", units="mm")
    assert rc[0] == pytest.approx(57.0, abs=2e-3) and abs(rc[1] - 57.0) > 1.0
    data = prob.check_partials(method="cs", out_stream=None, includes=["points"])
    for key, d in data["points"].items():
        assert d["abs error"].forward < 1e-12, key
    single = om.Problem(reports=False)
    single.model.add_subsystem("points", HardpointAssemblyComp(suspension=DW))
    single.setup()
    single.set_val("points.design_points", D[2:3])
    moved_x = DW.reference_points_mm["tie_rod_outer"][0] + 30.0
    with pytest.raises(SuspensionGeometryError, match=rf"tie_rod_outer x = {moved_x:.2f} mm"):
        single.run_model()


def test_a_design_s_kinematics_do_not_depend_on_its_batch():
    """Bit for bit: a design analysed with others (here also with one of larger continuation
    gaps) equals the design alone, so that a population split over MPI ranks in other
    batch sizes gives the same results (each design's Newton iterations and sub-steps are
    its own)."""
    for susp in (DW, FL):
        P = random_population(susp, 6, 11)
        together = analyze_kinematics(susp, P, TRAVEL)
        for rows in ([2], [4, 5], [5, 0, 3]):
            part = analyze_kinematics(susp, P[rows], TRAVEL)
            for key, val in together.values.items():
                np.testing.assert_array_equal(val[rows], part.values[key], err_msg=key)


def test_batched_poses_equal_the_continuation_and_fall_back_where_it_fails():
    """The one-batch solve from the first-order prediction gives the continuation's poses
    to round-off (three suspension types, perturbed hardpoints, bump and complex-free roll
    travel); a design that cannot reach the travel is solved by the continuation, with
    its failure point, beside designs that can."""
    from components.suspension_linkage import continued_poses
    from plugins.suspensions.macpherson import MacPherson

    rng = np.random.default_rng(5)
    travel = np.linspace(-0.08, 0.08, 17)
    for susp in (DW, FL, MacPherson()):
        ref = susp.reference_hardpoints()
        P = ref[None] + rng.normal(0.0, 0.004, (12, *ref.shape))
        pts = susp.linkage_points(P)
        rows = np.concatenate([np.broadcast_to(travel, (12, 17)),
                               np.linspace(-0.05, 0.05, 12)[:, None] * np.ones((1, 3))], axis=1)
        fast, slow = solve_poses(pts, rows), continued_poses(pts, rows)
        assert fast.assembled.all() and slow.assembled.all()
        np.testing.assert_allclose(fast.center, slow.center, rtol=0, atol=1e-14)
        np.testing.assert_allclose(fast.rotation, slow.rotation, rtol=0, atol=1e-13)
    mp = MacPherson()
    P = np.stack([mp.reference_hardpoints()] * 3)
    far = np.array([[-0.08, 0.0, 0.08], [-0.45, 0.0, 0.45], [-0.02, 0.0, 0.02]])
    fast = solve_poses(mp.linkage_points(P), far)
    slow = continued_poses(mp.linkage_points(P), far)
    np.testing.assert_array_equal(fast.assembled, [True, False, True])
    np.testing.assert_array_equal(fast.failed_at, slow.failed_at)
    assert np.isnan(fast.failed_at[[0, 2]]).all() and np.isfinite(fast.failed_at[1])
    np.testing.assert_allclose(fast.center, slow.center, rtol=0, atol=1e-14)
