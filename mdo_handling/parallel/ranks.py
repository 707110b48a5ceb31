"""Units over MPI ranks (``mpirun -n K mdo-handling run STUDY``).

Every rank runs the same study code (SPMD); rank 0 alone owns the run folder, the others
write into scratch folders that are thrown away (:mod:`mdo_handling.study.runner`). For
the units of one :func:`~mdo_handling.parallel.units.run_units` call:

1. rank 0 says which units are still to compute (``--resume`` keeps finished ones) and
   every rank takes that list;
2. the ranks form ``G = min(K, units)`` groups (``comm.Split``, colour ``rank % G``);
   group ``g`` starts with unit ``g``, and a group that finishes a unit asks rank 0 for the
   next one not yet handed out (the first free group gets it, as in a local worker pool;
   rank 0 answers between its own progress lines). With more ranks than units a group has
   several ranks: its communicator is the unit's (:func:`~mdo_handling.parallel.execution.
   unit_communicator`), over which a GA solve splits its generations;
3. the first rank of each group sends its progress lines (non-blocking) and, per unit, the
   result and files to rank 0, which prints the lines between its own, writes the files
   and calls ``on_done``;
4. rank 0 broadcasts all results, so every rank continues the study identically.

Which group computes a unit does not change its result (each unit carries its own seed,
and a GA split over a group's ranks equals the one-rank solve).

A unit that fails on another rank is reported by rank 0 with the unit, the rank and the
error; the run is marked failed and ``mpirun`` ends the remaining ranks.
"""

from __future__ import annotations

import traceback
from collections.abc import Callable
from typing import Any

from mdo_handling.parallel.execution import unit_communicator
from mdo_handling.parallel.units import Unit, compute_detached, write_files
from mdo_handling.progress import Progress, active, using

TAG_LINE, TAG_STATUS, TAG_DONE, TAG_FAILED, TAG_REQUEST = 11, 12, 13, 14, 15
"""Message tags towards rank 0."""
TAG_ASSIGN = 16
"""Message tag of rank 0's answer to a request: the index of the next unit, or None."""


class RankRelay(Progress):
    """The progress of a group's first rank other than 0: lines go to rank 0."""

    def __init__(self, comm: Any):
        super().__init__(quiet=False)
        self.comm = comm
        self.requests: list[Any] = []

    def __call__(self, message: str) -> None:
        """Send a progress line to rank 0."""
        self._context = message.split(": objective")[0][:60]
        self.requests.append(self.comm.isend(message, dest=0, tag=TAG_LINE))

    def status(self, text: str, last: bool = False) -> None:
        """Send a GA status text to rank 0."""
        self.requests.append(self.comm.isend((text, last), dest=0, tag=TAG_STATUS))

    def close(self) -> None:
        """Wait until rank 0 has every message."""
        from mpi4py import MPI

        MPI.Request.Waitall(self.requests)
        self.requests.clear()


class Silent(Progress):
    """The progress of a group's other ranks (their lines duplicate the first rank's)."""

    def __init__(self):
        super().__init__(quiet=True)


class Collector:
    """Rank 0's side: receives the other ranks' messages and finished units."""

    def __init__(self, comm: Any, folder: Any, progress: Any, units: list[Unit],
                 on_done: Callable[[Unit, Any], None], groups: int):
        self.comm, self.folder, self.progress = comm, folder, progress
        self.units = {u.key: u for u in units}
        self.on_done = on_done
        self.results: dict[str, Any] = {}
        self.queue = list(range(groups, len(units)))  # units not yet handed out
        self.leaders_left = groups - 1  # other groups still to be told "no more units"

    def next_unit(self) -> int | None:
        """Hand out the next unit (its index), None when every unit is handed out."""
        return self.queue.pop(0) if self.queue else None

    def _handle(self, message: Any, tag: int, source: int) -> None:
        if tag == TAG_LINE:
            self.progress(message)
        elif tag == TAG_STATUS:
            status = getattr(self.progress, "status", None)
            if status is not None:
                status(*message)
        elif tag == TAG_DONE:
            key, result, files = message
            self.finish(self.units[key], result, files)
        elif tag == TAG_REQUEST:
            index = self.next_unit()
            self.leaders_left -= index is None
            self.comm.send(index, dest=source, tag=TAG_ASSIGN)
        elif tag == TAG_FAILED:
            key, text = message
            raise RuntimeError(f"unit {key!r} failed on MPI rank {source}:\n{text}")

    def finish(self, unit: Unit, result: Any, files: dict[str, bytes]) -> None:
        """Write a finished unit's files and hand its result to ``on_done``."""
        write_files(self.folder, unit, files)
        self.results[unit.key] = result
        self.on_done(unit, result)

    def drain(self) -> None:
        """Handle every message that has arrived (without waiting)."""
        from mpi4py import MPI

        status = MPI.Status()
        while self.comm.iprobe(source=MPI.ANY_SOURCE, tag=MPI.ANY_TAG, status=status):
            source, tag = status.Get_source(), status.Get_tag()
            self._handle(self.comm.recv(source=source, tag=tag), tag, source)

    def wait_for_all(self) -> None:
        """Receive until every unit's result is in and every other group has been told
        that no unit is left."""
        from mpi4py import MPI

        status = MPI.Status()
        while len(self.results) < len(self.units) or self.leaders_left > 0:
            message = self.comm.recv(source=MPI.ANY_SOURCE, tag=MPI.ANY_TAG, status=status)
            self._handle(message, status.Get_tag(), status.Get_source())


class DrainingProgress(Progress):
    """Rank 0's progress while it computes its own units: the run's progress, which first
    prints what the other ranks sent."""

    def __init__(self, inner: Any, collector: Collector):
        super().__init__(quiet=getattr(inner, "quiet", False))
        self.inner, self.collector = inner, collector

    def __call__(self, message: str) -> None:
        """Print the other ranks' lines, then ``message``."""
        self.collector.drain()
        self.inner(message)

    def generation(self, summary: Any, max_gen: int) -> None:
        """Print the other ranks' lines, then this rank's GA generation."""
        self.collector.drain()
        generation = getattr(self.inner, "generation", None)
        if generation is not None:
            generation(summary, max_gen)

    def status(self, text: str, last: bool = False) -> None:
        """Forward a status text to the run's progress."""
        status = getattr(self.inner, "status", None)
        if status is not None:
            status(text, last)

    def close(self) -> None:
        """The run's progress is closed by the run."""


def run_over_ranks(units: list[Unit], folder: Any, progress: Callable[[str], None],
                   on_done: Callable[[Unit, Any], None], comm: Any) -> dict[str, Any]:
    """Compute ``units`` over the ranks of ``comm`` (see the module); every rank returns
    all results."""
    keys = comm.bcast([u.key for u in units] if comm.rank == 0 else None, root=0)
    by_key = {u.key: u for u in units}
    missing = [k for k in keys if k not in by_key]
    if missing:
        raise RuntimeError(f"MPI rank {comm.rank} does not know the units {missing}")
    todo = [by_key[k] for k in keys]
    if not todo:
        return {}
    groups = min(comm.size, len(todo))
    colour = comm.rank % groups
    group = comm.Split(colour, comm.rank)  # rank 0 is the first rank of group 0
    try:
        if comm.rank == 0:
            results = _root(comm, group, colour, todo, folder, progress, on_done, groups)
        else:
            _other(comm, group, colour, todo)
            results = None
        return comm.bcast(results, root=0)
    finally:
        group.Free()


def _root(comm, group, index, todo, folder, progress, on_done, groups) -> dict[str, Any]:
    run_progress = active() or progress
    collector = Collector(comm, folder, run_progress, todo, on_done, groups)
    relay = DrainingProgress(run_progress, collector)
    with using(relay), unit_communicator(group):
        while index is not None:
            unit = todo[index]
            result, files = compute_detached(unit, relay)
            collector.finish(unit, result, files)
            collector.drain()  # the requests that came first get the next units first
            index = group.bcast(collector.next_unit(), root=0)
    collector.wait_for_all()
    return {u.key: collector.results[u.key] for u in todo}


def _other(comm, group, index, todo) -> None:
    first = group.rank == 0
    relay = RankRelay(comm) if first else Silent()
    with using(relay), unit_communicator(group):
        while index is not None:
            unit = todo[index]
            try:
                result, files = compute_detached(unit, relay)
            except Exception:
                if first:
                    relay.close()
                    comm.send((unit.key, traceback.format_exc()), dest=0, tag=TAG_FAILED)
                raise
            following = None
            if first:
                comm.send((unit.key, result, files), dest=0, tag=TAG_DONE)
                comm.send(None, dest=0, tag=TAG_REQUEST)
                following = comm.recv(source=0, tag=TAG_ASSIGN)
            index = group.bcast(following, root=0)
    relay.close()
