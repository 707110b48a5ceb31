"""How reports present numbers and figures: formats, % change, colours, identical designs."""

from __future__ import annotations

import matplotlib.colors as mcolors
import matplotlib.pyplot as plt
import numpy as np
import pytest

from mdo_handling.reporting import concepts as rc
from mdo_handling.reporting.numbers import (
    UNITLESS,
    bushing_change_row,
    format_number,
    percent_change,
    units_label,
)
from mdo_handling.reporting.palette import concept_palette
from mdo_handling.runfolder import RunFolder
from tests.concept_results import brand_concepts


def test_numbers_by_magnitude():
    assert format_number(-8.441e-4) == "-844.1e-6"  # a compliance: engineering notation
    assert format_number(-1.01e-4) == "-101.0e-6"
    assert format_number(999.96e-6) == "1.000e-3"  # rounding carries into the next power
    assert format_number(25.0e6) == "25.00e6"
    assert format_number(0.0234) == "0.0234"
    assert format_number(3305.0) == "3305.00"
    assert format_number(123456.7) == "123457"
    assert format_number(False) == "no" and format_number(True) == "yes"
    assert format_number(0.0) == "0" and format_number(7) == "7"


def test_one_percent_change_and_one_unitless_spelling():
    # a stiffer lateral-force compliance steer (-1.01e-4 -> -0.37e-4 deg/N) is +63 %,
    # monotonic in the value whatever the sign of the reference
    assert percent_change(-1.01e-4, -0.37e-4) == pytest.approx(100 * 0.64e-4 / 1.01e-4)
    assert percent_change(16.4, 17.22) == pytest.approx(5.0)
    assert percent_change(0.0, 1.0) is None
    assert rc.percent_change is percent_change  # the concept report uses the same helper
    assert {units_label(u) for u in (None, "", "unitless", "-")} == {UNITLESS}
    assert units_label("deg/N") == "deg/N"
    assert bushing_change_row("tie_rod", 1e9, 1e9) == ["tie_rod", "rigid", "rigid", "-"]
    assert bushing_change_row("lower_front", 3305.0, 3470.25)[3] == pytest.approx(5.0)


def _colour(artist) -> str:
    """The colour an artist shows: a line's colour, a patch's or marker's face, or, for a
    hollow marker (a ring), its edge."""
    if hasattr(artist, "get_color") and not hasattr(artist, "get_facecolor"):
        return mcolors.to_hex(artist.get_color())
    face = np.atleast_2d(artist.get_facecolor())
    if face.size and face[0][3] > 0:
        return mcolors.to_hex(face[0])
    return mcolors.to_hex(np.atleast_2d(artist.get_edgecolor())[0])


def _colours_by_gid(fig) -> dict[str, set[str]]:
    out: dict[str, set[str]] = {}
    for ax in fig.axes:
        for artist in [*ax.lines, *ax.patches, *ax.collections]:
            gid = artist.get_gid()
            if gid:
                out.setdefault(gid, set()).add(_colour(artist))
    return out


def test_one_colour_per_concept_across_the_concept_figures():
    concepts = brand_concepts()
    palette = {n: mcolors.to_hex(c) for n, c in concept_palette(list(concepts)).items()}
    design_vars = list(next(iter(concepts.values()))["final"]["variables"])[:6]
    figures = {
        "attribute_chart": rc.attribute_chart(concepts, "t"),
        "steering_variables": rc.variable_change_chart(concepts, design_vars, "t"),
        "tire": rc.tire_figure(concepts),
        "spider": __import__("mdo_handling.reporting.figures", fromlist=["x"]).attribute_spider(
            {"reference": concepts["BMW"]["reference"]["attributes"],
             **{n: r["final"]["attributes"] for n, r in concepts.items()}},
            colours=rc.palette(concepts),
            relative_to=concepts["BMW"]["reference"]["attributes"]),
    }
    for name, fig in figures.items():
        seen = _colours_by_gid(fig)
        for concept in concepts:
            assert seen.get(concept) == {palette[concept]}, (name, concept, seen.get(concept))
        plt.close(fig)
    assert len({palette[c] for c in concepts}) == len(concepts)
    assert palette["reference"] == mcolors.to_hex("black")


def test_relative_spider_puts_the_reference_on_the_unit_ring():
    from mdo_handling.reporting.figures import attribute_spider

    ref = {"sporty": -0.231, "fun_to_drive": -0.5, "comfort": -0.5, "safety": -0.333}
    better = {a: v + 0.5 * abs(v) for a, v in ref.items()}
    fig = attribute_spider({"reference": ref, "better": better}, relative_to=ref)
    lines = {ln.get_gid(): ln for ln in fig.axes[0].lines if ln.get_gid()}
    assert np.allclose(lines["reference"].get_ydata(), 1.0)
    assert np.allclose(lines["better"].get_ydata(), 1.5)  # outward is better
    assert fig.axes[0].get_ylim()[0] <= 0.0  # a non-negative, readable radial axis
    plt.close(fig)


def test_dominant_percent_bar_switches_to_symlog_with_value_labels():
    from mdo_handling.reporting.figures import grouped_bars

    fig = grouped_bars(["a", "b", "c"], {"X": [194.0, 3.0, -2.0], "Y": [1.0, -4.0, 2.5]},
                       "% change", "t", value_labels=True)
    ax = fig.axes[0]
    assert ax.get_yscale() == "symlog"
    texts = [t.get_text() for t in ax.texts]
    assert "+194" in texts and "-4.0" in texts
    plt.close(fig)


def test_overlapping_pareto_picks_are_all_drawn():
    from mdo_handling.reporting.study_figures import pareto_scatter, shared_picks_note

    data = {"x": np.array([0.0, 1.0, 2.0]), "y": np.array([0.0, 1.0, 4.0])}
    picks = {"BMW": 1, "MINI": 2, "Lexus": 2, "Volvo": 2}
    fig = pareto_scatter([("x", "y")], data, picks)
    seen = _colours_by_gid(fig)
    assert set(seen) == set(picks)  # every brand has its own visible marker
    sizes = sorted(c.get_sizes()[0] for c in fig.axes[0].collections
                   if c.get_gid() in ("MINI", "Lexus", "Volvo"))
    assert len(set(sizes)) == 3  # star and two rings of growing size
    assert "MINI and Lexus and Volvo (design 2)" in shared_picks_note(picks)
    assert shared_picks_note({"BMW": 1, "MINI": 2}) == ""
    plt.close(fig)


def test_identical_designs_flagged_and_budget_limited_findings_not_judged(tmp_path):
    concepts = brand_concepts()
    lexus = concepts["Lexus"]
    concepts["Volvo"] = {**concepts["Volvo"], "final": {**concepts["Volvo"]["final"],
                                                         "variables": lexus["final"]["variables"]},
                         "level2": lexus["level2"]}
    assert rc.identical_designs(concepts) == [["Lexus", "Volvo"]]
    found = [rc.rank_finding(concepts, "Volvo", "safety", best=True)]
    folder = RunFolder(tmp_path)
    rc.write_concept_report(folder, concepts, title="t", targets=None, findings=found,
                            intro="", judged=False)
    text = (tmp_path / "report.md").read_text()
    assert "Identical designs: Lexus and Volvo" in text
    assert "## Findings (not judged: budget-limited run)" in text
    assert "| not judged (numbers: yes) |" in text
    runs = (tmp_path / "tables" / "runs.md").read_text()
    assert "| yes |" in runs and "True" not in runs  # booleans as yes/no
