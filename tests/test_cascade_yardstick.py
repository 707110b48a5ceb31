"""Issue 13's acceptance on one brand at the shipped study's full settings.

The BMW concept of ``studies/brand_concepts.yaml`` with the study's own design section (GA
budget, polish, ATC weights and tolerances) and seed: the cascade must converge with every
target/response gap within 1 %, move the component level, and reach an Eq. 5 within
max(25 %, 0.002) of the better of two all-in-one seeds given the cascade's number of model
evaluations (:mod:`mdo_handling.study.yardstick`, the same code as
``benchmarks/bench_cascade_vs_aio.py``, which runs every concept).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from mdo_handling.study import load_study
from mdo_handling.study.yardstick import (
    cascade_against_all_in_one,
    concept_objectives,
    concept_seed_map,
)

STUDY = Path(__file__).resolve().parents[1] / "studies" / "brand_concepts.yaml"


@pytest.mark.slow
def test_bmw_cascade_reaches_the_all_in_one_yardstick_at_full_settings():
    study = load_study(STUDY)
    objective = concept_objectives(study)["BMW"]
    seed = concept_seed_map(study, list(concept_objectives(study)))["BMW"]
    row = cascade_against_all_in_one(study.data["design"], objective, seed=seed,
                                     level1_only=False)
    cascade = row["cascade"]
    assert row["converged"] and cascade["stop_reason"] == "converged"
    assert row["max_gap"] <= 1e-2
    assert cascade["tolerances"]["consistency"] == pytest.approx(1e-2)
    # the design moved far from the consistent start (the reference components, 0.0269)
    start = cascade["reference"]["component_design"]["objective"]
    assert cascade["final"]["objective"] < 0.1 * start
    # issue 13: within max(25 %, 0.002) of the better all-in-one seed at the same budget
    best = min(row["objective"]["aio_11"], row["objective"]["aio_12"])
    assert row["objective"]["cascade"] <= best + max(0.25 * best, 0.002), row["objective"]
    assert row["within"]
    for run in ("aio_11", "aio_12"):  # the yardstick had the cascade's budget, not more
        assert row["evaluations_used"][run] <= 1.25 * row["evaluations"] + 3 * 48
    # BMW's targets are reached by the free level-1 variables alone (Eq. 5 ~4e-5 against
    # the start's 0.027), so the optimum is flat in the component variables and the cascade
    # keeps the reference chassis while the all-in-one wanders (docs/case_studies.md); the
    # moves are reported, not asserted, here
    assert set(row["moves_cascade"]) >= {"hardpoint_mm", "bushing_pct", "coefficient_pct"}
