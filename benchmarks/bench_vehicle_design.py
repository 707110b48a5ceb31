"""Timings of the vehicle design run (two-level ATC): wall time, iterations, evaluations.

Cases
-----
``test``      the end-to-end test's setting: reference coupe, BMW's targets, front axle
              redesigned, GA 12 x 2 + SLSQP polish (6) at level 1, 2 ATC iterations.
``fast``      ``studies/benchmark_match.yaml`` with its ``fast`` profile (both axles).
``fuller``    the ``test`` setting with GA 16 x 3 + polish 10 and 6 ATC iterations.

Each case also runs with the level-2 elements solved by SLSQP alone (one design per model
run, finite differences of the element group) as the baseline, and prints the ratio of the
wall times side by side (population-batched GA + polish against the baseline).

Usage::

    python benchmarks/bench_vehicle_design.py                 # test and fast
    python benchmarks/bench_vehicle_design.py --cases fuller --no-baseline
"""

from __future__ import annotations

import argparse
import copy
import sys
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mdo_handling.study import load_study  # noqa: E402
from mdo_handling.study.benchmark_match import objective_of  # noqa: E402
from mdo_handling.vehicle.design import run_vehicle_design  # noqa: E402

BMW = {
    "kind": "goal",
    "targets": {"sporty": -0.207, "fun_to_drive": -0.4555, "comfort": -0.4965,
                "safety": -0.30266666666666664},
    "weights": {"sporty": 0.2533803644914756, "fun_to_drive": 0.2721928277483833,
                "comfort": 0.21457965902410348, "safety": 0.25984714873603765},
}
TEST_SECTION = {
    "vehicle": str(ROOT / "studies" / "vehicles" / "rwd_coupe_reference.yaml"),
    "initial_targets": "components",
    "bounds": {"lat_force_compliance_steer_front": [-2.5e-4, -5.03e-5],
               "aligning_torque_compliance_steer_front": [1.42e-4, 1.0e-3]},
    "ga": {"pop_size": 12, "max_generations": 2, "stall_generations": 2, "polish": "SLSQP",
           "polish_maxiter": 6},
    "level2": {"pop_size": 16, "max_generations": 1, "maxiter": 10},
    "atc": {"max_iter": 2, "initial_weight": 5.0},
}


def cases() -> dict[str, tuple[dict, dict, int]]:
    """Return ``{name: (design section, objective, seed)}``."""
    fuller = copy.deepcopy(TEST_SECTION)
    fuller["ga"].update(pop_size=16, max_generations=3, stall_generations=3, polish_maxiter=10)
    fuller["level2"].update(max_generations=2, maxiter=20)
    fuller["atc"]["max_iter"] = 6
    study = load_study(ROOT / "studies" / "benchmark_match.yaml", "fast")
    obj = objective_of(study)
    bench = {k: obj[k] for k in ("kind", "metrics", "weights")}
    return {"test": (TEST_SECTION, BMW, 3), "fast": (study.data["design"], bench, study.seed),
            "fuller": (fuller, BMW, 3)}


def baseline(section: dict) -> dict:
    """The same setting with SLSQP alone on the level-2 elements."""
    out = copy.deepcopy(section)
    out["level2"] = {**out.get("level2", {}), "kind": "gradient"}
    return out


def measure(section: dict, objective: dict, seed: int) -> dict:
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore")
        r = run_vehicle_design(section, objective, seed=seed, progress=lambda m: None)
    return {"wall_s": r["wall_time_s"], "iterations": r["iterations"],
            "solves": r["subproblem_solves"], "evaluations": r["model_evaluations"],
            "stop": r["stop_reason"], "max_rel_c": r["consistency"]["max_rel"],
            "f_ref": r["reference"]["objective"], "f_final": r["final"]["objective"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", default="test,fast", help="comma-separated case names")
    parser.add_argument("--no-baseline", action="store_true", help="skip the baseline runs")
    args = parser.parse_args()
    all_cases = cases()
    head = (f"{'case':8} {'level-2 solver':16} {'stop':16} {'it':>3} {'solves':>6} "
            f"{'evals':>7} {'max rel c':>9} {'f ref':>8} {'f final':>8} {'wall s':>7} "
            f"{'ratio':>6}")
    print(head)
    print("-" * len(head))
    for name in args.cases.split(","):
        section, objective, seed = all_cases[name]
        rows = [("GA + polish", measure(section, objective, seed))]
        if not args.no_baseline:
            rows.append(("SLSQP (baseline)", measure(baseline(section), objective, seed)))
        base = rows[-1][1]["wall_s"]
        for label, m in rows:
            print(f"{name:8} {label:16} {m['stop']:16} {m['iterations']:3d} {m['solves']:6d} "
                  f"{m['evaluations']:7d} {m['max_rel_c']:9.2e} {m['f_ref']:8.4f} "
                  f"{m['f_final']:8.4f} {m['wall_s']:7.1f} {m['wall_s'] / base:6.2f}",
                  flush=True)


if __name__ == "__main__":
    main()
