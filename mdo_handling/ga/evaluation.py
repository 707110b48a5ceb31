"""Evaluate GA populations through an OpenMDAO model: a whole generation per run, or one by one.

A population of ``n`` individuals is cut into chunks of ``rows_per_run`` rows (the model's
population size when vectorized, 1 otherwise). A short last chunk is padded with copies of
its last row and the padded results are discarded, so the model always sees its fixed,
set-up population size.

Failed evaluations (an ``AnalysisError`` from the model, or any non-finite objective or
constraint value) are never passed on as NaN: the individual's objectives and constraints
are replaced by finite values and an extra inequality column ``evaluation_failed`` is set
to :data:`FAILED_VIOLATION`, so every constraint-handling rule ranks it behind any design
that evaluated.

Population split over MPI ranks: with a communicator of ``K`` ranks, the rows are cut into
the chunks one rank alone would evaluate per model run (``chunk_rows``, at most
``K x rows_per_run``); each rank evaluates one contiguous slice of every chunk
(:func:`row_slices`) on its own copy of the model, the slices' responses are gathered on
every rank (``allgather``), and the rest (failure filling, the GA's decisions) runs on the
whole population identically everywhere. A rank whose slice of a chunk is empty (a
one-row polish step) evaluates a copy of the chunk's last row, as the padding of a
one-rank run does, so every rank makes the same model runs as a one-rank run of
``chunk_rows`` rows: ``n_model_runs`` is that count on every rank, and a model counting
its runs (the ATC's penalty) counts alike everywhere. A row's responses do not depend on
the rows evaluated beside it (the model is vectorized row by row; for the vehicle model
``tests/test_time_response_modal.py`` checks it bit for bit), so the gathered population
equals the one-rank evaluation bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from openmdao.core.analysis_error import AnalysisError

from mdo_handling.ga.layout import GenomeLayout

FAILED_VIOLATION = 1.0e12
"""Constraint violation assigned to an individual whose evaluation failed."""


@dataclass
class Evaluation:
    """Responses of ``n`` individuals.

    Attributes
    ----------
    F : ndarray, shape (n, n_obj)
        Driver-scaled objectives (always minimized).
    G : ndarray, shape (n, n_ieq + 1)
        Inequality constraints ``<= 0``; the last column flags failed evaluations.
    H : ndarray, shape (n, n_eq)
        Equality constraints ``= 0``.
    F_model : ndarray, shape (n, n_obj)
        Objectives in model units (no driver scaling).
    C_model : ndarray, shape (n, n_con)
        Constraint values in model units, columns as ``layout.con_blocks``.
    failed : ndarray of bool, shape (n,)
        Individuals whose evaluation failed.
    """

    F: np.ndarray
    G: np.ndarray
    H: np.ndarray
    F_model: np.ndarray
    C_model: np.ndarray
    failed: np.ndarray


class ModelEvaluator:
    """Evaluates genome rows on the driver's model.

    Parameters
    ----------
    driver : openmdao.core.driver.Driver
        The driver owning the model (its design-variable vector and response getters).
    layout : GenomeLayout
        Column layout; ``layout.rows`` individuals per model run.
    comm : mpi4py.MPI.Comm, optional
        Ranks sharing each population (every rank holds the same driver and model); None
        evaluates every row here.
    chunk_rows : int, optional
        With ``comm``: the rows of one model run of a one-rank solve, which the ranks share
        (default and upper limit ``comm.size * layout.rows``).
    """

    def __init__(self, driver, layout: GenomeLayout, comm=None, chunk_rows: int | None = None):
        self.driver = driver
        self.layout = layout
        self.comm = comm if comm is not None and comm.size > 1 else None
        ranks = 1 if self.comm is None else int(self.comm.size)
        self.chunk_rows = min(int(chunk_rows or ranks * layout.rows), ranks * layout.rows)
        self.n_model_runs = 0
        self.n_evaluations = 0
        self.bytes_gathered = 0

    def __call__(self, X: np.ndarray) -> Evaluation:
        """Evaluate the rows of ``X`` (driver-scaled genome, shape ``(n, n_var)``)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        n = X.shape[0]
        if self.comm is None:
            F, G, H, Fm, Cm, failed = self._evaluate(X)
        else:
            F, G, H, Fm, Cm, failed = self._evaluate_split(X)
        self.n_evaluations += n
        G[failed, -1] = FAILED_VIOLATION
        for arr in (F, G, H, Fm, Cm):
            bad = ~np.isfinite(arr)
            if bad.any():
                good = arr[np.isfinite(arr)]
                arr[bad] = good.max() if good.size else 0.0
        return Evaluation(F, G, H, Fm, Cm, failed)

    def _evaluate_split(self, X: np.ndarray) -> tuple[np.ndarray, ...]:
        """This rank's slice of every chunk of ``X`` evaluated here (one model run per
        chunk), the others gathered from their ranks."""
        comm = self.comm
        if X.shape[0] == 0:
            return self._evaluate(X)
        mine = []
        for start in range(0, X.shape[0], self.chunk_rows):
            chunk = X[start:start + self.chunk_rows]
            a, b = row_slices(chunk.shape[0], comm.size)[comm.rank]
            # an empty slice computes the chunk's last row (the padding of a one-rank run)
            res = self._evaluate(chunk[a:b] if b > a else chunk[-1:])
            mine.append(tuple(r[:b - a] for r in res))
        parts = comm.allgather(mine)
        self.bytes_gathered += sum(int(a.nbytes) for part in parts for chunk in part
                                   for a in chunk)
        return tuple(np.concatenate([part[c][k] for c in range(len(mine)) for part in parts])
                     for k in range(6))

    def _evaluate(self, X: np.ndarray) -> tuple[np.ndarray, ...]:
        """Raw responses of the rows of ``X`` (no failure filling), in chunks of the model's
        population size."""
        lay, rows = self.layout, self.layout.rows
        n = X.shape[0]
        F = np.empty((n, lay.n_obj))
        G = np.zeros((n, lay.n_ieq + 1))
        H = np.empty((n, lay.n_eq))
        Fm = np.empty((n, lay.n_obj))
        Cm = np.empty((n, lay.n_con))
        failed = np.zeros(n, dtype=bool)
        for start in range(0, n, rows):
            chunk = X[start:start + rows]
            m = chunk.shape[0]
            if m < rows:
                chunk = np.vstack([chunk, np.repeat(chunk[-1:], rows - m, axis=0)])
            res = self._run(chunk)
            sl = slice(start, start + m)
            F[sl], G[sl, :-1], H[sl], Fm[sl], Cm[sl], failed[sl] = (r[:m] for r in res)
        return F, G, H, Fm, Cm, failed

    def _run(self, chunk: np.ndarray):
        drv, lay = self.driver, self.layout
        dv_vec = drv._vectors["design_var"]
        dv_vec.set_data(lay.to_driver_vector(chunk), driver_scaling=True)
        drv._set_design_vars(driver_scaling=True)
        ok = True
        try:
            drv._run_solve_nonlinear()
        except AnalysisError:
            drv._problem().model._clear_iprint()
            ok = False
        self.n_model_runs += 1
        F = lay.split_rows(drv.get_objective_values(), lay.obj_blocks, lay.n_obj)
        Fm = lay.split_rows(drv.get_objective_values(driver_scaling=False), lay.obj_blocks,
                            lay.n_obj)
        if lay.n_con:
            G, H = lay.constraint_rows(drv.get_constraint_values())
            Cm = lay.split_rows(drv.get_constraint_values(driver_scaling=False),
                                lay.con_blocks, lay.n_con)
        else:
            G, H, Cm = (np.zeros((lay.rows, 0)) for _ in range(3))
        failed = ~(np.all(np.isfinite(F), axis=1) & np.all(np.isfinite(G), axis=1)
                   & np.all(np.isfinite(H), axis=1))
        if not ok:
            failed[:] = True
        return F, G, H, Fm, Cm, failed


def row_slices(n: int, size: int) -> list[tuple[int, int]]:
    """Contiguous ``(start, stop)`` row ranges of ``n`` rows over ``size`` ranks.

    The first ``n % size`` ranks get one row more (``numpy.array_split``'s rule); a rank
    may get none.
    """
    base, extra = divmod(int(n), int(size))
    bounds = np.cumsum([0] + [base + (r < extra) for r in range(size)])
    return [(int(bounds[r]), int(bounds[r + 1])) for r in range(size)]
