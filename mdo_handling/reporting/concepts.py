"""Report of a set of vehicle concepts (case studies 1-3, dissertation §5.1-5.3).

Every function works on the results of :func:`mdo_handling.vehicle.design.run_vehicle_design`
(one dict per concept, the contract's shape) and writes into a
:class:`~mdo_handling.runfolder.RunFolder`; nothing is recomputed except the suspension
bump curves of Figures 21/23/25, which the suspension plugin's kinematics hook draws from
the stored hardpoints.

Tables (CSV and Markdown under ``tables/``):

* ``attributes`` - attribute values of the reference, each concept and its targets
  (the data of Figures 14/15, 27).
* ``metrics`` - every metric of every concept beside the reference (Tables 9, 13).
* ``<concept>_variables`` - the subsystem-level variables with % change (Tables 10, 14).
* ``<concept>_bushings`` - bushing radial stiffness with % change (Tables 11, 15).
* ``<concept>_hardpoints`` - hardpoints of each redesigned axle, reference and concept.
* ``runs`` - per concept: convergence, ATC iterations, model evaluations, wall time and the
  level-2 consistency gap.

Figures (``figures/``): ``attribute_spider`` (Figures 14, 27), ``attribute_chart``
(Figure 15), ``steering_variables``, ``kinematics_variables``, ``compliance_variables``
(Figures 16-18, 28-30: % change from the reference, since the variables have different
units), ``tire_cornering_stiffness`` (Figures 19, 31) and, per redesigned axle,
``<axle>_suspension_geometry``, ``<axle>_suspension_bump_curves`` and
``<axle>_suspension_bushings`` (Figures 20-26, 32-34).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from mdo_handling import ATTRIBUTES
from mdo_handling.reporting.numbers import (
    bushing_change_row,
    percent_cell,
    percent_change,
    seconds,
    units_label,
)
from mdo_handling.reporting.tables import markdown_table

__all__ = ["percent_change"]  # the one % change of every report (reporting.numbers)

KINEMATIC_PREFIXES = ("roll_camber_", "roll_steer_", "roll_center_height_", "anti_dive_",
                      "anti_squat_")
"""Suspension variables that the hardpoints set (level-2 kinematics, Figure 17)."""


def slug(name: str) -> str:
    """Return a file-name-safe lower-case form of a concept name (``Fun-to-Drive`` ->
    ``fun_to_drive``)."""
    out = re.sub(r"[^0-9a-zA-Z]+", "_", name).strip("_").lower()
    return out or "concept"


def variable_group(var_id: str) -> str:
    """Return ``steering``, ``kinematics``, ``compliance`` or ``tire`` for a catalogue id.

    Steering: the catalogue's steering subsystem (Figure 16); kinematics: roll camber,
    roll steer, roll-centre height and the anti-pitch angles (Figure 17); compliance: the
    other suspension variables (rates, roll stiffness, damping, compliance steer and
    camber, Figure 18); tire: the tire subsystem (Figure 19).
    """
    from mdo_handling.variables import variable

    sub = variable(var_id).subsystem
    if sub == "suspension":
        return "kinematics" if var_id.startswith(KINEMATIC_PREFIXES) else "compliance"
    return sub


def _reference(concepts: Mapping[str, Mapping[str, Any]]) -> Mapping[str, Any]:
    return next(iter(concepts.values()))["reference"]


def _units(concepts: Mapping[str, Mapping[str, Any]], key: str) -> str:
    for res in concepts.values():
        if key in res.get("units", {}):
            return units_label(res["units"][key])
    return units_label(None)


# -- tables ------------------------------------------------------------------------------
def attribute_rows(concepts: Mapping[str, Mapping[str, Any]],
                   targets: Mapping[str, Mapping[str, float]] | None = None) -> list[list[Any]]:
    """Rows ``[name, sporty, fun_to_drive, comfort, safety]``: reference, concepts, targets."""
    rows = [["reference", *(_reference(concepts)["attributes"][a] for a in ATTRIBUTES)]]
    rows += [[name, *(res["final"]["attributes"][a] for a in ATTRIBUTES)]
             for name, res in concepts.items()]
    for name, t in (targets or {}).items():
        rows.append([f"{name} target", *(t[a] for a in ATTRIBUTES)])
    return rows


def metric_rows(concepts: Mapping[str, Mapping[str, Any]]) -> tuple[list[str], list[list[Any]]]:
    """Headers and rows of the metric table (Tables 9, 13): metric, units, reference, ..."""
    ref = _reference(concepts)["metrics"]
    headers = ["metric", "units", "reference", *concepts]
    rows = [[mid, _units(concepts, mid), ref[mid],
             *(res["final"]["metrics"].get(mid, "n/a") for res in concepts.values())]
            for mid in ref]
    return headers, rows


def variable_rows(result: Mapping[str, Any]) -> list[list[Any]]:
    """Rows of one concept's subsystem table (Tables 10, 14): id, units, ref, concept, %."""
    from mdo_handling.variables import DESIGN_VARIABLES

    ref = result["reference"]["variables"]
    new = result["final"]["variables"]
    rows = []
    for vid in DESIGN_VARIABLES:
        if vid in ref and vid in new:
            rows.append([vid, units_label(result.get("units", {}).get(vid)
                                          or DESIGN_VARIABLES[vid].units),
                         ref[vid], new[vid], percent_cell(ref[vid], new[vid])])
    return rows


def bushing_rows(result: Mapping[str, Any]) -> list[list[Any]]:
    """Rows of one concept's bushing table (Tables 11, 15): axle, link, ref, concept, %."""
    rows = []
    for axle, level2 in result.get("level2", {}).items():
        ref = result["reference"]["bushings"][axle]
        for name, k in level2["bushings"].items():
            rows.append([axle, *bushing_change_row(name, ref[name], k)])
    return rows


def hardpoint_rows(result: Mapping[str, Any]) -> list[list[Any]]:
    """Rows of one concept's hardpoints: axle, point, reference xyz, concept xyz, |shift|."""
    rows = []
    for axle, level2 in result.get("level2", {}).items():
        ref = result["reference"]["hardpoints"][axle]
        for point, xyz in level2["hardpoints"].items():
            r = np.asarray(ref[point], float)
            c = np.asarray(xyz, float)
            rows.append([axle, point, *r, *c, float(np.linalg.norm(c - r))])
    return rows


def run_rows(concepts: Mapping[str, Mapping[str, Any]]) -> list[list[Any]]:
    """Rows of the run table: convergence, cost and the level-2 consistency of each concept."""
    return [[name, res["converged"], res["stop_reason"], res["iterations"],
             res["model_evaluations"], seconds(res["wall_time_s"]), res["final"]["objective"],
             res["consistency"]["max_abs"], res["consistency"]["max_rel"]]
            for name, res in concepts.items()]


RUN_HEADERS = ["concept", "converged", "stop reason", "ATC iterations", "model evaluations",
               "wall time (s)", "objective (-)", "max abs gap t - r", "max relative gap (-)"]


# -- figures ------------------------------------------------------------------------------
def palette(concepts: Mapping[str, Mapping[str, Any]]) -> dict[str, str]:
    """The study's colours: one per concept, in the order of the concept list."""
    from mdo_handling.reporting.palette import concept_palette

    return concept_palette(list(concepts))


def attribute_chart(concepts: Mapping[str, Mapping[str, Any]], title: str):
    """Figure 15: grouped bars of the attributes (higher is better) of every concept."""
    from mdo_handling.reporting.figures import ATTRIBUTE_LABELS, grouped_bars

    series = {"reference": [_reference(concepts)["attributes"][a] for a in ATTRIBUTES]}
    series.update({name: [res["final"]["attributes"][a] for a in ATTRIBUTES]
                   for name, res in concepts.items()})
    return grouped_bars([ATTRIBUTE_LABELS[a] for a in ATTRIBUTES], series,
                        "attribute value (higher is better)", title, palette(concepts))


def variable_change_chart(concepts: Mapping[str, Mapping[str, Any]], variables: Sequence[str],
                          title: str):
    """Figures 16-18: % change from the reference of ``variables``, one bar per concept."""
    from mdo_handling.reporting.figures import grouped_bars

    series = {}
    for name, res in concepts.items():
        ref, new = res["reference"]["variables"], res["final"]["variables"]
        series[name] = [percent_change(ref[v], new[v]) or 0.0 for v in variables]
    return grouped_bars(list(variables), series, "% change from the reference", title,
                        palette(concepts), value_labels=True)


def tire_figure(concepts: Mapping[str, Mapping[str, Any]]):
    """Figure 19: cornering stiffness against load of the reference tire and each concept."""
    from mdo_handling.reporting.tire_figures import cornering_stiffness_curves

    ref = _reference(concepts)["variables"]
    designs = {"reference": (ref["tire_a3"], ref["tire_a4"])}
    designs.update({name: (res["final"]["variables"]["tire_a3"],
                           res["final"]["variables"]["tire_a4"])
                    for name, res in concepts.items()})
    return cornering_stiffness_curves(designs, colours=palette(concepts))


def suspension_for(axle: str, point_names: Sequence[str], name: str | None = None):
    """Return the suspension type of ``axle``: the registered ``name`` if given (the
    results' ``level2.<axle>.suspension``), else the one whose hardpoints are
    ``point_names``.

    Raises
    ------
    LookupError
        When no installed suspension plugin matches (the message lists what was tried).
    """
    from mdo_handling import registry

    if name is not None:
        return registry.suspensions().get(name)()
    tried = []
    for name in registry.suspensions().names():
        cls = registry.suspensions().get(name)
        tried.append(f"{name} ({cls.axle})")
        if cls.axle == axle and set(point_names) <= set(cls.point_names):
            return cls()
    raise LookupError(f"no suspension plugin for the {axle} axle has the points "
                      f"{sorted(point_names)}; installed: {', '.join(tried)}")


def _to_m(xyz: Sequence[float], units: str) -> np.ndarray:
    import openmdao.api as om

    return np.asarray(xyz, float) * om.convert_units(1.0, units or "mm", "m")


def _hardpoint_array(suspension: Any, base: Mapping[str, Sequence[float]],
                     moved: Mapping[str, Sequence[float]], units: str) -> np.ndarray:
    """Full ``(P, 3)`` hardpoints in m: the reference's points with ``moved`` ones replaced."""
    ref_m = suspension.reference_hardpoints()
    P = ref_m.copy()
    for source in (base, moved):
        for point, xyz in source.items():
            P[suspension.point_index(point)] = _to_m(xyz, units)
    return P


def write_suspension(folder: Any, concepts: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """Figures 20-26 per redesigned axle: geometry, bump curves, bushings; return names."""
    from mdo_handling.reporting.suspension_figures import write_suspension_figures

    units = _units(concepts, "hardpoints") or "mm"
    axles = list(dict.fromkeys(a for res in concepts.values() for a in res.get("level2", {})))
    written = []
    for axle in axles:
        ref_points = _reference(concepts)["hardpoints"][axle]
        ref_bush = _reference(concepts)["bushings"][axle]
        named = [r["level2"][axle].get("suspension") for r in concepts.values()
                 if axle in r.get("level2", {})]
        suspension = suspension_for(axle, list(ref_points), named[0] if named else None)
        designs = {"reference": _hardpoint_array(suspension, ref_points, {}, units)}
        stiffness = {"reference": [ref_bush[n] for n in suspension.link_names()]}
        for name, res in concepts.items():
            if axle not in res.get("level2", {}):
                continue
            level2 = res["level2"][axle]
            designs[name] = _hardpoint_array(suspension, ref_points, level2["hardpoints"], units)
            stiffness[name] = [level2["bushings"].get(n, ref_bush[n])
                               for n in suspension.link_names()]
        paths = write_suspension_figures(suspension, designs, stiffness, folder.path("figures"),
                                         prefix=f"{axle}_suspension",
                                         colours=palette(concepts))
        written += [p.stem for p in paths]
    return written


# -- findings -----------------------------------------------------------------------------
def goal_deviation(attributes: Mapping[str, float], objective: Mapping[str, Any]) -> float:
    """Eq. 5, ``sum_a w_a |f_a - y_a|``, of ``attributes`` under a goal ``objective``."""
    return float(sum(objective["weights"][a] * abs(attributes[a] - objective["targets"][a])
                     for a in objective["weights"]))


def rank_finding(concepts: Mapping[str, Mapping[str, Any]], concept: str, attribute: str,
                 best: bool, targets: Mapping[str, Mapping[str, float]] | None = None,
                 objectives: Mapping[str, Mapping[str, Any]] | None = None
                 ) -> dict[str, Any]:
    """Check "``concept`` is the best (or the least) of all concepts in ``attribute``".

    Returns a dict with the statement, whether it holds, the winner and a reason that
    quotes the numbers (and, when it does not hold, how far each concept is from its
    target in that attribute, which says whether the GA or the targets decided it).
    With the concepts' goal ``objectives`` a finding that fails also gets
    ``own_objective`` and ``winner_objective``: Eq. 5 of ``concept``'s objective at its own
    design and at the winner's. Own below winner's means ``concept``'s objective prefers
    its design, which gives up the attribute for its other targets, to the winner's (the
    model's trade-offs decide the ranking); above means the search missed a design better
    for ``concept`` (the budget decides it).
    """
    values = {n: r["final"]["attributes"][attribute] for n, r in concepts.items()}
    winner = (max if best else min)(values, key=values.get)
    word = "best" if best else "least"
    holds = winner == concept
    statement = f"{concept} concept is {word} in {attribute}"
    numbers = ", ".join(f"{n} {v:.3f}" for n, v in values.items())
    reason = f"{attribute}: {numbers}."
    extra: dict[str, float] = {}
    if not holds and concept in values:
        reason += (f" The {word} is {winner} ({values[winner]:.3f}, {concept} "
                   f"{values[concept]:.3f}).")
        if targets:
            gaps = ", ".join(f"{n} {values[n] - targets[n][attribute]:+.3f}"
                             for n in values if n in targets)
            reason += f" Achieved minus target: {gaps}."
            wanted = {n: targets[n][attribute] for n in values if n in targets}
            if wanted:
                by_target = (max if best else min)(wanted, key=wanted.get)
                reason += (f" By the targets the {word} is {by_target}"
                           + (" (the ranking was lost in the design)." if by_target == concept
                              else " (the targets already differ from the dissertation)."))
        if objectives and concept in objectives:
            own = goal_deviation(concepts[concept]["final"]["attributes"], objectives[concept])
            other = goal_deviation(concepts[winner]["final"]["attributes"], objectives[concept])
            extra = {"own_objective": own, "winner_objective": other}
            reason += (f" On {concept}'s own Eq. 5 its design scores {own:.4f} and {winner}'s "
                       f"{other:.4f}: "
                       + (f"{concept}'s own objective prefers its design, which gives up "
                          f"{attribute} for its other targets, to {winner}'s (the model's "
                          "attribute trade-offs decide this ranking; a longer search may "
                          f"still find a {concept} design with more {attribute})."
                          if own <= other else
                          f"{winner}'s design is better for {concept} too, so the search "
                          "missed it (the GA budget decides this ranking)."))
    elif concept not in values:
        holds = False
        reason = f"no concept named {concept!r} in this run."
    return {"statement": statement, "holds": holds, "winner": winner, "reason": reason,
            **extra}


def findings_markdown(findings: Sequence[Mapping[str, Any]], judged: bool = True) -> str:
    """Return the findings as a Markdown table (statement, holds, numbers).

    With ``judged=False`` (a budget-limited run) the column says "not judged" beside what
    the numbers show, so that a smoke run never reads "yes".
    """
    def verdict(holds: bool) -> str:
        word = "yes" if holds else "**no**"
        return word if judged else f"not judged (numbers: {word.strip('*')})"

    rows = [[f["statement"], verdict(f["holds"]), f["reason"]] for f in findings]
    return markdown_table(["finding (dissertation)", "holds here", "numbers"], rows)


def _design_vector(result: Mapping[str, Any]) -> np.ndarray:
    """Every subsystem variable, hardpoint coordinate and bushing of a concept, in order."""
    parts = [float(v) for _, v in sorted(result["final"]["variables"].items())]
    for _, level2 in sorted(result.get("level2", {}).items()):
        parts += [c for _, xyz in sorted(level2["hardpoints"].items()) for c in map(float, xyz)]
        parts += [float(k) for _, k in sorted(level2["bushings"].items())]
    return np.asarray(parts)


def identical_designs(concepts: Mapping[str, Mapping[str, Any]],
                      rtol: float = 1e-9) -> list[list[str]]:
    """Groups (two or more) of concepts whose designs are the same.

    Same design: every subsystem variable, hardpoint coordinate and bushing stiffness equal
    within ``rtol`` (relative). Different concepts with one design mean the search did not
    tell their objectives apart (typically a budget-limited run), so their differences in
    the report are not differences of the concepts.
    """
    groups: list[list[str]] = []
    vectors = {n: _design_vector(r) for n, r in concepts.items()}
    for name, v in vectors.items():
        for group in groups:
            w = vectors[group[0]]
            if v.shape == w.shape and np.allclose(v, w, rtol=rtol, atol=0.0):
                group.append(name)
                break
        else:
            groups.append([name])
    return [g for g in groups if len(g) > 1]


def identical_designs_markdown(groups: Sequence[Sequence[str]]) -> str:
    """The warning of the report for :func:`identical_designs` (empty without groups)."""
    if not groups:
        return ""
    named = "; ".join(" and ".join(g) for g in groups)
    return (f"\n> **Identical designs: {named}.** These concepts came out with the same "
            "subsystem variables, hardpoints and bushings, so the differences between them "
            "in this report are not differences of the concepts; findings that compare them "
            "say nothing.\n")


# -- the whole report ----------------------------------------------------------------------
def write_concept_report(folder: Any, concepts: Mapping[str, Mapping[str, Any]], *,
                         title: str, targets: Mapping[str, Mapping[str, float]] | None,
                         findings: Sequence[Mapping[str, Any]], intro: str,
                         notes: str = "", published: Mapping[str, Any] | None = None,
                         published_table: str = "", judged: bool = True,
                         partial: bool = False) -> dict[str, list[str]]:
    """Write every table, figure and ``report.md`` of a set of concepts.

    Parameters
    ----------
    folder : RunFolder
        Where to write.
    concepts : mapping
        Concept name -> result of ``run_vehicle_design``.
    title : str
        Report title.
    targets : mapping, optional
        Concept name -> attribute targets (drawn in the attribute table).
    findings : sequence of dict
        From :func:`rank_finding`.
    intro, notes : str
        Markdown paragraphs before the results and after the findings.
    published, published_table : optional
        The dissertation's concept metrics (``load_published``) and the table they are
        from; adds :func:`write_published_comparison`'s tables and section.
    judged : bool
        False for a budget-limited run: the findings are shown but not judged.
    partial : bool
        The concepts are those a run that did not finish kept (a partial report): the
        findings are not judged, for that reason.

    Returns
    -------
    dict
        ``{"tables": [...], "figures": [...]}``: the stems written.
    """
    from mdo_handling.reporting.figures import attribute_spider

    tables, figures = [], []
    digits = 4
    att_rows = attribute_rows(concepts, targets)
    folder.write_table("attributes", ["", *ATTRIBUTES], att_rows, digits)
    tables.append("attributes")
    m_headers, m_rows = metric_rows(concepts)
    folder.write_table("metrics", m_headers, m_rows, digits)
    tables.append("metrics")
    folder.write_table("runs", RUN_HEADERS, run_rows(concepts), digits)
    tables.append("runs")
    per_concept_md = []
    for name, res in concepts.items():
        s = slug(name)
        v_rows = variable_rows(res)
        folder.write_table(f"{s}_variables", ["variable", "units", "reference", name,
                                              "% change"], v_rows, digits)
        b_rows = bushing_rows(res)
        folder.write_table(f"{s}_bushings", ["axle", "link", "reference (N/mm)",
                                             f"{name} (N/mm)", "% change"], b_rows, digits)
        hp_units = _units(concepts, "hardpoints") or "mm"
        h_rows = hardpoint_rows(res)
        folder.write_table(f"{s}_hardpoints",
                           ["axle", "point", *(f"ref {c} ({hp_units})" for c in "xyz"),
                            *(f"{name} {c} ({hp_units})" for c in "xyz"),
                            f"shift ({hp_units})"], h_rows, 2)
        tables += [f"{s}_variables", f"{s}_bushings", f"{s}_hardpoints"]
        moved = [r for r in v_rows if isinstance(r[4], float) and abs(r[4]) > 1e-9]
        per_concept_md += [
            f"\n### {name}\n",
            f"Subsystem variables that changed ({len(moved)} of {len(v_rows)}; full table "
            f"`tables/{s}_variables.md`):\n",
            markdown_table(["variable", "units", "reference", name, "% change"], moved, 4)
            if moved else "(none)\n",
            f"\nBushings (`tables/{s}_bushings.md`):\n",
            markdown_table(["axle", "link", "reference (N/mm)", f"{name} (N/mm)", "% change"],
                           b_rows, 4) if b_rows else "(no redesigned axle)\n",
            f"\nHardpoints that moved more than 0.5 mm (`tables/{s}_hardpoints.md`):\n",
            markdown_table(["axle", "point", "shift (mm)"],
                           [[r[0], r[1], r[-1]] for r in sorted(h_rows, key=lambda r: -r[-1])
                            if r[-1] > 0.5], 1)
            if any(r[-1] > 0.5 for r in h_rows) else "(none)\n",
        ]

    series = {"reference": _reference(concepts)["attributes"]}
    series.update({n: r["final"]["attributes"] for n, r in concepts.items()})
    folder.write_figure("attribute_spider", attribute_spider(
        series, title=title, colours=palette(concepts),
        relative_to=_reference(concepts)["attributes"]))
    folder.write_figure("attribute_chart", attribute_chart(concepts, title))
    figures += ["attribute_spider", "attribute_chart"]
    design_vars = [v for v in _reference(concepts)["variables"]
                   if all(v in r["final"]["variables"] for r in concepts.values())]
    for group, fig_title in (("steering", "Steering K&C"),
                             ("kinematics", "Suspension kinematics"),
                             ("compliance", "Suspension compliance")):
        chosen = [v for v in design_vars if variable_group(v) == group]
        folder.write_figure(f"{group}_variables",
                            variable_change_chart(concepts, chosen, f"{fig_title}: % change"))
        figures.append(f"{group}_variables")
    folder.write_figure("tire_cornering_stiffness", tire_figure(concepts))
    figures.append("tire_cornering_stiffness")
    figures += write_suspension(folder, concepts)

    runs = run_rows(concepts)
    total_time = sum(r[5] for r in runs)
    total_evals = sum(r[4] for r in runs)
    lines = [
        f"# {title}\n", intro, identical_designs_markdown(identical_designs(concepts)),
        "\n## Attributes (higher is better)\n",
        markdown_table(["", *ATTRIBUTES], att_rows, 3),
        "\n![attribute spider](figures/attribute_spider.png)\n",
        "\n![attribute chart](figures/attribute_chart.png)\n",
        "\n## Findings\n" if judged else
        "\n## Findings (not judged: partial report)\n\nThe run did not finish (see the "
        "banner above): the table shows what the numbers of the finished concepts say, not "
        "whether the dissertation's finding holds.\n" if partial else
        "\n## Findings (not judged: budget-limited run)\n\nThe budget of this run is below "
        "the study's (see the banner above): the table shows what the numbers say, not "
        "whether the dissertation's finding holds.\n",
        findings_markdown(findings, judged) if findings else "(none checked)\n",
    ]
    if notes:
        lines += ["\n", notes if judged else f"What the numbers show (not judged): {notes}"]
    comparison = write_published_comparison(folder, concepts, published, published_table)
    if comparison:
        tables += ["published_metrics", "published_agreement"]
        lines.append(comparison)
    from mdo_handling.reporting.method_comparison import comparison_section

    comparison_md = comparison_section(folder, concepts)
    if comparison_md:
        tables.append("cascade_vs_all_in_one")
    lines += comparison_md
    lines += [
        "\n## Metrics of every concept beside the reference\n",
        markdown_table(m_headers, m_rows, 3),
        "\n## Runs and consistency\n",
        f"Total: {total_time:.1f} s of ATC runs, {total_evals} model evaluations. "
        "`max abs gap t - r` is the largest gap between a level-1 target and the level-2 "
        "response (units of each variable); the final metrics were re-evaluated from the "
        "component-level design (level-2 responses in place of the targets).\n",
        markdown_table(RUN_HEADERS, runs, 4),
        "\n## Subsystem and component level per concept\n",
        *per_concept_md,
        "\n## Figures\n",
        *(f"\n![{f}](figures/{f}.png)\n" for f in figures[2:]),
    ]
    folder.write_text("report.md", "\n".join(lines))
    return {"tables": tables, "figures": figures}


# -- against the dissertation ---------------------------------------------------------------
def direction_agreement(concepts: Mapping[str, Mapping[str, Any]],
                        published: Mapping[str, Any], threshold_pct: float = 1.0
                        ) -> list[list[Any]]:
    """Per concept: do our metrics move from the reference the way the published ones do?

    Our concept is compared with our reference vehicle (the model's metrics), the published
    concept with the published reference (Table 8), since the two models' reference values
    differ (docs/vehicle_metrics.md). A metric counts when both moved by more than
    ``threshold_pct`` percent; rows: concept, metrics compared, same direction, opposite,
    moved only here, moved only in the dissertation.
    """
    rows = []
    ref = _reference(concepts)["metrics"]
    for name, res in concepts.items():
        pub = published["concepts"].get(name)
        if pub is None:
            continue
        same = opposite = only_ours = only_pub = 0
        for mid, p in pub.items():
            ours = percent_change(ref[mid], res["final"]["metrics"][mid]) if mid in ref else None
            theirs = percent_change(published["table8"][mid], p)
            if ours is None or theirs is None:
                continue
            moved_ours, moved_pub = abs(ours) > threshold_pct, abs(theirs) > threshold_pct
            if moved_ours and moved_pub:
                same += int(np.sign(ours) == np.sign(theirs))
                opposite += int(np.sign(ours) != np.sign(theirs))
            else:
                only_ours += int(moved_ours and not moved_pub)
                only_pub += int(moved_pub and not moved_ours)
        rows.append([name, same + opposite, same, opposite, only_ours, only_pub])
    return rows


AGREEMENT_HEADERS = ["concept", "metrics moved in both", "same direction", "opposite",
                     "moved only here", "moved only in the dissertation"]


def write_published_comparison(folder: Any, concepts: Mapping[str, Mapping[str, Any]],
                               published: Mapping[str, Any] | None, table: str) -> str:
    """Write ``tables/published_metrics`` and ``tables/published_agreement``; return Markdown.

    ``published_metrics`` puts each of our concept metrics beside the dissertation's
    (``table`` names it, e.g. "Table 9"); ``published_agreement`` counts per concept the
    metrics that move from the reference in the same direction in both.
    """
    if not published:
        return ""
    names = [n for n in concepts if n in published["concepts"]]
    if not names:
        return ""
    ref = _reference(concepts)["metrics"]
    headers = ["metric", "units", "reference (ours)", "Table 8",
               *(f"{n} {w}" for n in names for w in ("ours", table))]
    rows = []
    for mid in ref:
        row = [mid, _units(concepts, mid), ref[mid], published["table8"].get(mid, "n/a")]
        for n in names:
            row += [concepts[n]["final"]["metrics"].get(mid, "n/a"),
                    published["concepts"][n].get(mid, "n/a")]
        rows.append(row)
    folder.write_table("published_metrics", headers, rows, 3)
    agree = direction_agreement({n: concepts[n] for n in names}, published)
    folder.write_table("published_agreement", AGREEMENT_HEADERS, agree, 0)
    total = sum(r[1] for r in agree)
    same = sum(r[2] for r in agree)
    return (
        f"\n## Against the dissertation ({table})\n\n"
        f"Our concept metrics beside {published['source'] or table}: "
        "`tables/published_metrics.md`. Direction of change from the reference (ours from "
        f"our model's reference, the dissertation's from Table 8), metrics that moved by more "
        f"than 1 % in both: {same} of {total} move the same way.\n\n"
        + markdown_table(AGREEMENT_HEADERS, agree, 0)
        + "\n\nThe two models start from different reference metrics (our Table 8 comparison "
        "is in docs/vehicle_metrics.md) and the dissertation's GA budget and bounds on the "
        "component level are not fully given, so the metric values are not expected to "
        "match; the direction of change says whether the same design trade is found.\n"
    )
