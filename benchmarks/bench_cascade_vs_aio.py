"""The cascade against the all-in-one optimization of the same model, concept by concept.

For every concept of a shipped vehicle study (brand concepts, maximum performance or the
benchmark match) this runs

* the study's cascade (``design.method: atc``, the study's settings, the concept's seed);
* the all-in-one GA + polish over the same variables (free level-1 variables, knuckle points,
  bushings; coefficients in the study's bounds) with the cascade's number of model
  evaluations, for two seeds (restarting when it stalls, until the budget is spent);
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
    python benchmarks/bench_cascade_vs_aio.py --study max_performance \
        --aio-only Sporty=63864 Comfort=67416        # the all-in-one seeds alone
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")
ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    """Run the comparison and print the table."""
    from mdo_handling.study import load_study
    from mdo_handling.study.yardstick import (
        cascade_against_all_in_one,
        concept_objectives,
        concept_seed_map,
    )

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", default="brand_concepts",
                    choices=["brand_concepts", "max_performance", "benchmark_match"])
    ap.add_argument("--concepts", nargs="*", default=None)
    ap.add_argument("--aio-seeds", nargs=2, type=int, default=(11, 12))
    ap.add_argument("--json", default=None, help="also write the rows to this file")
    ap.add_argument("--keep", default=None,
                    help="write each concept's cascade and best all-in-one results here "
                         "(<concept>_cascade.json, <concept>_aio.json)")
    ap.add_argument("--cascade-only", action="store_true",
                    help="run the cascade alone (no all-in-one, no level 1 alone)")
    ap.add_argument("--no-level1-only", action="store_true",
                    help="skip the level-1-only run (frozen coefficients)")
    ap.add_argument("--aio-only", nargs="+", default=None, metavar="CONCEPT=EVALUATIONS",
                    help="run the all-in-one seeds alone with these budgets (e.g. the "
                         "evaluations of an earlier cascade run), no cascade")
    args = ap.parse_args()
    study = load_study(ROOT / "studies" / f"{args.study}.yaml")
    objectives = concept_objectives(study)
    seeds = concept_seed_map(study, list(objectives))
    names = args.concepts or list(objectives)
    if args.aio_only:
        _aio_only(study, objectives, args)
        return
    rows = []
    print("concept       evals  cascade   aio_a    aio_b    L1-only  ratio  within conv "
          "gap%   it  hp_mm(c/a)   bush%(c/a)   coef%(c/a)")
    for name in names:
        r = cascade_against_all_in_one(study.data["design"], objectives[name],
                                       seed=seeds[name],
                                       aio_seeds=() if args.cascade_only else
                                       tuple(args.aio_seeds),
                                       level1_only=not (args.no_level1_only
                                                        or args.cascade_only))
        if args.keep:
            from mdo_handling import strict_json

            keep = Path(args.keep)
            keep.mkdir(parents=True, exist_ok=True)
            for run in ("cascade", "best_aio")[:1 if args.cascade_only else 2]:
                (keep / f"{name}_{run}.json").write_text(strict_json.dumps(r[run]))
        r = {"concept": name, **{k: v for k, v in r.items()
                                 if k not in ("cascade", "best_aio")}}
        rows.append(r)
        if args.cascade_only:
            print(f"{name:12s} {r['evaluations']:6d} {r['objective']['cascade']:.4g}  "
                  f"converged {r['converged']}  gap {100 * r['max_gap']:.2f} %  "
                  f"{r['iterations']} it  moves {r['moves_cascade']}", flush=True)
            continue
        o, mc, ma = r["objective"], r["moves_cascade"], r["moves_aio"]
        a, b = (o[f"aio_{s}"] for s in args.aio_seeds)
        print(f"{name:12s} {r['evaluations']:6d} {o['cascade']:.4g}  {a:.4g}  {b:.4g}  "
              f"{o.get('level1_only', float('nan')):.4g}  {r['ratio_to_aio']:.2f}  "
              f"{r['within']!s:5s}  "
              f"{r['converged']!s:5s} {100 * r['max_gap']:.2f} {r['iterations']:3d}  "
              f"{mc['hardpoint_mm']:.1f}/{ma['hardpoint_mm']:.1f}  "
              f"{mc['bushing_pct']:.0f}/{ma['bushing_pct']:.0f}  "
              f"{mc['coefficient_pct']:.0f}/{ma['coefficient_pct']:.0f}", flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


def _aio_only(study, objectives, args) -> None:
    """The all-in-one seeds alone at given budgets: one row per concept and seed."""
    from mdo_handling.vehicle.all_in_one import component_moves, run_all_in_one

    rows = []
    print("concept       seed  budget  used    objective  runs  moves (hp mm / bush % / coef %)")
    for item in args.aio_only:
        name, _, budget = item.rpartition("=")
        for seed in args.aio_seeds:
            r = run_all_in_one(study.data["design"], objectives[name], seed=seed,
                               progress=lambda _m: None, evaluations=int(budget))
            m = component_moves(r)
            row = {"concept": name, "seed": seed, "budget": int(budget),
                   "evaluations_used": r["model_evaluations"],
                   "objective": r["final"]["objective"], "runs": r["ga"]["runs"], "moves": m}
            rows.append(row)
            print(f"{name:12s} {seed:5d} {int(budget):7d} {r['model_evaluations']:7d}  "
                  f"{r['final']['objective']:.5g}  {len(r['ga']['runs']):4d}  "
                  f"{m['hardpoint_mm']:.1f} / {m['bushing_pct']:.0f} / "
                  f"{m['coefficient_pct']:.0f}", flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
