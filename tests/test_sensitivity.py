"""DOE, Spearman and Sobol' helpers against closed forms; batched population metrics."""

from pathlib import Path

import numpy as np
import pytest

from mdo_handling.population import bounds, evaluate_metrics, model_inputs
from mdo_handling.sensitivity import (
    sobol_design,
    sobol_sensitivity,
    spearman_matrix,
    strong_pairs,
)

ROOT = Path(__file__).resolve().parents[1]


def test_sobol_design_is_seeded_inside_the_box_and_needs_a_power_of_two():
    box = np.array([[1.0, 2.0], [-5.0, 5.0], [0.0, 1e-4]])
    a = sobol_design(box, 64, seed=3)
    assert a.shape == (64, 3)
    assert np.all(a >= box[:, 0]) and np.all(a <= box[:, 1])
    np.testing.assert_array_equal(a, sobol_design(box, 64, seed=3))
    assert not np.array_equal(a, sobol_design(box, 64, seed=4))
    # balance of a scrambled Sobol' net: each half of every axis holds exactly half the points
    unit = (a - box[:, 0]) / (box[:, 1] - box[:, 0])
    assert np.all((unit < 0.5).sum(axis=0) == 32)
    with pytest.raises(ValueError, match="samples = 100: a Sobol' design needs a power of two"):
        sobol_design(box, 100, seed=0)


def test_spearman_matrix_closed_forms_and_constant_columns():
    x = np.linspace(0.1, 3.0, 50)
    rng = np.random.default_rng(0)
    noise = rng.permutation(50).astype(float)
    values = np.column_stack([x, np.exp(x), -x**3, np.full(50, 2.0), noise])
    values[7, 1] = np.nan  # an infeasible design is dropped from every pair
    r, varies = spearman_matrix(values)
    assert varies.tolist() == [True, True, True, False, True]
    assert r[0, 1] == pytest.approx(1.0) and r[0, 2] == pytest.approx(-1.0)
    assert np.all(np.isnan(r[3])) and np.all(np.isnan(r[:, 3]))
    # Spearman's closed form for distinct ranks: 1 - 6 sum d^2 / (n (n^2 - 1))
    keep = np.arange(50) != 7
    rx = np.argsort(np.argsort(x[keep])) + 1.0
    rn = np.argsort(np.argsort(noise[keep])) + 1.0
    n = keep.sum()
    expected = 1.0 - 6.0 * np.sum((rx - rn) ** 2) / (n * (n**2 - 1))
    assert r[0, 4] == pytest.approx(expected, abs=1e-12)
    pairs = strong_pairs(r, ["a", "b", "c", "d", "e"], 0.6)
    assert [(p["a"], p["b"]) for p in pairs[:3]] == [("a", "b"), ("a", "c"), ("b", "c")]
    assert all(abs(p["r"]) > 0.6 for p in pairs)


def test_sobol_indices_of_the_ishigami_function():
    # Ishigami & Homma (1990), a = 7, b = 0.1 on [-pi, pi]^3: analytic indices
    a, b = 7.0, 0.1

    def f(x):
        return (np.sin(x[0]) + a * np.sin(x[1]) ** 2 + b * x[2] ** 4 * np.sin(x[0]))[None, :]

    var = a**2 / 8 + b * np.pi**4 / 5 + b**2 * np.pi**8 / 18 + 0.5
    v1 = 0.5 * (1 + b * np.pi**4 / 5) ** 2
    v2 = a**2 / 8
    v13 = b**2 * np.pi**8 * (1 / 18 - 1 / 50)
    box = np.array([[-np.pi, np.pi]] * 3)
    idx = sobol_sensitivity(f, box, 2**12, seed=1)
    np.testing.assert_allclose(idx["first_order"][0], [v1 / var, v2 / var, 0.0], atol=0.03)
    np.testing.assert_allclose(idx["total_order"][0],
                               [(v1 + v13) / var, v2 / var, v13 / var], atol=0.03)


def test_sobol_confidence_intervals_are_reproducible():
    """The bootstrap intervals depend on the seed alone (not NumPy's global state)."""
    def f(x):
        return (np.sin(x[0]) + 7.0 * np.sin(x[1]) ** 2)[None, :]

    box = np.array([[-np.pi, np.pi]] * 2)
    first = sobol_sensitivity(f, box, 64, seed=2)
    np.random.seed(12345)  # noqa: NPY002 (whatever the global state, the same intervals)
    again = sobol_sensitivity(f, box, 64, seed=2)
    for key in ("first_order_low", "first_order_high", "total_order_low",
                "total_order_high"):
        np.testing.assert_array_equal(first[key], again[key])
    assert not np.array_equal(first["total_order_low"],
                              sobol_sensitivity(f, box, 64, seed=3)["total_order_low"])


def test_population_metrics_equal_one_by_one_and_do_not_depend_on_the_batch():
    from components.vehicle_metrics.model import evaluate
    from mdo_handling.api import metric_definitions
    from mdo_handling.vehicle import load_vehicle

    base = load_vehicle(ROOT / "studies/vehicles/rwd_coupe_reference.yaml").model_inputs()
    metrics = metric_definitions()
    names = ["steering_ratio", "mechanical_trail", "tire_a3"]
    designs = sobol_design(bounds(names, "doe"), 8, seed=2)
    whole = evaluate_metrics(base, names, designs, metrics, batch_size=512)
    small = evaluate_metrics(base, names, designs, metrics, batch_size=3)
    np.testing.assert_allclose(whole.values, small.values, rtol=1e-9)
    parallel = evaluate_metrics(base, names, designs, metrics, batch_size=3, workers=2)
    np.testing.assert_array_equal(parallel.values, small.values)
    for i in (0, 5):
        one = evaluate(model_inputs(base, names, designs[i:i + 1]))
        np.testing.assert_allclose(whole.values[i], [one[m.id][0] for m in metrics],
                                   rtol=1e-9)
    # catalogue units reach the model in SI: mechanical trail in mm -> m
    p = model_inputs(base, names, designs[:1])
    assert p["mechanical_trail"][0] == pytest.approx(designs[0, 1] / 1000.0)
    assert not whole.infeasible.any()
    # the steering ratio alone sets the parking torque's spread: A.1 is ~ 1 / ratio
    torque = whole.column("parking_torque") * designs[:, 0]
    np.testing.assert_allclose(torque, torque[0], rtol=1e-9)


def test_infeasible_designs_are_flagged_not_passed_on():
    from mdo_handling.api import metric_definitions
    from mdo_handling.vehicle import load_vehicle

    base = load_vehicle(ROOT / "studies/vehicles/rwd_coupe_reference.yaml").model_inputs()
    # a total roll stiffness below W_s H diverges in roll (docs/vehicle_metrics.md)
    pm = evaluate_metrics(base, ["roll_stiffness_total"], np.array([[1641.0], [50.0]]),
                          metric_definitions())
    assert pm.infeasible.tolist() == [False, True]
    assert np.all(np.isnan(pm.values[1])) and np.all(np.isfinite(pm.values[0]))
    assert pm.reasons["roll_divergence"].tolist() == [False, True]
    with pytest.raises(ValueError, match="which='table'"):
        bounds(["tire_a3"], "table")
