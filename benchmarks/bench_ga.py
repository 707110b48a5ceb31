"""GADriver versus OpenMDAO's SimpleGADriver on the same Rastrigin model and budget.

Both drivers minimize the n-dimensional Rastrigin function (global minimum 0 at x = 0)
with the same population size and the same number of model evaluations (individuals).
SimpleGADriver runs the per-individual model (vec_size = 1, one model run per
individual, 16-bit encoding per variable); GADriver runs the same component class
vectorized over the population (one model run per generation) and, as a third column, on
the per-individual model, which separates the algorithm from the vectorization gain.
Wall and CPU times (``time.process_time``, less sensitive to other jobs on a shared
machine) are medians over the seeds, ratios are SimpleGADriver's time over each driver's;
the objective is each run's best f (median over the seeds).

The one-component model computes the whole function in one component (an OpenMDAO run
costs ~0.1 ms, so the GA's own bookkeeping dominates); the group models assemble the same
function from one component per dimension and a sum (``n + 2`` systems: 12 and 22),
closer to the multi-component vehicle model, where a model run costs more.

The default run compares the 1-, 12- and 22-system models side by side in one process
(pop 100, 100 generations, 3 seeds) and prints one table of ratios.

Usage::

    python benchmarks/bench_ga.py                                   # all three models
    python benchmarks/bench_ga.py --configurations "1 component"    # one of them
    python benchmarks/bench_ga.py --quick                           # pop 40, 30 gens
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

import numpy as np

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import openmdao.api as om

from mdo_handling.ga import GADriver
from mdo_handling.ga.analytic import make_problem, make_rastrigin_group

MODELS = {
    # one component evaluating the whole function
    "single": (lambda drv, N, n: make_problem("rastrigin", drv, vec_size=N, n_var=n), "p"),
    # one component per dimension plus a sum: n + 2 systems, like a multi-component model
    "group": (lambda drv, N, n: make_rastrigin_group(drv, vec_size=N, n_var=n), "dv"),
}


def _objective(prob, model):
    return float(prob.get_val("p.f" if model == "single" else "sum.f")[0])


def run_simple_ga(model: str, n_var: int, pop: int, gen: int, seed: int):
    """SimpleGADriver on the per-individual model; returns (seconds, best f, evaluations)."""
    build, dv = MODELS[model]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        drv = om.SimpleGADriver(pop_size=pop, max_gen=gen, bits={f"{dv}.x": 16})
        drv._randomstate = seed  # seeds its initial Latin hypercube
        prob = build(drv, 1, n_var)
        # SimpleGADriver draws crossover and mutation from the legacy global generator
        np.random.seed(seed)  # noqa: NPY002
        t0, c0 = time.perf_counter(), time.process_time()
        prob.run_driver()
        dt, dc = time.perf_counter() - t0, time.process_time() - c0
    return dt, _objective(prob, model), drv._nfit, dc


def run_ga_driver(model: str, n_var: int, pop: int, budget: int, seed: int, vectorized: bool):
    """GADriver with ``budget`` evaluations (stall criterion off); (seconds, best f, evals)."""
    build, _ = MODELS[model]
    gen = int(np.ceil(budget / pop))
    drv = GADriver(vectorized=vectorized, pop_size=pop, max_gen=gen, seed=seed, disp=False,
                   stall_generations=gen + 1)
    prob = build(drv, pop if vectorized else 1, n_var)
    t0, c0 = time.perf_counter(), time.process_time()
    prob.run_driver()
    dt, dc = time.perf_counter() - t0, time.process_time() - c0
    return dt, float(drv.ga_result.best_f[0]), drv.ga_result.n_evaluations, dc


CONFIGURATIONS = {
    # label: (model, n_var); systems = 1 for "single", n_var + 2 for "group"
    "1 component": ("single", 5),
    "12 components": ("group", 10),
    "22 components": ("group", 20),
}


def compare(model: str, n_var: int, pop: int, gen: int, n_seeds: int, verbose: bool = True):
    """Run the three drivers on one model for each seed; return the per-seed rows."""
    rows = []
    for seed in range(n_seeds):
        s = run_simple_ga(model, n_var, pop, gen, seed)
        v = run_ga_driver(model, n_var, pop, s[2], seed, vectorized=True)
        p = run_ga_driver(model, n_var, pop, s[2], seed, vectorized=False)
        rows.append((seed, s, v, p))
        if verbose:
            print(f"  {model} n={n_var} seed {seed}: SimpleGA {s[0]:7.3f} s f={s[1]:.4g} "
                  f"({s[2]} evals) | GADriver vectorized {v[0]:7.3f} s f={v[1]:.4g} | "
                  f"per-individual {p[0]:7.3f} s f={p[1]:.4g}", flush=True)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small settings")
    ap.add_argument("--seeds", type=int, default=None)
    ap.add_argument("--configurations", nargs="+", choices=sorted(CONFIGURATIONS),
                    default=list(CONFIGURATIONS), metavar="LABEL",
                    help=f"models to compare, of {list(CONFIGURATIONS)}")
    args = ap.parse_args(argv)
    pop, gen, n_seeds = (40, 30, 2) if args.quick else (100, 100, 3)
    n_seeds = args.seeds or n_seeds
    results = {}
    for label in args.configurations:
        model, n_var = CONFIGURATIONS[label]
        results[label] = compare(model, n_var, pop, gen, n_seeds)

    def med(rows, i, j):
        return float(np.median([r[i][j] for r in rows]))

    print()
    print(f"Rastrigin, pop_size={pop}, {gen} SimpleGADriver generations (equal evaluation "
          f"budget for GADriver), {n_seeds} seeds, medians; ratio = SimpleGADriver time / "
          "GADriver time (CPU time: less sensitive to other jobs on the machine)")
    print(f"{'model':15s} {'n_var':>5s} {'SimpleGA CPU s':>14s} {'GADriver CPU s':>14s} "
          f"{'CPU ratio':>9s} {'wall ratio':>10s} {'per-ind. ratio':>14s} "
          f"{'SimpleGA f':>11s} {'GADriver f':>11s}")
    for label, rows in results.items():
        model, n_var = CONFIGURATIONS[label]
        print(f"{label:15s} {n_var:5d} {med(rows, 1, 3):14.3f} {med(rows, 2, 3):14.3f} "
              f"{med(rows, 1, 3) / med(rows, 2, 3):9.1f} "
              f"{med(rows, 1, 0) / med(rows, 2, 0):10.1f} "
              f"{med(rows, 1, 3) / med(rows, 3, 3):14.1f} "
              f"{med(rows, 1, 1):11.4g} {med(rows, 2, 1):11.4g}")


if __name__ == "__main__":
    main()
