"""MPI for a run started by ``mpirun``: detection, communicators, and the error without it.

mpi4py is optional (``pip install "mdo-handling[mpi]"`` installs it with the ``mpich``
wheel, so no system MPI is needed). A process started by ``mpirun -n K`` with ``K > 1``
sees the launcher's environment (``PMI_SIZE`` for MPICH and Intel MPI,
``OMPI_COMM_WORLD_SIZE`` for Open MPI, ...); without mpi4py such a run would silently run
``K`` serial copies into one folder, so :func:`world` refuses it with a message that says
what to install. A single process (``mpirun -n 1`` or no launcher) runs as today.
"""

from __future__ import annotations

import os
from typing import Any

SIZE_VARIABLES = ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "MPI_LOCALNRANKS", "MV2_COMM_WORLD_SIZE")
"""Environment variables in which MPI launchers announce the number of ranks."""


class MPIUnavailableError(RuntimeError):
    """Started by ``mpirun`` with several ranks, but mpi4py cannot be imported."""


def launched_ranks() -> int:
    """The number of ranks the MPI launcher announced (1 when not started by ``mpirun``)."""
    for name in SIZE_VARIABLES:
        value = os.environ.get(name, "")
        if value.isdigit():
            return int(value)
    return 1


def world() -> Any:
    """Return ``MPI.COMM_WORLD`` of a run with more than one rank, else None.

    Raises
    ------
    MPIUnavailableError
        If the launcher started several ranks and mpi4py is not installed.
    """
    ranks = launched_ranks()
    if ranks <= 1:
        return None
    try:
        from mpi4py import MPI
    except ImportError as exc:
        raise MPIUnavailableError(
            f"started by mpirun with {ranks} ranks, but mpi4py is not installed ({exc}); "
            "install the MPI extra, `python -m pip install \"mdo-handling[mpi]\"` (mpi4py "
            "and the mpich wheel), or run without mpirun (`--workers N` for local "
            "processes)") from None
    comm = MPI.COMM_WORLD
    return comm if comm.size > 1 else None


def world_rank() -> int:
    """This process's rank in ``MPI.COMM_WORLD`` when mpi4py is in use (else 0)."""
    import sys

    mpi = sys.modules.get("mpi4py.MPI")
    return 0 if mpi is None else int(mpi.COMM_WORLD.rank)


def self_comm() -> Any:
    """``MPI.COMM_SELF`` (one rank), for Problems that must not span the world."""
    from mpi4py import MPI

    return MPI.COMM_SELF
