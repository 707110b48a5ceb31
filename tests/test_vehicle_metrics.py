"""Vehicle-level model: closed forms of the single-track model, consistency, Table 8, flags.

The single-track ("bicycle") closed forms below are written independently of the
package's matrix model, from the two equations of motion (Gillespie, "Fundamentals of
Vehicle Dynamics", ch. 6; Abe, "Vehicle Handling Dynamics", ch. 3):

    m V (beta' + r) = C_f (delta - beta - a r / V) + C_r (-beta + b r / V)
    I_z r'          = a C_f (delta - beta - a r / V) - b C_r (-beta + b r / V)

solved by Cramer's rule in the Laplace domain.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numpy.polynomial import polynomial as poly
from scipy.optimize import brentq

from components.units import STANDARD_GRAVITY as G
from components.vehicle_metrics.feasibility import InfeasibleDesignError
from components.vehicle_metrics.frequency import transient_metrics
from components.vehicle_metrics.linear_model import (
    IX,
    descriptor,
    frequency_response,
    lateral_acceleration,
    reduce,
    steady_state,
    steering_torque,
)
from components.vehicle_metrics.model import METRIC_IDS, check_single, evaluate
from components.vehicle_metrics.parameters import ModelConfig
from components.vehicle_metrics.steady_state import UNDERSTEER_TERMS, steady_state_gains
from components.vehicle_metrics.time_response import step_steer
from components.vehicle_metrics.tire_axle import axle_characteristics
from mdo_handling.vehicle import load_vehicle

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "studies" / "vehicles" / "rwd_coupe_reference.yaml"
BICYCLE = ModelConfig.bicycle()


@pytest.fixture(scope="module")
def ref() -> dict[str, np.ndarray]:
    return load_vehicle(REFERENCE).model_inputs()


def population(p: dict[str, np.ndarray], **columns: np.ndarray) -> dict[str, np.ndarray]:
    """Repeat the reference to the length of ``columns`` and set those columns."""
    n = len(next(iter(columns.values())))
    out = {k: np.repeat(v, n) for k, v in p.items()}
    out.update({k: np.asarray(v, float) for k, v in columns.items()})
    return out


class SingleTrack:
    """Independent closed forms of the linear 2-DOF single-track model."""

    def __init__(self, m, iz, a, b, cf, cr, v, ratio):
        self.m, self.iz, self.a, self.b, self.cf, self.cr, self.v = m, iz, a, b, cf, cr, v
        self.L = a + b
        self.ratio = ratio
        cs, cp, cq = cf + cr, a * cf - b * cr, a**2 * cf + b**2 * cr
        # Delta(s) = (m V s + cs)(Iz s + cq/V) - cp (m V + cp/V), ascending powers.
        self.den = poly.polysub(poly.polymul([cs, m * v], [cq / v, iz]), [cp * (m * v + cp / v)])
        self.num_r = poly.polysub(poly.polymul([cs, m * v], [a * cf]), [cp * cf])
        self.num_beta = poly.polysub([cf * cq / v, cf * iz], [(m * v + cp / v) * a * cf])

    def h(self, num, w):
        s = 1j * np.asarray(w)
        return poly.polyval(s, num) / poly.polyval(s, self.den) / self.ratio

    def yaw(self, w):
        return self.h(self.num_r, w)

    def lateral_accel(self, w):
        s = 1j * np.asarray(w)
        return self.v * (s * self.h(self.num_beta, w) + self.yaw(w))

    def understeer(self):
        return self.m / self.L * (self.b / self.cf - self.a / self.cr)

    def yaw_rate_gain(self):
        return self.v / self.L / (1.0 + self.understeer() * self.v**2 / self.L) / self.ratio

    def sideslip_gain(self):
        return self.b / self.v**2 - self.m * self.a / (self.L * self.cr)

    def natural_frequency(self):
        return np.sqrt(self.den[0] / self.den[2])

    def damping(self):
        return self.den[1] / self.den[2] / (2.0 * self.natural_frequency())

    def yaw_moment_sensitivity(self):
        cf, cr = self.cf, self.cr
        return self.v * (cf + cr) / (self.L**2 * cf * cr - self.m * self.v**2 * (
            self.a * cf - self.b * cr))


def single_track(p, axle) -> SingleTrack:
    return SingleTrack(p["mass_total"][0], p["yaw_inertia"][0], p["cg_to_front_axle"][0],
                       p["cg_to_rear_axle"][0], axle["c_front"][0], axle["c_rear"][0],
                       p["speed"][0], p["steering_ratio"][0])


def rel(a, b):
    return abs(a - b) / abs(b)


@pytest.mark.parametrize("speed_kmh", [40.0, 80.0, 120.0])
def test_bicycle_configuration_reproduces_single_track_closed_forms(ref, speed_kmh):
    p = dict(ref, speed=np.array([speed_kmh / 3.6]))
    axle = axle_characteristics(p, BICYCLE)
    st = single_track(p, axle)
    gains = steady_state_gains(p, axle, BICYCLE)
    assert rel(gains["yaw_rate_gain"][0], st.yaw_rate_gain()) < 1e-9
    assert rel(gains["sideslip_gain"][0], st.sideslip_gain()) < 1e-9
    sys = descriptor(p, axle, BICYCLE)
    z0 = steady_state(sys)[0, :, 0]
    assert rel(z0[IX["r"]], st.yaw_rate_gain()) < 1e-9
    eig = np.linalg.eigvals(reduce(sys).A[0])
    assert eig.shape == (2,)
    wn = np.sqrt(np.prod(eig)).real
    zeta = -eig.sum().real / (2.0 * wn)
    assert rel(wn, st.natural_frequency()) < 1e-6
    assert rel(zeta, st.damping()) < 1e-6
    w45 = brentq(lambda w: np.angle(st.yaw(w)) + np.pi / 4, 1e-3, 200.0, xtol=1e-14)
    m = transient_metrics(sys)
    assert rel(m["yaw_phase_45_frequency"][0], w45) < 1e-6
    assert rel(m["yaw_rate_time_constant"][0], 1000.0 / w45) < 1e-6
    phase_1hz = np.degrees(np.angle(st.lateral_accel(2 * np.pi)))
    assert rel(m["lateral_accel_phase_lag"][0], phase_1hz) < 1e-6
    w = np.linspace(0.01, 60.0, 20001)
    assert m["yaw_rate_damping_ratio"][0] == pytest.approx(
        abs(st.yaw(0.0)) / np.abs(st.yaw(w)).max(), rel=1e-6)
    assert rel(np.degrees(np.real(steady_state(sys)[0, IX["r"], 1])) * 1000.0,
               np.degrees(st.yaw_moment_sensitivity()) * 1000.0) < 1e-9


def test_bicycle_frequency_response_matches_closed_form_transfer_functions(ref):
    p = ref
    axle = axle_characteristics(p, BICYCLE)
    st = single_track(p, axle)
    sys = descriptor(p, axle, BICYCLE)
    w = np.array([0.3, 2.0, 6.28, 15.0])
    Z = frequency_response(sys, w)[..., 0]
    np.testing.assert_allclose(Z[0, :, IX["r"]], st.yaw(w), rtol=1e-10)
    np.testing.assert_allclose(lateral_acceleration(sys, Z, 1j * w[None])[0],
                               st.lateral_accel(w), rtol=1e-10)


def test_full_model_zero_frequency_equals_steady_state_budget(ref):
    p = population(ref, roll_stiffness_total=[94022.0, 70000.0, 120000.0],
                   speed=[22.22, 15.0, 30.0], pneumatic_trail=[0.0277, 0.02, 0.035])
    axle = axle_characteristics(p)
    gains = steady_state_gains(p, axle)
    sys = descriptor(p, axle, ModelConfig())
    z0 = steady_state(sys)[..., 0]
    zero = np.zeros((3, 1))
    ay = lateral_acceleration(sys, z0[:, None, :], zero)[:, 0]
    np.testing.assert_allclose(z0[:, IX["r"]], gains["yaw_rate_gain"], rtol=1e-10)
    np.testing.assert_allclose(ay, gains["lateral_accel_gain"], rtol=1e-10)
    np.testing.assert_allclose(z0[:, IX["beta"]] / ay, gains["sideslip_gain"], rtol=1e-9)
    np.testing.assert_allclose(z0[:, IX["phi"]] / ay, gains["roll_gain"], rtol=1e-10)
    np.testing.assert_allclose(z0[:, IX["delta"]], gains["road_wheel_gain"], rtol=1e-10)
    torque = steering_torque(sys, z0[:, None, :], zero)[:, 0]
    np.testing.assert_allclose(torque, gains["steering_torque_gain"], rtol=1e-9)
    # The frequency response tends to the same values.
    Z = frequency_response(sys, np.array([1e-7]))[..., 0]
    np.testing.assert_allclose(Z[:, 0, IX["r"]].real, gains["yaw_rate_gain"], rtol=1e-8)
    total = sum(gains[f"understeer_{t}"] for t in UNDERSTEER_TERMS)
    np.testing.assert_allclose(total, gains["understeer_gradient"], rtol=1e-12)


def test_step_response_final_values_equal_steady_state(ref):
    p = ref
    axle = axle_characteristics(p)
    gains = steady_state_gains(p, axle)
    sys = descriptor(p, axle, ModelConfig())
    target = 0.4 * G
    step = step_steer(sys, gains["lateral_accel_gain"], np.array([target]), duration=8.0,
                      dt=0.005)
    theta0 = target / gains["lateral_accel_gain"][0]
    assert step.steering_wheel_angle[0, -1] == pytest.approx(theta0)
    assert step.lateral_accel[0, -1] == pytest.approx(target, rel=1e-6)
    assert step.yaw_rate[0, -1] == pytest.approx(gains["yaw_rate_gain"][0] * theta0, rel=1e-6)
    assert step.roll_angle[0, -1] == pytest.approx(gains["roll_gain"][0] * target, rel=1e-6)
    assert step.sideslip[0, -1] == pytest.approx(gains["sideslip_gain"][0] * target, rel=1e-6)


def test_reference_vehicle_table8_roll_gain_ssf_and_stars(ref):
    r = evaluate(ref)
    assert r["roll_gain"][0] == pytest.approx(3.57, rel=0.01)
    assert r["static_stability_factor"][0] == pytest.approx(1.499, rel=1e-12)
    assert r["nhtsa_stars"][0] == 5.0
    assert r["infeasible"][0] == 0.0
    for k in METRIC_IDS:
        assert np.isfinite(r[k][0]), k


def test_roll_gain_closed_form(ref):
    """B.23 by hand: H from the roll axis through both roll centres (Gillespie Eq. 7-14)."""
    # roll-centre heights of the reference file (its components bottom-up, Table 10's
    # 57.0 and 99.7 mm within 0.001 mm)
    hf, hr = ref["roll_center_height_front"][0], ref["roll_center_height_rear"][0]
    assert (hf, hr) == pytest.approx((0.057, 0.0997), abs=2e-6)
    hra = hf + (hr - hf) * 1.250 / 2.706
    H = 0.550 - hra
    k = 1641.0 * 180.0 / np.pi
    expected = 1187.0 * G * H / (k - 1187.0 * G * H) * 180.0 / np.pi  # deg per g
    assert evaluate(ref)["roll_gain"][0] == pytest.approx(expected, rel=1e-9)


def test_nhtsa_stars_thresholds(ref):
    ssf = np.array([1.46, 1.45, 1.30, 1.20, 1.10, 1.00])
    p = population(ref, cg_height=1.499 / (2 * ssf))
    r = evaluate(p)
    np.testing.assert_allclose(r["static_stability_factor"], ssf)
    np.testing.assert_array_equal(r["nhtsa_stars"], [5, 5, 4, 3, 2, 1])


def test_population_equals_one_by_one(ref):
    rng = np.random.default_rng(5)
    n = 4
    cols = {
        "roll_stiffness_total": rng.uniform(75000, 113000, n),
        "roll_stiffness_dist_front": rng.uniform(0.4, 0.75, n),
        "steering_ratio": rng.uniform(13, 19, n),
        "tire_a3": rng.uniform(1700, 2800, n),
        "relaxation_length": rng.uniform(0.15, 0.45, n),
        "roll_steer_front": rng.uniform(0.02, 0.05, n),
    }
    p = population(ref, **cols)
    whole = evaluate(p)
    for i in range(n):
        single = evaluate({k: v[i:i + 1] for k, v in p.items()})
        for k in METRIC_IDS:
            assert single[k][0] == pytest.approx(whole[k][i], rel=1e-10, abs=1e-12), k


def _ws_h(p):
    H = 0.550 - (0.057 + (0.0997 - 0.057) * 1.250 / 2.706)
    return p["sprung_mass"][0] * G * H


def test_unstable_designs_flagged_in_population_and_explained_alone(ref):
    ws_h = _ws_h(ref)
    oversteer = -1.0e-3 * np.pi / 180.0 * -1  # +1e-3 deg/N: front steers into the turn
    p = population(ref, roll_stiffness_total=[94022.0, 0.9 * ws_h, 94022.0],
                   lat_force_compliance_steer_front=[-1.763e-6, -1.763e-6, oversteer])
    r = evaluate(p)
    np.testing.assert_array_equal(r["infeasible"], [0.0, 1.0, 1.0])
    assert r["infeasible_count"][0] == 2.0
    assert r["infeasible_roll_divergence"][1] == 1.0
    assert r["infeasible_critical_speed"][2] == 1.0
    assert np.isnan(r["understeer_gradient"][1]) and np.isnan(r["yaw_rate_gain"][2])
    assert np.isfinite(r["understeer_gradient"][0])
    single = {k: v[1:2] for k, v in p.items()}
    with pytest.raises(InfeasibleDesignError, match=r"roll_stiffness_total = .* W_s\*H"):
        check_single(evaluate(single))
    single = {k: v[2:3] for k, v in p.items()}
    with pytest.raises(InfeasibleDesignError, match="critical speed"):
        check_single(evaluate(single))


def test_critical_speed_boundary(ref):
    """An oversteering design is flagged exactly above V_crit = sqrt(L / -K_us)."""
    p = dict(ref, lat_force_compliance_steer_front=np.array([1.0e-3 * np.pi / 180.0]))
    kus = steady_state_gains(p, axle_characteristics(p))["understeer_gradient"][0]
    assert kus < 0
    vcrit = np.sqrt(p["wheelbase"][0] / -kus)
    r = evaluate(population(p, speed=[0.95 * vcrit, 1.05 * vcrit]))
    np.testing.assert_array_equal(r["infeasible_critical_speed"], [0.0, 1.0])


def test_understeer_contributions_follow_dissertation_signs(ref):
    r = evaluate(ref)
    # Front compliance steer out of the turn (A_F < 0) and roll understeer add understeer.
    assert r["understeer_lat_force_compliance_steer"][0] > 0
    assert r["understeer_roll_steer"][0] == pytest.approx(
        (ref["roll_steer_front"][0] - ref["roll_steer_rear"][0]) * r["roll_gain"][0], rel=1e-9)
    assert ref["roll_steer_front"][0] - ref["roll_steer_rear"][0] == pytest.approx(
        0.035 + 0.044, rel=1e-3)  # Table 10
    # B.20 by hand with the effective axle stiffnesses.
    m, L, tp = 1378.0, 2.706, 0.0277
    cf, cr = r["front_axle_cornering_stiffness"][0], r["rear_axle_cornering_stiffness"][0]
    assert r["understeer_pneumatic_trail"][0] == pytest.approx(
        m * tp / L * (1 / cf + 1 / cr) * G * 180 / np.pi, rel=1e-9)


def _si(name: str, value: float) -> float:
    from openmdao.utils.units import convert_units

    from components.vehicle_metrics.parameters import ALL_INPUTS
    from mdo_handling.variables import DESIGN_VARIABLES

    units, si = DESIGN_VARIABLES[name].units, ALL_INPUTS[name][0]
    return value if units is None or si is None else convert_units(value, units, si)


@pytest.mark.slow
def test_property_zero_frequency_equals_budget_over_table22_bounds(ref):
    """Anywhere in Table 22's box the transient model's DC gains equal the budget."""
    from hypothesis import given, settings
    from hypothesis import strategies as st

    from mdo_handling.variables import DESIGN_VARIABLES

    names = ["roll_stiffness_dist_front", "roll_steer_front", "lat_force_compliance_steer_front",
             "steering_ratio", "tire_a3", "tire_a4", "mechanical_trail", "caster_angle",
             "scrub_radius", "roll_center_height_front"]
    box = st.tuples(*(st.floats(DESIGN_VARIABLES[n].lower, DESIGN_VARIABLES[n].upper)
                      for n in names))

    @settings(max_examples=15, deadline=None, derandomize=True)
    @given(box)
    def check(values):
        p = dict(ref, **{n: np.array([_si(n, v)]) for n, v in zip(names, values, strict=True)})
        axle = axle_characteristics(p)
        gains = steady_state_gains(p, axle)
        z0 = steady_state(descriptor(p, axle, ModelConfig()))[0, :, 0]
        assert z0[IX["r"]] == pytest.approx(gains["yaw_rate_gain"][0], rel=1e-9)
        assert z0[IX["phi"]] / (z0[IX["r"]] * p["speed"][0]) == pytest.approx(
            gains["roll_gain"][0], rel=1e-9)
        assert z0[IX["delta"]] == pytest.approx(gains["road_wheel_gain"][0], rel=1e-9)

    check()


def test_steady_characteristics_are_kept_for_equal_inputs_only(ref):
    """The steady-state and transient components share one operating-point solve: equal
    inputs return the kept result, any changed value (or a nan) computes again, and the
    model's outputs are bitwise those without the kept result."""
    from components.vehicle_metrics import model
    from components.vehicle_metrics import time_response as tr

    n = 6
    p = {k: np.repeat(np.atleast_1d(v), n) * np.linspace(1.0, 1.03, n)
         if np.ndim(v) == 0 or np.shape(v)[0] == 1 else v for k, v in ref.items()}
    model._STEADY_CACHE.clear()
    first = model.steady_characteristics(p)
    again = model.steady_characteristics({k: v.copy() for k, v in p.items()})
    assert again is first  # equal values, other arrays
    changed = dict(p, tire_a3=p["tire_a3"] * (1.0 + 1e-15 * np.arange(1, n + 1)))
    other = model.steady_characteristics(changed)
    assert other is not first
    assert not np.array_equal(other[0]["c_front"], first[0]["c_front"])
    with_nan = dict(p, tire_a3=np.where(np.arange(n) == 2, np.nan, p["tire_a3"]))
    assert model.steady_characteristics(with_nan) is not model.steady_characteristics(with_nan)
    with tr.reference_path():  # the model as before issue 16: nothing kept
        assert model.steady_characteristics(p) is not model.steady_characteristics(p)
    model._STEADY_CACHE.clear()
    kept = evaluate(p)  # the transient component's call finds the steady one's result
    original = model.steady_characteristics

    def never_kept(q, config=model.FULL_MODEL):
        model._STEADY_CACHE.clear()
        return original(q, config)

    model.steady_characteristics = never_kept
    try:
        fresh = evaluate(p)
    finally:
        model.steady_characteristics = original
    for k, v in fresh.items():
        np.testing.assert_array_equal(np.asarray(kept[k]), np.asarray(v), err_msg=k)
