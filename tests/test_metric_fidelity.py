"""Issue 14: the tire linearized at its operating point, combined slip, Appendix A scenarios.

Every reference below is computed in the test from the formulas themselves (finite
differences of B.31, the friction ellipse, the single-track closed form, an ODE solver on
a hand-written one-mass and single-track model), not from the model's own functions.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from components import tire
from components.units import STANDARD_GRAVITY as G
from components.vehicle_metrics import disturbance
from components.vehicle_metrics.linear_model import descriptor, frequency_response, steering_torque
from components.vehicle_metrics.parameters import REFERENCE_SI, ModelConfig
from components.vehicle_metrics.steady_state import steady_state_gains, steady_turn
from components.vehicle_metrics.tire_axle import axle_characteristics

DEG = np.pi / 180.0


def _reference(**changes: float) -> dict[str, np.ndarray]:
    p = {k: np.array([v]) for k, v in REFERENCE_SI.items()}
    p.update({k: np.array([v]) for k, v in changes.items()})
    return p


def _coeffs() -> dict:
    return {**tire.MF_REFERENCE, "a3": REFERENCE_SI["tire_a3"], "a4": REFERENCE_SI["tire_a4"]}


@pytest.mark.parametrize("axle", ["front", "rear"])
def test_tangent_stiffness_is_the_finite_difference_of_b31_at_the_operating_point(axle):
    p = _reference()
    ax = axle_characteristics(p)
    op = ax["op"][axle]
    alpha, gamma = float(op["alpha"][0]), float(op["gamma"][0])
    loads = (float(op["fz_in"][0]), float(op["fz_out"][0]))
    c = _coeffs()
    # the slip angle gives the axle force of the yaw/lateral balance, m (b + t_p) a_y / L
    m, L, tp = REFERENCE_SI["mass_total"], REFERENCE_SI["wheelbase"], REFERENCE_SI[
        "pneumatic_trail"]
    arm = REFERENCE_SI["cg_to_rear_axle"] + tp if axle == "front" else (
        REFERENCE_SI["cg_to_front_axle"] - tp)
    force = m * arm / L * REFERENCE_SI["lateral_accel"]
    assert sum(tire.lateral_force(alpha, fz, gamma, c) for fz in loads) == pytest.approx(
        force, rel=1e-12)
    # a 0.4 g operating point is well inside the linear range but not at zero slip
    assert 0.8 < alpha < 2.0 and -2.0 < gamma < -0.5
    h = 1e-5

    def fd(f):
        return (f(h) - f(-h)) / (2.0 * h)

    slope = sum(fd(lambda e, fz=fz: tire.lateral_force(alpha + e, fz, gamma, c)) for fz in loads)
    camber = sum(fd(lambda e, fz=fz: tire.lateral_force(alpha, fz, gamma + e, c)) for fz in loads)
    sens = (fd(lambda e: tire.lateral_force(alpha, loads[1] + 1e3 * e, gamma, c))
            - fd(lambda e: tire.lateral_force(alpha, loads[0] + 1e3 * e, gamma, c))) / 1e3
    assert float(ax[f"c_{axle}"][0]) * DEG == pytest.approx(slope, rel=1e-7)
    assert float(ax[f"camber_{axle}"][0]) * DEG == pytest.approx(camber, rel=1e-6)
    assert float(ax[f"load_sensitivity_{axle}"][0]) == pytest.approx(sens, rel=1e-6)
    # the tangent is below the zero-slip stiffness BCD at the same loads
    bcd = sum(tire.cornering_stiffness(fz, c["a3"], c["a4"]) for fz in loads)
    assert 0.7 < slope / bcd < 0.95


def test_tangent_budget_is_the_slope_of_the_nonlinear_steady_turn():
    """K_us and the side-slip gain are d/da_y of the B.31 steady turn solved at each a_y."""
    p = _reference()
    gains = steady_state_gains(p, axle_characteristics(p))
    ay, V, L = p["lateral_accel"], p["speed"], p["wheelbase"]
    h = 1e-4
    up, down = steady_turn(p, ay + h, V, gains=gains), steady_turn(p, ay - h, V, gains=gains)
    kus = (up["steer"] - down["steer"]) / (2 * h) - L / V**2
    beta = (up["sideslip"] - down["sideslip"]) / (2 * h)
    np.testing.assert_allclose(gains["understeer_gradient"], kus, rtol=1e-7)
    np.testing.assert_allclose(gains["sideslip_gain"], beta, rtol=1e-7)


class TestCombinedSlip:
    fz = np.array([2500.0, 3600.0, 5000.0])

    def dx(self, fz):
        z = fz / 1000.0
        return (-21.3 * z + 1144.0) * z  # Bakker et al. 1987 longitudinal peak, N

    @pytest.mark.parametrize("share", [0.0, 0.3, 0.6, 0.95])
    def test_friction_ellipse_closed_form(self, share):
        fx = share * self.dx(self.fz)
        alpha = np.array([0.5, 2.0, 6.0])
        got = tire.combined_lateral_force(alpha, self.fz, fx)
        expected = np.sqrt(1.0 - share**2) * tire.lateral_force(alpha, self.fz)
        np.testing.assert_allclose(got, expected, rtol=1e-12)
        # braking gives the same reduction as driving
        np.testing.assert_allclose(tire.combined_lateral_force(alpha, self.fz, -fx), got,
                                   rtol=1e-12)

    def test_peak_forces_lie_on_the_friction_ellipse(self):
        alpha = np.linspace(0.0, 30.0, 30001)[:, None]
        for share in (0.2, 0.5, 0.8):
            fx = share * self.dx(self.fz)
            fy_peak = tire.combined_lateral_force(alpha, self.fz, fx).max(axis=0)
            dy = tire.peak_lateral_force(self.fz)
            np.testing.assert_allclose((fy_peak / dy) ** 2 + (fx / self.dx(self.fz)) ** 2, 1.0,
                                       rtol=1e-7)

    def test_exponent_and_saturation(self):
        fx = 0.5 * self.dx(self.fz)
        np.testing.assert_allclose(tire.combined_slip_factor(fx, self.fz, 4.0),
                                   (1.0 - 0.5**4) ** 0.25, rtol=1e-12)
        assert np.all(tire.combined_slip_factor(1.01 * self.dx(self.fz), self.fz) == 0.0)


def _bicycle_stiffness(fz_front: float, fz_rear: float, rear_share: float = 1.0):
    c = _coeffs()
    cf = 2.0 * tire.cornering_stiffness(fz_front, c["a3"], c["a4"]) / DEG
    cr = 2.0 * rear_share * tire.cornering_stiffness(fz_rear, c["a3"], c["a4"]) / DEG
    return cf, cr


@pytest.mark.parametrize("cg_height", [1e-6, 0.5])
def test_accel_out_of_turn_of_a_linear_bicycle_is_its_quasi_static_closed_form(cg_height):
    """Speed rising under the drive force, steering held: the single-track closed form."""
    p = _reference(cg_height=cg_height)
    got = float(disturbance.yaw_rate_increment_accel(p, ModelConfig.bicycle())[0])
    m, L = REFERENCE_SI["mass_total"], REFERENCE_SI["wheelbase"]
    a, b = REFERENCE_SI["cg_to_front_axle"], REFERENCE_SI["cg_to_rear_axle"]
    ms, as_, bs = (REFERENCE_SI[k] for k in ("sprung_mass", "sprung_cg_to_front_axle",
                                              "sprung_cg_to_rear_axle"))
    fz_f = 0.5 * (REFERENCE_SI["unsprung_mass_front"] + ms * bs / L) * G
    fz_r = 0.5 * (REFERENCE_SI["unsprung_mass_rear"] + ms * as_ / L) * G
    ax, t_n, V0 = (REFERENCE_SI[k] for k in ("accel_out_of_turn", "accel_evaluation_time",
                                             "speed"))
    shift = m * ax * cg_height / (2.0 * L)
    drive = m * ax / 2.0  # per rear tire
    z = (fz_r + shift) / 1000.0
    share = np.sqrt(1.0 - (drive / ((-21.3 * z + 1144.0) * z)) ** 2)
    cf0, cr0 = _bicycle_stiffness(fz_f, fz_r)
    cf, cr = _bicycle_stiffness(fz_f - shift, fz_r + shift, share)
    k0 = m / L * (b / cf0 - a / cr0)
    kn = m / L * (b / cf - a / cr)
    Vn = V0 + ax * t_n
    expected = 100.0 * ((Vn / V0) * (1.0 + k0 * V0**2 / L) / (1.0 + kn * Vn**2 / L) - 1.0)
    assert got == pytest.approx(expected, rel=1e-9)
    if cg_height < 1e-3:
        assert got > 0.0  # speed rise and rear combined slip both raise the yaw rate


def test_rough_road_index_equals_a_hand_computed_one_mass_and_single_track_response():
    config = ModelConfig(False, False, True, False, False, False, False, False)
    p = _reference(bump_height=0.01)
    got = float(disturbance.yaw_rate_increment_rough_road(
        p, descriptor(p, axle_characteristics(p, config), config),
        axle_characteristics(p, config), dt=2.5e-4)[0])
    r = dict(REFERENCE_SI, bump_height=0.01)
    m, L, Iz, V = r["mass_total"], r["wheelbase"], r["yaw_inertia"], r["speed"]
    a, b, RL = r["cg_to_front_axle"], r["cg_to_rear_axle"], r["relaxation_length"]
    kt, h, length = r["tire_vertical_stiffness"], r["bump_height"], r["bump_length"]
    ms = r["sprung_mass"]
    static = {
        "front": 0.5 * (r["unsprung_mass_front"] + ms * r["sprung_cg_to_rear_axle"] / L) * G,
        "rear": 0.5 * (r["unsprung_mass_rear"] + ms * r["sprung_cg_to_front_axle"] / L) * G}
    force = {"front": m * b / L * r["lateral_accel"], "rear": m * a / L * r["lateral_accel"]}
    c = _coeffs()
    bcd = {k: tire.cornering_stiffness(v, c["a3"], c["a4"]) for k, v in static.items()}
    slip = {k: force[k] / (2.0 * bcd[k]) for k in static}  # deg, linear tire
    stiff = {k: 2.0 * bcd[k] / DEG for k in static}

    grid = np.linspace(0.0, 1.8, 72001)

    def road(x):
        return np.where((x >= 0.0) & (x <= length), h * np.sin(np.pi * x / length), 0.0)

    def hop(axle):
        """One-mass wheel hop, body fixed: load change on the fine grid."""
        mu = r[f"unsprung_mass_{axle}"] / 2.0
        kw, cw = r[f"wheel_rate_{axle}"], r[f"shock_damping_{axle}"]
        delay = 0.0 if axle == "front" else L / V

        def rhs(t, y):
            return [y[1], (-(kw + kt) * y[0] - cw * y[1] + kt * road(V * (t - delay))) / mu]

        # at rest before the bump; the hop has decayed to < 1e-6 of its peak 0.5 s later
        window = (grid >= delay) & (grid <= delay + 0.5)
        sol = solve_ivp(rhs, (delay, delay + 0.5), [0.0, 0.0], t_eval=grid[window],
                        method="DOP853", max_step=2e-4, rtol=1e-10, atol=1e-13)
        z = np.zeros_like(grid)
        z[window] = sol.y[0]
        return kt * (road(V * (grid - delay)) - z)

    d_force = {}
    for axle in static:
        fz = np.maximum(static[axle] + hop(axle), 1.0)
        d_force[axle] = 2.0 * (tire.lateral_force(slip[axle], fz, 0.0, c)
                               - tire.lateral_force(slip[axle], static[axle], 0.0, c))

    def rhs(t, y):
        beta, yaw, ff, fr = y
        beta_dot = (ff + fr) / (m * V) - yaw
        dff, dfr = (np.interp(t, grid, d_force[k]) for k in ("front", "rear"))
        return [beta_dot, (a * ff - b * fr) / Iz,
                (stiff["front"] * (-beta - a * yaw / V) + dff - ff) * V / RL,
                (stiff["rear"] * (-beta + b * yaw / V) + dfr - fr) * V / RL]

    t = np.linspace(0.0, 1.5 + L / V, 20001)
    sol = solve_ivp(rhs, (0.0, t[-1]), [0.0] * 4, t_eval=t, method="DOP853", max_step=1e-3,
                    rtol=1e-7,
                    atol=1e-12)
    yaw = sol.y[1]
    r0 = r["lateral_accel"] / V
    sign = -1.0 if abs(yaw.min()) > abs(yaw.max()) else 1.0
    expected = 100.0 * sign * (yaw.max() - yaw.min()) / r0
    assert got == pytest.approx(expected, rel=5e-3)
    assert got < 0.0  # the front axle's loss of cornering force dominates


def test_b30_torque_as_written_and_the_optional_hand_wheel_dynamics():
    p = _reference()
    w = np.array([0.5, 2.0 * np.pi * 0.2, 6.0])
    torques = []
    for hand in (False, True):
        config = ModelConfig(hand_wheel_dynamics=hand)
        sys = descriptor(p, axle_characteristics(p, config), config)
        Z = frequency_response(sys, w, slice(0, 1))[..., 0]
        torques.append(steering_torque(sys, Z, 1j * w[None, :])[0])
    s = 1j * w
    added = REFERENCE_SI["steering_wheel_inertia"] * s**2 + REFERENCE_SI[
        "steering_column_damping"] * s
    np.testing.assert_allclose(torques[1] - torques[0], added, rtol=1e-12)
    # B.30: T_H = K_S (theta / K_ST - delta), referred to the hand wheel
    sys = descriptor(p, axle_characteristics(p), ModelConfig())
    Z = frequency_response(sys, w, slice(0, 1))[0, :, :, 0]
    ks = 1.0 / REFERENCE_SI["aligning_torque_compliance_steer_front"]
    ratio = REFERENCE_SI["steering_ratio"]
    np.testing.assert_allclose(torques[0], ks * (1.0 / ratio - Z[:, 4]) / ratio, rtol=1e-9)
