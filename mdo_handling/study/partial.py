"""The partial report of a run that did not finish (``mdo-handling report DIR``, issue 18).

A run interrupted (Ctrl-C, SIGTERM) or failed has no ``results.json``, but the units it
finished are in its folder (``concepts/<slug>.json`` of the concept kinds). The partial
report is the kind's own report of those units alone, opened by a banner that says the
run did not finish, which units finished and which did not, and how to continue it. Kinds
that keep no units (or a run that finished none) get a short report of the same banner
and the steps ``status.json`` lists.

``results.json`` is not written: the folder stays a run that did not finish, which
``--resume`` continues and whose full report ``mdo-handling report`` writes afterwards.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from mdo_handling.runfolder import RunFolder
from mdo_handling.schema import Problem, StudyError

UNFINISHED = ("interrupted", "failed", "running")
"""States of a run that has no results (``running``: a run killed outright, whose lock is
stale; a live run's lock refuses the report)."""


class CollectingFolder(RunFolder):
    """A run folder whose kind only collects the units an earlier run finished.

    A kind whose ``StudyKind.partial`` is true runs against this folder and, for every unit,
    keeps the finished one (:meth:`RunFolder.finished_unit`) or records it in
    :attr:`missing` instead of computing it; :attr:`kept` lists the units kept. Nothing is
    written to ``status.json``.
    """

    collect_only = True

    def __init__(self, root: str | Path):
        super().__init__(root, resuming=True)
        self.kept: list[str] = []
        self.missing: list[str] = []

    def step_done(self, step: str) -> None:
        """Not recorded: a partial report changes no step of the run."""

    def annotate(self, key: str, value: Any) -> None:
        """Not recorded (see :meth:`step_done`)."""


def banner_markdown(status: dict[str, Any], kept: list[str], missing: list[str],
                    run_dir: Path, study_file: str, units: bool = True) -> str:
    """The block quote that opens a partial report.

    ``units``: ``kept`` and ``missing`` name the kind's units (concepts); otherwise the kind
    keeps no units its report can show, ``kept`` are the steps ``status.json`` lists and
    the report waits for the whole run.
    """
    state = status.get("state", "unknown")
    reason = status.get("reason")
    why = f"{state}" + (f": {reason}" if reason else "")
    if units:
        done = ", ".join(kept) if kept else "none of its units"
        todo = ", ".join(missing) if missing else "the results of the whole study"
        total = len(kept) + len(missing)
        count = f" ({len(kept)} of {total})" if total else ""
        shown = ("Only the finished units are reported; findings that compare units are "
                 "not judged.")
    else:
        done = "the steps " + ", ".join(f"`{s}`" for s in kept) if kept else "no step"
        todo, count = "the results of the whole study", ""
        shown = "This kind's report needs the whole run, so it shows none of its results."
    return (f"> **partial report: the run did not finish** ({why}). Finished{count}: "
            f"{done}. Not finished: {todo}. {shown} Continue the run with `mdo-handling run "
            f"{Path(study_file).name} --out {run_dir.name} --resume`; then "
            "`mdo-handling report` writes the whole report.\n")


def _insert_after_title(text: str, block: str) -> str:
    head, sep, rest = text.partition("\n")
    if not head.startswith("#"):
        return block + "\n" + text
    return head + sep + "\n" + block + rest


def write_partial_report(run_dir: str | Path, expanded: dict[str, Any],
                         status: dict[str, Any]) -> Path:
    """Write the partial report of an unfinished run into ``run_dir``; return it.

    Parameters
    ----------
    run_dir : str or Path
        The run folder (its ``study.expanded.yaml`` read into ``expanded``).
    expanded : dict
        The expanded study of the run.
    status : dict
        The run's ``status.json`` (state one of :data:`UNFINISHED`).

    Raises
    ------
    StudyError
        If the state is not one of :data:`UNFINISHED` or the study kind is unknown.
    """
    from mdo_handling import provenance as prov
    from mdo_handling.progress import Progress
    from mdo_handling.reporting.html import write_report_html
    from mdo_handling.runfolder import RunLock
    from mdo_handling.study import KINDS, Study

    run_dir = Path(run_dir)
    state = status.get("state")
    if state not in UNFINISHED:
        raise StudyError([Problem(str(run_dir / "status.json"), None, "state",
                                  f"state {state!r}: a partial report is written for a run "
                                  f"that did not finish ({', '.join(UNFINISHED)})")])
    kind = KINDS.get(expanded.get("kind"))
    if kind is None or kind.report is None:
        raise StudyError([Problem(str(run_dir / "study.expanded.yaml"), None, "kind",
                                  f"no report for study kind {expanded.get('kind')!r}")])
    data = {k: v for k, v in expanded.items() if not str(k).startswith("_")}
    source = str(expanded.get("_source") or "study.yaml")
    provenance = status.get("provenance") if isinstance(status.get("provenance"),
                                                        dict) else None
    lock = RunLock(run_dir)  # refuses while a live run holds the folder
    lock.acquire()
    try:
        folder = CollectingFolder(run_dir)
        results = None
        if kind.partial:
            study = Study(file=Path(source), kind=kind.name, data=data,
                          profile=expanded.get("_profile"))
            collected = kind.run(study, folder, Progress(quiet=True))
            if folder.kept:
                results = {**collected, "partial": True}
        steps = [s.get("step") for s in status.get("steps", []) if isinstance(s, dict)]
        banner = (banner_markdown(status, folder.kept, folder.missing, run_dir, source)
                  if kind.partial else
                  banner_markdown(status, steps, [], run_dir, source, units=False))
        if results is not None:
            if provenance is not None:
                results = {"provenance": provenance, **results}
            kind.report(folder, results)
            text = folder.path("report.md").read_text(encoding="utf-8")
            if provenance is not None:
                text = prov.stamp_report(text, provenance)
        else:
            text = (f"# {kind.name} study: partial report\n\n"
                    + (prov.header_markdown(provenance) + "\n" if provenance else "")
                    + "The run kept no finished unit to report. Steps it finished "
                    "(`status.json`): " + (", ".join(f"`{s}`" for s in steps) or "none")
                    + ".\n")
        folder.write_text("report.md", _insert_after_title(text, banner))
        write_report_html(folder)
    finally:
        lock.release()
    return run_dir
