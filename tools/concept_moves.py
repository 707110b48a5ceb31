"""Markdown tables of a concept's component moves: which knuckle points moved how far,
which bushings and coefficients changed (issue 13's per-concept tables).

Reads the result files that ``benchmarks/bench_cascade_vs_aio.py --keep DIR`` writes
(``<concept>_cascade.json``, ``<concept>_aio.json``) or a run folder's
``concepts/<slug>.json``.

Usage::

    python tools/concept_moves.py DIR/Comfort_cascade.json [more.json ...] [--min-mm 0.5]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from mdo_handling.reporting.concepts import bushing_rows, hardpoint_rows, variable_rows
from mdo_handling.reporting.tables import markdown_table


def moves_markdown(result: dict[str, Any], title: str, min_mm: float = 0.5,
                   min_pct: float = 5.0) -> str:
    """Return the three tables of one result: points, bushings, coefficients that moved."""
    points = [[r[0], r[1], *(round(c - p, 1) for p, c in zip(r[2:5], r[5:8], strict=True)),
               round(r[8], 1)] for r in hardpoint_rows(result) if r[8] >= min_mm]
    bushings = [r for r in bushing_rows(result)
                if isinstance(r[4], float) and abs(r[4]) >= min_pct]
    level2 = {k for lv in result.get("level2", {}).values() for k in lv.get("responses", {})}
    coefs = [r for r in variable_rows(result)
             if r[0] in level2 and isinstance(r[4], float) and abs(r[4]) >= min_pct]
    parts = [f"#### {title}\n"]
    parts.append(markdown_table(["axle", "point", "dx (mm)", "dy (mm)", "dz (mm)", "|d| (mm)"],
                                points, 3) if points else f"(no point moved {min_mm} mm)\n")
    parts.append(markdown_table(["axle", "link", "reference (N/mm)", "design (N/mm)",
                                 "% change"], bushings, 3)
                 if bushings else f"(no bushing changed {min_pct} %)\n")
    parts.append(markdown_table(["coefficient", "units", "reference", "design", "% change"],
                                coefs, 3) if coefs else f"(no coefficient changed {min_pct} %)\n")
    return "\n\n".join(p.rstrip("\n") for p in parts) + "\n"


def main() -> None:
    """Print the tables of every result file given."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("--min-mm", type=float, default=0.5)
    ap.add_argument("--min-pct", type=float, default=5.0)
    args = ap.parse_args()
    for f in args.files:
        result = json.loads(Path(f).read_text())
        result = result.get("result", result)  # a run folder's concepts/<slug>.json
        print(moves_markdown(result, Path(f).stem, args.min_mm, args.min_pct))


if __name__ == "__main__":
    main()
