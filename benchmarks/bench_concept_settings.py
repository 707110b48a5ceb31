"""One brand (or maximum-performance) concept with overridden design settings, and its ATC history.

Measures how the vehicle design's settings (start, bounds, weights, GA budget) change the
convergence of one concept of the shipped case studies 1 and 2, without running the whole
study. Prints the cost, the consistency and one row per ATC iteration.

Usage::

    python benchmarks/bench_concept_settings.py MINI
    python benchmarks/bench_concept_settings.py MINI \\
        '{initial_targets: vehicle, coefficient_bounds: table22, atc: {max_iter: 20}}'
    python benchmarks/bench_concept_settings.py --study max_performance Fun-to-Drive \\
        '{ga: {max_generations: 20}}' --seed 1
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import sys
from pathlib import Path
from typing import Any

import yaml

os.environ.setdefault("OPENMDAO_REPORTS", "0")
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))


def _merge(base: dict[str, Any], override: dict[str, Any]) -> None:
    for key, value in override.items():
        if isinstance(value, dict):
            _merge(base.setdefault(key, {}), value)
        else:
            base[key] = value


def concept_objective(study: Any, name: str) -> dict[str, Any]:
    """The objective of concept ``name`` as the study kind builds it."""
    from mdo_handling.study.yardstick import concept_objectives

    return concept_objectives(study)[name]


def main() -> None:
    """Run one concept and print its cost, consistency and ATC history."""
    from mdo_handling.study import load_study
    from mdo_handling.vehicle.design import run_vehicle_design

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("concept")
    ap.add_argument("overrides", nargs="?", default="{}",
                    help="YAML mapping merged into the study's design section")
    ap.add_argument("--study", default="brand_concepts",
                    choices=["brand_concepts", "max_performance"])
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    study = load_study(ROOT / "studies" / f"{args.study}.yaml")
    design = copy.deepcopy(study.data["design"])
    _merge(design, yaml.safe_load(args.overrides) or {})
    res = run_vehicle_design(design, concept_objective(study, args.concept), seed=args.seed,
                             progress=lambda _m: None)
    print(json.dumps({k: res[k] for k in ("converged", "stop_reason", "iterations",
                                          "model_evaluations", "wall_time_s")}))
    print(f"Eq. objective: consistent start {res['reference']['component_design']['objective']:.4g}"
          f", final {res['final']['objective']:.4g}; largest relative gap "
          f"{res['consistency']['max_rel']:.3g}")
    print("iteration objective max|c| change multiplier dual objective_change")
    for row in res["history"]:
        print(row["iteration"], " ".join(f"{row[k]:.3e}" for k in (
            "objective", "consistency_norm", "consistency_change", "multiplier_change",
            "dual_residual", "objective_change")))


if __name__ == "__main__":
    main()
