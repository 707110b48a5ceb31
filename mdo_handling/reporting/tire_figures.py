"""Tire figures for reports: Fy vs slip (Fig. 63), C_alpha vs load (Fig. 64, 19), B.35 (Fig. 65).

Each function draws on a fresh :class:`matplotlib.figure.Figure` (no pyplot global state,
so it works with any backend, including Agg in batch runs), returns it and, when ``path``
is given, saves it as a PNG (writing to a temporary file first, then renaming).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from components import tire
from mdo_handling.atomic import write_atomic_with


def _save(fig: Figure, path: str | os.PathLike | None, dpi: int) -> None:
    if path is None:
        return
    write_atomic_with(path, lambda fh: fig.savefig(fh, dpi=dpi, format="png"))


def lateral_force_curves(
    loads_n: Sequence[float] = (2000.0, 4000.0, 6000.0, 8000.0),
    coeffs: Mapping[str, float] = tire.MF_REFERENCE,
    alpha_max_deg: float = 15.0,
    gamma_deg: float = 0.0,
    path: str | os.PathLike | None = None,
    dpi: int = 120,
) -> Figure:
    """Return Fig. 63: lateral force against slip angle at several normal loads (Eq. B.31)."""
    alpha = np.linspace(-alpha_max_deg, alpha_max_deg, 601)
    loads = np.asarray(loads_n, dtype=float)
    fy = tire.lateral_force(alpha[:, None], loads[None, :], gamma_deg, coeffs)
    fig = Figure(figsize=(6.4, 4.4))
    ax = fig.add_subplot()
    for j, fz in enumerate(loads):
        ax.plot(alpha, fy[:, j], label=f"Fz = {fz:,.0f} N")
    ax.axhline(0.0, color="0.7", lw=0.6)
    ax.axvline(0.0, color="0.7", lw=0.6)
    ax.set_xlabel("Slip angle (deg)")
    ax.set_ylabel("Lateral force Fy (N)")
    ax.set_title(f"Magic Formula lateral force (B.31), camber {gamma_deg:g} deg")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize="small")
    fig.tight_layout()
    _save(fig, path, dpi)
    return fig


def cornering_stiffness_curves(
    designs: Mapping[str, tuple[float, float]] | None = None,
    fz_max_n: float = 10000.0,
    marked_loads_n: Mapping[str, float] | None = None,
    path: str | os.PathLike | None = None,
    dpi: int = 120,
    colours: Mapping[str, str] | None = None,
) -> Figure:
    """Return Fig. 64/19: cornering stiffness (N/deg) against normal load (N).

    Parameters
    ----------
    designs : mapping, optional
        Label -> ``(a3 [N/deg], a4 [kN])``, one curve each (Fig. 19 compares the concepts);
        default: the reference tire of Table 10.
    fz_max_n : float, optional
        Largest load drawn.
    marked_loads_n : mapping, optional
        Label -> load, drawn as vertical lines (e.g. the static front and rear loads).
    colours : mapping, optional
        Label -> colour (the study's palette, :mod:`mdo_handling.reporting.palette`).
    """
    from mdo_handling.reporting.palette import colour_of

    designs = designs or {"reference": (tire.MF_REFERENCE["a3"], tire.MF_REFERENCE["a4"])}
    fz = np.linspace(0.0, fz_max_n, 401)
    fig = Figure(figsize=(6.4, 4.4))
    ax = fig.add_subplot()
    for k, (label, (a3, a4)) in enumerate(designs.items()):
        ax.plot(fz, tire.cornering_stiffness(fz, a3, a4), color=colour_of(colours, label, k),
                label=f"{label} (a3={a3:g}, a4={a4:g})", gid=label)
    for label, load in (marked_loads_n or {}).items():
        ax.axvline(load, color="0.5", ls="--", lw=0.8)
        ax.text(load, ax.get_ylim()[0], f" {label}", rotation=90, va="bottom", fontsize="small")
    ax.set_xlabel("Normal load Fz (N)")
    ax.set_ylabel("Cornering stiffness (N/deg)")
    ax.set_title("Cornering stiffness BCD = a3 sin(2 atan(Fz/a4))")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize="small")
    fig.tight_layout()
    _save(fig, path, dpi)
    return fig


def combined_slip_curves(
    fz_n: float = 3608.0,
    exponents: Sequence[float] = (2.0, 4.0, 8.0),
    coeffs: Mapping[str, float] = tire.MF_REFERENCE,
    path: str | os.PathLike | None = None,
    dpi: int = 120,
) -> Figure:
    """Return Fig. 65/66: cornering stiffness against longitudinal force (Eq. B.35)."""
    c_alpha = float(tire.cornering_stiffness(fz_n, coeffs["a3"], coeffs["a4"]))
    mu = float(tire.peak_friction_coefficient(fz_n, coeffs))
    fx = np.linspace(-mu * fz_n, mu * fz_n, 401)
    fig = Figure(figsize=(6.4, 4.4))
    ax = fig.add_subplot()
    for n in exponents:
        ax.plot(fx, tire.combined_slip_cornering_stiffness(c_alpha, mu, fz_n, fx, n),
                label=f"n = {n:g}")
    ax.set_xlabel("Longitudinal force Fx (N), braking < 0 < driving")
    ax.set_ylabel("Cornering stiffness (N/deg)")
    ax.set_title(f"Combined slip (B.35), Fz = {fz_n:,.0f} N, mu = {mu:.3f}")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower center", fontsize="small")
    fig.tight_layout()
    _save(fig, path, dpi)
    return fig
