"""One colour per brand or concept across every figure of a study.

The palette comes from the study's concept list (:func:`concept_palette`), so MINI has the
same colour in the attribute chart, the % change charts, the tire curves, the suspension
figures and the Pareto plots. The reference vehicle is always black.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

REFERENCE_COLOUR = "black"
REFERENCE_NAMES = ("reference", "original")
"""Series names drawn in :data:`REFERENCE_COLOUR`."""

CONCEPT_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple",
                   "tab:brown", "tab:pink", "tab:olive", "tab:cyan")
"""Matplotlib's tab10 without its grey (kept for the Pareto set's background points)."""


def concept_palette(names: Sequence[str]) -> dict[str, str]:
    """Return name -> colour: the reference names black, the others in :data:`CONCEPT_COLOURS`.

    The order of ``names`` (the study's concept list) decides the colours, so every figure
    of a study built from the same list agrees.
    """
    out = {r: REFERENCE_COLOUR for r in REFERENCE_NAMES}
    concepts = [n for n in names if n not in REFERENCE_NAMES]
    for k, name in enumerate(concepts):
        out[name] = CONCEPT_COLOURS[k % len(CONCEPT_COLOURS)]
    return out


def colour_of(palette: Mapping[str, str] | None, name: str, k: int) -> str:
    """The colour of series ``name`` (the ``k``-th of its figure) in ``palette``.

    Without a palette (or a name outside it) the series gets the figure's own ``k``-th
    colour of :data:`CONCEPT_COLOURS` (the reference names stay black).
    """
    if palette and name in palette:
        return palette[name]
    if name in REFERENCE_NAMES:
        return REFERENCE_COLOUR
    return CONCEPT_COLOURS[k % len(CONCEPT_COLOURS)]
