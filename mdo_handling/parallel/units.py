"""Independent units of a study, run serially, over local processes or over MPI ranks.

A :class:`Unit` is one independent computation of a study (a concept of
``brand_concepts``): a module-level function, its arguments, the sub-folder it writes
and the progress line that announces it. :func:`run_units` computes the units with the
run's settings (:func:`mdo_handling.parallel.execution.current`):

* serially, in this process, writing its sub-folder directly (as before scale-out);
* over ``--workers N`` local processes (:mod:`mdo_handling.parallel.local`);
* over the ranks of ``mpirun -n K`` (:mod:`mdo_handling.parallel.ranks`).

In the parallel cases a unit writes into a private temporary folder; its files and its
result come back to the parent (rank 0), which alone writes the run folder (atomically,
through :class:`~mdo_handling.runfolder.RunFolder`) and prints the merged progress. The
unit's function is the same in every case and each unit carries its own seed, so the
results do not depend on where a unit ran.
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mdo_handling.parallel.execution import current


@dataclass(frozen=True)
class Unit:
    """One independent unit of a study.

    Attributes
    ----------
    key : str
        Unique name of the unit in its study (a concept's name).
    function : callable
        Module-level (picklable) ``function(*args, progress=..., folder=...)`` returning
        a picklable result; ``folder`` is a :class:`~mdo_handling.runfolder.RunFolder`
        (or None when ``subfolder`` is None), ``progress`` takes one message.
    args : tuple
        Positional arguments (picklable).
    subfolder : str or None
        The unit's folder relative to the run folder (``concepts/mini``; ``.``: the run
        folder itself), or None.
    announce : str
        Progress line printed when the unit starts (``concept 2/5: MINI (seed 42)``).
    label : str
        Prefix of the unit's own progress lines (``MINI``).
    kwargs : dict
        Further keyword arguments of ``function`` (picklable).
    """

    key: str
    function: Callable[..., Any]
    args: tuple = ()
    subfolder: str | None = None
    announce: str = ""
    label: str = ""
    kwargs: dict[str, Any] = field(default_factory=dict)


def run_units(units: Sequence[Unit], folder: Any, progress: Callable[[str], None],
              on_done: Callable[[Unit, Any], None]) -> dict[str, Any]:
    """Compute ``units``; call ``on_done(unit, result)`` in the parent as each finishes.

    Parameters
    ----------
    units : sequence of Unit
        The units still to compute (those kept by ``--resume`` left out by the caller).
    folder : RunFolder
        The run folder (the parent's; a scratch folder on ranks other than 0).
    progress : callable
        The run's progress.
    on_done : callable
        Writes a finished unit's result (called by the process owning the folder only).

    Returns
    -------
    dict
        Unit key -> result, in the order of ``units`` (on every MPI rank).
    """
    settings = current()
    if settings.comm is not None:
        from mdo_handling.parallel.ranks import run_over_ranks

        return run_over_ranks(list(units), folder, progress, on_done, settings.comm)
    if settings.workers > 1 and len(units) > 1:
        from mdo_handling.parallel.local import run_over_workers

        return run_over_workers(list(units), folder, progress, on_done, settings.workers)
    results = {}
    for unit in units:
        if unit.announce:
            progress(unit.announce)
        sub = folder_of(folder, unit)
        results[unit.key] = unit.function(*unit.args, progress=tagger(progress, unit),
                                          folder=sub, **unit.kwargs)
        on_done(unit, results[unit.key])
    return results


def prepare_units(n_units: int) -> None:
    """Get the run's local workers ready for ``n_units`` units while the caller does its
    serial work before them (:func:`mdo_handling.parallel.local.start_fork_server`);
    nothing when the units will run serially or over MPI ranks."""
    settings = current()
    if settings.comm is None and settings.workers > 1 and n_units > 1:
        from mdo_handling.parallel.local import start_fork_server

        start_fork_server()


def folder_of(folder: Any, unit: Unit) -> Any:
    """The :class:`RunFolder` of ``unit``'s sub-folder of ``folder`` (None without one)."""
    from mdo_handling.runfolder import RunFolder

    return None if unit.subfolder is None else RunFolder(Path(folder.root) / unit.subfolder)


def tagger(progress: Callable[[str], None], unit: Unit) -> Callable[[str], None]:
    """``progress`` with the unit's label in front of each message."""
    if not unit.label:
        return progress

    def tagged(message: str) -> None:
        progress(f"{unit.label}: {message}")

    return tagged


def compute_detached(unit: Unit, progress: Callable[[str], None]) -> tuple[Any,
                                                                           dict[str, bytes]]:
    """Compute ``unit`` in a private temporary folder; return its result and files.

    Used by worker processes and by MPI ranks: the files (relative path -> bytes) are
    written into the run folder by its owner (:func:`write_files`).
    """
    from mdo_handling.runfolder import RunFolder

    if unit.announce:
        progress(unit.announce)
    with tempfile.TemporaryDirectory(prefix="mdo-handling-unit-") as tmp:
        sub = None if unit.subfolder is None else RunFolder(tmp)
        result = unit.function(*unit.args, progress=tagger(progress, unit), folder=sub,
                               **unit.kwargs)
        files = {str(p.relative_to(tmp)): p.read_bytes()
                 for p in sorted(Path(tmp).rglob("*"))
                 if p.is_file() and not p.name.startswith(".")}
    return result, files


def write_files(folder: Any, unit: Unit, files: dict[str, bytes]) -> None:
    """Write a detached unit's files into its sub-folder of the run folder, atomically."""
    for rel, data in files.items():
        folder.write_bytes(rel if unit.subfolder == "." else f"{unit.subfolder}/{rel}", data)
