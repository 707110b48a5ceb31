"""The all-in-one vehicle design (``design.method: all_in_one``) and the cascade's yardstick.

Independent checks: the all-in-one design's final metrics equal a direct evaluation of its
hardpoints and bushings without any of the hierarchy's groups (``direct_final_metrics``);
its coefficients lie in the study's bounds; its objective is no worse than the consistent
start (the reference components, which the GA's initial population holds); the budget split
counts population rows as the ATC does.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from mdo_handling.vehicle.all_in_one import budget_settings, component_moves, run_design
from mdo_handling.vehicle.design import run_vehicle_design
from tests.test_vehicle_design import BMW, VEHICLE, direct_final_metrics

SMALL = {
    "vehicle": str(VEHICLE),
    "ga": {"pop_size": 8, "max_generations": 2, "stall_generations": 2, "target_maxiter": 3},
    "level2": {"pop_size": 8, "max_generations": 1, "maxiter": 4},
    "atc": {"max_iter": 1, "initial_weight": 3.0},
    "all_in_one": {"pop_size": 8, "max_generations": 4, "polish_maxiter": 2},
}


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*with units of 'unitless'")
        yield


def test_budget_split_counts_population_rows():
    assert budget_settings(4800, 48, None) == (100, 1)
    gens, iters = budget_settings(4800, 48, "SLSQP")
    assert gens == 80 and gens * 48 <= 0.8 * 4800
    assert iters == (4800 - 80 * 48) // (3 * 48)
    # a gradient of 101 rows fills three runs of 48: an iteration costs five runs
    assert budget_settings(4800, 48, "SLSQP", n_var=100) == (80, (4800 - 80 * 48) // (5 * 48))


@pytest.mark.slow
def test_all_in_one_design_is_one_physical_car():
    res = run_vehicle_design({**SMALL, "method": "all_in_one"}, BMW, seed=4,
                             progress=lambda _m: None)
    assert res["method"] == "all_in_one" and res["converged"]
    assert res["model_evaluations"] % 8 == 0 and res["model_evaluations"] >= 4 * 8
    # no worse than the consistent start held in the initial population
    start = res["reference"]["component_design"]["objective"]
    assert res["final"]["objective"] <= start + 1e-12
    assert res["final"]["objective"] < start  # and it moved
    # the final metrics are those of its hardpoints and bushings, evaluated directly
    for k, v in direct_final_metrics(res).items():
        assert res["final"]["metrics"][k] == pytest.approx(v, rel=1e-8, abs=1e-10), k
    # the coefficients stay within the study's (the cascade's target) bounds
    for k, value in res["level2"]["front"]["responses"].items():
        lo, hi = res["bounds"][k]
        assert lo - 1e-9 * abs(lo) <= value <= hi + 1e-9 * abs(hi), k
    moves = component_moves(res)
    assert moves["hardpoint_mm"] > 0.0 and moves["hardpoint"].startswith("front ")


@pytest.mark.slow
def test_run_design_adds_the_all_in_one_yardstick_at_the_cascades_budget():
    section = {**SMALL, "all_in_one": {**SMALL["all_in_one"], "compare": True}}
    res = run_design(section, BMW, seed=2, progress=lambda _m: None)
    aio = res["all_in_one"]
    assert res["method"] == "atc"
    # the cascade's budget: four fifths to the GA (whole generations of 8 rows), the rest to
    # the polish; either may stop early (the GA on its stall rule), never far beyond it
    budget = res["model_evaluations"]
    assert aio["model_evaluations"] <= 1.25 * budget + 3 * 8
    if aio["model_evaluations"] < 0.8 * budget - 8:
        assert aio["ga"]["stop_reason"] == "stall"
    assert aio["final"]["objective"] <= res["reference"]["component_design"]["objective"]
    assert set(aio["moves"]) == set(res["moves"]) >= {"hardpoint_mm", "bushing_pct"}
    assert np.isfinite(aio["final"]["objective"])


@pytest.mark.slow
def test_a_stalled_all_in_one_search_restarts_until_its_budget_is_spent():
    """With an evaluation budget, a GA that stalls restarts (new seed, the best design so far
    in a new population) until the budget is spent; the best design is never lost, and the
    same seed gives the same run."""
    aio = {"pop_size": 8, "stall_generations": 2, "function_tolerance": 10.0,
           "polish": "none", "evaluations": 8 * 12}
    section = {**SMALL, "method": "all_in_one", "all_in_one": aio}
    res = run_vehicle_design(section, BMW, seed=4, progress=lambda _m: None)
    runs = res["ga"]["runs"]
    # a tolerance of 10 stalls every search after its stall generations (3 generations,
    # the initial one included, measured), so the 12-generation budget makes 4 runs
    assert len(runs) >= 3 and all(r["stop_reason"] == "stall" for r in runs)
    assert len({r["seed"] for r in runs}) == len(runs) and runs[0]["seed"] == 4
    assert res["model_evaluations"] == sum(r["model_evaluations"] for r in runs)
    assert 12 * 8 - 3 * 8 < res["model_evaluations"] <= 12 * 8
    bests = [r["best"] for r in runs]
    assert np.all(np.diff(bests) <= 1e-12)  # each restart holds the best design so far
    assert res["final"]["objective"] == pytest.approx(min(bests), rel=1e-9)
    off = run_vehicle_design({**section, "all_in_one": {**aio, "restarts": False}}, BMW,
                             seed=4, progress=lambda _m: None)
    assert len(off["ga"]["runs"]) == 1 and off["ga"]["runs"][0] == runs[0]
    again = run_vehicle_design(section, BMW, seed=4, progress=lambda _m: None)
    assert again["ga"]["runs"] == runs
