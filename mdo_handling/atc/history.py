"""History of an ATC run: one row per outer iteration, one row per sub-problem solve.

Written as CSV into the run folder (``history.csv`` and ``atc_solves.csv``), atomically
(temporary file, then rename). Array-valued entries are flattened into one column per
scalar, named ``<kind>:<link>[<index>]`` (e.g. ``c:kin__hardpoints[3]``), in the scaled
values the ATC compares.

A hierarchy that knows what its links mean gives :class:`LinkColumns` per link (the
driver's ``history_columns`` option): ``history.csv`` then holds physical values under
readable names with their units, e.g. ``target roll steer front (deg/deg)``, ``response
...``, ``gap ...`` (target minus response), ``multiplier ... (per deg/deg)`` and ``weight
...`` (the penalty ``v c + (w c)^2`` per physical unit of the gap).
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mdo_handling.atomic import write_atomic


@dataclass(frozen=True)
class LinkColumns:
    """How one link's entries are written: ``physical = offset + scale * scaled``.

    Parameters
    ----------
    labels : str or sequence of str
        Readable name of the linked value, or one name per entry of an array link.
    units : str, optional
        Units of the physical value (None: unitless, written ``-``).
    scale, offset : float or array
        The map from the scaled value the ATC compares to the physical one (broadcast to
        the link's entries).
    """

    labels: str | Sequence[str]
    units: str | None = None
    scale: Any = 1.0
    offset: Any = 0.0


_KINDS = {"t": "target", "r": "response", "c": "gap", "v": "multiplier", "w": "weight"}


def physical_history(rows: Sequence[Mapping[str, Any]],
                     columns: Mapping[str, LinkColumns] | None) -> list[dict[str, Any]]:
    """Rows of an ATC history with the links of ``columns`` in physical units.

    The entries ``t:``, ``r:``, ``c:``, ``v:`` and ``w:`` of every link in ``columns``
    become ``"<target|response|gap|multiplier|weight> <label> (<units>)"``: targets and
    responses are ``offset + scale * value``, gaps ``scale * c``, multipliers and weights
    ``v / scale`` and ``w / scale`` (per unit of the gap). Links not in ``columns`` and
    the other entries keep their names and values.
    """
    if not columns:
        return [dict(r) for r in rows]
    out = []
    for row in rows:
        new: dict[str, Any] = {}
        for key, value in row.items():
            kind, sep, link = key.partition(":")
            spec = columns.get(link) if sep and kind in _KINDS else None
            if spec is None:
                new[key] = value
                continue
            x = np.ravel(np.asarray(value, dtype=float))
            scale = np.broadcast_to(np.asarray(spec.scale, dtype=float).ravel()
                                    if np.ndim(spec.scale) else spec.scale, x.shape)
            offset = np.broadcast_to(np.asarray(spec.offset, dtype=float).ravel()
                                     if np.ndim(spec.offset) else spec.offset, x.shape)
            if kind in ("t", "r"):
                x = offset + scale * x
            elif kind == "c":
                x = scale * x
            else:
                x = x / scale
            labels = ([spec.labels] if isinstance(spec.labels, str) else list(spec.labels))
            if len(labels) != x.size:
                labels = [f"{labels[0]}[{i}]" for i in range(x.size)] if x.size > 1 \
                    else labels[:1]
            units = spec.units or "-"
            shown = units if kind in ("t", "r", "c") else (
                "-" if units == "-" else f"per {units}")
            for label, v in zip(labels, x, strict=True):
                new[f"{_KINDS[kind]} {label} ({shown})"] = float(v)
        out.append(new)
    return out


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
