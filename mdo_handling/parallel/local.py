"""Units over local worker processes (``mdo-handling run STUDY --workers N``).

A :class:`concurrent.futures.ProcessPoolExecutor` on the ``forkserver`` start method
(``spawn`` where there is none): a worker is a fresh interpreter, never a fork of a parent
holding threads, open recorders or locks. Each worker computes a unit in a private
temporary folder (:func:`~mdo_handling.parallel.units.compute_detached`); its progress
lines and GA status lines travel through one queue to the parent, which prints them
between the results it collects, writes each finished unit's files and calls ``on_done``.
Workers ignore Ctrl-C: the parent, interrupted, ends them (by their process ids) and marks
the run interrupted, keeping the units that finished.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any

from mdo_handling.parallel.units import Unit, compute_detached, write_files
from mdo_handling.progress import Progress, using

POLL_S = 0.1
"""How often the parent looks for progress messages while the workers run."""

_QUEUE: Any = None


class Relay(Progress):
    """A worker's progress: every line and GA status goes to the parent's queue."""

    def __init__(self, queue: Any):
        super().__init__(quiet=False)
        self.queue = queue

    def __call__(self, message: str) -> None:
        """Send a progress line (it also becomes the context of the status line)."""
        self._context = message.split(": objective")[0][:60]
        self.queue.put(("line", message))

    def status(self, text: str, last: bool = False) -> None:
        """Send a GA status text (shown by the parent as its live line)."""
        self.queue.put(("status", text, last))

    def close(self) -> None:
        """Nothing to end: the parent owns the terminal."""


def _start_worker(queue: Any) -> None:
    """Worker initializer: keep the queue; leave Ctrl-C to the parent."""
    global _QUEUE
    _QUEUE = queue
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _compute(unit: Unit) -> tuple[Any, dict[str, bytes]]:
    relay = Relay(_QUEUE)
    with using(relay):
        return compute_detached(unit, relay)


PRELOAD = ("numpy", "scipy.optimize", "openmdao.api", "pymoo.core.problem",
           "mdo_handling.vehicle.all_in_one", "mdo_handling.pareto")
"""Modules the fork server imports once, so that every worker forked from it starts warm."""


def _context() -> Any:
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(["__main__", *PRELOAD])
    return ctx


def start_fork_server() -> None:
    """Start the workers' fork server now, without waiting for it.

    Its imports (:data:`PRELOAD`, about 1.3 s) then run on another core while the study
    does its serial work before the units (the reference vehicle), instead of after it;
    :func:`run_over_workers` forks its workers from the same server. Without the
    ``forkserver`` start method (``spawn``) there is nothing to start early.
    """
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return
    _context()
    from multiprocessing import forkserver

    forkserver.ensure_running()


def _drain(queue: Any, progress: Callable[[str], None]) -> None:
    while not queue.empty():
        message = queue.get()
        if message[0] == "line":
            progress(message[1])
        else:
            status = getattr(progress, "status", None)
            if status is not None:
                status(message[1], message[2])


def _end_workers(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and end the running workers (by their pids)."""
    pool.shutdown(wait=False, cancel_futures=True)
    terminate = getattr(pool, "terminate_workers", None)  # Python 3.14
    if terminate is not None:
        terminate()
        return
    for pid in list(getattr(pool, "_processes", {}) or {}):
        try:
            os.kill(pid, signal.SIGTERM)
        except ProcessLookupError:
            pass


def run_over_workers(units: list[Unit], folder: Any, progress: Callable[[str], None],
                     on_done: Callable[[Unit, Any], None], workers: int) -> dict[str, Any]:
    """Compute ``units`` on ``min(workers, len(units))`` processes (see the module)."""
    ctx = _context()
    queue = ctx.SimpleQueue()
    pool = ProcessPoolExecutor(max_workers=min(workers, len(units)), mp_context=ctx,
                               initializer=_start_worker, initargs=(queue,))
    results: dict[str, Any] = {}
    try:
        pending: dict[Future, Unit] = {pool.submit(_compute, u): u for u in units}
        while pending:
            done, _ = wait(pending, timeout=POLL_S, return_when=FIRST_COMPLETED)
            _drain(queue, progress)
            for future in done:
                unit = pending.pop(future)
                result, files = future.result()
                write_files(folder, unit, files)
                results[unit.key] = result
                on_done(unit, result)
        _drain(queue, progress)
    except BaseException:
        _end_workers(pool)
        raise
    pool.shutdown(wait=True)
    return {u.key: results[u.key] for u in units}
