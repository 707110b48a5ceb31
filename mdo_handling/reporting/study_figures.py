"""Figures of the DOE sensitivity (Figures 47, 48) and Pareto selection (Figures 42-46)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Rectangle

from mdo_handling.reporting.palette import concept_palette


def shared_picks(picks: Mapping[str, int]) -> dict[int, list[str]]:
    """Pareto index -> the brands that picked it, for indices picked by two or more."""
    by_index: dict[int, list[str]] = {}
    for brand, i in picks.items():
        by_index.setdefault(int(i), []).append(brand)
    return {i: b for i, b in by_index.items() if len(b) > 1}


def shared_picks_note(picks: Mapping[str, int]) -> str:
    """Markdown note naming the brands that picked one and the same Pareto design."""
    shared = shared_picks(picks)
    if not shared:
        return ""
    named = "; ".join(f"{' and '.join(b)} (design {i})" for i, b in shared.items())
    return (f"\n> **Same pick: {named}.** These brands chose the same Pareto design; the plots "
            "draw the first as a star and the others as rings around it.\n")


def correlation_heatmap(r: np.ndarray, labels: Sequence[str], threshold: float, title: str):
    """Heatmap of a correlation matrix; cells with ``|r| > threshold`` are outlined in bold.

    ``nan`` cells (constant metrics) are grey.
    """
    m = len(labels)
    size = max(5.0, 0.45 * m + 2.0)
    fig, ax = plt.subplots(figsize=(size + 1.0, size))
    data = np.ma.masked_invalid(np.asarray(r, dtype=float))
    cmap = plt.get_cmap("RdBu_r").with_extremes(bad="0.85")
    im = ax.imshow(data, cmap=cmap, vmin=-1.0, vmax=1.0)
    for i in range(m):
        for j in range(m):
            v = r[i, j]
            if not np.isfinite(v):
                continue
            strong = abs(v) > threshold and i != j
            ax.text(j, i, f"{v:.2f}", ha="center", va="center",
                    fontsize=6 if m > 12 else 8, fontweight="bold" if strong else "normal",
                    color="white" if abs(v) > 0.75 else "black")
            if strong:
                ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, lw=1.8,
                                       edgecolor="black"))
    ax.set_xticks(range(m))
    ax.set_yticks(range(m))
    ax.set_xticklabels(labels, rotation=60, ha="right", fontsize=7)
    ax.set_yticklabels(labels, fontsize=7)
    ax.set_title(f"{title}\n(|r| > {threshold:g} outlined; grey: constant over the DOE)")
    fig.colorbar(im, ax=ax, fraction=0.04, label="Spearman r")
    fig.tight_layout()
    return fig


def index_heatmap(indices: np.ndarray, rows: Sequence[str], cols: Sequence[str], title: str):
    """Heatmap of sensitivity indices (metrics x variables), values in [0, 1]."""
    nr, nc = len(rows), len(cols)
    fig, ax = plt.subplots(figsize=(max(6.0, 0.35 * nc + 3.0), max(4.0, 0.35 * nr + 1.5)))
    data = np.ma.masked_invalid(np.clip(np.asarray(indices, dtype=float), 0.0, 1.0))
    cmap = plt.get_cmap("viridis").with_extremes(bad="0.85")
    im = ax.imshow(data, cmap=cmap, vmin=0.0, vmax=1.0, aspect="auto")
    for i in range(nr):
        for j in range(nc):
            v = indices[i, j]
            if np.isfinite(v) and v >= 0.1:
                ax.text(j, i, f"{v:.2f}", ha="center", va="center", fontsize=6,
                        color="black" if v > 0.6 else "white")
    ax.set_xticks(range(nc))
    ax.set_yticks(range(nr))
    ax.set_xticklabels(cols, rotation=70, ha="right", fontsize=7)
    ax.set_yticklabels(rows, fontsize=7)
    ax.set_title(title)
    fig.colorbar(im, ax=ax, fraction=0.03, label="index")
    fig.tight_layout()
    return fig


def pareto_scatter(
    panels: Sequence[tuple[str, str]],
    data: Mapping[str, np.ndarray],
    picks: Mapping[str, int],
    labels: Mapping[str, str] | None = None,
    title: str = "",
    reference: Mapping[str, float] | None = None,
    colours: Mapping[str, str] | None = None,
):
    """Scatter plots of a Pareto set, one panel per pair, the brands' picks highlighted.

    Brands that picked the same design are all visible: the first as a star, the others
    as rings of growing size around it (labelled "same design as ...").

    Parameters
    ----------
    panels : sequence of (x, y)
        Keys of ``data`` to plot against each other.
    data : mapping
        Key -> values over the Pareto set ``(P,)``.
    picks : mapping
        Brand -> index of its pick in the Pareto set.
    labels : mapping, optional
        Axis label per key.
    reference : mapping, optional
        Key -> the reference vehicle's value, drawn as a black cross.
    colours : mapping, optional
        Brand -> colour (default: :func:`~mdo_handling.reporting.palette.concept_palette`
        of the brands in ``picks`` order).
    """
    labels = labels or {}
    palette = dict(colours or concept_palette(list(picks)))
    first_at: dict[int, str] = {}
    for brand, i in picks.items():
        first_at.setdefault(int(i), brand)
    n = len(panels)
    cols = min(n, 2)
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.2 * rows), squeeze=False)
    for k, (x, y) in enumerate(panels):
        ax = axes[k // cols][k % cols]
        ax.scatter(data[x], data[y], s=14, c="0.55", alpha=0.7, label="Pareto set")
        seen: dict[int, int] = {}
        for brand, i in picks.items():
            colour = palette.get(brand, "tab:blue")
            n_before = seen.get(int(i), 0)
            seen[int(i)] = n_before + 1
            if n_before == 0:  # the first brand at this design: a star
                ax.scatter([data[x][i]], [data[y][i]], s=110, marker="*", color=colour,
                           edgecolor="black", zorder=3, label=brand, gid=brand)
            else:  # the others: rings of growing size around it, so that none hides
                ax.scatter([data[x][i]], [data[y][i]], s=110 + 160 * n_before, marker="o",
                           facecolors="none", edgecolors=colour, linewidths=2.0, zorder=3,
                           label=f"{brand} (same design as {first_at[int(i)]})", gid=brand)
        if reference is not None and x in reference and y in reference:
            ax.scatter([reference[x]], [reference[y]], s=70, marker="X", color="black",
                       zorder=4, label="reference")
        ax.set_xlabel(labels.get(x, x))
        ax.set_ylabel(labels.get(y, y))
        ax.grid(alpha=0.3)
        if k == 0:
            ax.legend(fontsize="small")
    for k in range(n, rows * cols):
        axes[k // cols][k % cols].set_visible(False)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def index_interval_chart(rows: Sequence[Sequence], title: str):
    """Each metric's largest total Sobol' index with its confidence interval.

    Parameters
    ----------
    rows : sequence
        ``[metric, variable, index, low, high]`` (``low``/``high`` may be "n/a").
    title : str
        Figure title.
    """
    fig, ax = plt.subplots(figsize=(7.5, max(3.0, 0.32 * len(rows) + 1.2)))
    y = np.arange(len(rows))
    value = np.array([float(r[2]) for r in rows])
    lo = np.array([float(r[3]) if r[3] != "n/a" else v for r, v in zip(rows, value,
                                                                        strict=True)])
    hi = np.array([float(r[4]) if r[4] != "n/a" else v for r, v in zip(rows, value,
                                                                        strict=True)])
    ax.errorbar(value, y, xerr=[np.maximum(value - lo, 0), np.maximum(hi - value, 0)],
                fmt="o", color="tab:blue", ecolor="0.4", capsize=3)
    ax.axvline(1.0, color="0.5", ls="--", lw=0.8)
    ax.set_yticks(y)
    ax.set_yticklabels([f"{r[0]} <- {r[1]}" for r in rows], fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("total Sobol' index (95 % bootstrap confidence interval)")
    ax.set_title(title)
    ax.grid(True, axis="x", alpha=0.3)
    fig.tight_layout()
    return fig
