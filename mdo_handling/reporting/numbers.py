"""How every report writes numbers, units and changes (one rule for every table).

* :func:`percent_change` is the one % change of the project: ``100 (value - reference) /
  |reference|``. It is monotonic in ``value`` (a positive change always means the value
  grew on the number line), also for negative references such as the lateral-force
  compliance steer (-1.01e-4 deg/N): a change to -0.37e-4 deg/N, a stiffer link, is
  +63 %, and its magnitude fell by 63 %.
* :func:`format_number` picks the notation by magnitude: fixed decimals between 0.01 and
  10^6, engineering notation (exponent a multiple of 3, ``-101.0e-6``) outside, integers
  as they are, booleans as yes/no.
* :func:`units_label` spells every unitless quantity the same way, :data:`UNITLESS`.
* :func:`stiffness_cell` writes a rigid link (stiffness at or above
  :data:`RIGID_STIFFNESS`) as ``rigid``.
"""

from __future__ import annotations

import math
from typing import Any

UNITLESS = "-"
"""The one spelling of "no units" in tables and figures."""

RIGID_STIFFNESS = 1.0e8
"""Bushing radial stiffness (N/mm) from which a link is rigid (the suspension plugins'
rigid tie rod is 1e9 N/mm; the vehicle ATC treats links from 1e8 N/mm up as rigid)."""


def percent_change(reference: float, value: float) -> float | None:
    """Return ``100 (value - reference) / |reference|``, or None when the reference is 0."""
    if reference == 0.0:
        return None
    return 100.0 * (value - reference) / abs(reference)


def percent_cell(reference: float, value: float) -> float | str:
    """:func:`percent_change` for a table cell: ``"n/a"`` when the reference is zero."""
    pct = percent_change(reference, value)
    return "n/a" if pct is None else pct


def units_label(units: str | None) -> str:
    """Return ``units`` for a table column; None, ``""`` and ``"unitless"`` are ``-``."""
    return UNITLESS if units in (None, "", "unitless", UNITLESS) else str(units)


def stiffness_cell(value: float) -> float | str:
    """A bushing stiffness for a table cell: ``"rigid"`` from :data:`RIGID_STIFFNESS` up."""
    return "rigid" if value >= RIGID_STIFFNESS else value


def engineering(value: float, significant: int = 4) -> str:
    """Return ``value`` in engineering notation: ``-844.1e-6``, ``12.30e9``."""
    if value == 0.0 or not math.isfinite(value):
        return str(value)
    rounded = float(f"{value:.{significant - 1}e}")  # to ``significant`` digits first
    exponent = 3 * math.floor(math.log10(abs(rounded)) / 3)
    mantissa = rounded / 10.0**exponent
    decimals = max(0, significant - 1 - math.floor(math.log10(abs(mantissa))))
    return f"{mantissa:.{decimals}f}e{exponent}"


def format_number(value: Any, digits: int = 4) -> str:
    """Return a table cell: by magnitude for floats, yes/no for booleans, text as it is.

    Parameters
    ----------
    value : any
        The cell.
    digits : int
        Decimals of a float between 0.01 and 10^6 (fewer for large values, so that a
        number keeps at most ``digits + 2`` significant digits).
    """
    if isinstance(value, bool):
        return "yes" if value else "no"
    if value is None:
        return UNITLESS
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return str(value)
        if value == 0.0:
            return "0"
        magnitude = abs(value)
        if magnitude < 1e-2 or magnitude >= 1e6:
            return engineering(value)
        int_digits = math.floor(math.log10(magnitude)) + 1
        decimals = max(0, min(digits, digits + 2 - int_digits))
        return f"{value:.{decimals}f}"
    return str(value)


def seconds(value: float) -> float:
    """Round a wall time for a table (0.1 s)."""
    return round(float(value), 1)


def bushing_change_row(link: str, reference: float, value: float) -> list[Any]:
    """Row ``[link, reference, value, % change]`` of a bushing table (rigid links: no %)."""
    rigid = max(reference, value) >= RIGID_STIFFNESS
    return [link, stiffness_cell(reference), stiffness_cell(value),
            "-" if rigid else percent_cell(reference, value)]
