"""What a GA run leaves behind: best design, history, Pareto set, final population, files."""

from __future__ import annotations

import csv
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

from mdo_handling.atomic import write_atomic


@dataclass
class GAResult:
    """Result of one :class:`~mdo_handling.ga.driver.GADriver` run.

    Design values are in model units (no driver scaling), one row per individual:
    ``{design variable name: (n, k)}``; objectives ``{name: (n, m)}`` and constraint
    values ``{name: (n, c)}`` likewise. ``population_x``/``population_f`` are the final
    population in the driver-scaled genome space, best first, ready for a warm start.

    Attributes
    ----------
    best_design, best_objectives, best_constraints : dict
        The best individual (single objective) or the compromise Pareto member (the one
        closest to the ideal point in range-normalized objectives) as ``(1, k)`` rows.
    best_f : ndarray
        Driver-scaled objective vector of that individual.
    feasible : bool
        Whether that individual satisfies every constraint.
    pareto_designs, pareto_objectives, pareto_constraints : dict
        Multi-objective: the whole first non-dominated front of the final population
        (:func:`first_front`: the feasible designs no other feasible design of the final
        population dominates; if none is feasible, the non-dominated designs of least
        violation), one row per distinct design, sorted by the first objective. This is
        not pymoo's ``algorithm.opt``, which for NSGA-III is only the front members
        nearest the reference directions. Single objective: the best individual.
    pareto_f : ndarray
        Driver-scaled objectives of the Pareto set, ``(n, n_obj)``.
    history : list of dict
        One summary per generation (see ``docs/ga.md``).
    population_x, population_f, population_cv : ndarray
        Final population (driver-scaled genome), objectives and constraint violations.
    n_generations, n_evaluations, n_model_runs : int
        Generations run, individuals evaluated, model runs made.
    stop_reason : str
        ``"max_gen"`` or ``"stall"`` (function tolerance over the stall generations).
    algorithm : str
        ``"ga"``, ``"nsga2"`` or ``"nsga3"``.
    seed : int or None
        The seed of the run.
    polish : dict or None
        Polish outcome (method, accepted, f_before, f_after, feasible, n_evaluations).
    """

    best_design: dict
    best_objectives: dict
    best_constraints: dict
    best_f: np.ndarray
    feasible: bool
    pareto_designs: dict
    pareto_objectives: dict
    pareto_constraints: dict
    pareto_f: np.ndarray
    history: list
    population_x: np.ndarray
    population_f: np.ndarray
    population_cv: np.ndarray
    n_generations: int
    n_evaluations: int
    n_model_runs: int
    stop_reason: str
    algorithm: str
    seed: int | None
    polish: dict | None = None
    files: dict = field(default_factory=dict)


def first_front(F: np.ndarray, cv: np.ndarray, X: np.ndarray | None = None) -> np.ndarray:
    """Indices of the first front of a set of designs under Deb's feasibility rules.

    With at least one feasible row (``cv <= 0``) the front is the feasible rows that no
    other feasible row dominates: what pymoo's NSGA-II and NSGA-III survivals rank first
    (``split_by_feasibility``, then non-dominated sorting of the feasible part). Otherwise
    it is the rows of least violation (pymoo ranks infeasible rows by violation alone),
    of which those no other dominates (ties of violation resolved by dominance, as in
    Deb's constrained domination). The sorting is pymoo's own ``NonDominatedSorting``.

    Parameters
    ----------
    F : ndarray, shape (n, n_obj)
        Objectives (minimized).
    cv : ndarray, shape (n,)
        Total constraint violation, ``<= 0`` where feasible.
    X : ndarray, shape (n, n_var), optional
        Genome rows; when given, a design that occurs more than once keeps its first row.

    Returns
    -------
    ndarray of int
        Row indices into ``F``, sorted by the first objective (stable, so ties keep the
        input order). With one objective: the single best row (first on ties).
    """
    F = np.asarray(F, dtype=float)
    cv = np.asarray(cv, dtype=float).reshape(-1)
    if F.shape[0] == 0:
        return np.zeros(0, dtype=int)
    feasible = np.flatnonzero(cv <= 0.0)
    pool = feasible if feasible.size else np.flatnonzero(cv == cv.min())
    if F.shape[1] == 1:
        return pool[[int(np.argmin(F[pool, 0]))]]
    front = np.sort(pool[NonDominatedSorting().do(F[pool], only_non_dominated_front=True)])
    if X is not None:
        _, first = np.unique(np.asarray(X)[front], axis=0, return_index=True)
        front = front[np.sort(first)]
    return front[np.argsort(F[front, 0], kind="stable")]


def _columns(prefix: str, values: dict) -> tuple[list[str], list[np.ndarray]]:
    names, cols = [], []
    for name, arr in values.items():
        arr = np.asarray(arr, dtype=float)
        arr = arr.reshape(arr.shape[0], -1)
        for j in range(arr.shape[1]):
            names.append(f"{prefix}{name}" + (f"[{j}]" if arr.shape[1] > 1 else ""))
            cols.append(arr[:, j])
    return names, cols


def _csv_text(header: list[str], rows) -> str:
    from io import StringIO

    buf = StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    return buf.getvalue()


def write_run_folder(result: GAResult, folder: str | os.PathLike, prefix: str = "ga") -> dict:
    """Write ``<prefix>_history.csv``, ``<prefix>_pareto.csv`` and ``<prefix>_best.json``.

    Columns of the Pareto table are ``dv:<name>[j]``, ``obj:<name>[j]``, ``con:<name>[j]``
    in model units. Files are written atomically. Returns ``{kind: path}``.
    """
    folder = Path(folder)
    files = {}
    if result.history:
        keys = list(result.history[0])
        rows = [[json.dumps(h[k]) if isinstance(h[k], list) else h[k] for k in keys]
                for h in result.history]
        files["history"] = folder / f"{prefix}_history.csv"
        write_atomic(files["history"], _csv_text(keys, rows))
    header, cols = [], []
    for pre, vals in (("dv:", result.pareto_designs), ("obj:", result.pareto_objectives),
                      ("con:", result.pareto_constraints)):
        h, c = _columns(pre, vals)
        header += h
        cols += c
    files["pareto"] = folder / f"{prefix}_pareto.csv"
    rows = np.column_stack(cols).tolist() if cols else []
    write_atomic(files["pareto"], _csv_text(header, [[repr(v) for v in r] for r in rows]))
    best = {
        "algorithm": result.algorithm, "seed": result.seed, "stop_reason": result.stop_reason,
        "n_generations": result.n_generations, "n_evaluations": result.n_evaluations,
        "n_model_runs": result.n_model_runs, "feasible": result.feasible,
        "best_design": {k: np.asarray(v).tolist() for k, v in result.best_design.items()},
        "best_objectives": {k: np.asarray(v).tolist()
                            for k, v in result.best_objectives.items()},
        "best_constraints": {k: np.asarray(v).tolist()
                             for k, v in result.best_constraints.items()},
        "polish": result.polish,
    }
    files["best"] = folder / f"{prefix}_best.json"
    write_atomic(files["best"], json.dumps(best, indent=2) + "\n")
    return {k: str(v) for k, v in files.items()}
