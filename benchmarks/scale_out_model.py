"""Inputs of the scale-out model of ``docs/scaling.md``, measured on this machine, and the
model's throughput and efficiency at 16, 64 and 256 ranks.

Measured (one process, one core):

* ``c``: seconds per design of the vectorized vehicle model with the 20 metric plugins
  (``population.evaluate_metrics``, batches of 256: the DOE's and the Pareto GA's cost);
* ``g(N)``: seconds per generation of the GA's own work (pymoo NSGA-III ask and tell on
  20 objectives, the driver's bookkeeping) at population ``N``, on a model that costs
  nothing (DTLZ2), fitted as ``a N^p`` and extrapolated to 10,000;
* ``b``: bytes per individual gathered per generation (the driver's ``bytes_gathered``
  per row; 20 objectives, no constraints: F, F_model, the failed flag and its column).

The model (the assumptions are in ``docs/scaling.md``):

* units (``brand_concepts``): ``T(K) = T_s + ceil(U / K) T_u`` for ``K <= U`` units of
  ``T_u`` each and a serial part ``T_s``; beyond ``U`` ranks nothing more is split;
* DOE of ``N`` designs: ``T(K) = T_s + N c / K + N b_d / B + (N / 256 / K) L``;
* Pareto GA, per generation: ``T(K) = g(N) + N c / K + N b / B + log2(K) L``;

with a network bandwidth ``B`` (default 10 GB/s, an HDR InfiniBand link) and a latency
``L`` per message (default 5 us). Efficiency is ``T(1) / (K T(K))``.

Usage::

    python benchmarks/scale_out_model.py                 # measure, then the tables
    python benchmarks/scale_out_model.py --units-serial 14 --unit-time 38 --units 5
"""

from __future__ import annotations

import argparse
import math
import os
import time
import warnings

import numpy as np

os.environ.setdefault("OPENMDAO_REPORTS", "0")

RANKS = (1, 2, 16, 64, 256)


def model_cost(n: int = 2048) -> float:
    """Seconds per design of the vehicle model with every metric (batches of 256)."""
    from pathlib import Path

    from mdo_handling.population import bounds, evaluate_metrics
    from mdo_handling.registry import metric_definitions
    from mdo_handling.vehicle import load_vehicle

    root = Path(__file__).resolve().parents[1]
    base = load_vehicle(root / "studies/vehicles/rwd_coupe_reference.yaml").model_inputs()
    names = ["steering_ratio", "tire_a3", "relaxation_length", "roll_steer_front",
             "lat_force_compliance_steer_front", "roll_stiffness_dist_front"]
    box = bounds(names)
    X = box[:, 0] + np.random.default_rng(0).random((n, len(names))) * (box[:, 1] - box[:, 0])
    metrics = metric_definitions()
    evaluate_metrics(base, names, X[:256], metrics)  # warm up (imports, caches)
    t0 = time.perf_counter()
    evaluate_metrics(base, names, X, metrics)
    return (time.perf_counter() - t0) / n


def ga_generation_cost(pop: int, n_obj: int = 20, generations: int = 4) -> float:
    """Seconds per generation of NSGA-III's own work at population ``pop`` (a model that
    costs nothing): the median gap between the driver's generation reports, so the set-up
    (reference directions, the Problem) is left out."""
    from mdo_handling.ga import GADriver
    from mdo_handling.ga.analytic import make_problem
    from mdo_handling.progress import Progress, using

    stamps: list[float] = []

    class Clock(Progress):
        def generation(self, summary, max_gen):
            stamps.append(time.perf_counter())

    driver = GADriver(vectorized=True, pop_size=pop, max_gen=generations, seed=1,
                      disp=False, algorithm="nsga3")
    prob = make_problem("dtlz2", driver, vec_size=pop, n_var=n_obj + 4, n_obj=n_obj)
    with warnings.catch_warnings(), using(Clock(quiet=True)):
        warnings.simplefilter("ignore")
        prob.run_driver()
    prob.cleanup()
    return float(np.median(np.diff(stamps)))


def fit_power(ns, ts) -> tuple[float, float]:
    """``a, p`` of ``t = a n^p`` (least squares in log-log)."""
    p, log_a = np.polyfit(np.log(ns), np.log(ts), 1)
    return float(np.exp(log_a)), float(p)


def table(title: str, times: dict[int, float], work: float, unit: str) -> str:
    """Markdown rows: ranks, time, throughput, efficiency."""
    lines = [f"\n{title}\n", f"| ranks | time (s) | throughput ({unit}/s) | efficiency |",
             "|---|---|---|---|"]
    for k, t in times.items():
        lines.append(f"| {k} | {t:.3g} | {work / t:.3g} | {times[1] / (k * t):.2f} |")
    return "\n".join(lines)


def main(argv=None) -> None:
    """Measure the inputs and print the model's tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--units", type=int, default=5, help="concepts (brand_concepts: 5)")
    parser.add_argument("--unit-time", type=float, default=None,
                        help="seconds per concept (measured: bench_scale_out's serial run)")
    parser.add_argument("--units-serial", type=float, default=None,
                        help="serial part of a brand_concepts run (s)")
    parser.add_argument("--bandwidth", type=float, default=10e9, help="bytes/s")
    parser.add_argument("--latency", type=float, default=5e-6, help="s per message")
    args = parser.parse_args(argv)

    c = model_cost()
    print(f"c = {c * 1e3:.3f} ms per design (vehicle model, 20 metrics, one core)")
    pops = (100, 200, 400, 800)
    gs = [ga_generation_cost(n) for n in pops]
    a, p = fit_power(pops, gs)
    print("g(N) NSGA-III, 20 objectives: " + ", ".join(
        f"N={n}: {g * 1e3:.1f} ms" for n, g in zip(pops, gs, strict=True))
        + f"; fit {a:.3g} N^{p:.2f}")
    b_ga = 20 * 8 * 2 + 8 + 1  # F, F_model, the failed column of G, the failed flag
    b_doe = 20 * 8 + 1 + 12  # metrics, the infeasible flag, the reason flags
    B, L = args.bandwidth, args.latency

    if args.unit_time is not None and args.units_serial is not None:
        U, Tu, Ts = args.units, args.unit_time, args.units_serial
        print(table(f"brand_concepts, {U} concepts of {Tu:.0f} s, serial part {Ts:.0f} s",
                    {k: Ts + math.ceil(U / min(k, U)) * Tu for k in RANKS}, U, "concepts"))
    N = 1_000_000
    doe = {k: N * c / k + N * b_doe / B * (k > 1) + (N / 256 / k) * L * (k > 1)
           for k in RANKS}
    print(table(f"DOE of {N:,} designs (model part; c = {c * 1e3:.3f} ms)", doe, N,
                "designs"))
    N = 10_000
    g = a * N ** p
    ga = {k: g + N * c / k + (N * b_ga / B + math.log2(k) * L) * (k > 1) for k in RANKS}
    print(table(f"Pareto GA, population {N:,}: per generation, g(N) = {g:.3g} s serial",
                ga, N, "designs"))
    print(f"\nbytes gathered per generation at N = {N:,}: {N * b_ga / 1e6:.2f} MB "
          f"({b_ga} B per individual)")


if __name__ == "__main__":
    main()
