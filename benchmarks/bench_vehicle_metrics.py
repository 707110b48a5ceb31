"""Throughput of the whole vehicle-level model: new vs reference time responses, population
vs per-design loop, measured side by side in one process.

Every run is the OpenMDAO group :class:`components.vehicle_metrics.components.
VehicleMetricsGroup` with every installed metric plugin (steady state, linear transient
model with frequency responses, step steer and single-bump simulations, metrics):

* new: one ``run_model`` of a group with ``vec_size = N`` (time responses solved by blocks,
  only the extremes the metrics read, each design until its tail bound settles them, and
  the bump's small load changes through the polynomial of B.31: docs/performance.md,
  section 8);
* reference: the same run inside ``time_response.reference_path()`` (every time response
  stepped sample by sample over its whole duration, every history formed, B.31 on every
  load sample: the implementation before issue 16);
* loop: a ``vec_size = 1`` group run once per design (what a GA evaluating one individual
  per model run, like OpenMDAO's SimpleGADriver, does), measured on ``min(N, --loop-max)``
  designs (its cost per design does not depend on N).

Rates are designs per CPU second (``time.process_time``: less sensitive than wall time to
the other jobs on a shared machine; the wall-time ratio is printed too). ``max rel diff``
is the largest relative difference of any metric between new and reference.

Designs: a seeded Latin hypercube over Table 22's bounds of every design variable around
the reference vehicle.

Run: ``python benchmarks/bench_vehicle_metrics.py [--sizes 1 100 1000 10000]
[--loop-max 50]``
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import openmdao.api as om
from scipy.stats import qmc

from components.vehicle_metrics import time_response
from components.vehicle_metrics.components import VehicleMetricsGroup
from components.vehicle_metrics.parameters import ALL_INPUTS
from mdo_handling.api import metric_definitions
from mdo_handling.population import bounds, model_inputs
from mdo_handling.variables import DESIGN_VARIABLES
from mdo_handling.vehicle import load_vehicle

REFERENCE = Path(__file__).resolve().parents[1] / "studies/vehicles/rwd_coupe_reference.yaml"
SAMPLED = tuple(k for k, v in DESIGN_VARIABLES.items() if k in ALL_INPUTS and v.lower is not None)


def designs(n: int, seed: int = 0) -> dict[str, np.ndarray]:
    """Return ``n`` designs (SI) around the reference, sampled in Table 22's bounds."""
    box = bounds(SAMPLED)
    unit = qmc.LatinHypercube(d=len(SAMPLED), rng=seed).random(n)
    return model_inputs(load_vehicle(REFERENCE).model_inputs(), SAMPLED,
                        box[:, 0] + unit * (box[:, 1] - box[:, 0]))


def problem(n: int, metrics) -> om.Problem:
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("v", VehicleMetricsGroup(metrics=metrics, vec_size=n,
                                                      raise_on_infeasible=False),
                             promotes=["*"])
    prob.setup()
    return prob


def _timed_run(prob: om.Problem, reference: bool) -> tuple[float, float]:
    """Run the model; return (CPU s, wall s)."""
    c, t = time.process_time(), time.perf_counter()
    if reference:
        with time_response.reference_path():
            prob.run_model()
    else:
        prob.run_model()
    return time.process_time() - c, time.perf_counter() - t


def run_population(p: dict[str, np.ndarray], metrics, reference: bool = False
                   ) -> tuple[float, float, dict[str, np.ndarray]]:
    """One population run; (CPU s, wall s, metric values)."""
    n = len(p["speed"])
    prob = problem(n, metrics)
    for k, v in p.items():
        prob.set_val(k, v)
    prob.final_setup()
    cpu, wall = _timed_run(prob, reference)
    return cpu, wall, {m.id: prob.get_val(m.id).copy() for m in metrics}


def run_loop(p: dict[str, np.ndarray], metrics, count: int) -> tuple[float, np.ndarray]:
    """``count`` single-design runs; (CPU s, yaw-rate gains)."""
    prob = problem(1, metrics)
    out = np.empty(count)
    c = time.process_time()
    for i in range(count):
        for k, v in p.items():
            prob.set_val(k, v[i:i + 1])
        prob.run_model()
        out[i] = prob.get_val("yaw_rate_gain")[0]
    return time.process_time() - c, out


def max_relative_difference(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> float:
    """Largest ``|a - b| / max(|b|, 1e-12)`` over every metric (nan where both are nan)."""
    worst = 0.0
    for k in b:
        d = np.abs(a[k] - b[k]) / np.maximum(np.abs(b[k]), 1e-12)
        d = d[~(np.isnan(a[k]) & np.isnan(b[k]))]
        worst = max(worst, float(np.max(d)) if d.size else 0.0)
    return worst


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 100, 1000, 10000])
    parser.add_argument("--loop-max", type=int, default=50,
                        help="designs of the one-by-one loop at most (0: no loop)")
    args = parser.parse_args()
    metrics = metric_definitions(with_attributes_only=False)
    run_population(designs(2), metrics)  # warm-up (imports, caches)
    print(f"{'N':>6} {'new [1/s]':>10} {'ref [1/s]':>10} {'new/ref':>8} {'wall':>6} "
          f"{'loop [1/s]':>11} {'pop/loop':>9} {'max rel diff':>13} {'infeasible':>10}")
    for n in args.sizes:
        p = designs(n)
        cpu_new, wall_new, new = run_population(p, metrics)
        cpu_ref, wall_ref, ref = run_population(p, metrics, reference=True)
        count = min(n, args.loop_max)
        rate_loop, agree = float("nan"), True
        if count > 0:
            cpu_loop, loop = run_loop(p, metrics, count)
            rate_loop = count / cpu_loop
            agree = np.allclose(loop, new["yaw_rate_gain"][:count], rtol=1e-12,
                                equal_nan=True)
        rate_new, rate_ref = n / cpu_new, n / cpu_ref
        print(f"{n:>6} {rate_new:>10.1f} {rate_ref:>10.1f} {rate_new / rate_ref:>8.2f} "
              f"{wall_ref / wall_new:>6.2f} {rate_loop:>11.1f} {rate_new / rate_loop:>9.1f} "
              f"{max_relative_difference(new, ref):>13.1e} "
              f"{int(np.isnan(new['yaw_rate_gain']).sum()):>10d}"
              + ("" if agree else "  (loop differs!)"), flush=True)


if __name__ == "__main__":
    main()
