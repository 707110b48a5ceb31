"""History of an ATC run: one row per outer iteration, one row per sub-problem solve.

Written as CSV into the run folder (``history.csv`` and ``atc_solves.csv``), atomically
(temporary file, then rename). Array-valued entries are flattened into one column per
scalar, named ``<kind>:<link>[<index>]`` (e.g. ``c:kin__hardpoints[3]``).
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Mapping, Sequence
from dataclasses import asdict, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mdo_handling.atomic import write_atomic


def flatten(row: Mapping[str, Any]) -> dict[str, Any]:
    """Return ``row`` with every array value spread over ``name[i]`` columns."""
    out: dict[str, Any] = {}
    for key, value in row.items():
        if isinstance(value, np.ndarray | list | tuple) and np.ndim(value) > 0:
            for i, x in enumerate(np.ravel(value)):
                out[f"{key}[{i}]"] = float(x)
        elif isinstance(value, np.generic):
            out[key] = value.item()
        else:
            out[key] = value
    return out


def write_csv_atomic(path: str | os.PathLike, rows: Sequence[Mapping[str, Any] | Any]) -> Path:
    """Write ``rows`` (mappings or dataclasses) as CSV to ``path`` via a temporary file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    flat = [flatten(asdict(r) if is_dataclass(r) else r) for r in rows]
    columns: list[str] = []
    for r in flat:
        columns += [k for k in r if k not in columns]
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(flat)
    return write_atomic(path, buf.getvalue())


def read_history_csv(path: str | os.PathLike) -> list[dict[str, float | str]]:
    """Read a CSV written by :func:`write_csv_atomic`; numeric cells become floats."""
    rows = []
    with open(path, encoding="utf-8", newline="") as fh:
        for raw in csv.DictReader(fh):
            row: dict[str, float | str] = {}
            for k, v in raw.items():
                try:
                    row[k] = float(v)
                except (TypeError, ValueError):
                    row[k] = v
            rows.append(row)
    return rows
