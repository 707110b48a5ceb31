"""The cascade against its all-in-one yardstick on a shipped vehicle study (issue 13).

For one concept of a vehicle study (brand concepts, maximum performance or the benchmark
match), :func:`cascade_against_all_in_one` runs

* the study's cascade (``design.method: atc``, the study's settings, the concept's seed);
* the all-in-one GA + polish over the same variables (free level-1 variables, knuckle points,
  bushings; coefficients in the study's bounds) with the cascade's number of model
  evaluations, for two seeds (a GA that stalls restarts until that budget is spent, so
  both methods spend the same; ``all_in_one.restarts``);
* optionally level 1 alone with the coefficients frozen at the reference (no axle
  redesigned), at the same budget;

and returns Eq. 5 (or the benchmark deviation) of each, the cascade's ratio to the better
all-in-one seed, issue 13's acceptance test (the cascade within max(25 %, 0.002) of the
best all-in-one) and the component moves of the cascade and of the best all-in-one design.
``benchmarks/bench_cascade_vs_aio.py`` prints the table for every concept;
``tests/test_cascade_yardstick.py`` asserts it for one brand at full settings.
"""

from __future__ import annotations

import copy
import time
from collections.abc import Mapping, Sequence
from typing import Any

__all__ = ["ACCEPTANCE_ABS", "ACCEPTANCE_REL", "cascade_against_all_in_one",
           "concept_objectives", "concept_seed_map", "within_yardstick"]

ACCEPTANCE_REL = 0.25
"""Issue 13: the cascade's objective may exceed the best all-in-one by 25 % ..."""
ACCEPTANCE_ABS = 0.002
"""... or by 0.002 absolute, whichever is larger."""


def within_yardstick(cascade: float, best_all_in_one: float) -> bool:
    """Whether ``cascade <= best + max(ACCEPTANCE_REL * best, ACCEPTANCE_ABS)``."""
    return cascade <= best_all_in_one + max(ACCEPTANCE_REL * best_all_in_one, ACCEPTANCE_ABS)


def concept_objectives(study: Any) -> dict[str, dict[str, Any]]:
    """Concept name -> objective, as the study kind builds them."""
    if study.kind == "benchmark_match":
        from mdo_handling.study.benchmark_match import objective_of

        return {"vehicle B": objective_of(study)}
    from mdo_handling.study.concept_runs import reference_vehicle_attributes

    ref = reference_vehicle_attributes(study.data["design"]["vehicle"])["attributes"]
    if study.kind == "brand_concepts":
        from mdo_handling.study.brand_concepts import brand_objectives

        sec = study.data["brand_concepts"]
        return brand_objectives(sec["market"], sec["brands"], ref)
    from mdo_handling.study.max_performance import objectives_of

    return objectives_of(study, ref)


def concept_seed_map(study: Any, names: Sequence[str]) -> dict[str, int]:
    """The seed each concept's cascade runs with in the study itself."""
    from mdo_handling.study.concept_runs import concept_seeds

    if study.kind == "benchmark_match":
        return {n: study.seed for n in names}
    return concept_seeds(study.seed, list(names))


def cascade_against_all_in_one(design: Mapping[str, Any], objective: Mapping[str, Any], *,
                               seed: int, aio_seeds: tuple[int, ...] = (11, 12),
                               level1_only: bool = True) -> dict[str, Any]:
    """Run the cascade, two all-in-one seeds and (optionally) level 1 alone for a concept.

    Parameters
    ----------
    design : mapping
        The study's expanded ``design`` section (``study.data["design"]``).
    objective : mapping
        The concept's objective (targets and weights of Eq. 5).
    seed : int
        The cascade's seed (the concept's seed in the study).
    aio_seeds : (int, int) or ()
        Seeds of the two all-in-one runs (``()``: the cascade alone, without the comparison
        keys).
    level1_only : bool
        Also run level 1 with the coefficients frozen at the reference.

    Returns
    -------
    dict
        ``objective`` and ``evaluations_used`` per run (``cascade``, ``aio_<seed>``,
        ``level1_only``), ``evaluations`` (the cascade's budget), ``ratio_to_aio``,
        ``within`` (:func:`within_yardstick`), ``converged``, ``max_gap``, ``iterations``,
        ``moves_cascade``/``moves_aio``, ``attributes`` and ``wall_time_s``.
    """
    from mdo_handling.vehicle.all_in_one import component_moves, run_all_in_one
    from mdo_handling.vehicle.design import run_vehicle_design

    def quiet(_message: str) -> None:
        return None

    t = time.perf_counter()
    cascade = run_vehicle_design(design, dict(objective), seed=seed, progress=quiet)
    budget = int(cascade["model_evaluations"])
    rows = {"cascade": cascade}
    for s in aio_seeds:
        rows[f"aio_{s}"] = run_all_in_one(design, dict(objective), seed=s, progress=quiet,
                                          evaluations=budget)
    if level1_only:
        frozen = copy.deepcopy(dict(design))
        frozen["redesigned_axles"] = []
        rows["level1_only"] = run_all_in_one(frozen, dict(objective), seed=aio_seeds[0],
                                             progress=quiet, evaluations=budget)
    f_c = cascade["final"]["objective"]
    if not aio_seeds:  # the cascade alone
        return {"evaluations": budget, "objective": {"cascade": f_c},
                "evaluations_used": {"cascade": budget}, "converged": bool(cascade["converged"]),
                "max_gap": float(cascade["consistency"]["max_rel"]),
                "iterations": int(cascade["iterations"]), "moves_cascade":
                component_moves(cascade), "cascade": cascade,
                "wall_time_s": time.perf_counter() - t}
    best_aio = min((rows[f"aio_{s}"] for s in aio_seeds), key=lambda r: r["final"]["objective"])
    f_a = best_aio["final"]["objective"]
    return {
        "evaluations": budget,
        "objective": {k: r["final"]["objective"] for k, r in rows.items()},
        "evaluations_used": {k: r["model_evaluations"] for k, r in rows.items()},
        "ratio_to_aio": f_c / f_a if f_a > 0 else float("inf"),
        "within": bool(within_yardstick(f_c, f_a)),
        "converged": bool(cascade["converged"]),
        "max_gap": float(cascade["consistency"]["max_rel"]),
        "iterations": int(cascade["iterations"]),
        "moves_cascade": component_moves(cascade), "moves_aio": component_moves(best_aio),
        "attributes": {"cascade": cascade["final"]["attributes"],
                       "aio": best_aio["final"]["attributes"]},
        "cascade": cascade, "best_aio": best_aio,
        "wall_time_s": time.perf_counter() - t,
    }
