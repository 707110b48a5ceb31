"""Step-steer histories: CSV and figure, written atomically into a run folder."""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from mdo_handling.atomic import write_atomic_with, write_text_atomic

COLUMNS: tuple[tuple[str, str], ...] = (
    ("time", "s"),
    ("steering_wheel_angle", "deg"),
    ("yaw_rate", "deg/s"),
    ("lateral_accel", "G"),
    ("roll_angle", "deg"),
    ("sideslip", "deg"),
)
"""CSV columns and their units."""


def write_csv(path: Path, histories: Mapping[str, np.ndarray]) -> None:
    """Write the histories (1-D arrays in the units of :data:`COLUMNS`) as CSV."""

    def write(fh) -> None:
        w = csv.writer(fh)
        w.writerow([f"{name} [{units}]" for name, units in COLUMNS])
        rows = np.column_stack([histories[name] for name, _ in COLUMNS])
        w.writerows([[f"{v:.6g}" for v in row] for row in rows])

    write_text_atomic(path, write)


def plot(path: Path, histories: Mapping[str, np.ndarray], title: str,
         steady: Mapping[str, float], panels: Sequence[str] = ("yaw_rate", "lateral_accel",
                                                               "roll_angle")) -> None:
    """Plot the steering input and the response histories with their steady values."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    units = dict(COLUMNS)
    fig, axes = plt.subplots(len(panels) + 1, 1, sharex=True, figsize=(7.0, 8.0))
    t = histories["time"]
    axes[0].plot(t, histories["steering_wheel_angle"], color="k")
    axes[0].set_ylabel(f"SWA [{units['steering_wheel_angle']}]")
    axes[0].set_title(title)
    for ax, name in zip(axes[1:], panels, strict=True):
        ax.plot(t, histories[name], label="linear model")
        ax.axhline(steady[name], color="0.5", ls="--", lw=1.0, label="steady state")
        ax.set_ylabel(f"{name.replace('_', ' ')} [{units[name]}]")
        ax.grid(True, alpha=0.3)
    axes[1].legend(loc="lower right")
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    write_atomic_with(path, lambda fh: fig.savefig(fh, dpi=120, format="png"))
    plt.close(fig)
