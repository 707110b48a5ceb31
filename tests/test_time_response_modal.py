"""Modal and matrix-exponential simulation paths against closed-form responses."""

from pathlib import Path

import numpy as np
import pytest

from components.vehicle_metrics import time_response as tr


def test_first_order_ramp_then_hold_matches_closed_form():
    # x' = -a x + b u, u ramps 0 -> 1 over T then holds; from rest.
    a = np.array([2.0, 40.0, 0.5])
    b = np.array([3.0, 1.0, 7.0])
    T, dt = 0.3, 0.01
    t = np.arange(0.0, 2.0 + 0.5 * dt, dt)
    u = np.clip(t / T, 0.0, 1.0)
    A, B = -a[:, None, None], b[:, None, None]
    x = tr.simulate_linear(A, B, np.broadcast_to(u[None, :, None], (3, t.size, 1)), dt)

    def ramp_response(tau):  # response to u = tau / T from rest, tau >= 0
        tau = np.maximum(tau, 0.0)[None, :]
        return b[:, None] / (a[:, None] * T) * (tau - (1.0 - np.exp(-a[:, None] * tau))
                                                 / a[:, None])

    exact = ramp_response(t) - ramp_response(t - T)
    np.testing.assert_allclose(x[:, :, 0], exact, rtol=1e-10, atol=1e-13)


def test_defective_matrix_takes_the_exponential_path_and_is_exact():
    # Jordan block: A = [[-a, 1], [0, -a]], unit step on the second state.
    a = 3.0
    A = np.array([[[-a, 1.0], [0.0, -a]]])
    B = np.array([[[0.0], [1.0]]])
    dt = 0.005
    t = np.arange(0.0, 3.0 + 0.5 * dt, dt)
    u = np.ones((1, t.size, 1))
    u[0, 0, 0] = 0.0
    x = tr.simulate_linear(A, B, u, dt)
    # the first interval ramps 0 -> 1 (first-order hold): the input is the difference of
    # two unit-slope ramps scaled by 1/dt, each with the closed-form response below

    def ramp(tau):
        tau = np.maximum(tau, 0.0)
        e = np.exp(-a * tau)
        x2 = (tau - (1.0 - e) / a) / a
        x1 = (tau / a - 2.0 * (1.0 - e) / a**2 + tau * e / a) / a
        return np.stack([x1, x2], axis=-1) / dt

    exact = ramp(t) - ramp(t - dt)
    np.testing.assert_allclose(x[0], exact, rtol=1e-9, atol=1e-13)


def test_modal_and_exponential_paths_agree_on_the_vehicle(monkeypatch):
    from components.vehicle_metrics.linear_model import descriptor, reduce
    from components.vehicle_metrics.model import _population
    from components.vehicle_metrics.parameters import FULL_MODEL
    from components.vehicle_metrics.tire_axle import axle_characteristics
    from mdo_handling.vehicle import load_vehicle
    root = Path(tr.__file__).resolve().parents[2]
    p = _population(load_vehicle(root / "studies/vehicles/rwd_coupe_reference.yaml")
                    .model_inputs())
    ss = reduce(descriptor(p, axle_characteristics(p, FULL_MODEL), FULL_MODEL))
    t = np.arange(0.0, 1.0, 0.005)
    u = np.zeros((1, t.size, 4))
    u[0, :, 0] = np.clip(t / 0.15, 0.0, 1.0) * 0.02
    modal = tr.simulate_linear(ss.A, ss.B, u, 0.005)
    monkeypatch.setattr(tr, "MODAL_CONDITION_LIMIT", 0.0)
    stepped = tr.simulate_linear(ss.A, ss.B, u, 0.005)
    assert np.abs(modal).max() > 0
    np.testing.assert_allclose(modal, stepped, rtol=1e-8, atol=1e-10 * np.abs(stepped).max())


@pytest.mark.parametrize("box", ["optimization", "doe"])
def test_block_solution_equals_the_stepping_reference_over_table_22(box):
    """Every output of the vehicle model, the default path vs the reference (issue 16: time
    stepping, every history formed, B.31 on every sample): the shipped vehicle and a
    Latin hypercube of every design variable over Table 22's bounds (``optimization``) or
    Table 25's DOE range (``doe``)."""
    from scipy.stats import qmc

    from components.vehicle_metrics.model import evaluate
    from components.vehicle_metrics.parameters import ALL_INPUTS
    from mdo_handling.population import bounds, model_inputs
    from mdo_handling.variables import DESIGN_VARIABLES
    from mdo_handling.vehicle import load_vehicle

    root = Path(tr.__file__).resolve().parents[2]
    base = load_vehicle(root / "studies/vehicles/rwd_coupe_reference.yaml").model_inputs()
    names = [k for k, v in DESIGN_VARIABLES.items() if k in ALL_INPUTS and v.lower is not None]
    box = bounds(names, box)
    X = box[:, 0] + qmc.LatinHypercube(d=len(names), rng=3).random(24) * (box[:, 1] - box[:, 0])
    p = model_inputs(base, names, X)
    p = {k: np.concatenate([np.asarray(base[k], float).reshape(-1)[:1], v]) for k, v in p.items()}
    blocks = evaluate(p)
    with tr.reference_path():
        stepped = evaluate(p)
    np.testing.assert_array_equal(blocks["infeasible"], stepped["infeasible"])
    assert np.isfinite(blocks["roll_overshoot"][0])  # the shipped vehicle is feasible
    for key, value in stepped.items():
        np.testing.assert_allclose(blocks[key], value, rtol=1e-9, atol=1e-12, err_msg=key)


def _random_stable_population(n: int, states: int, inputs: int, seed: int):
    """Real stable systems with lightly and strongly damped modes (x' = A x + B u)."""
    rng = np.random.default_rng(seed)
    A = np.zeros((n, states, states))
    for i in range(n):
        q, _ = np.linalg.qr(rng.normal(size=(states, states)))
        blocks = np.zeros((states, states))
        for j in range(0, states - 1, 2):  # damped oscillators, 0.5-8 Hz
            w, zeta = 2 * np.pi * rng.uniform(0.5, 8.0), rng.uniform(0.05, 0.9)
            blocks[j:j + 2, j:j + 2] = [[-zeta * w, w], [-w, -zeta * w]]
        if states % 2:
            blocks[-1, -1] = -rng.uniform(1.0, 30.0)
        A[i] = q @ blocks @ q.T
    B = rng.normal(size=(n, states, inputs))
    C = rng.normal(size=(n, 2, states))
    return A, B, C


def test_extremes_equal_the_histories_and_stop_early():
    """`simulate_linear(..., extremes=True)` returns the largest and smallest output of the
    histories (issue 16), also for inputs held at a non-zero level (the step steer)."""
    A, B, C = _random_stable_population(30, 5, 2, seed=4)
    dt = 0.005
    t = np.arange(0.0, 8.0 + 0.5 * dt, dt)
    u = np.zeros((30, t.size, 2))
    u[:, :, 0] = np.clip(t / 0.15, 0.0, 1.0)  # ramp and hold
    u[:, :, 1] = np.where(t < 0.4, np.sin(2 * np.pi * 3.0 * t), 0.0)  # a pulse
    history = tr.simulate_linear(A, B, u, dt, C)
    ext = tr.simulate_linear(A, B, u, dt, C, extremes=True)
    np.testing.assert_allclose(ext[:, 0], history.max(axis=1), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(ext[:, 1], history.min(axis=1), rtol=1e-12, atol=1e-14)
    # the first 3 s with the input held beyond them: the same extremes, or nan where the
    # bound has not settled them within those samples
    short = int(3.0 / dt) + 1
    held = tr.simulate_linear(A, B, u[:, :short], dt, C, extremes=True, beyond="held")
    settled = np.isfinite(held[:, 0, 0])
    assert settled.sum() >= 20  # most designs settle within 3 s
    np.testing.assert_allclose(held[settled], ext[settled], rtol=1e-12, atol=1e-14)


def test_extremes_with_bounded_inputs_beyond_the_samples():
    """`beyond` as an input bound: the extremes of the continued history where settled."""
    A, B, C = _random_stable_population(30, 4, 1, seed=5)
    dt = 0.002
    t = np.arange(0.0, 6.0 + 0.5 * dt, dt)
    u = (np.sin(2 * np.pi * 5.0 * t) * np.exp(-4.0 * t))[None, :, None].repeat(30, axis=0)
    full = tr.simulate_linear(A, B, u, dt, C)
    short = int(2.0 / dt) + 1
    beyond = np.abs(u[:, short:]).max(axis=1)  # (n, 1): a true bound on the rest
    ext = tr.simulate_linear(A, B, u[:, :short], dt, C, extremes=True, beyond=beyond)
    settled = np.isfinite(ext[:, 0, 0])
    assert settled.sum() >= 15
    np.testing.assert_allclose(ext[settled, 0], full[settled].max(axis=1), rtol=1e-12,
                               atol=1e-14)
    np.testing.assert_allclose(ext[settled, 1], full[settled].min(axis=1), rtol=1e-12,
                               atol=1e-14)
    # an input bound too large to settle anything: nan throughout, never a wrong value
    loose = tr.simulate_linear(A, B, u[:, :short], dt, C, extremes=True,
                               beyond=np.full((30, 1), 1e6))
    assert np.isnan(loose).all()


def _lhs_population(seed: int = 3, count: int = 24, box: str = "optimization"):
    from scipy.stats import qmc

    from components.vehicle_metrics.parameters import ALL_INPUTS
    from mdo_handling.population import bounds, model_inputs
    from mdo_handling.variables import DESIGN_VARIABLES
    from mdo_handling.vehicle import load_vehicle

    root = Path(tr.__file__).resolve().parents[2]
    base = load_vehicle(root / "studies/vehicles/rwd_coupe_reference.yaml").model_inputs()
    names = [k for k, v in DESIGN_VARIABLES.items() if k in ALL_INPUTS and v.lower is not None]
    lim = bounds(names, box)
    X = lim[:, 0] + qmc.LatinHypercube(d=len(names), rng=seed).random(count) * (
        lim[:, 1] - lim[:, 0])
    return model_inputs(base, names, X)


def _bump_scenario(p, dt=5e-4, duration=1.5):
    from components.vehicle_metrics import disturbance as dist
    from components.vehicle_metrics.model import _population
    from components.vehicle_metrics.parameters import FULL_MODEL
    from components.vehicle_metrics.tire_axle import axle_characteristics

    p = _population(p)
    axle = axle_characteristics(p, FULL_MODEL)
    L, V = np.real(p["wheelbase"]), np.real(p["speed"])
    t = np.arange(0.0, duration + float(np.max(L / V)) + 0.5 * dt, dt)
    return dist, p, axle, t, dt


def test_small_load_polynomial_equals_b31_on_the_bump_histories():
    """The single bump's force changes through the interpolating polynomial equal B.31
    evaluated on every sample (the reference path) to round-off, over Table 22's box."""
    dist, p, axle, t, dt = _bump_scenario(_lhs_population(count=60))
    loads = dist.wheel_hop_loads(p, dist.single_bump_profile(p, t), dt)
    fast = dist.bump_force_inputs(p, axle, loads)
    with tr.reference_path():
        exact = dist.bump_force_inputs(p, axle, loads)
    peak = np.abs(exact).max(axis=1)
    assert np.all(peak > 10.0)  # newtons: the bump does load the tires
    err = np.abs(fast - exact).max(axis=1)
    assert np.all(err <= 1e-12 * peak)
    share = np.mean(np.abs(loads["rear"]) <= dist.SMALL_LOAD_FRACTION * np.minimum(
        np.real(axle["op"]["rear"]["fz_in"]), np.real(axle["op"]["rear"]["fz_out"]))[:, None])
    assert share > 0.8  # most of the passage is in the polynomial's interval


def test_wheel_hop_by_windows_equals_the_stepped_history():
    """The wheel-hop loads from the strip windows and the closed-form free decay equal
    the whole history stepped sample by sample (the reference path), for underdamped
    wheels and for overdamped ones (two real modes), and so do the tail bounds."""
    dist, p, _axle, t, dt = _bump_scenario(_lhs_population(count=20, seed=5))
    damping = np.real(p["shock_damping_front"]).copy()
    mu, kw = np.real(p["unsprung_mass_front"]) / 2.0, np.real(p["wheel_rate_front"])
    critical = 2.0 * np.sqrt((kw + np.real(p["tire_vertical_stiffness"])) * mu)
    damping[:5] = 1.5 * critical[:5]  # overdamped front wheels
    p = {**p, "shock_damping_front": damping}
    road = dist.single_bump_profile(p, t)
    cut = int(np.searchsorted(t, 0.6)) + 1
    short_road = {k: v[:, :cut] for k, v in road.items()}
    loads, bounds = dist.wheel_hop_loads_and_tail(p, short_road, dt)
    with tr.reference_path():
        stepped = dist.wheel_hop_loads(p, road, dt)
        _, stepped_bounds = dist.wheel_hop_loads_and_tail(p, short_road, dt)
    for name in ("front", "rear"):
        peak = np.abs(stepped[name]).max(axis=1, keepdims=True)
        assert np.all(peak > 100.0)  # newtons
        assert np.all(np.abs(loads[name] - stepped[name][:, :cut]) <= 1e-13 * peak)
        np.testing.assert_allclose(bounds[name], stepped_bounds[name], rtol=1e-12)
    whole = dist.wheel_hop_loads(p, road, dt)  # the free decay over the whole passage
    np.testing.assert_allclose(whole["front"], stepped["front"], rtol=0, atol=1e-13 * float(
        np.abs(stepped["front"]).max()))


def test_tail_bounds_of_the_bump_hold_on_the_whole_passage():
    """Wheel loads and axle forces after a cut stay within the bounds computed at it."""
    dist, p, axle, t, dt = _bump_scenario(_lhs_population(count=40, seed=7))
    road = dist.single_bump_profile(p, t)
    loads = dist.wheel_hop_loads(p, road, dt)
    cut = int(np.searchsorted(t, 0.6)) + 1
    short_road = {k: v[:, :cut] for k, v in road.items()}
    short_loads, bounds = dist.wheel_hop_loads_and_tail(p, short_road, dt)
    models = dist.axle_force_models(p, axle)
    u = dist.bump_force_inputs(p, axle, loads, models)
    force_bound = dist.bump_force_bound(models, bounds)
    for col, name in enumerate(("front", "rear")):
        np.testing.assert_allclose(short_loads[name], loads[name][:, :cut], rtol=1e-12,
                                   atol=1e-9)
        after = np.abs(loads[name][:, cut:]).max(axis=1)
        assert np.all(np.isfinite(bounds[name]))
        assert np.all(after <= bounds[name] * (1 + 1e-9))
        assert np.all(np.abs(u[:, cut:, col]).max(axis=1) <= force_bound[:, col])
        assert np.all(force_bound[:, col] < 0.2 * np.abs(u[:, :cut, col]).max(axis=1))


def test_default_path_equals_the_reference_on_the_front_drive_vehicle():
    """The second shipped vehicle (front drive, other suspensions) through both paths."""
    from components.vehicle_metrics.model import evaluate
    from mdo_handling.vehicle import load_vehicle

    root = Path(tr.__file__).resolve().parents[2]
    p = load_vehicle(root / "studies/vehicles/fwd_compact_reference.yaml").model_inputs()
    fast = evaluate(p)
    with tr.reference_path():
        stepped = evaluate(p)
    assert fast["infeasible"][0] == 0.0
    for key, value in stepped.items():
        np.testing.assert_allclose(fast[key], value, rtol=1e-9, atol=1e-12, err_msg=key)


def test_safeguarded_newton_refinement_reaches_the_roots_and_the_peak():
    """The frequency metrics' Newton refinement: roots of ``atan(w - c)`` (whose Newton
    steps from the bracket's midpoint overshoot it, so the bisection safeguard must act)
    and the resonance peak of a second-order system against its closed form
    ``w_n sqrt(1 - 2 zeta^2)``, each to round-off."""
    from components.vehicle_metrics import frequency as fr

    c = np.array([1.3, 7.9, 19.0, 5.0])
    lo, hi = np.full(4, 1.0), np.full(4, 20.0)
    active = np.array([True, True, True, False])
    steps = []

    def atan_step(w):
        g = np.arctan(w - c)
        steps.append(w)
        return -g * (1.0 + (w - c) ** 2), g < 0.0

    root = fr._newton_in_bracket(atan_step, lo, hi, active)
    np.testing.assert_allclose(root[:3], c[:3], rtol=1e-13)
    assert root[3] == pytest.approx(np.sqrt(20.0))  # inactive: left at the midpoint
    assert len(steps) < 20  # Newton's quadratic convergence once inside, not 60 halvings

    # |H|^2 of H = w_n^2 / ((j w)^2 + 2 zeta w_n j w + w_n^2) as one modal variable
    wn, zeta = np.array([8.0, 12.0]), np.array([0.2, 0.45])
    lam = np.stack([-zeta * wn + 1j * wn * np.sqrt(1 - zeta**2),
                    -zeta * wn - 1j * wn * np.sqrt(1 - zeta**2)], axis=1)
    r = wn[:, None] ** 2 / (lam - lam[:, ::-1])
    modal = (lam, r, np.zeros(2, dtype=complex))
    h0 = fr._modal_derivatives(modal, np.zeros(2), 0)[0]
    np.testing.assert_allclose(h0, 1.0, rtol=1e-14)

    def peak_step(w):
        h, dh, d2h = fr._modal_derivatives(modal, w, 2)
        slope = np.real(np.conj(h) * dh)
        curvature = np.abs(dh) ** 2 + np.real(np.conj(h) * d2h)
        return -slope / curvature, slope > 0.0

    w_peak = fr._newton_in_bracket(peak_step, 0.5 * wn, 1.5 * wn, np.ones(2, dtype=bool))
    np.testing.assert_allclose(w_peak, wn * np.sqrt(1 - 2 * zeta**2), rtol=1e-12)


@pytest.mark.parametrize("box", ["optimization", "doe"])
def test_a_design_s_outputs_do_not_depend_on_the_designs_beside_it(box):
    """Every output of a design evaluated alone equals, bit for bit, its value among 40
    others over Table 22's (or Table 25's) box, and among copies of itself (a padded GA
    chunk): what the MPI split of a population (``mdo_handling.ga.evaluation``) and the
    polish's value from its difference stencil rely on. Each design's own block lengths,
    free-response blocks, polynomial or B.31 per sample, and K16 stop decide its
    round-off (issue 16). The last design's front wheels are overdamped (three times the
    critical damping): its wheel-hop model has two real modes where the others have one
    conjugate pair, so the population's modes are padded for the others."""
    from components.vehicle_metrics.model import evaluate

    p = {k: np.array(v, dtype=float) for k, v in
         _lhs_population(seed=11, count=40, box=box).items()}
    stiffness = p["wheel_rate_front"][39] + p["tire_vertical_stiffness"][39]
    p["shock_damping_front"][39] = 3.0 * 2.0 * np.sqrt(
        stiffness * p["unsprung_mass_front"][39] / 2.0)
    together = evaluate(p)
    for row in (0, 17, 39):
        alone = evaluate({k: v[row:row + 1] for k, v in p.items()})
        copies = evaluate({k: np.repeat(v[row:row + 1], 5) for k, v in p.items()})
        for key, value in together.items():
            if key == "infeasible_count":  # the population's count, not a design's value
                continue
            assert np.shape(value)[0] == 40 and np.shape(copies[key])[0] == 5, key
            np.testing.assert_array_equal(alone[key][0], value[row], err_msg=key)
            np.testing.assert_array_equal(copies[key][2], value[row], err_msg=key)
