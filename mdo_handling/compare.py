"""Side-by-side comparison of two run folders (``mdo-handling compare RUN_A RUN_B``).

Each run's ``results.json`` is read into designs (:func:`designs_of`): a concept study's
concepts, a benchmark match's optimized vehicle, a Pareto selection's brand picks. Every
design both runs share is compared entry by entry (attributes, metrics, subsystem
variables, hardpoints, bushings) with the project's one % change
(:func:`~mdo_handling.reporting.numbers.percent_change`). Runs of different profiles,
kinds, seeds or tool versions are flagged, so that a fast run is never compared with a full
one unawares.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from mdo_handling import ATTRIBUTES
from mdo_handling.reporting.numbers import percent_change, units_label

SECTIONS = ("attributes", "metrics", "variables", "hardpoints", "bushings")

COMPARED_KINDS = ("brand_concepts", "max_performance", "benchmark_match", "pareto_selection")


def read_run(run_dir: str | Path) -> dict[str, Any]:
    """Return a finished run folder's ``results.json``.

    Raises
    ------
    StudyError
        When the folder has no ``results.json``.
    """
    import json

    from mdo_handling.study import Problem, StudyError

    path = Path(run_dir) / "results.json"
    if not path.is_file():
        raise StudyError([Problem(str(path), None, "", "not found: is this a finished run "
                                                        "folder?")])
    return json.loads(path.read_text(encoding="utf-8"))


def _level2(design: dict[str, dict[str, float]], level2: Mapping[str, Any]) -> None:
    for axle, lv in level2.items():
        for point, xyz in lv.get("hardpoints", {}).items():
            for c, v in zip("xyz", xyz, strict=True):
                design["hardpoints"][f"{axle}.{point}.{c}"] = float(v)
        for link, k in lv.get("bushings", {}).items():
            design["bushings"][f"{axle}.{link}"] = float(k)


def _vehicle_design(res: Mapping[str, Any]) -> dict[str, dict[str, float]]:
    design = {s: {} for s in SECTIONS}
    design["attributes"] = dict(res["final"].get("attributes", {}))
    design["metrics"] = dict(res["final"]["metrics"])
    design["variables"] = dict(res["final"]["variables"])
    _level2(design, res.get("level2", {}))
    return design


def designs_of(results: Mapping[str, Any]) -> tuple[dict[str, dict], dict[str, str]]:
    """Return (design name -> section -> entry -> value, entry -> units) of a run's results."""
    kind = results.get("kind") or results.get("provenance", {}).get("kind")
    units: dict[str, str] = {}
    out: dict[str, dict] = {}
    if "concepts" in results and isinstance(results["concepts"], Mapping):
        for name, res in results["concepts"].items():
            out[name] = _vehicle_design(res)
            units.update(res.get("units", {}))
    elif kind == "benchmark_match" or ("final" in results and "level2" in results):
        out["optimized"] = _vehicle_design(results)
        units.update(results.get("units", {}))
    elif "modes" in results:
        units.update(results.get("metric_units", {}))
        from mdo_handling.variables import DESIGN_VARIABLES

        units.update({n: DESIGN_VARIABLES[n].units for n in results.get("variables", [])
                      if n in DESIGN_VARIABLES})
        for mode, res in results["modes"].items():
            for brand, pick in res["picks"].items():
                metrics = dict(zip(results["metrics"], res["metrics"][pick["index"]],
                                   strict=True))
                out[f"{mode}: {brand}"] = {"attributes": dict(pick["attributes"]),
                                           "metrics": metrics,
                                           "variables": dict(pick["design"]),
                                           "hardpoints": {}, "bushings": {}}
    units.update({"hardpoints": "mm", "bushings": "N/mm"})
    return out, units


def _run_summary(path: str | Path, results: Mapping[str, Any]) -> dict[str, Any]:
    p = results.get("provenance", {})
    return {"path": str(path), "kind": results.get("kind") or p.get("kind"),
            "profile": p.get("profile"), "seed": p.get("seed"), "version": p.get("version"),
            "git_commit": p.get("git_commit"), "budget_limited": p.get("budget_limited"),
            "study_sha256": p.get("study_sha256")}


def _warnings(a: Mapping[str, Any], b: Mapping[str, Any]) -> list[str]:
    out = []
    for key, what in (("kind", "study kinds"), ("profile", "profiles"), ("seed", "seeds"),
                      ("version", "tool versions"), ("study_sha256", "study files")):
        if a[key] != b[key]:
            out.append(f"different {what}: {a[key]!r} (A) and {b[key]!r} (B)")
    for name, run in (("A", a), ("B", b)):
        if run["budget_limited"]:
            out.append(f"run {name} is budget-limited (profile {run['profile']!r})")
        if run["kind"] not in COMPARED_KINDS:
            out.append(f"run {name} is a {run['kind']!r} study: compare reads designs of "
                       f"{', '.join(COMPARED_KINDS)}")
    return out


def compare_runs(run_a: str | Path, run_b: str | Path) -> dict[str, Any]:
    """Compare two run folders; return ``{"runs", "warnings", "designs", "rows"}``.

    ``rows`` holds one entry per compared value: ``design``, ``section``, ``name``,
    ``units``, ``a``, ``b``, ``change_percent`` (B against A; None when A is zero or the
    entry is missing in one run). ``designs`` lists the design names found in both runs,
    ``only_a`` and ``only_b`` the others.
    """
    ra, rb = read_run(run_a), read_run(run_b)
    da, units_a = designs_of(ra)
    db, units_b = designs_of(rb)
    units = {**units_b, **units_a}
    runs = {"a": _run_summary(run_a, ra), "b": _run_summary(run_b, rb)}
    common = [n for n in da if n in db]
    rows = []
    for name in common:
        for section in SECTIONS:
            entries = list(dict.fromkeys([*da[name][section], *db[name][section]]))
            for entry in entries:
                va, vb = da[name][section].get(entry), db[name][section].get(entry)
                unit_key = section if section in ("hardpoints", "bushings") else entry
                change = (percent_change(va, vb) if va is not None and vb is not None
                          else None)
                rows.append({"design": name, "section": section, "name": entry,
                             "units": units_label(units.get(unit_key)) if section !=
                             "attributes" else units_label(None),
                             "a": va, "b": vb, "change_percent": change})
    return {"runs": runs, "warnings": _warnings(runs["a"], runs["b"]), "designs": common,
            "only_a": [n for n in da if n not in db], "only_b": [n for n in db if n not in da],
            "rows": rows}


def comparison_markdown(comparison: Mapping[str, Any]) -> str:
    """The comparison as Markdown: the two runs, the warnings, one table per section."""
    from mdo_handling.reporting.tables import markdown_table

    a, b = comparison["runs"]["a"], comparison["runs"]["b"]
    lines = ["# Comparison of two runs\n",
             markdown_table(["", "A", "B"], [[k, str(a[k]), str(b[k])] for k in a]) + "\n"]
    if comparison["warnings"]:
        lines += ["> **" + w + "**\n" for w in comparison["warnings"]]
    if comparison["only_a"] or comparison["only_b"]:
        lines.append(f"Only in A: {', '.join(comparison['only_a']) or 'none'}; only in B: "
                     f"{', '.join(comparison['only_b']) or 'none'}.\n")
    for section in SECTIONS:
        rows = [r for r in comparison["rows"] if r["section"] == section]
        if not rows:
            continue
        if section == "attributes":
            rows.sort(key=lambda r: (r["design"], ATTRIBUTES.index(r["name"])
                                     if r["name"] in ATTRIBUTES else 9))
        lines += [f"\n## {section.capitalize()}\n", markdown_table(
            ["design", "name", "units", "A", "B", "% change B vs A"],
            [[r["design"], r["name"], r["units"], "n/a" if r["a"] is None else r["a"],
              "n/a" if r["b"] is None else r["b"],
              "n/a" if r["change_percent"] is None else r["change_percent"]]
             for r in rows], 4)]
    return "\n".join(lines) + "\n"
