"""Populations of subsystem-level designs: bounds, model inputs and batched metrics.

A design is a row of values of some catalogue variables (``mdo_handling.variables``, in
the catalogue's units, e.g. ``mm`` or ``deg/N``); every other input of the vehicle-level
model keeps the vehicle file's value. The metrics of a population are computed by the
vehicle-level model (``components.vehicle_metrics.model.evaluate``, vectorized over the
population) in batches, then by each metric plugin's ``compute``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from openmdao.utils.units import convert_units

from components.vehicle_metrics.parameters import ALL_INPUTS
from mdo_handling.variables import DESIGN_VARIABLES, variable


def bounds(names: Sequence[str], which: str = "optimization") -> np.ndarray:
    """Return the ``(k, 2)`` bounds of catalogue variables.

    Parameters
    ----------
    names : sequence of str
        Catalogue ids.
    which : {"optimization", "doe"}
        Table 22's bounds (``lower``/``upper``) or Table 25's DOE range (``doe_range``).
    """
    if which not in ("optimization", "doe"):
        raise ValueError(f"bounds: which={which!r}; allowed: 'optimization', 'doe'")
    rows = []
    for name in names:
        v = variable(name)
        rows.append(v.doe_range if which == "doe" else (v.lower, v.upper))
    return np.array(rows, dtype=float)


def to_si(name: str, values: np.ndarray) -> np.ndarray:
    """Convert values of catalogue variable ``name`` to the model's SI input units."""
    units = DESIGN_VARIABLES[name].units
    si = ALL_INPUTS[name][0]
    values = np.asarray(values, dtype=float)
    if units is None or si is None or units == si:
        return values
    return convert_units(values, units, si)


def model_inputs(base: dict[str, np.ndarray], names: Sequence[str],
                 values: np.ndarray) -> dict[str, np.ndarray]:
    """Return the SI inputs of the model for designs ``values`` ``(N, k)`` of ``names``.

    ``base`` holds the vehicle's SI inputs, shape ``(1,)`` each (``Vehicle.model_inputs``).
    """
    values = np.atleast_2d(np.asarray(values, dtype=float))
    n = values.shape[0]
    if values.shape[1] != len(names):
        raise ValueError(f"designs have {values.shape[1]} columns for {len(names)} variables")
    p = {k: np.repeat(np.asarray(v, dtype=float).reshape(-1)[:1], n) for k, v in base.items()}
    for j, name in enumerate(names):
        p[name] = to_si(name, values[:, j])
    return p


@dataclass
class PopulationMetrics:
    """Metrics of a population.

    Attributes
    ----------
    ids : list of str
        Metric ids, the columns of ``values``.
    values : ndarray
        ``(N, M)`` metric values in each metric's units; ``nan`` where infeasible.
    infeasible : ndarray
        ``(N,)`` bool: the model flagged the design (reasons in ``reasons``).
    reasons : dict
        Check name -> ``(N,)`` bool.
    """

    ids: list[str]
    values: np.ndarray
    infeasible: np.ndarray
    reasons: dict[str, np.ndarray]

    def column(self, metric_id: str) -> np.ndarray:
        """Return one metric's values ``(N,)``."""
        return self.values[:, self.ids.index(metric_id)]


def evaluate_metrics(
    base: dict[str, np.ndarray], names: Sequence[str], values: np.ndarray,
    metrics: Sequence[Any], batch_size: int = 256,
    progress: Callable[[str], None] | None = None, workers: int = 1, comm: Any = None,
) -> PopulationMetrics:
    """Evaluate the metric plugins ``metrics`` for every design, in vectorized batches.

    Parameters
    ----------
    base : dict
        The vehicle's SI model inputs (``Vehicle.model_inputs()``).
    names : sequence of str
        Catalogue ids of the design columns.
    values : ndarray
        ``(N, k)`` designs in catalogue units.
    metrics : sequence
        Metric plugin objects (``id``, ``compute(responses)``).
    batch_size : int
        Designs per model evaluation (bounds the memory of the time responses).
    progress : callable, optional
        Called with a message after each batch.
    workers : int
        Processes evaluating batches in parallel (``fork``); 1 evaluates in this process.
        The result does not depend on it.
    comm : mpi4py.MPI.Comm, optional
        MPI ranks sharing the batches (batch ``b`` on rank ``b % size``, gathered on every
        rank; every rank of ``comm`` must call with the same designs). The result does not
        depend on it.
    """
    values = np.atleast_2d(np.asarray(values, dtype=float))
    n = values.shape[0]
    ids = [m.id for m in metrics]
    out = np.full((n, len(ids)), np.nan)
    bad = np.zeros(n, dtype=bool)
    reasons: dict[str, np.ndarray] = {}
    starts = list(range(0, n, batch_size))
    jobs = [(base, list(names), values[s:s + batch_size], list(metrics)) for s in starts]
    if comm is not None and comm.size > 1 and len(jobs) > 1:
        mine = [(b, _evaluate_batch(*jobs[b])) for b in range(comm.rank, len(jobs), comm.size)]
        gathered = dict(pair for part in comm.allgather(mine) for pair in part)
        _collect((gathered[b] for b in range(len(jobs))), starts, n, out, bad, reasons,
                 progress)
    elif workers > 1 and len(jobs) > 1:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        pool = ProcessPoolExecutor(max_workers=workers,
                                   mp_context=multiprocessing.get_context("fork"))
        with pool:
            blocks = pool.map(_evaluate_batch, *zip(*jobs, strict=True))
            _collect(blocks, starts, n, out, bad, reasons, progress)
    else:
        _collect(map(_evaluate_batch, *zip(*jobs, strict=True)) if jobs else [], starts, n,
                 out, bad, reasons, progress)
    return PopulationMetrics(ids, out, bad, reasons)


def _evaluate_batch(base: dict[str, np.ndarray], names: Sequence[str], values: np.ndarray,
                    metrics: Sequence[Any]) -> tuple[np.ndarray, np.ndarray, dict]:
    """Metrics ``(n, M)`` (``nan`` where infeasible), flags and reasons of one batch."""
    from components.vehicle_metrics.metric_values import metric_values
    from components.vehicle_metrics.model import evaluate

    responses = evaluate(model_inputs(base, names, values))
    computed = metric_values(metrics, responses, values.shape[0])
    block = np.column_stack([computed[m.id] for m in metrics])
    flagged = (responses["infeasible"] > 0.5) | ~np.all(np.isfinite(block), axis=1)
    reasons = {key[len("infeasible_"):]: flag > 0.5 for key, flag in responses.items()
               if key.startswith("infeasible_") and key != "infeasible_count"}
    return np.where(flagged[:, None], np.nan, block), flagged, reasons


def _collect(blocks, starts: list[int], n: int, out: np.ndarray, bad: np.ndarray,
             reasons: dict[str, np.ndarray], progress) -> None:
    for start, (block, flagged, why) in zip(starts, blocks, strict=True):
        stop = start + block.shape[0]
        out[start:stop] = block
        bad[start:stop] = flagged
        for key, flag in why.items():
            reasons.setdefault(key, np.zeros(n, dtype=bool))[start:stop] = flag
        if progress is not None:
            progress(f"evaluated {stop}/{n} designs")
