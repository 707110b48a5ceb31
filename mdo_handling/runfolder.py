"""One run folder per run; every file written atomically; a status file says what finished.

Layout (DESIGN.md §3): ``study.expanded.yaml``, ``results.json``, ``tables/*.csv|md``,
``figures/*.png``, ``cases.sql`` (recorder), ``history.csv``, ``report.md`` and
``status.json``. A file is first written under a temporary name in the same folder and then
renamed, so an interrupted run never leaves a half-written file; ``status.json`` lists the
steps that finished and ends with ``"state": "finished"`` (or ``"interrupted"`` /
``"failed"`` with the reason).
"""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
import socket
import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mdo_handling import strict_json
from mdo_handling.atomic import write_atomic
from mdo_handling.reporting.tables import markdown_table
from mdo_handling.schema import Problem, StudyError

__all__ = ["LOCK_NAME", "RunFolder", "RunLock", "Terminated", "open_run_folder",
           "write_atomic"]

LOCK_NAME = ".lock"
"""The lock file of a run folder being written (JSON: pid, host, started)."""

STALE_UNREADABLE_LOCK_S = 30.0
"""A lock file without readable content older than this is stale (its writer died)."""


class Terminated(KeyboardInterrupt):
    """The run was stopped by a signal other than Ctrl-C (SIGTERM); handled like Ctrl-C."""


def _refuse(root: Path, message: str) -> StudyError:
    return StudyError([Problem(str(root), None, "--out", message)])


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # a process of another user
        return True
    return True


class RunLock:
    """The lock file that keeps a second run out of a run folder.

    Created with ``O_EXCL`` (atomic on local and NFSv3+ file systems), it holds the holder's
    pid, host and start time. A lock whose holder is gone (same host, no such process; or
    an unreadable lock older than :data:`STALE_UNREADABLE_LOCK_S`) is stale and taken over.
    """

    def __init__(self, root: Path):
        self.path = Path(root) / LOCK_NAME
        self.info = {"pid": os.getpid(), "host": socket.gethostname(), "started": _now()}
        self.taken_over: dict[str, Any] | None = None

    def _holder(self) -> dict[str, Any] | None:
        """The current holder, or None if the lock is stale (or gone)."""
        try:
            text = self.path.read_text(encoding="utf-8")
            age = time.time() - self.path.stat().st_mtime
        except FileNotFoundError:
            return None
        try:
            holder = json.loads(text)
            pid, host = int(holder["pid"]), str(holder["host"])
        except (ValueError, KeyError, TypeError):
            return None if age > STALE_UNREADABLE_LOCK_S else {"pid": "?", "host": "?",
                                                               "started": "just now"}
        if host == self.info["host"] and not _pid_alive(pid):
            self.taken_over = holder
            return None
        return holder

    def acquire(self) -> None:
        """Take the lock, or raise :class:`StudyError` naming its live holder."""
        for _ in range(3):
            try:
                fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            except FileExistsError:
                holder = self._holder()
                if holder is not None:
                    raise _refuse(self.path.parent, (
                        f"another run (pid {holder.get('pid')} on {holder.get('host')}, "
                        f"since {holder.get('started')}) is writing into this folder; wait "
                        "for it to end or choose another --out (if that run no longer "
                        f"exists, delete {self.path})")) from None
                self.path.unlink(missing_ok=True)
                continue
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                json.dump(self.info, fh)
            return
        raise _refuse(self.path.parent, f"cannot take the lock {self.path}")

    def release(self) -> None:
        """Remove the lock if it is still ours."""
        try:
            if json.loads(self.path.read_text(encoding="utf-8")).get("pid") == os.getpid():
                self.path.unlink()
        except (OSError, ValueError):
            pass


def _round_trip(payload: Any) -> Any:
    """``payload`` as it reads back from ``study.expanded.yaml`` (with our loader's rules)."""
    from mdo_handling.documents import dump_yaml, parse_text

    return parse_text(dump_yaml(payload))


def _previous_run(root: Path) -> tuple[dict[str, Any], dict[str, Any]] | None:
    """The expanded study and status of the run in ``root``; None if it holds no run."""
    from mdo_handling.documents import read_yaml

    expanded_file = root / "study.expanded.yaml"
    if not expanded_file.is_file():
        return None
    try:
        expanded, _ = read_yaml(expanded_file)
    except StudyError:
        return None
    if not isinstance(expanded, dict) or "_source" not in expanded:
        return None
    status_file = root / "status.json"
    try:
        status = json.loads(status_file.read_text(encoding="utf-8"))
        if not isinstance(status, dict):
            raise ValueError("not a JSON object")
    except FileNotFoundError:
        status = {"state": "unknown (no status.json)"}
    except (OSError, ValueError) as exc:
        status = {"state": "unknown", "corrupt": f"{status_file}: {exc}"}
    return expanded, status


def _differences(old: Mapping[str, Any], new: Mapping[str, Any], prefix: str = "") -> list[str]:
    keys = [k for k in dict.fromkeys([*old, *new]) if old.get(k) != new.get(k)]
    out = []
    for k in keys:
        a, b = old.get(k), new.get(k)
        if isinstance(a, dict) and isinstance(b, dict):
            out += _differences(a, b, f"{prefix}{k}.")
        else:
            out.append(f"{prefix}{k}")
    return out


def open_run_folder(root: str | Path, expanded: Mapping[str, Any], *, resume: bool = False,
                    force: bool = False) -> RunFolder:
    """Prepare the run folder of a run and lock it; refuse one that would be corrupted.

    Parameters
    ----------
    root : str or Path
        The ``--out`` folder. An empty string is refused (it would be the current folder).
    expanded : mapping
        The expanded study the run writes as ``study.expanded.yaml`` (with ``_source``).
    resume : bool
        Continue the interrupted or failed run of the same study in ``root``: its finished
        units are kept. The study, profile and seed must be those of that run.
    force : bool
        Empty ``root`` first when it holds a run of the same study.

    Raises
    ------
    StudyError
        For an ``--out`` that is a file, not empty and not a run of this study, a run of
        this study without ``--resume``/``--force``, a ``--resume`` with other settings or a
        corrupt ``status.json``, or a folder another live run holds.
    """
    if str(root).strip() == "":
        raise _refuse(Path("''"), "an empty --out would write into the current folder; give "
                      "a folder name")
    root = Path(root)
    if root.exists() and not root.is_dir():
        raise _refuse(root, "exists and is not a folder")
    try:
        root.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _refuse(root, f"cannot create the folder: {exc.strerror or exc}") from None
    lock = RunLock(root)
    lock.acquire()
    try:
        resuming = _check_contents(root, expanded, resume, force)
    except BaseException:
        lock.release()
        raise
    folder = RunFolder(root, resuming=resuming)
    folder.lock = lock
    return folder


def _check_contents(root: Path, expanded: Mapping[str, Any], resume: bool, force: bool
                    ) -> bool:
    """Refuse what :func:`open_run_folder` refuses; empty for ``force``; True if resuming."""
    contents = [p for p in root.iterdir() if p.name != LOCK_NAME]
    if not contents:
        return False
    previous = _previous_run(root)
    if previous is None:
        raise _refuse(root, "is not empty and holds no run (no readable study.expanded.yaml);"
                      " refusing to write into it: choose a new or empty folder")
    old, status = previous
    new = _round_trip(dict(expanded))
    if (old.get("_source"), old.get("kind")) != (new.get("_source"), new.get("kind")):
        raise _refuse(root, f"holds a {old.get('kind')!r} run of {old.get('_source')}, not of "
                      f"this study ({new.get('_source')}); choose another --out")
    state = status.get("state")
    if force:
        for p in contents:
            shutil.rmtree(p) if p.is_dir() and not p.is_symlink() else p.unlink()
        return False
    if not resume:
        raise _refuse(root, f"holds a run of this study (state: {state}); use --resume to "
                      "continue it or --force to start it over")
    if "corrupt" in status:
        raise _refuse(root, f"cannot resume: {status['corrupt']}; use --force to start over")
    changed = _differences(old, new)
    if changed:
        raise _refuse(root, "cannot resume: the study differs from that run's in "
                      f"{', '.join(changed[:5])}; --resume needs the same study, profile "
                      "and seed (or use --force to start over)")
    return True


def _csv_cell(value: Any) -> Any:
    """A CSV cell: booleans as yes/no (as :func:`reporting.numbers.cell`), the rest as it is."""
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    return value


class RunFolder:
    """A run's output folder.

    Parameters
    ----------
    root : Path
        The folder; created if needed. A run opens its folder with
        :func:`open_run_folder` (checks and lock); sub-folders of a run are plain.
    resuming : bool
        The run continues an earlier one in this folder: its kind keeps the finished units
        it finds (:meth:`finished_unit`).
    """

    def __init__(self, root: str | Path, resuming: bool = False):
        self.root = Path(root)
        self.root.mkdir(parents=True, exist_ok=True)
        self.resuming = resuming
        self.lock: RunLock | None = None
        self._status: dict[str, Any] = {"state": "running", "started": _now(), "steps": []}
        previous = previous_status(self.root)
        if previous is not None:
            self._status["previous_state"] = previous.get("state")
            if resuming:
                self._status["resumed"] = True
                self._status["steps"] = [s for s in previous.get("steps", [])
                                         if isinstance(s, dict)]

    def path(self, name: str) -> Path:
        """Return the path of ``name`` inside the folder."""
        return self.root / name

    def write_text(self, name: str, text: str) -> Path:
        """Write a text file atomically."""
        return write_atomic(self.path(name), text)

    def write_bytes(self, name: str, data: bytes) -> Path:
        """Write a binary file atomically."""
        return write_atomic(self.path(name), data)

    def write_json(self, name: str, payload: Any) -> Path:
        """Write strict JSON (numpy arrays as lists, non-finite numbers as null) atomically."""
        return self.write_text(name, strict_json.dumps(payload, indent=2) + "\n")

    def finished_unit(self, name: str) -> Any:
        """The JSON of a unit (``concepts/bmw.json``) an earlier run finished, when resuming.

        None when not resuming, or the file is missing or unreadable (then the unit is
        computed again).
        """
        if not self.resuming:
            return None
        try:
            return self.read_json(name)
        except (OSError, ValueError):
            return None

    def read_json(self, name: str) -> Any:
        """Read a JSON file of the folder."""
        return json.loads(self.path(name).read_text(encoding="utf-8"))

    def write_yaml(self, name: str, payload: Any) -> Path:
        """Write YAML atomically."""
        from mdo_handling.documents import dump_yaml

        return self.write_text(name, dump_yaml(payload))

    def write_table(self, stem: str, headers: Sequence[str], rows: Iterable[Sequence[Any]],
                    digits: int = 4) -> tuple[Path, Path]:
        """Write ``tables/<stem>.csv`` and ``tables/<stem>.md``."""
        rows = [list(r) for r in rows]
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(headers)
        # booleans as yes/no in both formats (reporting.numbers.cell); numbers stay full precision
        writer.writerows([[_csv_cell(v) for v in r] for r in rows])
        csv_path = self.write_text(f"tables/{stem}.csv", buf.getvalue())
        md_path = self.write_text(f"tables/{stem}.md", markdown_table(headers, rows, digits) + "\n")
        return csv_path, md_path

    def write_figure(self, name: str, fig: Any) -> Path:
        """Save a matplotlib figure as ``figures/<name>.png`` atomically and close it."""
        import matplotlib.pyplot as plt

        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=120, bbox_inches="tight")
        plt.close(fig)
        return self.write_bytes(f"figures/{name}.png", buf.getvalue())

    def annotate(self, key: str, value: Any) -> None:
        """Record ``value`` under ``key`` in ``status.json`` (e.g. the run's provenance)."""
        self._status[key] = value
        self.write_json("status.json", self._status)

    def step_done(self, step: str) -> None:
        """Record that ``step`` finished (and persist the status)."""
        self._status["steps"].append({"step": step, "at": _now()})
        self.write_json("status.json", self._status)

    def finish(self, state: str = "finished", reason: str = "") -> None:
        """Mark the run ``finished``, ``interrupted`` or ``failed``; release the lock."""
        self._status.update(state=state, ended=_now())
        if reason:
            self._status["reason"] = reason
        else:
            self._status.pop("reason", None)
        try:
            self.write_json("status.json", self._status)
        finally:
            if self.lock is not None:
                self.lock.release()
                self.lock = None

    @property
    def status(self) -> dict[str, Any]:
        """The current status."""
        return dict(self._status)


def previous_status(root: Path) -> dict[str, Any] | None:
    """The status.json of a folder (None if absent; state "unreadable" if corrupt)."""
    try:
        status = json.loads((root / "status.json").read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None
    except (OSError, ValueError):
        return {"state": "unreadable"}
    return status if isinstance(status, dict) else {"state": "unreadable"}


def _now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S%z")
