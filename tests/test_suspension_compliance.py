"""Suspension compliance (J K Jᵀ) against closed forms and an energy route."""

from __future__ import annotations

import numpy as np
import openmdao.api as om
import pytest

from components.geometry import plucker_lines, rotation_matrix
from components.suspension_compliance import (
    SuspensionComplianceComp,
    analyze_compliance,
    unit_load_responses,
    wheel_stiffness,
)
from components.suspension_kinematics import SuspensionGeometryError
from plugins.suspensions.double_wishbone import DoubleWishbone
from plugins.suspensions.five_link import FiveLink

DW = DoubleWishbone()
FL = FiveLink()


def reference_inputs(susp, n=1):
    links, spring, tire = susp.reference_stiffness()
    return (np.broadcast_to(susp.reference_hardpoints(), (n, len(susp.point_names), 3)),
            np.broadcast_to(links * 1e3, (n, 5)), np.full(n, spring * 1e3),
            np.full(n, tire * 1e3))


def test_single_link_along_the_load_has_compliance_one_over_k():
    c = np.array([0.1, 0.7, 0.3])
    ex, ey, ez = np.eye(3)
    a = 0.2
    # Element 1 along y through the centre; the others (along x or z) do not resist a
    # translation along y, so K_wheel decouples and δy = F / k1.
    starts = np.array([c, c, c, c + a * ez, c + a * ex, c + a * ey, c + a * ey])
    dirs = np.array([ey, ex, ez, ex, ez, ex, ez])
    k = np.array([2.5e6, 1e6, 3e6, 4e6, 5e6, 6e6, 7e6])
    lines = plucker_lines(starts[None], (starts + dirs)[None], c[None])
    K = wheel_stiffness(lines, k[None])
    x = np.linalg.solve(K[0], np.array([0.0, 1.0, 0, 0, 0, 0]))
    np.testing.assert_allclose(x, [0, 1 / 2.5e6, 0, 0, 0, 0], atol=1e-20)
    assert x[1] == pytest.approx(1.0 / k[0], rel=1e-12)


def symmetric_wishbone() -> np.ndarray:
    """Elements symmetric under the mirror x -> -x: A-arm legs, and tie rod <-> spring.

    Under that mirror a yaw rotation is odd and the lateral force at the patch even, so
    the compliance steer must vanish. (With the tie rod alone in the plane x = 0 the
    carrier could yaw freely: three mirrored pairs are needed to hold the three odd
    motions v_x, ω_y, ω_z.)
    """
    pts = {
        "lower_front_inner": (200.0, 330.0, 125.0), "lower_rear_inner": (-200.0, 330.0, 125.0),
        "lower_outer": (0.0, 690.0, 120.0),
        "upper_front_inner": (150.0, 430.0, 450.0), "upper_rear_inner": (-150.0, 430.0, 450.0),
        "upper_outer": (0.0, 620.0, 480.0),
        "tie_rod_inner": (120.0, 350.0, 160.0), "tie_rod_outer": (120.0, 660.0, 160.0),
        "spring_body": (-120.0, 350.0, 160.0), "spring_carrier": (-120.0, 660.0, 160.0),
        "wheel_center": (0.0, 749.5, 318.0),
    }
    return np.array([pts[p] for p in DW.point_names]) * 1e-3


def test_symmetric_arrangement_has_zero_compliance_steer():
    _, _, _, tire = reference_inputs(DW)
    links = np.array([[3000e3, 3000e3, 5000e3, 5000e3, 4000e3]])
    spring = np.array([4000e3])  # the mirror image of the tie rod
    vals, status, _ = analyze_compliance(DW, symmetric_wishbone()[None], links, spring, tire)
    assert status[0] == 0
    assert vals["lat_force_compliance_steer"][0] == pytest.approx(0.0, abs=1e-16)
    # ... while the camber compliance is a real, positive number.
    assert vals["lat_force_camber_compliance"][0] > 1e-7
    assert vals["aligning_torque_compliance_steer"][0] > 1e-7
    # Breaking the symmetry (the tie rod's inner joint 30 mm forward) makes it non-zero.
    P = symmetric_wishbone()
    P[DW.point_index("tie_rod_inner"), 0] += 0.03
    vals, _, _ = analyze_compliance(DW, P[None], links, spring, tire)
    assert abs(vals["lat_force_compliance_steer"][0]) > 1e-9


def element_lengths(susp, P, x):
    """Exact element lengths after moving the carrier by x = (translation, rotation)."""
    start, end = susp.compliance_elements(P[None])
    start, end = start[0], end[0]
    wc = P[susp.point_index(susp.wheel_center)]
    R = rotation_matrix(x[3:])
    moved = wc + x[:3] + (end - wc) @ R.T
    # The tire's line is a 1 m strut from the ground to a carrier point above the patch.
    return np.linalg.norm(moved - start, axis=1)


def test_compliance_equals_energy_hessian_of_exact_kinematics():
    """Two routes: J K Jᵀ versus the finite-difference Hessian of the elastic energy."""
    for susp in (DW, FL):
        P = susp.reference_hardpoints()
        k = np.array([3305e3, 1885e3, 7831e3, 3531e3, 5000e3, 30e3, 230e3])
        L0 = element_lengths(susp, P, np.zeros(6))

        def energy(x, L0=L0, k=k, susp=susp, P=P):
            return 0.5 * np.sum(k * (element_lengths(susp, P, x) - L0) ** 2)

        h = 1e-5
        H = np.zeros((6, 6))
        eye = np.eye(6) * h
        for i in range(6):
            for j in range(6):
                H[i, j] = (energy(eye[i] + eye[j]) - energy(eye[i] - eye[j])
                           - energy(-eye[i] + eye[j]) + energy(-eye[i] - eye[j])) / (4 * h * h)
        wc = P[susp.point_index(susp.wheel_center)]
        contact = wc * [1, 1, 0]
        W = np.concatenate([[0, 1, 0], np.cross(contact - wc, [0, 1, 0])])
        x_energy = np.linalg.solve(H, W)
        vals, status, _ = analyze_compliance(susp, P[None], k[None, :5], k[None, 5], k[None, 6])
        assert status[0] == 0
        assert vals["lat_force_compliance_steer"][0] == pytest.approx(x_energy[5], rel=1e-5)
        assert vals["lat_force_camber_compliance"][0] == pytest.approx(x_energy[3], rel=1e-5)
        assert vals["lateral_force_displacement"][0] == pytest.approx(x_energy[1], rel=1e-5)
        x_mz = np.linalg.solve(H, [0, 0, 0, 0, 0, 1.0])
        assert vals["aligning_torque_compliance_steer"][0] == pytest.approx(x_mz[5], rel=1e-5)


def test_unit_loads_satisfy_equilibrium():
    P, links, spring, tire = reference_inputs(DW)
    start, end = DW.compliance_elements(P)
    pts = DW.linkage_points(P)
    lines = plucker_lines(start, end, pts.wheel_center)
    k = np.concatenate([links, spring[:, None], tire[:, None]], axis=1)
    K = wheel_stiffness(lines, k)
    lat, _ = unit_load_responses(K, pts.wheel_center, pts.contact)
    forces = k * np.einsum("nki,ni->nk", lines, lat)  # F = K Jᵀ x (Eq. B.41-B.42)
    wrench = np.einsum("nki,nk->ni", lines, forces)  # W = J F
    arm = pts.contact[0] - pts.wheel_center[0]
    np.testing.assert_allclose(wrench[0], [0, 1, 0, *np.cross(arm, [0, 1, 0])], atol=1e-9)


def make_problem(susp, n):
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("comp", SuspensionComplianceComp(suspension=susp, vec_size=n))
    prob.setup(force_alloc_complex=True)
    return prob


def test_reference_compliances_are_physical():
    out = {}
    for susp in (DW, FL):
        prob = make_problem(susp, 1)
        prob.run_model()
        ax = susp.axle
        out[ax] = [prob.get_val(f"comp.{n}_{ax}")[0] for n in (
            "lat_force_compliance_steer", "lat_force_camber_compliance",
            "aligning_torque_compliance_steer")]
    # Orders of magnitude of Table 10 (deg/N, deg/(N m)); docs/suspension.md compares.
    steer_f, camber_f, atc_f = out["front"]
    assert -1e-3 < steer_f < 0.0  # compliance understeer at the front
    assert 1e-5 < camber_f < 1e-3
    assert 1e-5 < atc_f < 1e-2
    assert all(1e-6 < abs(v) < 1e-2 for v in out["rear"])


def random_population(susp, n, seed):
    lo, hi = susp.packaging_bounds()
    rng = np.random.default_rng(seed)
    return lo + (hi - lo) * rng.random((n, *lo.shape))


@pytest.mark.parametrize("susp", [DW, FL], ids=lambda s: s.id)
def test_population_equals_one_by_one_and_partials(susp):
    n = 3
    rng = np.random.default_rng(11)
    P = random_population(susp, n, 5)
    links = susp.reference_stiffness()[0] * rng.uniform(0.5, 1.5, (n, 5))
    prob = make_problem(susp, n)
    prob.set_val("comp.hardpoints", P)
    prob.set_val("comp.link_stiffness", links)
    prob.run_model()
    name = f"comp.lat_force_compliance_steer_{susp.axle}"
    together = prob.get_val(name).copy()
    for i in range(n):
        one = make_problem(susp, 1)
        one.set_val("comp.hardpoints", P[i:i + 1])
        one.set_val("comp.link_stiffness", links[i:i + 1])
        one.run_model()
        assert one.get_val(name)[0] == pytest.approx(together[i], rel=1e-12)
    data = prob.check_partials(method="cs", out_stream=None)
    for comp in data.values():
        for key, d in comp.items():
            assert d["abs error"].forward <= 1e-6 * max(1e-12, d["magnitude"].fd), key


def test_bad_stiffness_is_an_error_or_a_flag():
    prob = make_problem(DW, 1)
    prob.set_val("comp.link_stiffness", [[3305.0, -1.0, 7831.0, 3531.0, 1e9]])
    with pytest.raises(SuspensionGeometryError, match="'lower_rear' = -1 N/mm"):
        prob.run_model()
    prob = make_problem(DW, 3)
    prob.set_val("comp.link_stiffness", [[3305.0, 1885.0, 7831.0, 3531.0, 1e9],
                                        [3305.0, np.nan, 7831.0, 3531.0, 1e9],
                                        [3305.0, 1885.0, 7831.0, 3531.0, 1e9]])
    P = np.broadcast_to(DW.reference_hardpoints(), (3, 11, 3)).copy()
    P[2, 0, 0] = np.inf
    prob.set_val("comp.hardpoints", P)
    prob.run_model()
    np.testing.assert_array_equal(prob.get_val("comp.compliance_infeasible_front"), [0, 1, 1])
    assert prob.get_val("comp.n_compliance_infeasible_front")[0] == 2
    assert "hardpoints[lower_front_inner]" in prob.model.comp.reasons[2]
    assert np.all(np.isfinite(prob.get_val("comp.lat_force_compliance_steer_front")))


def test_elements_through_one_point_are_singular():
    # Every element line through the wheel centre: nothing resists a rotation about it.
    P = DW.reference_hardpoints().copy()
    wc = P[DW.point_index("wheel_center")]
    for name in ("lower_outer", "upper_outer", "tie_rod_outer", "spring_carrier"):
        P[DW.point_index(name)] = wc
    _, links, spring, tire = reference_inputs(DW)
    vals, status, reasons = analyze_compliance(DW, P[None], links, spring, tire)
    assert status[0] == 3 and "singular stiffness matrix" in reasons[0]
    assert all(np.all(v == 0.0) for v in vals.values())


def test_wheel_rate_equals_spring_rate_times_squared_installation_ratio():
    from components.suspension_linkage import bump_twist
    from mdo_handling.variables import DESIGN_VARIABLES as DV

    for susp in (DW, FL):
        P, links, spring, tire = reference_inputs(susp)
        pts = susp.linkage_points(P)
        sb, sc = (P[:, susp.point_index(p)] for p in susp.spring)
        # Independent route: spring length rate per unit patch travel from the bump twist.
        twist = bump_twist(pts)
        u = (sc - sb) / np.linalg.norm(sc - sb)
        r = sc - pts.wheel_center
        ratio = np.sum(u * (twist[:, :3] + np.cross(twist[:, 3:], r)), axis=1)
        rigid, _, _ = analyze_compliance(susp, P, np.full((1, 5), 1e15), spring, tire)
        assert rigid["wheel_rate"][0] == pytest.approx(spring[0] * ratio[0] ** 2, rel=1e-6)
        # With the table bushings in series the rate is a little lower, and the reference
        # spring was chosen so that the rigid-link rate is Table 10's wheel rate.
        soft, _, _ = analyze_compliance(susp, P, links, spring, tire)
        target = DV[f"wheel_rate_{susp.axle}"].default * 1e3
        assert rigid["wheel_rate"][0] == pytest.approx(target, rel=1e-3)
        assert 0.98 * target < soft["wheel_rate"][0] < rigid["wheel_rate"][0]


@pytest.mark.parametrize(("susp", "tolerance"), [
    (DW, {"lat_force_compliance_steer": 0.011, "lat_force_camber_compliance": 0.011,
          "aligning_torque_compliance_steer": 0.011}),
    (FL, {"lat_force_compliance_steer": 0.011, "lat_force_camber_compliance": 0.037,
          "aligning_torque_compliance_steer": 0.011}),
], ids=lambda v: getattr(v, "id", ""))
def test_reference_components_give_table_10_axle_compliances(susp, tolerance):
    # One car: the joint-fit reference (docs/suspension.md, "Joint fit") gives Table 10's
    # axle compliances (front within 1 %, rear camber within 3.6 %, the best the packaging
    # limits allow together with the other two).
    from mdo_handling.variables import DESIGN_VARIABLES as DV

    prob = om.Problem(reports=False)
    prob.model.add_subsystem("comp", SuspensionComplianceComp(suspension=susp))
    prob.setup()
    prob.run_model()
    for key, tol in tolerance.items():
        cid = f"{key}_{susp.axle}"
        value = prob.get_val(f"comp.{cid}", units=DV[cid].units)[0]
        assert value == pytest.approx(DV[cid].default, rel=tol), cid
