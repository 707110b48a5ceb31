"""The parallel settings of the run in progress: local workers, or the MPI world.

:func:`mdo_handling.study.runner.run_study` enters :func:`executing` once per run; the
study kinds read :func:`current` when they distribute their units
(:func:`mdo_handling.parallel.units.run_units`). Outside a run the settings are serial.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from mdo_handling.schema import Problem, StudyError


@dataclass(frozen=True)
class Execution:
    """How a run distributes its independent units.

    Attributes
    ----------
    workers : int
        Local worker processes (1: in this process).
    comm : mpi4py.MPI.Comm or None
        The MPI world of a run started by ``mpirun`` with more than one rank, else None.
        When set, ``workers`` is 1: the ranks are the workers.
    """

    workers: int = 1
    comm: Any = None

    @property
    def ranks(self) -> int:
        """MPI ranks of the run (1 without MPI)."""
        return 1 if self.comm is None else int(self.comm.size)

    @property
    def rank(self) -> int:
        """This process's rank (0 without MPI)."""
        return 0 if self.comm is None else int(self.comm.rank)

    @property
    def root(self) -> bool:
        """Whether this process owns the run folder (rank 0, or the only process)."""
        return self.rank == 0

    def describe(self) -> dict[str, int]:
        """The settings as the provenance records them."""
        return {"workers": self.workers, "mpi_ranks": self.ranks}


_STACK: list[Execution] = []


def active() -> Execution | None:
    """The settings of the run in progress, None outside a run."""
    return _STACK[-1] if _STACK else None


def current() -> Execution:
    """The settings of the run in progress (serial outside a run)."""
    return _STACK[-1] if _STACK else Execution()


@contextlib.contextmanager
def executing(settings: Execution) -> Iterator[Execution]:
    """Make ``settings`` the current ones; a study run inside another keeps the outer ones."""
    if _STACK:
        yield _STACK[-1]
        return
    _STACK.append(settings)
    try:
        yield settings
    finally:
        _STACK.pop()


def check_workers(workers: Any) -> int:
    """Return ``workers`` as an int, or raise naming the option and its allowed values.

    Raises
    ------
    StudyError
        Unless ``workers`` is an integer of at least 1 (``--workers 0``, ``-2``, ``1.5``).
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise StudyError([Problem("--workers", None, "workers",
                                  f"{workers!r} is not allowed; give an integer of at least 1 "
                                  "(1 runs serially in this process, N uses N local worker "
                                  "processes)")])
    return workers


WORKERS_VARIABLE = "MDO_HANDLING_WORKERS"
"""Environment variable that sets the default of ``--workers`` (e.g. ``1`` on a shared node)."""


def default_workers() -> int:
    """The default of ``mdo-handling run --workers``.

    Under ``mpirun`` with several ranks, 1 (the ranks are the workers); else the value of
    ``MDO_HANDLING_WORKERS`` if set; else the number of cores this process may run on
    (``os.sched_getaffinity``, which honours a batch scheduler's CPU set; ``os.cpu_count``
    where it does not exist). A study with fewer units than workers starts only as many
    processes as it has units, and a study with one unit starts none.

    Raises
    ------
    StudyError
        If ``MDO_HANDLING_WORKERS`` is set to anything but an integer of at least 1.
    """
    from mdo_handling.parallel.mpi import launched_ranks

    if launched_ranks() > 1:
        return 1
    text = os.environ.get(WORKERS_VARIABLE)
    if text is not None:
        try:
            value = int(text)
        except ValueError:
            value = 0
        if value < 1:
            raise StudyError([Problem(WORKERS_VARIABLE, None, WORKERS_VARIABLE,
                                      f"{text!r} is not allowed; set it to an integer of at "
                                      "least 1 (the default number of local worker "
                                      "processes of `mdo-handling run`), or unset it")])
        return value
    affinity = getattr(os, "sched_getaffinity", None)
    return max(1, len(affinity(0)) if affinity else (os.cpu_count() or 1))


_UNIT_COMMS: list[Any] = []


@contextlib.contextmanager
def unit_communicator(comm: Any) -> Iterator[Any]:
    """Make ``comm`` the communicator of the unit being computed (its GA solves split their
    generations over its ranks, :func:`population_comm`)."""
    _UNIT_COMMS.append(comm)
    try:
        yield comm
    finally:
        _UNIT_COMMS.pop()


def problem_comm() -> Any:
    """The ``comm=`` of an ``om.Problem`` this package builds: None without MPI, else
    ``MPI.COMM_SELF``.

    Under ``mpirun`` (a run, or any process the launcher started) OpenMDAO gives a
    Problem ``MPI.COMM_WORLD`` by default; its setup is collective over the ranks (and a
    Problem on several ranks needs PETSc). The ranks of a run compute different units, so
    each Problem lives on its own rank; a GA splits its generations over the unit's ranks
    through the driver's ``population_comm`` (:func:`population_comm`).
    """
    from mdo_handling.parallel.mpi import launched_ranks, self_comm

    if current().comm is None and not _UNIT_COMMS and launched_ranks() <= 1:
        return None
    try:
        return self_comm()
    except ImportError:  # mpirun without mpi4py: OpenMDAO runs without MPI too
        return None


def population_comm() -> Any:
    """The ``comm=`` of a GA Problem: the current unit's communicator under MPI (the
    :class:`~mdo_handling.ga.GADriver` splits each generation over its ranks), else None."""
    if _UNIT_COMMS:
        return _UNIT_COMMS[-1]
    return problem_comm()


def work_comm() -> Any:
    """The ranks sharing the work at hand under MPI: the current unit's communicator, or
    the run's world outside units; None without MPI (or on one rank)."""
    comm = _UNIT_COMMS[-1] if _UNIT_COMMS else current().comm
    return comm if comm is not None and comm.size > 1 else None


def population_share(pop_size: int, comm: Any) -> int:
    """Model rows per rank for a generation of ``pop_size`` split over ``comm``
    (``ceil(pop_size / size)``; ``pop_size`` without a communicator)."""
    size = 1 if comm is None else int(comm.size)
    return -(-int(pop_size) // size)
