"""Brand-scoring component: Eq. 2 attributes, Eq. 5 goal programming, benchmark matching."""

import numpy as np
import openmdao.api as om
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from openmdao.utils.assert_utils import assert_check_partials

from components.brand_scoring import ATTRIBUTES, BrandScoringComp
from components.units import declared_units
from mdo_handling.api import metric_definitions

METRICS = metric_definitions()
REF = np.array([m.reference_value for m in METRICS])


def _problem(n):
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("score", BrandScoringComp(metrics=METRICS, vec_size=n),
                             promotes=["*"])
    prob.setup(force_alloc_complex=True)
    return prob


def _set(prob, values, targets=None, weights=None, bench=None):
    for k, m in enumerate(METRICS):
        prob.set_val(m.id, values[:, k], units=declared_units(m.units))
        if bench is not None:
            prob.set_val(f"{m.id}_benchmark", bench[k], units=declared_units(m.units))
    if targets is not None:
        prob.set_val("attribute_targets", targets)
    if weights is not None:
        prob.set_val("attribute_weights", weights)


def test_twenty_metrics_carry_table_5_associations():
    assert len(METRICS) == 20
    counts = {a: sum(1 for m in METRICS if a in m.attributes) for a in ATTRIBUTES}
    assert counts == {"sporty": 13, "fun_to_drive": 8, "comfort": 8, "safety": 6}
    maximized = {a: sum(1 for m in METRICS if m.attributes.get(a) == 1) for a in ATTRIBUTES}
    assert maximized == {"sporty": 5, "fun_to_drive": 2, "comfort": 2, "safety": 2}


def test_reference_vehicle_scores_its_own_attributes():
    prob = _problem(1)
    _set(prob, REF[None, :])
    prob.run_model()
    got = [prob.get_val(a)[0] for a in ATTRIBUTES]
    np.testing.assert_allclose(got, [-3 / 13, -0.5, -0.5, -1 / 3], rtol=1e-12)


def test_goal_and_benchmark_objectives_against_hand_sums():
    rng = np.random.default_rng(3)
    values = REF * rng.uniform(0.7, 1.3, size=(4, len(METRICS)))
    targets = np.array([-0.207, -0.456, -0.497, -0.303])
    weights = np.array([0.253, 0.272, 0.215, 0.260])
    bench = REF * rng.uniform(0.8, 1.2, size=len(METRICS))
    prob = _problem(4)
    _set(prob, values, targets, weights, bench)
    prob.run_model()
    # independent evaluation of Eq. 2 and Eq. 5 with explicit loops over Table 5
    for i in range(4):
        attrs = []
        for a in ATTRIBUTES:
            terms = []
            for k, m in enumerate(METRICS):
                if a in m.attributes:
                    K = values[i, k] / REF[k]
                    if m.normalization == "abs_ratio":
                        K = abs(K)
                    terms.append(m.attributes[a] * K)
            attrs.append(sum(terms) / len(terms))
        assert [prob.get_val(a)[i] for a in ATTRIBUTES] == pytest.approx(attrs, rel=1e-12)
        goal = sum(w * abs(f - y) for w, f, y in zip(weights, attrs, targets, strict=True))
        assert prob.get_val("goal_deviation")[i] == pytest.approx(goal, rel=1e-12)
        bdev = sum(abs(values[i, k] - bench[k]) / abs(bench[k]) for k in range(len(METRICS)))
        assert prob.get_val("benchmark_deviation")[i] == pytest.approx(bdev, rel=1e-12)


def test_check_partials_complex_step():
    rng = np.random.default_rng(7)
    values = REF * rng.uniform(0.7, 1.3, size=(3, len(METRICS)))
    prob = _problem(3)
    _set(prob, values, np.array([-0.2, -0.4, -0.5, -0.3]), np.array([0.3, 0.2, 0.2, 0.3]),
         REF * 1.1)
    prob.run_model()
    data = prob.check_partials(method="cs", compact_print=True, out_stream=None)
    assert_check_partials(data, atol=1e-9, rtol=1e-9)


def test_population_equals_one_by_one():
    rng = np.random.default_rng(11)
    values = REF * rng.uniform(0.6, 1.4, size=(5, len(METRICS)))
    pop = _problem(5)
    _set(pop, values)
    pop.run_model()
    single = _problem(1)
    for i in range(5):
        _set(single, values[i : i + 1])
        single.run_model()
        for a in (*ATTRIBUTES, "goal_deviation", "benchmark_deviation"):
            assert single.get_val(a)[0] == pytest.approx(pop.get_val(a)[i], rel=1e-14)


MAXIMIZED = [(k, m) for k, m in enumerate(METRICS) if 1 in m.attributes.values()]


@settings(max_examples=40, deadline=None)
@given(
    which=st.integers(0, len(MAXIMIZED) - 1),
    scale=st.floats(0.5, 1.5),
    growth=st.floats(0.01, 0.5),
)
def test_attributes_move_the_right_way_when_a_maximized_metric_grows(which, scale, growth):
    k, metric = MAXIMIZED[which]
    prob = _problem(2)
    values = np.tile(REF, (2, 1))
    values[:, k] *= scale
    values[1, k] *= 1.0 + growth  # |value| grows, same sign as the reference
    _set(prob, values)
    prob.run_model()
    for attr, sign in metric.attributes.items():
        before, after = prob.get_val(attr)
        assert np.sign(after - before) == sign
    for attr in set(ATTRIBUTES) - set(metric.attributes):
        before, after = prob.get_val(attr)
        assert after == pytest.approx(before, abs=1e-15)


def test_reference_of_the_opposite_sign_keeps_table_5_directions():
    """A model whose reference lag is a lead (negative) must not reverse Table 5's direction."""
    lag = next(k for k, m in enumerate(METRICS) if m.id == "on_center_torque_lag")
    ref = REF.copy()
    ref[lag] = -30.0  # ms: the model's reference leads instead of lagging (Table 8: +63 ms)
    values = np.tile(ref, (3, 1))
    values[1, lag] = -10.0  # less lead = more delay
    values[2, lag] = +20.0  # a real delay
    prob = _problem(3)
    _set(prob, values)
    for m in METRICS:
        prob.set_val(f"{m.id}_ref", ref[METRICS.index(m)], units=declared_units(m.units))
    prob.run_model()
    K = prob.get_val("on_center_torque_lag_normalized")
    np.testing.assert_allclose(K, [1.0, 1.0 + 20.0 / 30.0, 1.0 + 50.0 / 30.0], rtol=1e-12)
    comfort = prob.get_val("comfort")  # Table 5: comfort wants a higher on-centre delay
    assert comfort[0] < comfort[1] < comfort[2]
    sporty = prob.get_val("sporty")  # ... and sporty a lower one
    assert sporty[0] > sporty[1] > sporty[2]
    data = prob.check_partials(method="cs", compact_print=True, out_stream=None)
    assert_check_partials(data, atol=1e-9, rtol=1e-9)


def test_reference_of_the_expected_sign_is_the_plain_ratio():
    rng = np.random.default_rng(5)
    values = REF * rng.uniform(-0.5, 2.0, size=(6, len(METRICS)))
    prob = _problem(6)
    _set(prob, values)
    prob.run_model()
    for k, m in enumerate(METRICS):
        ratio = values[:, k] / REF[k]
        expected = np.abs(ratio) if m.normalization == "abs_ratio" else ratio
        np.testing.assert_allclose(prob.get_val(f"{m.id}_normalized"), expected, rtol=1e-12,
                                   atol=1e-15)


def test_a_design_s_scores_do_not_depend_on_its_batch():
    """Bit for bit, the attributes and Eq. 5 of a design evaluated with 6 others and with 3
    (the rows one of two MPI ranks computes): a BLAS product's rounding depends on the
    number of rows it is given, a product summed row by row does not."""
    rng = np.random.default_rng(4)
    values = REF * (1.0 + 0.3 * rng.standard_normal((7, len(REF))))
    targets, weights = np.array([-0.2, -0.45, -0.5, -0.3]), np.array([0.25, 0.27, 0.21, 0.26])
    names = (*ATTRIBUTES, "goal_deviation", "benchmark_deviation")
    out = {}
    for n, rows in ((7, np.arange(7)), (4, np.array([4, 5, 6, 6]))):
        prob = _problem(n)
        _set(prob, values[rows], targets, weights, REF)
        prob.run_model()
        out[n] = {k: prob.get_val(k).copy() for k in names}
    for k in names:
        np.testing.assert_array_equal(out[7][k][4:7], out[4][k][:3], err_msg=k)
        assert np.all(np.isfinite(out[7][k])) and np.ptp(out[7][k]) > 0.0
