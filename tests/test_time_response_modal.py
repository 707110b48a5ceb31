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
    """Every output of the vehicle model, blocks vs step-by-step (issue 16): the shipped
    vehicle and a Latin hypercube of every design variable over Table 22's bounds
    (``optimization``) or Table 25's DOE range (``doe``)."""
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
