"""GA solves whose generations are split over the ranks of ``MPI.COMM_WORLD`` (a helper of
``tests/test_scale_out.py``, started as ``mpiexec -n K python tests/ga_split_case.py OUT``
or as a plain ``python`` process for the one-rank reference).

Writes ``OUT`` (``.npz``, rank 0 only): the final population, best design and objectives,
history values and Pareto set of three solves: single-objective Rastrigin with an odd
population (an uneven split) and an SLSQP polish (one-row evaluations), NSGA-II on ZDT1,
and the Pareto GA of case study 5 on the real vehicle model (NSGA-III, 20 metrics); and the
whole results (designs, history, evaluation counts) of a BMW concept by the vehicle ATC and
by the all-in-one GA, computed as one study unit on all ranks.
"""

from __future__ import annotations

import json
import sys

import numpy as np


def _world():
    from mdo_handling.parallel import mpi

    return mpi.world()


def _flatten(prefix: str, driver, out: dict[str, np.ndarray]) -> None:
    r = driver.ga_result
    out[f"{prefix}.population_x"] = r.population_x
    out[f"{prefix}.population_f"] = r.population_f
    out[f"{prefix}.population_cv"] = r.population_cv
    out[f"{prefix}.best_f"] = r.best_f
    out[f"{prefix}.pareto_f"] = r.pareto_f
    for name, value in r.best_design.items():
        out[f"{prefix}.best.{name}"] = np.asarray(value)
    out[f"{prefix}.history"] = np.array(json.dumps(r.history))  # repr: exact floats
    out[f"{prefix}.ranks"] = np.array(driver.population_split["ranks"])
    out[f"{prefix}.bytes_gathered"] = np.array(driver.population_split["bytes_gathered"])


def analytic(comm, out: dict[str, np.ndarray]) -> None:
    """Rastrigin (GA with polish) and ZDT1 (NSGA-II) on the analytic models."""
    from mdo_handling.ga import GADriver
    from mdo_handling.ga.analytic import make_problem
    from mdo_handling.parallel.execution import population_share, problem_comm

    for prefix, kind, pop, extra in (
        ("rastrigin", "rastrigin", 21, {"polish_method": "SLSQP", "polish_maxiter": 5}),
        ("zdt1", "zdt1", 20, {}),
    ):
        rows = population_share(pop, comm)
        driver = GADriver(vectorized=True, pop_size=pop, rows_per_run=rows, max_gen=8,
                          seed=11, disp=False, population_comm=comm, **extra)
        prob = make_problem(kind, driver, vec_size=rows, n_var=4, comm=problem_comm())
        prob.run_driver()
        _flatten(prefix, driver, out)


def vehicle(comm, out: dict[str, np.ndarray]) -> None:
    """Case study 5's Pareto GA (NSGA-III over the vehicle model's 20 metrics)."""
    from pathlib import Path

    from mdo_handling.pareto import build_problem
    from mdo_handling.population import evaluate_metrics
    from mdo_handling.registry import metric_definitions
    from mdo_handling.vehicle import load_vehicle

    studies = Path(__file__).resolve().parents[1] / "studies"
    vehicle = load_vehicle(studies / "vehicles" / "rwd_coupe_reference.yaml")
    base = vehicle.model_inputs()
    metrics = metric_definitions()
    reference = evaluate_metrics(base, [], np.zeros((1, 0)), metrics).values[0]
    names = ["steering_ratio", "tire_a3", "relaxation_length", "roll_steer_front",
             "lat_force_compliance_steer_front", "roll_stiffness_dist_front"]
    prob = build_problem(base, names, metrics, reference, "metrics", 20, comm=comm,
                         max_gen=2, seed=5)
    prob.run_driver()
    _flatten("vehicle", prob.driver, out)


CASCADE = {  # the BMW concept of case study 1 at a tiny budget, both methods
    "ga": {"pop_size": 7, "max_generations": 2, "stall_generations": 2, "target_maxiter": 2,
           "polish": "SLSQP", "polish_maxiter": 2},
    "level2": {"pop_size": 8, "max_generations": 1, "maxiter": 3},
    "atc": {"max_iter": 1, "initial_weight": 3.0},
    "all_in_one": {"pop_size": 7, "max_generations": 2, "polish_maxiter": 2},
}
BMW = {"kind": "goal",
       "targets": {"sporty": -0.207, "fun_to_drive": -0.4555, "comfort": -0.4965,
                   "safety": -0.30266666666666664},
       "weights": {"sporty": 0.2533803644914756, "fun_to_drive": 0.2721928277483833,
                   "comfort": 0.21457965902410348, "safety": 0.25984714873603765}}


def cascade(comm, out: dict[str, np.ndarray]) -> None:
    """The vehicle ATC (GA at both levels, odd level-1 population) and the all-in-one GA,
    as a study unit whose communicator is the world (``mpirun -n 2`` on one concept)."""
    import contextlib
    from pathlib import Path

    from mdo_handling.parallel.execution import unit_communicator
    from mdo_handling.vehicle.design import run_vehicle_design

    vehicle = Path(__file__).resolve().parents[1] / "studies" / "vehicles"
    section = {"vehicle": str(vehicle / "rwd_coupe_reference.yaml"), **CASCADE}
    unit = unit_communicator(comm) if comm is not None else contextlib.nullcontext()
    with unit:
        for method in ("atc", "all_in_one"):
            res = run_vehicle_design({**section, "method": method}, BMW, seed=2,
                                     progress=lambda line: None)
            res.pop("wall_time_s")
            out[f"{method}.result"] = np.array(json.dumps(res, sort_keys=True))
            out[f"{method}.ranks"] = np.array(1 if comm is None else comm.size)


def main(path: str) -> None:
    """Run the solves on the world's ranks; rank 0 writes ``path``."""
    comm = _world()
    out: dict[str, np.ndarray] = {}
    analytic(comm, out)
    vehicle(comm, out)
    cascade(comm, out)
    if comm is None or comm.rank == 0:
        np.savez(path, **out)


if __name__ == "__main__":
    main(sys.argv[1])
