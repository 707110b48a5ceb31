"""The cascade beside its all-in-one yardstick (issue 13): one table for a set of designs.

Works on results of :func:`mdo_handling.vehicle.all_in_one.run_design` that carry
``all_in_one`` (``design.all_in_one.compare: true``): per concept the objective, the four
attributes, the component moves (largest hardpoint move, bushing and coefficient change)
and the model evaluations of the cascade and of the all-in-one optimization run with the
cascade's evaluations.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from mdo_handling import ATTRIBUTES
from mdo_handling.reporting.tables import markdown_table

HEADERS = ["concept", "method", "objective", *ATTRIBUTES, "largest hardpoint move (mm)",
           "largest bushing change (%)", "largest coefficient change (%)",
           "model evaluations", "wall time (s)"]


def comparison_rows(designs: Mapping[str, Mapping[str, Any]]) -> list[list[Any]]:
    """Two rows (cascade, all-in-one) per design that has an ``all_in_one`` yardstick."""
    rows = []
    for name, res in designs.items():
        aio = res.get("all_in_one")
        if not aio:
            continue
        for method, r in (("cascade (ATC)", res), ("all-in-one", aio)):
            mv = r["moves"]
            rows.append([name, method, r["final"]["objective"],
                         *(r["final"]["attributes"][a] for a in ATTRIBUTES),
                         mv["hardpoint_mm"], mv["bushing_pct"], mv["coefficient_pct"],
                         r["model_evaluations"], r["wall_time_s"]])
    return rows


def comparison_section(folder: Any, designs: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """Write ``tables/cascade_vs_all_in_one``; return its Markdown section (empty if none)."""
    rows = comparison_rows(designs)
    if not rows:
        return []
    folder.write_table("cascade_vs_all_in_one", HEADERS, rows, 4)
    ratios = []
    for name, res in designs.items():
        if res.get("all_in_one"):
            f_c, f_a = res["final"]["objective"], res["all_in_one"]["final"]["objective"]
            ratios.append(f"{name} {f_c / f_a:.2f}" if f_a > 0 else f"{name} -")
    return [
        "\n## Cascade against the all-in-one optimization\n",
        "The same objective optimized directly over the free level-1 variables and the "
        "knuckle points and bushings of every redesigned axle through the same components "
        "(`design.method: all_in_one`, the dissertation's AiO alternative, §2.3), with the "
        "cascade's number of model evaluations (population rows computed). Objective ratio "
        f"cascade / all-in-one: {', '.join(ratios)}.\n",
        markdown_table(HEADERS, rows, 4),
    ]
