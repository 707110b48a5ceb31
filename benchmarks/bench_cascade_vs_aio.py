"""The cascade against the all-in-one optimization of the same model, concept by concept.

For every concept of a shipped vehicle study (brand concepts, maximum performance or the
benchmark match) this runs

* the study's cascade (``design.method: atc``, the study's settings, the concept's seed);
* the all-in-one GA + polish over the same variables (free level-1 variables, knuckle points,
  bushings; coefficients in the study's bounds) with the cascade's number of model
  evaluations, for two seeds;
* level 1 alone with the coefficients frozen at the reference (no axle redesigned), at the
  same budget;

and prints one row per concept: Eq. 5 (or the benchmark deviation) of each, the cascade's
ratio to the better all-in-one seed, the acceptance test of issue 13 (cascade within
max(25 %, 0.002) of the best all-in-one), and the largest hardpoint move, bushing change and
coefficient change of the cascade and of the best all-in-one design.

Usage::

    python benchmarks/bench_cascade_vs_aio.py                       # brand concepts, all
    python benchmarks/bench_cascade_vs_aio.py --concepts BMW Lexus
    python benchmarks/bench_cascade_vs_aio.py --study max_performance
    python benchmarks/bench_cascade_vs_aio.py --study benchmark_match --json out.json
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import time
from pathlib import Path
from typing import Any

os.environ.setdefault("OPENMDAO_REPORTS", "0")
ROOT = Path(__file__).resolve().parents[1]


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


def run_concept(study: Any, name: str, objective: dict[str, Any], seed: int,
                aio_seeds: tuple[int, int]) -> dict[str, Any]:
    """Cascade, two all-in-one seeds and level 1 alone for one concept."""
    from mdo_handling.vehicle_all_in_one import component_moves, run_all_in_one
    from mdo_handling.vehicle_design import run_vehicle_design

    quiet = lambda _m: None  # noqa: E731
    design = study.data["design"]
    t = time.perf_counter()
    cascade = run_vehicle_design(design, dict(objective), seed=seed, progress=quiet)
    budget = int(cascade["model_evaluations"])
    rows = {"cascade": cascade}
    for s in aio_seeds:
        rows[f"aio_{s}"] = run_all_in_one(design, dict(objective), seed=s, progress=quiet,
                                          evaluations=budget)
    frozen = copy.deepcopy(design)
    frozen["redesigned_axles"] = []
    rows["level1_only"] = run_all_in_one(frozen, dict(objective), seed=aio_seeds[0],
                                         progress=quiet, evaluations=budget)
    best_aio = min((rows[f"aio_{s}"] for s in aio_seeds), key=lambda r: r["final"]["objective"])
    f_c, f_a = cascade["final"]["objective"], best_aio["final"]["objective"]
    return {
        "concept": name, "evaluations": budget,
        "objective": {k: r["final"]["objective"] for k, r in rows.items()},
        "evaluations_used": {k: r["model_evaluations"] for k, r in rows.items()},
        "ratio_to_aio": f_c / f_a if f_a > 0 else float("inf"),
        "within": bool(f_c <= f_a + max(0.25 * f_a, 0.002)),
        "converged": bool(cascade["converged"]),
        "max_gap": float(cascade["consistency"]["max_rel"]),
        "iterations": int(cascade["iterations"]),
        "moves_cascade": component_moves(cascade), "moves_aio": component_moves(best_aio),
        "attributes": {"cascade": cascade["final"]["attributes"],
                       "aio": best_aio["final"]["attributes"]},
        "wall_time_s": time.perf_counter() - t,
    }


def main() -> None:
    """Run the comparison and print the table."""
    from mdo_handling.study import load_study
    from mdo_handling.study.concept_runs import concept_seeds

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", default="brand_concepts",
                    choices=["brand_concepts", "max_performance", "benchmark_match"])
    ap.add_argument("--concepts", nargs="*", default=None)
    ap.add_argument("--aio-seeds", nargs=2, type=int, default=(11, 12))
    ap.add_argument("--json", default=None, help="also write the rows to this file")
    args = ap.parse_args()
    study = load_study(ROOT / "studies" / f"{args.study}.yaml")
    objectives = concept_objectives(study)
    seeds = concept_seeds(study.seed, list(objectives))
    if study.kind == "benchmark_match":
        seeds = {n: study.seed for n in objectives}
    names = args.concepts or list(objectives)
    rows = []
    print("concept       evals  cascade   aio_a    aio_b    L1-only  ratio  within conv "
          "gap%   it  hp_mm(c/a)   bush%(c/a)   coef%(c/a)")
    for name in names:
        r = run_concept(study, name, objectives[name], seeds[name], tuple(args.aio_seeds))
        rows.append(r)
        o, mc, ma = r["objective"], r["moves_cascade"], r["moves_aio"]
        a, b = (o[f"aio_{s}"] for s in args.aio_seeds)
        print(f"{name:12s} {r['evaluations']:6d} {o['cascade']:.4g}  {a:.4g}  {b:.4g}  "
              f"{o['level1_only']:.4g}  {r['ratio_to_aio']:.2f}  {r['within']!s:5s}  "
              f"{r['converged']!s:5s} {100 * r['max_gap']:.2f} {r['iterations']:3d}  "
              f"{mc['hardpoint_mm']:.1f}/{ma['hardpoint_mm']:.1f}  "
              f"{mc['bushing_pct']:.0f}/{ma['bushing_pct']:.0f}  "
              f"{mc['coefficient_pct']:.0f}/{ma['coefficient_pct']:.0f}", flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
