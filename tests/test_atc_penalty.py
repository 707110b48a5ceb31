"""AL penalty (Eq. 4), multiplier and weight updates, and the penalty component's partials."""

import numpy as np
import openmdao.api as om
import pytest
from openmdao.utils.assert_utils import assert_check_partials

from mdo_handling.atc import ALPenaltyComp, al_penalty, update_multipliers, update_weights


def test_penalty_matches_hand_sum():
    c = np.array([[0.5, -2.0], [1.0, 3.0]])
    v = np.array([0.1, -0.3])
    w = np.array([2.0, 0.5])
    # pi = sum_i v_i c_i + (w_i c_i)^2, written out entry by entry
    expected = [0.1 * 0.5 + (-0.3) * (-2.0) + (2.0 * 0.5) ** 2 + (0.5 * -2.0) ** 2,
                0.1 * 1.0 + (-0.3) * 3.0 + (2.0 * 1.0) ** 2 + (0.5 * 3.0) ** 2]
    assert al_penalty(c, v, w) == pytest.approx(expected, rel=1e-14)


def test_multiplier_update_is_two_w_squared_c():
    v = np.array([1.0, -1.0])
    w = np.array([3.0, 0.5])
    c = np.array([0.2, 0.4])
    assert update_multipliers(v, w, c) == pytest.approx([1.0 + 2 * 9 * 0.2, -1.0 + 2 * 0.25 * 0.4])


def test_weight_update_grows_only_where_consistency_stalled_and_is_capped():
    w = np.array([1.0, 1.0, 8.0])
    c_prev = np.array([1.0, 1.0, 1.0])
    c = np.array([0.1, 0.9, 0.9])  # shrank enough / stalled / stalled but near the cap
    out = update_weights(w, c, c_prev, beta=2.0, gamma=0.5, w_max=10.0)
    assert out == pytest.approx([1.0, 2.0, 10.0])


def test_weights_of_consistent_entries_hold_with_hold_below():
    w = np.array([1.0, 1.0, 1.0])
    c_prev = np.array([1e-4, 1e-4, 0.05])
    c = np.array([3e-4, -8e-3, 0.04])  # scatter below 1e-2 / below / stalled above
    assert update_weights(w, c, c_prev, 1.5, 0.5, 10.0) == pytest.approx([1.5, 1.5, 1.5])
    out = update_weights(w, c, c_prev, 1.5, 0.5, 10.0, hold_below=1e-2)
    assert out == pytest.approx([1.0, 1.0, 1.5])


def test_penalty_component_values_and_partials():
    N = 3
    links = [("kin__hp", (2,), "mm"), ("comp__k", (1,), None)]
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("atc", ALPenaltyComp(vec_size=N, links=links,
                                                  objectives=["top"]), promotes=["*"])
    prob.setup(force_alloc_complex=True)
    rng = np.random.default_rng(3)
    vals = {}
    for name in ("t__kin__hp", "r__kin__hp"):
        vals[name] = rng.normal(size=(N, 2))
    for name in ("t__comp__k", "r__comp__k"):
        vals[name] = rng.normal(size=(N, 1))
    vals.update(v__kin__hp=np.array([0.3, -0.2]), w__kin__hp=np.array([1.5, 0.7]),
                v__comp__k=np.array([0.1]), w__comp__k=np.array([2.0]),
                f__top=np.array([1.0, 2.0, 3.0]))
    for k, x in vals.items():
        prob.set_val(k, x)
    prob.run_model()
    c1 = vals["t__kin__hp"] - vals["r__kin__hp"]
    c2 = vals["t__comp__k"] - vals["r__comp__k"]
    pen = (c1 @ [0.3, -0.2] + (c1 ** 2) @ [1.5 ** 2, 0.7 ** 2]
           + 0.1 * c2[:, 0] + 4.0 * c2[:, 0] ** 2)
    assert prob.get_val("c__kin__hp") == pytest.approx(c1)
    assert prob.get_val("penalty") == pytest.approx(pen)
    assert prob.get_val("objective") == pytest.approx(pen + np.array([1.0, 2.0, 3.0]))
    assert_check_partials(prob.check_partials(method="cs", out_stream=None), atol=1e-10,
                          rtol=1e-10)
