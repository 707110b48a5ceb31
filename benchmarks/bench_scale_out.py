"""Wall time of a study run serially, with ``--workers 2`` and with ``mpirun -n 2``, side by
side in one run, and the values compared with the serial run's.

Each configuration is one ``mdo-handling run`` command line (a fresh process, as a user
runs it; the times include the interpreter start, the imports and the report), run one
after the other on the same machine, repeated ``--repeats`` times in rotation (serial,
workers, MPI, serial, ...) so that a background load shifts all three alike; the table
gives each configuration's median wall time, its ratio against serial (the speed-up) and
the parallel efficiency (speed-up / 2). The ``results.json`` values of every run are
compared with the serial run's (wall times and provenance aside): a run that differs is
reported and the script exits 1. No timed assertion: ratios, not thresholds.

The default is the fast profile of ``studies/brand_concepts.yaml`` (its two concepts, the
independent units); ``--study``/``--profile`` choose another (e.g. the fast
``pareto_selection``, two GA runs, or ``doe_sensitivity``, 14 batches).

Usage::

    python benchmarks/bench_scale_out.py                      # brand_concepts, fast
    python benchmarks/bench_scale_out.py --repeats 3
    python benchmarks/bench_scale_out.py --study studies/pareto_selection.yaml
    python benchmarks/bench_scale_out.py --profile "" --baseline /tmp/prev   # vs a checkout
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CONFIGURATIONS = {
    "serial": ([], ["--workers", "1"]),
    "--workers 2": ([], ["--workers", "2"]),
    "mpirun -n 2": (["mpiexec", "-n", "2"], []),
}
"""Name -> (launcher prefix, extra ``run`` arguments)."""


def values(results):
    """``results`` without wall times and provenance (what legitimately differs)."""
    if isinstance(results, dict):
        return {k: values(v) for k, v in results.items()
                if k not in ("wall_time_s", "seconds", "provenance", "timing")}
    if isinstance(results, list):
        return [values(v) for v in results]
    return results


def run_once(prefix: list[str], extra: list[str], study: str, profile: str | None,
             out: Path, code: Path = ROOT) -> float:
    """Run one configuration into ``out`` with the package of ``code``; return its wall
    time (s)."""
    command = [*prefix, sys.executable, "-m", "mdo_handling.cli", "run", study, "--out",
               str(out), "-q", *(["--profile", profile] if profile else []), *extra]
    env = {**os.environ, "OPENMDAO_REPORTS": "0", "MPLBACKEND": "Agg",
           "PYTHONPATH": os.pathsep.join([str(code), *filter(None, [
               os.environ.get("PYTHONPATH")])])}
    t0 = time.perf_counter()
    # the working directory is the tree too: ``python -m`` puts it first on sys.path
    proc = subprocess.run(command, env=env, capture_output=True, text=True, cwd=code)
    seconds = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed ({proc.returncode}):\n"
                         f"{proc.stderr[-3000:]}")
    return seconds


def main(argv: list[str] | None = None) -> int:
    """Run the configurations side by side; print the table; 1 if a run's values differ."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", default="studies/brand_concepts.yaml")
    parser.add_argument("--profile", default="fast")
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--baseline", type=Path, default=None,
                        help="a checkout of an earlier commit (git worktree add DIR REV): "
                        "its serial run is timed beside this tree's, values compared")
    parser.add_argument("--only-serial", action="store_true",
                        help="serial runs only (with --baseline: the implementations)")
    args = parser.parse_args(argv)
    args.study = str(Path(args.study).resolve())  # the runs start in the measured tree
    configurations = dict(CONFIGURATIONS)
    if args.only_serial:
        configurations = {"serial": configurations["serial"]}
    code = {name: ROOT for name in configurations}
    if args.baseline is not None:
        configurations[f"serial, {args.baseline}"] = configurations["serial"]
        code[f"serial, {args.baseline}"] = args.baseline.resolve()
    if shutil.which("mpiexec") is None:
        print("mpiexec not found (pip install '.[mpi]'): MPI column left out",
              file=sys.stderr)
        configurations.pop("mpirun -n 2", None)
    times: dict[str, list[float]] = {name: [] for name in configurations}
    differ: list[str] = []
    unit_times: dict[str, float] = {}
    with tempfile.TemporaryDirectory(prefix="bench-scale-out-") as tmp:
        reference = None
        for k in range(args.repeats):
            for i, (name, (prefix, extra)) in enumerate(configurations.items()):
                out = Path(tmp) / f"run{k}_{i}"
                times[name].append(run_once(prefix, extra, args.study, args.profile, out,
                                            code[name]))
                raw = json.loads((out / "results.json").read_text())
                got = values(raw)
                if reference is None:
                    reference = got
                    unit_times = {n: float(c["wall_time_s"]) for n, c in
                                  raw.get("concepts", {}).items() if "wall_time_s" in c}
                elif got != reference:
                    differ.append(f"{name} (repeat {k + 1})")
                print(f"{name:>12}: {times[name][-1]:7.1f} s", file=sys.stderr, flush=True)
    serial = statistics.median(times["serial"])
    print(f"\n{args.study} --profile {args.profile}: median of {args.repeats} run(s), "
          f"{os.cpu_count()} cores\n")
    print("| configuration | wall time (s) | speed-up vs serial | efficiency (2 processes) |")
    print("|---|---|---|---|")
    for name, ts in times.items():
        t = statistics.median(ts)
        speedup = serial / t
        eff = "-" if name.startswith("serial") else f"{speedup / 2:.2f}"
        print(f"| {name} | {t:.1f} | {speedup:.2f} | {eff} |")
    if unit_times:
        units = sorted(unit_times.values(), reverse=True)
        rest = serial - sum(units)
        ideal = rest + sum(units[::2])  # two processes, the longest units first
        print(f"\nserial run: units {', '.join(f'{n} {t:.1f} s' for n, t in unit_times.items())}"
              f"; the rest (start, reference vehicle, report) {rest:.1f} s; on two idle "
              f"cores the units' bound is {ideal:.1f} s (speed-up {serial / ideal:.2f})")
    print("\nvalues equal to the serial run: "
          + ("yes" if not differ else f"NO: {', '.join(differ)}"))
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
