"""The whole vehicle-metrics group at the population sizes the studies use, this tree against
a checkout of an earlier commit, side by side in one run.

The ATC's level-1 GA runs the vehicle model on 12-40 rows per generation (and its polishes
one row padded to the population); ``bench_vehicle_metrics.py`` measures the large-N
throughput. Here each size runs in a fresh process per implementation (the checkout's
package first on ``PYTHONPATH``), alternating baseline and this tree ``--repeats`` times so
that a background load shifts both alike; a process builds the group (every metric
plugin), runs it once to warm its caches, then times ``--runs`` runs of the same designs
(Latin hypercube over Table 22's box, as ``bench_vehicle_metrics.py``) and a run whose last
rows copy one design (a GA chunk padded after ``--padded-rows`` rows). The table gives the
median milliseconds per run and the ratio baseline / this tree; every output of the two
implementations is compared (bit for bit, or the largest relative difference; the script
exits 1 if it exceeds ``--rtol``, default 0). No timed assertion.

Usage::

    git worktree add /tmp/prev <commit>
    python benchmarks/bench_model_sizes.py --baseline /tmp/prev --sizes 1 12 24 96 1000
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
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import hashlib, json, sys, time
sys.path.insert(1, sys.argv[1] + "/benchmarks")  # after the tree being measured
import numpy as np
import bench_vehicle_metrics
from bench_vehicle_metrics import designs, problem
import components
from pathlib import Path
# the designs around the measured tree's own reference vehicle (its file format)
bench_vehicle_metrics.REFERENCE = Path.cwd() / "studies/vehicles/rwd_coupe_reference.yaml"
from mdo_handling.api import metric_definitions
print(components.__file__, file=sys.stderr)

n, runs, padded_rows = int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
prob = problem(n, metric_definitions())
p = designs(n, seed=1)
k = min(padded_rows, n)
pad = {name: np.concatenate([v[:k], np.repeat(v[k - 1:k], n - k)]) for name, v in p.items()}
out = {}
for label, values in (("distinct", p), ("padded", pad)):
    for name, v in values.items():
        prob.set_val(name, v)
    prob.run_model()
    t = []
    for _ in range(runs):
        t0 = time.perf_counter(); prob.run_model(); t.append(time.perf_counter() - t0)
    digest = hashlib.sha256()
    values = {}
    for name, meta in sorted(prob.model.list_outputs(val=True, out_stream=None,
                                                     return_format="dict").items()):
        digest.update(name.encode()); digest.update(np.ascontiguousarray(meta["val"]).tobytes())
        values[meta.get("prom_name", name)] = np.asarray(meta["val"], float)
    np.savez(f"{sys.argv[5]}_{label}.npz", **values)
    out[label] = {"ms": 1000.0 * float(np.median(t)), "sha": digest.hexdigest()}
print(json.dumps(out))
"""


def measure(code: Path, n: int, runs: int, padded_rows: int, dump: Path) -> dict:
    """One fresh process on the package of ``code``: ms per run and output digests; the
    outputs are written to ``<dump>_distinct.npz`` and ``<dump>_padded.npz``."""
    env = {**os.environ, "OPENMDAO_REPORTS": "0",
           "PYTHONPATH": os.pathsep.join([str(code), *filter(None, [
               os.environ.get("PYTHONPATH")])])}
    # the working directory is the tree too: ``python -c`` puts it first on sys.path
    proc = subprocess.run([sys.executable, "-c", CHILD, str(ROOT), str(n), str(runs),
                           str(padded_rows), str(dump)], env=env, capture_output=True,
                          text=True, cwd=code)
    if proc.returncode != 0:
        raise SystemExit(f"N = {n} on {code} failed:\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def max_relative_difference(a: Path, b: Path) -> float:
    """Return the largest ``|x - y| / max(|y|, 1e-12)`` over the outputs both files hold
    (``nan`` in the same places counts as equal; ``inf`` where the ``nan`` differ)."""
    worst = 0.0
    with np.load(a) as x, np.load(b) as y:
        for name in sorted(set(x.files) & set(y.files)):
            u, v = x[name], y[name]
            if u.shape != v.shape or not np.array_equal(np.isnan(u), np.isnan(v)):
                return float("inf")
            ok = ~np.isnan(v)
            if ok.any():
                rel = np.abs(u[ok] - v[ok]) / np.maximum(np.abs(v[ok]), 1e-12)
                worst = max(worst, float(rel.max()))
    return worst


def main(argv: list[str] | None = None) -> int:
    """Measure both implementations per size; print the table; 1 if outputs differ."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", type=Path, required=True,
                        help="checkout of the earlier commit (git worktree add DIR REV)")
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 12, 24, 96, 1000])
    parser.add_argument("--runs", type=int, default=5, help="timed runs per process")
    parser.add_argument("--repeats", type=int, default=1, help="processes per size and tree")
    parser.add_argument("--padded-rows", type=int, default=1,
                        help="distinct rows of the padded population (1: a polish step)")
    parser.add_argument("--rtol", type=float, default=0.0,
                        help="largest relative difference of any output allowed between "
                        "the trees (default 0: bit for bit)")
    args = parser.parse_args(argv)
    dumps = Path(tempfile.mkdtemp(prefix="bench_model_sizes_"))
    trees = {"baseline": args.baseline.resolve(), "this tree": ROOT}
    print(f"baseline {trees['baseline']} against {ROOT}; median ms per run of the whole "
          f"VehicleMetricsGroup; padded: {args.padded_rows} distinct row(s), the rest copies\n")
    print("| N | baseline (ms) | this tree (ms) | ratio | padded: baseline | padded: this "
          "tree | ratio | outputs: max rel. diff. |")
    print("|---|---|---|---|---|---|---|---|")
    differ = False
    for n in args.sizes:
        got: dict[str, list[dict]] = {name: [] for name in trees}
        for _ in range(args.repeats):
            for name, code in trees.items():
                got[name].append(measure(code, n, args.runs, args.padded_rows,
                                         dumps / f"{name.replace(' ', '_')}_{n}"))
        ms = {name: {label: statistics.median(r[label]["ms"] for r in rows)
                     for label in ("distinct", "padded")} for name, rows in got.items()}
        same = all(got["baseline"][0][label]["sha"] == got["this tree"][0][label]["sha"]
                   for label in ("distinct", "padded"))
        diff = 0.0 if same else max(
            max_relative_difference(dumps / f"this_tree_{n}_{label}.npz",
                                    dumps / f"baseline_{n}_{label}.npz")
            for label in ("distinct", "padded"))
        differ |= diff > args.rtol
        b, t = ms["baseline"], ms["this tree"]
        print(f"| {n} | {b['distinct']:.1f} | {t['distinct']:.1f} | "
              f"{b['distinct'] / t['distinct']:.2f} | {b['padded']:.1f} | {t['padded']:.1f} | "
              f"{b['padded'] / t['padded']:.2f} | {'0 (bit for bit)' if same else f'{diff:.1e}'} |",
              flush=True)
    shutil.rmtree(dumps, ignore_errors=True)
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
