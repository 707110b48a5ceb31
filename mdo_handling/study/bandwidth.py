"""Study kind ``bandwidth``: vehicle handling bandwidth diagrams (case study 3, §5.3).

A bandwidth diagram shows, per attribute, the minimum and maximum achieved on one chassis
architecture by a family of concepts (Hazare 2014, §5.3): the OEM diagram (Figure 35) from
the brand concepts of case study 1, the aftermarket diagram (Figure 36) from the
maximum-performance concepts of case study 2. Each source is either a finished run folder
of that kind (``run``: its ``results.json``), reused without recomputing, or a study file
(``study``, with an optional ``profile``) that this study runs into ``<run folder>/oem`` or
``<run folder>/aftermarket``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from mdo_handling import ATTRIBUTES
from mdo_handling.study import schema as s
from mdo_handling.study.kinds import StudyKind, register_kind

DIAGRAMS = {"oem": ("brand_concepts", "OEM vehicle handling bandwidth (brand concepts)"),
            "aftermarket": ("max_performance",
                            "Aftermarket vehicle handling bandwidth (maximum-performance "
                            "concepts)")}
"""Diagram -> (study kind of its concepts, title)."""


def _source(kind: str) -> s.Field:
    return s.section({
        "run": s.path(f"results.json of a finished {kind} run to reuse (not recomputed).",
                      default=None),
        "study": s.path(f"{kind} study file to run when no run is given.", default=None),
        "profile": s.string("Profile of that study to run with ('' for none).", default=""),
    }, f"Where the {kind} concepts come from.",
        check=lambda spec, ctx, keypath: _check_source(kind, spec, ctx, keypath))


def _check_source(kind: str, spec: dict[str, Any], ctx: s.Context, keypath: tuple) -> None:
    """A finished run of ``kind`` to reuse, or a study of ``kind`` that validates."""
    import json

    from mdo_handling.study import checks, load_study

    if spec["run"] is not None:
        try:
            found = json.loads(Path(spec["run"]).read_text(encoding="utf-8")).get("kind")
        except (OSError, ValueError, AttributeError) as exc:
            ctx.add((*keypath, "run"), f"{spec['run']} is not a run's results.json: {exc}")
            return
        if found != kind:
            ctx.add((*keypath, "run"), f"{spec['run']} holds a {found!r} run; expected "
                    f"{kind!r}")
    elif spec["study"] is not None:
        study = checks.loaded(ctx, lambda: load_study(spec["study"], spec["profile"] or None))
        if study is not None and study.kind != kind:
            ctx.add((*keypath, "study"), f"{spec['study']} is a {study.kind!r} study; "
                    f"expected {kind!r}")
    else:
        ctx.add(keypath, f"give 'run' (a finished {kind} run's results.json) or 'study' (a "
                "study file to run)")


SECTION = s.section({name: _source(kind) for name, (kind, _) in DIAGRAMS.items()},
                    "Handling bandwidth diagrams from finished or new concept runs (case "
                    "study 3).", default=s.REQUIRED)


def band(concepts: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """Return per attribute the minimum and maximum over the concepts and who reaches them."""
    out: dict[str, Any] = {"min": {}, "max": {}, "argmin": {}, "argmax": {}}
    for a in ATTRIBUTES:
        values = {n: r["final"]["attributes"][a] for n, r in concepts.items()}
        lo, hi = min(values, key=values.get), max(values, key=values.get)
        out["min"][a], out["max"][a] = values[lo], values[hi]
        out["argmin"][a], out["argmax"][a] = lo, hi
    return out


def _bad(study, name: str, message: str) -> None:
    from mdo_handling.study import Problem, StudyError

    raise StudyError([Problem(str(study.file), None, f"bandwidth.{name}", message)])


def _load_source(name: str, spec: dict[str, Any], study, folder, progress) -> dict[str, Any]:
    from mdo_handling.study.runner import run_study

    kind = DIAGRAMS[name][0]
    if spec["run"] is not None:
        results_file = Path(spec["run"])
        progress(f"{name}: reusing the finished run {results_file.parent}")
    elif spec["study"] is not None:
        progress(f"{name}: running {spec['study']}"
                 + (f" (profile {spec['profile']})" if spec["profile"] else ""))
        run_dir = run_study(spec["study"], out=folder.root / name,
                            profile=spec["profile"] or None, seed=study.seed,
                            quiet=getattr(progress, "quiet", False),
                            resume=getattr(folder, "resuming", False))
        results_file = run_dir / "results.json"
        folder.step_done(f"{name} concepts")
    else:
        _bad(study, name, f"give 'run' (a finished {kind} run's results.json) or 'study' "
             "(a study file to run)")
    import json

    results = json.loads(results_file.read_text(encoding="utf-8"))
    if results.get("kind") != kind:
        _bad(study, name, f"{results_file} holds a {results.get('kind')!r} run; expected "
             f"{kind!r}")
    return {"source": str(results_file), "kind": kind,
            "reference_attributes": results["reference_attributes"],
            "concepts": {n: {"final": {"attributes": r["final"]["attributes"]},
                             "converged": r["converged"]}
                         for n, r in results["concepts"].items()},
            "totals": results.get("totals", {})}


def run(study, folder, progress) -> dict[str, Any]:
    """Collect (or compute) both concept families and their bands."""
    out: dict[str, Any] = {"kind": "bandwidth", "diagrams": {}}
    for name in DIAGRAMS:
        src = _load_source(name, study.section[name], study, folder, progress)
        src["band"] = band(src["concepts"])
        out["diagrams"][name] = src
    return out


def report(folder, results: dict[str, Any]) -> None:
    """Write the bandwidth tables, Figures 35-36 and ``report.md``."""
    from mdo_handling.provenance import budget_limited
    from mdo_handling.reporting.figures import attribute_spider
    from mdo_handling.reporting.palette import concept_palette
    from mdo_handling.reporting.tables import markdown_table

    lines = ["# Vehicle handling bandwidth (case study 3)\n",
             "Hazare (2014), §5.3: per attribute, the minimum and maximum achieved by a family "
             "of concepts on the one architecture; higher is better on every axis. The "
             "reference vehicle is drawn for comparison.\n"]
    headers = ["attribute", "reference", "minimum", "by", "maximum", "by", "range"]
    widths = {}
    for name, d in results["diagrams"].items():
        b = d["band"]
        rows = [[a, d["reference_attributes"][a], b["min"][a], b["argmin"][a], b["max"][a],
                 b["argmax"][a], b["max"][a] - b["min"][a]] for a in ATTRIBUTES]
        widths[name] = {a: b["max"][a] - b["min"][a] for a in ATTRIBUTES}
        folder.write_table(f"{name}_bandwidth", headers, rows, 4)
        title = DIAGRAMS[name][1]
        series = {"reference": d["reference_attributes"]}
        series.update({n: c["final"]["attributes"] for n, c in d["concepts"].items()})
        folder.write_figure(f"{name}_bandwidth", attribute_spider(
            series, title=title, band=(b["min"], b["max"]),
            colours=concept_palette(list(d["concepts"])),
            relative_to=d["reference_attributes"]))
        not_conv = [n for n, c in d["concepts"].items() if not c["converged"]]
        source = Path(d["source"])
        shown = (source.relative_to(folder.root) if source.is_relative_to(folder.root)
                 else Path(source.parent.name) / source.name)
        lines += [f"\n## {title}\n", f"Concepts from `{shown}`"
                  + (f"; not converged: {', '.join(not_conv)}" if not_conv else "") + ".\n",
                  markdown_table(headers, rows, 3),
                  f"\n![{name} bandwidth](figures/{name}_bandwidth.png)\n"]
    if set(widths) == set(DIAGRAMS):
        wider = [a for a in ATTRIBUTES if widths["aftermarket"][a] > widths["oem"][a]]
        lines += ["\n## Reading" + (" (not judged: budget-limited run)" if
                                     budget_limited(results) else "") + "\n",
                  "The dissertation expects the aftermarket band to be wider than the OEM band "
                  "(OEMs keep the attributes balanced, aftermarket set-ups push one). Here the "
                  f"aftermarket band is wider in {len(wider)} of {len(ATTRIBUTES)} attributes"
                  + (f" ({', '.join(wider)})" if wider else "") + ".\n"]
    folder.write_text("report.md", "\n".join(lines))


KIND = register_kind(
    StudyKind("bandwidth", SECTION, "Handling bandwidth diagrams (OEM and aftermarket) from "
              "brand and maximum-performance concepts (case study 3).", run=run, report=report)
)
