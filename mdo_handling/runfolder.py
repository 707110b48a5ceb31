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
import tempfile
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from mdo_handling.reporting.tables import markdown_table


def _default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"cannot write {type(obj).__name__} to JSON")


def write_atomic(path: Path, data: bytes | str) -> Path:
    """Write ``data`` to ``path`` through a temporary file and a rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


class RunFolder:
    """A run's output folder.

    Parameters
    ----------
    root : Path
        The folder; created if needed.
    """

    def __init__(self, root: str | Path):
        self.root = Path(root)
        self.root.mkdir(parents=True, exist_ok=True)
        self._status: dict[str, Any] = {"state": "running", "started": _now(), "steps": []}
        if (self.root / "status.json").is_file():
            previous = json.loads((self.root / "status.json").read_text())
            self._status["previous_state"] = previous.get("state")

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
        """Write JSON (numpy arrays become lists) atomically."""
        return self.write_text(name, json.dumps(payload, indent=2, default=_default) + "\n")

    def read_json(self, name: str) -> Any:
        """Read a JSON file of the folder."""
        return json.loads(self.path(name).read_text(encoding="utf-8"))

    def write_yaml(self, name: str, payload: Any) -> Path:
        """Write YAML atomically."""
        return self.write_text(name, yaml.safe_dump(payload, sort_keys=False))

    def write_table(self, stem: str, headers: Sequence[str], rows: Iterable[Sequence[Any]],
                    digits: int = 4) -> tuple[Path, Path]:
        """Write ``tables/<stem>.csv`` and ``tables/<stem>.md``."""
        rows = [list(r) for r in rows]
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(headers)
        writer.writerows(rows)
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
        """Mark the run ``finished``, ``interrupted`` or ``failed``."""
        self._status.update(state=state, ended=_now())
        if reason:
            self._status["reason"] = reason
        self.write_json("status.json", self._status)

    @property
    def status(self) -> dict[str, Any]:
        """The current status."""
        return dict(self._status)


def _now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S%z")
