"""Tire subsystem: Magic Formula (B.31), its small-slip properties, B.34, B.35, TireComp."""

from __future__ import annotations

import math

import numpy as np
import openmdao.api as om
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from openmdao.utils.assert_utils import assert_check_partials, assert_near_equal

from components import tire
from components.input_validation import UnphysicalInputError
from mdo_handling.variables import DESIGN_VARIABLES

G = 9.80665
MASS, WHEELBASE, A_CG, B_CG = 1378.0, 2.706, 1.261, 1.445  # Table 7
FZ_FRONT = MASS * G * B_CG / (2 * WHEELBASE)  # per tire
FZ_REAR = MASS * G * A_CG / (2 * WHEELBASE)


def mf89_scalar(alpha: float, fz_n: float, gamma: float, a: dict) -> float:
    """Independent scalar transcription of Eq. B.31 (Z in kN, angles in deg, force in N)."""
    z = fz_n / 1000.0
    c = a["a0"]
    d = (a["a1"] * z + a["a2"]) * z
    bcd = a["a3"] * math.sin(2.0 * math.atan(z / a["a4"])) * (1.0 - a["a5"] * abs(gamma))
    b = bcd / (c * d)
    e = a["a6"] * z + a["a7"]
    sh = a["a8"] * gamma + a["a9"] * z + a["a10"]
    sv = (a["a112"] * z + a["a111"]) * z * gamma + a["a12"] * z + a["a13"]
    x = alpha + sh
    phi = (1.0 - e) * x + e / b * math.atan(b * x)
    return d * math.sin(c * math.atan(b * phi)) + sv


def test_lateral_force_matches_independent_transcription():
    coeffs = {**tire.MF_REFERENCE, "a9": 0.01, "a10": -0.05, "a111": 3.0, "a112": -0.4,
              "a12": 5.0, "a13": -12.0}
    alphas = np.linspace(-12.0, 12.0, 9)
    loads = np.array([1500.0, 3608.0, 7000.0])
    gammas = np.array([-3.0, 0.0, 2.0])
    got = tire.lateral_force(alphas[:, None, None], loads[None, :, None], gammas, coeffs)
    for i, al in enumerate(alphas):
        for j, fz in enumerate(loads):
            for k, ga in enumerate(gammas):
                assert got[i, j, k] == pytest.approx(mf89_scalar(al, fz, ga, coeffs), rel=1e-12)


@pytest.mark.parametrize("fz", [1000.0, FZ_REAR, FZ_FRONT, 6000.0, 9000.0])
@pytest.mark.parametrize("gamma", [-4.0, 0.0, 1.5, 3.0])
def test_slope_at_zero_slip_is_cornering_stiffness(fz, gamma):
    coeffs = tire.MF_REFERENCE
    zero = -coeffs["a8"] * gamma  # zero effective slip alpha + SH = 0 (= 0 at zero camber)
    h = 1e-4
    slope = (tire.lateral_force(zero + h, fz, gamma) - tire.lateral_force(zero - h, fz, gamma))
    slope /= 2 * h
    c = tire.cornering_stiffness(fz, coeffs["a3"], coeffs["a4"], gamma, coeffs["a5"])
    assert slope == pytest.approx(float(c), rel=1e-6)


def test_reference_cornering_stiffness_matches_table10():
    a3 = DESIGN_VARIABLES["tire_a3"].default
    a4 = DESIGN_VARIABLES["tire_a4"].default
    c = tire.cornering_stiffness(np.array([FZ_FRONT, FZ_REAR]), a3, a4)
    np.testing.assert_allclose(c, [1279.0, 1145.0], rtol=0.01)


def test_camber_stiffness_consistent_with_table10():
    cg = tire.camber_stiffness(np.array([FZ_FRONT, FZ_REAR]))
    np.testing.assert_allclose(cg, [191.9, 171.7], rtol=0.01)
    # the numerical camber slope at zero slip and camber is the closed form
    h = 1e-5
    for fz in (FZ_FRONT, FZ_REAR, 6000.0):
        for coeffs in (tire.MF_REFERENCE, tire.MF_BAKKER_1987):
            num = (tire.lateral_force(0.0, fz, h, coeffs) - tire.lateral_force(0.0, fz, -h, coeffs))
            assert num / (2 * h) == pytest.approx(float(tire.camber_stiffness(fz, coeffs)),
                                                  rel=1e-4)


def test_bakker_camber_variant_documented_value():
    # Bakker 1987 camber terms: BCD * 0.028 + 14.8 * Z(kN)
    z = FZ_FRONT / 1000
    expected = 2203 * math.sin(2 * math.atan(z / 11.21)) * 0.028 + 14.8 * z
    assert float(tire.camber_stiffness(FZ_FRONT, tire.MF_BAKKER_1987)) == pytest.approx(expected)
    assert expected / 191.9 == pytest.approx(0.466, abs=0.005)


def test_load_slope_and_curvature_against_finite_differences():
    a3, a4 = 2203.0, 11.21
    for fz in (2000.0, FZ_FRONT, 11210.0, 15000.0):
        h = 1.0
        c = lambda f: float(tire.cornering_stiffness(f, a3, a4))  # noqa: E731
        slope = (c(fz + h) - c(fz - h)) / (2 * h)
        assert float(tire.cornering_stiffness_load_slope(fz, a3, a4)) == pytest.approx(
            slope, rel=1e-6, abs=1e-8)
        # B.15: a +-dF transfer loses C2 dF**2 per tire
        df = 50.0
        loss = c(fz) - 0.5 * (c(fz + df) + c(fz - df))
        assert float(tire.cornering_stiffness_load_curvature(fz, a3, a4)) * df**2 == (
            pytest.approx(loss, rel=1e-3))
    # at the peak load a4 the slope vanishes
    assert float(tire.cornering_stiffness_load_slope(a4 * 1000, a3, a4)) == pytest.approx(
        0.0, abs=1e-12)


def test_peak_lateral_force_is_the_curve_maximum():
    alpha = np.linspace(0.0, 25.0, 25001)
    for fz in (2000.0, FZ_FRONT, 8000.0):
        curve_max = tire.lateral_force(alpha, fz).max()
        z = fz / 1000
        assert float(tire.peak_lateral_force(fz)) == pytest.approx((-22.1 * z + 1011) * z)
        assert curve_max == pytest.approx(float(tire.peak_lateral_force(fz)), rel=1e-7)


class TestCombinedSlip:
    c_alpha, mu, fz = 1285.0, 0.93, FZ_FRONT

    def test_no_longitudinal_force_unchanged(self):
        for n in (2.0, 4.0, 8.0):
            assert float(tire.combined_slip_cornering_stiffness(
                self.c_alpha, self.mu, self.fz, 0.0, n)) == pytest.approx(self.c_alpha)

    def test_driving_limit_zero_braking_limit_sliding(self):
        limit = self.mu * self.fz
        drive = tire.combined_slip_cornering_stiffness(self.c_alpha, self.mu, self.fz, limit)
        assert float(drive) == pytest.approx(0.0, abs=1e-9)
        brake = tire.combined_slip_cornering_stiffness(self.c_alpha, self.mu, self.fz, -limit)
        # locked wheel: Fy = mu Fz sin(alpha) -> mu Fz N/rad
        assert float(brake) == pytest.approx(limit * math.pi / 180.0)
        # beyond the limit the force saturates at the limit value
        beyond = tire.combined_slip_cornering_stiffness(self.c_alpha, self.mu, self.fz,
                                                        1.5 * limit)
        assert float(beyond) == pytest.approx(0.0, abs=1e-9)

    def test_elliptic_closed_form(self):
        fx = 0.6 * self.mu * self.fz
        c_rad = self.c_alpha * 180 / math.pi
        lim = self.mu * self.fz
        expected = math.sqrt(1 - 0.36) * (c_rad - lim / 2) + (lim - fx) / 2
        got = tire.combined_slip_cornering_stiffness(self.c_alpha, self.mu, self.fz, fx, 2.0)
        assert float(got) == pytest.approx(expected * math.pi / 180)

    def test_higher_exponent_keeps_more_stiffness(self):
        fx = 0.5 * self.mu * self.fz
        vals = [float(tire.combined_slip_cornering_stiffness(self.c_alpha, self.mu, self.fz,
                                                             fx, n)) for n in (2, 4, 8)]
        assert vals[0] < vals[1] < vals[2] < self.c_alpha


def test_relaxation_time_constant_b34():
    assert float(tire.relaxation_time_constant(0.4225, 80 / 3.6)) == pytest.approx(
        0.4225 * 3.6 / 80)


def test_relaxation_lag_step_response_is_first_order():
    from scipy.integrate import solve_ivp

    rl, vx, fy_ss = 0.4225, 80 / 3.6, 2500.0
    tau = rl / vx
    t = np.linspace(0.0, 5 * tau, 11)
    sol = solve_ivp(lambda _t, y: tire.relaxation_lag_rate(y, fy_ss, rl, vx), (0.0, t[-1]),
                    [0.0], t_eval=t, rtol=1e-10, atol=1e-8)
    np.testing.assert_allclose(sol.y[0], fy_ss * (1 - np.exp(-t / tau)), rtol=1e-6, atol=1e-5)


@settings(max_examples=40, deadline=None)
@given(a3=st.floats(1000.0, 3500.0), a4=st.floats(4.0, 17.0), fz=st.floats(100.0, 9000.0))
def test_cornering_stiffness_properties(a3, a4, fz):
    c = float(tire.cornering_stiffness(fz, a3, a4))
    assert 0.0 < c <= a3 * (1 + 1e-12)
    assert float(tire.cornering_stiffness(a4 * 1000.0, a3, a4)) == pytest.approx(a3)
    # camber reduces, never increases, the stiffness
    assert float(tire.cornering_stiffness(fz, a3, a4, 3.0)) < c


def test_defaults_match_catalogue():
    for name, value in tire.TIRE_DEFAULTS.items():
        var = DESIGN_VARIABLES[name]
        scale = 1e-3 if var.units == "mm" else 1.0
        assert value == pytest.approx(var.default * scale)


# --------------------------------------------------------------------------- component


def _problem(n: int, **values) -> om.Problem:
    prob = om.Problem()
    prob.model.add_subsystem("tire", tire.TireComp(vec_size=n), promotes=["*"])
    prob.setup(force_alloc_complex=True)
    for k, v in values.items():
        prob.set_val(k, v)
    return prob


POP = {
    "fz": np.array([[FZ_FRONT, 3000.0, 4300.0], [FZ_REAR, 2400.0, 3900.0],
                    [5000.0, 4000.0, 6000.0], [1500.0, 900.0, 2100.0]]),
    "camber": np.array([[0.0, 1.0, -2.0], [0.5, 0.0, 0.0], [0.0, -1.0, 3.0], [0.0, 0.0, 0.0]]),
    "fx": np.array([[0.0, 600.0, -900.0], [0.0, 0.0, 0.0], [1000.0, 0.0, 0.0],
                    [0.0, -300.0, 0.0]]),
    "tire_a3": np.array([2203.0, 1500.0, 3000.0, 2600.0]),
    "tire_a4": np.array([11.21, 8.0, 16.0, 5.0]),
    "relaxation_length": np.array([0.4225, 0.1, 0.3, 0.2]),
    "pneumatic_trail": np.array([0.0277, 0.025, 0.033, 0.0222]),
    "combined_slip_exponent": np.array([2.0, 3.0, 8.0, 2.0]),
}


def test_component_reference_values():
    prob = _problem(1, fz=np.array([[FZ_FRONT, FZ_FRONT - 500, FZ_FRONT + 500]]))
    prob.run_model()
    c = prob.get_val("cornering_stiffness")[0]
    assert c[0] == pytest.approx(1285.0, rel=1e-3)
    assert c[1] < c[0] < c[2]  # below the peak load, stiffness rises with load
    assert prob.get_val("camber_stiffness")[0, 0] == pytest.approx(0.15 * c[0])
    assert prob.get_val("aligning_stiffness", units="N*m/deg")[0, 0] == pytest.approx(
        0.0277 * c[0])
    assert prob.get_val("relaxation_time_constant", units="ms")[0] == pytest.approx(19.0125)
    assert prob.get_val("n_tire_infeasible")[0] == 0.0
    z = np.array([FZ_FRONT, FZ_FRONT - 500, FZ_FRONT + 500]) / 1000.0
    np.testing.assert_allclose(prob.get_val("peak_longitudinal_force")[0],
                               (-21.3 * z + 1144.0) * z, rtol=1e-12)
    np.testing.assert_array_equal(prob.get_val("lateral_force_share")[0], 1.0)  # fx = 0


def test_component_population_equals_one_by_one():
    n = 4
    prob = _problem(n, **POP)
    prob.run_model()
    outs = ["cornering_stiffness", "camber_stiffness", "cornering_stiffness_load_slope",
            "cornering_stiffness_load_curvature", "peak_lateral_force",
            "combined_cornering_stiffness", "aligning_stiffness", "relaxation_time_constant",
            "lateral_force_share", "peak_longitudinal_force"]
    pop = {o: prob.get_val(o).copy() for o in outs}
    for i in range(n):
        single = _problem(1, **{k: v[i:i + 1] for k, v in POP.items()})
        single.run_model()
        for o in outs:  # equal to the last bit but for numpy's vectorized pow (1 ulp)
            np.testing.assert_allclose(single.get_val(o)[0], pop[o][i], rtol=1e-15, atol=0.0)


def test_component_partials():
    prob = _problem(4, **POP)
    prob.run_model()
    data = prob.check_partials(method="cs", compact_print=True, out_stream=None)
    assert_check_partials(data, atol=1e-8, rtol=1e-8)
    data = prob.check_partials(method="fd", form="central", step=1e-3, step_calc="rel",
                               compact_print=True, out_stream=None)
    assert_check_partials(data, atol=1e-3, rtol=1e-4)


@pytest.mark.parametrize(
    ("name", "value", "fragment"),
    [("fz", [[-100.0, 3000.0, 3000.0]], "'fz'"),
     ("tire_a4", [0.0], "'tire_a4'"),
     ("camber", [[0.0, 20.0, 0.0]], "'camber'"),
     ("fx", [[5000.0, 0.0, 0.0]], "'fx'")],
)
def test_single_design_bad_input_raises(name, value, fragment):
    prob = _problem(1, **{name: np.array(value)})
    with pytest.raises(UnphysicalInputError, match=fragment):
        prob.run_model()


def test_population_bad_input_is_flagged_without_nan():
    values = {k: v.copy() for k, v in POP.items()}
    values["fz"][1, 2] = -50.0  # negative load
    values["tire_a3"][2] = -1.0  # unphysical stiffness
    values["fx"][3, 0] = 1e5  # beyond friction
    prob = _problem(4, **values)
    prob.run_model()
    np.testing.assert_array_equal(prob.get_val("tire_infeasible"), [0.0, 1.0, 1.0, 1.0])
    assert prob.get_val("n_tire_infeasible")[0] == 3.0
    for name in ("cornering_stiffness", "combined_cornering_stiffness", "peak_lateral_force"):
        assert np.all(np.isfinite(prob.get_val(name)))
    assert_near_equal(prob.get_val("cornering_stiffness")[0, 0],
                      float(tire.cornering_stiffness(FZ_FRONT, 2203.0, 11.21)), 1e-12)


def test_force_and_slope_equal_the_full_partials_and_the_complex_step_slope():
    """The slip-angle solve's lean evaluation: bit for bit the force and slope of
    ``lateral_force_partials``, and the slope equals a complex-step derivative of the
    forward B.31 ``lateral_force`` (an independent route), stacked tires included."""
    rng = np.random.default_rng(4)
    alpha = rng.uniform(-8.0, 8.0, 40)
    fz = np.stack([rng.uniform(1500.0, 7000.0, 40), rng.uniform(1500.0, 7000.0, 40)])
    gamma = rng.uniform(-3.0, 3.0, 40)
    coeffs = {**tire.MF_REFERENCE, "a3": rng.uniform(1000.0, 1600.0, 40)}
    fy, slope = tire.lateral_force_and_slope(alpha, fz, gamma, coeffs)
    assert fy.shape == slope.shape == (2, 40)
    for k in range(2):
        full = tire.lateral_force_partials(alpha, fz[k], gamma, coeffs)
        assert fy[k].tobytes() == full["fy"].tobytes()
        assert slope[k].tobytes() == full["d_alpha"].tobytes()
        h = 1e-30
        cs = np.imag(tire.lateral_force(alpha + 1j * h, fz[k], gamma, coeffs)) / h
        assert np.allclose(slope[k], cs, rtol=1e-12, atol=1e-9)
