"""Public facade: what the CLI and users call."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from mdo_handling import ATTRIBUTES, __version__, registry
from mdo_handling.market import MarketData, load_market
from mdo_handling.study import Problem, Study, StudyError, json_schema, load_study
from mdo_handling.vehicle import Vehicle, load_vehicle
from mdo_handling.vehicle_analysis import step_steer_report, vehicle_metrics

__all__ = [
    "ATTRIBUTES",
    "MarketData",
    "Study",
    "StudyError",
    "Vehicle",
    "__version__",
    "check_study",
    "compare_runs",
    "json_schema",
    "list_plugins",
    "load_market",
    "load_study",
    "load_vehicle",
    "market_report",
    "metric_definitions",
    "reference_attributes",
    "report_run",
    "run_study",
    "step_steer_report",
    "validate_study",
    "variable_catalogue",
    "vehicle_metrics",
    "write_study_n2",
    "write_study_template",
]


def validate_study(file: str | Path, profile: str | None = None) -> Study:
    """Load and validate a study file; raise :class:`StudyError` on bad input."""
    return load_study(file, profile)


def list_plugins() -> dict[str, Any]:
    """Return every plugin found, per group, with its distribution, and the failures."""
    out: dict[str, Any] = {"plugins": {}, "failures": []}
    for group in registry.GROUPS:
        reg = registry.registry(group)
        loaded, failures = reg.load_all()
        entries = reg.entries()
        out["plugins"][group] = [
            {
                "name": name,
                "value": entries[name].value,
                "distribution": entries[name].distribution,
                "version": entries[name].version,
                "description": getattr(cls, "description", ""),
            }
            for name, cls in sorted(loaded.items())
        ]
        out["failures"] += [
            {"group": group, "name": f.entry.name, "distribution": f.entry.distribution,
             "version": f.entry.version, "error": f.error}
            for f in failures
        ]
    return out


def metric_definitions(with_attributes_only: bool = True) -> list[Any]:
    """Return the installed metric plugins as instances, ordered by K index then id.

    Parameters
    ----------
    with_attributes_only : bool
        Keep only the metrics associated with at least one attribute (Table 5).
    """
    loaded, _ = registry.metrics().load_all()
    metrics = [cls() for cls in loaded.values()]
    if with_attributes_only:
        metrics = [m for m in metrics if m.attributes]
    return sorted(metrics, key=lambda m: (m.k_index is None, m.k_index or 0, m.id))


def _metric_vector(metrics: list[Any], values: dict[str, float], what: str) -> np.ndarray:
    unknown = sorted(set(values) - {m.id for m in metrics})
    if unknown:
        raise KeyError(
            f"{what}: unknown metric id(s) {', '.join(unknown)}; known: "
            f"{', '.join(m.id for m in metrics)}"
        )
    return np.array([values.get(m.id, m.reference_value) for m in metrics], float)


def reference_attributes(
    reference_metrics: dict[str, float] | None = None,
    vehicle_metrics: dict[str, float] | None = None,
) -> dict[str, float]:
    """Return the attributes (Eq. 2) of a vehicle's metrics normalized by a reference's.

    With no arguments both are the metric plugins' reference values (Table 8), every
    normalized metric is one and the result is case study 1's step one.
    """
    from components.brand_scoring import attributes

    metrics = metric_definitions()
    ref = _metric_vector(metrics, reference_metrics or {}, "reference_metrics")
    veh = ref if vehicle_metrics is None else _metric_vector(metrics, vehicle_metrics,
                                                              "vehicle_metrics")
    a = attributes(veh, ref, metrics)[0]
    return dict(zip(ATTRIBUTES, map(float, a), strict=True))


def market_report(
    market_file: str | Path,
    brands: list[str] | None = None,
    reference_metrics: dict[str, float] | None = None,
    vehicle_metrics: dict[str, float] | None = None,
) -> dict[str, Any]:
    """Return % differences, DNA weights and desired targets for every brand.

    Parameters
    ----------
    market_file : str or Path
        Market-data YAML file.
    brands : list of str, optional
        Subset of brands; all when omitted.
    reference_metrics : dict, optional
        Reference vehicle's metrics (defaults: Table 8 via the metric plugins).
    vehicle_metrics : dict, optional
        A vehicle to score against the reference (its attributes are reported too).
    """
    market = load_market(market_file)
    chosen = brands or market.brands
    unknown = [b for b in chosen if b not in market.ratings]
    if unknown:
        raise KeyError(f"unknown brand(s) {', '.join(unknown)} in {market_file}; brands: "
                       f"{', '.join(market.brands)}")
    ref_attrs = reference_attributes(reference_metrics)
    ref_vec = np.array([ref_attrs[a] for a in ATTRIBUTES])

    def named(v: np.ndarray) -> dict[str, float]:
        return dict(zip(ATTRIBUTES, map(float, v), strict=True))

    out: dict[str, Any] = {
        "market_file": str(market_file),
        "reference_brand": market.reference_brand,
        "reference_attributes": ref_attrs,
        "brands": {},
        "tradeoff_weights": {n: named(w) for n, w in market.tradeoff_weights.items()},
    }
    if vehicle_metrics is not None:
        out["vehicle_attributes"] = reference_attributes(reference_metrics, vehicle_metrics)
    for b in chosen:
        out["brands"][b] = {
            "ratings": named(market.ratings[b]),
            "percent_difference": named(market.pct_difference(b)),
            "percent_difference_source": "published" if b in market.published_pct else "computed",
            "percent_difference_computed": named(market.computed_pct_difference(b)),
            "dna_weights": named(market.dna_weights(b)),
            "desired_targets": named(market.desired_targets(b, ref_vec)),
        }
    return out


def default_run_folder(study_file: str | Path) -> Path:
    """Return the default run folder: ``<study stem>_out`` next to the study file."""
    study_file = Path(study_file)
    return study_file.with_name(f"{study_file.stem}_out")


def run_study(
    file: str | Path,
    out: str | Path | None = None,
    profile: str | None = None,
    seed: int | None = None,
    quiet: bool = False,
) -> Path:
    """Validate and run a study; write everything into one run folder; return its path.

    The expanded study (defaults filled in, seed and profile applied) is written first, then
    ``results.json``, then the kind's tables, figures and ``report.md``; ``status.json`` says
    which steps finished. An interrupted (Ctrl-C) or failed run is marked as such and leaves
    only complete files behind.
    """
    from mdo_handling import provenance as prov
    from mdo_handling.progress import running
    from mdo_handling.runfolder import RunFolder
    from mdo_handling.study import KINDS

    study = load_study(file, profile)
    if seed is not None:
        study.data["seed"] = int(seed)
    provenance = prov.collect(study, profile)
    kind = KINDS[study.kind]
    if kind.run is None:
        raise StudyError([Problem(str(file), None, "kind",
                                  f"study kind {study.kind!r} cannot be run")])
    folder = RunFolder(out if out is not None else default_run_folder(file))
    folder.annotate("provenance", provenance)
    with running(quiet) as progress:  # a study inside a study keeps the outer clock
        progress(f"{study.kind} study {study.file.name} -> {folder.root}")
        folder.write_yaml("study.expanded.yaml", {**study.data, "_source": str(study.file),
                                                  "_profile": profile})
        folder.step_done("study.expanded.yaml")
        try:
            results = kind.run(study, folder, progress)
            provenance["seeds"] = prov.concept_seeds(results)
            results = {"provenance": provenance, **results}
            folder.annotate("provenance", provenance)
            folder.write_json("results.json", results)
            folder.step_done("results.json")
            if kind.report is not None:
                write_report(kind, folder, results)
                folder.step_done("report")
        except KeyboardInterrupt:
            folder.finish("interrupted", "interrupted by the user (Ctrl-C)")
            raise
        except Exception as exc:
            folder.finish("failed", f"{type(exc).__name__}: {exc}")
            raise
        folder.finish("finished")
        progress(f"done: {folder.root}")
        return folder.root


def report_run(run_dir: str | Path) -> Path:
    """Rebuild the tables, figures and ``report.md`` of a finished run without re-running."""
    import yaml

    from mdo_handling.runfolder import RunFolder
    from mdo_handling.study import KINDS, ensure_builtin_kinds

    ensure_builtin_kinds()  # the lazily registered kinds (their reports) must be known
    run_dir = Path(run_dir)
    expanded = run_dir / "study.expanded.yaml"
    results = run_dir / "results.json"
    for needed in (expanded, results):
        if not needed.is_file():
            raise StudyError([Problem(str(needed), None, "",
                                      "not found: is this a finished run folder?")])
    kind_name = yaml.safe_load(expanded.read_text(encoding="utf-8")).get("kind")
    if kind_name not in KINDS or KINDS[kind_name].report is None:
        raise StudyError([Problem(str(expanded), None, "kind",
                                  f"no report for study kind {kind_name!r}")])
    folder = RunFolder(run_dir)
    write_report(KINDS[kind_name], folder, folder.read_json("results.json"))
    return run_dir


def write_report(kind: Any, folder: Any, results: dict[str, Any]) -> None:
    """Write a kind's tables, figures and ``report.md``, opened by the provenance header.

    The header (:func:`mdo_handling.provenance.header_markdown`) carries the budget banner
    of a budget-limited run; runs written before provenance existed get none. The same
    content is written as the self-contained ``report.html``.
    """
    from mdo_handling import provenance as prov
    from mdo_handling.reporting.html import write_report_html

    kind.report(folder, results)
    report_md = folder.path("report.md")
    if "provenance" in results and report_md.is_file():
        text = report_md.read_text(encoding="utf-8")
        folder.write_text("report.md", prov.stamp_report(text, results["provenance"]))
    write_report_html(folder)


def write_study_n2(file: str | Path, out: str | Path, level: int | None = None,
                   profile: str | None = None) -> Path:
    """Write the N2 diagram of a study's vehicle-design Problem (no browser).

    Parameters
    ----------
    file : str or Path
        A study with a ``design`` section (e.g. ``studies/benchmark_match.yaml``).
    out : str or Path
        HTML file to write.
    level : int, optional
        Open the diagram zoomed on ATC level ``level`` (1 vehicle, 2 components).
    profile : str, optional
        Profile of the study to apply first.
    """
    from mdo_handling.atc import write_n2
    from mdo_handling.vehicle_design import study_problem

    study = load_study(file, profile)
    prob = study_problem(study)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        write_n2(prob, str(out), level=level)
    except ValueError as exc:
        raise StudyError([Problem(str(file), None, "--level", str(exc))]) from None
    return out


def write_study_template(kind: str, out: str | Path) -> Path:
    """Write the commented template of study ``kind`` to ``out`` (see
    :mod:`mdo_handling.study.template`); it validates and runs as written."""
    from mdo_handling.study.template import write_template

    return write_template(kind, out)


def variable_catalogue() -> dict[str, list[dict[str, Any]]]:
    """Every design variable (level 1), suspension hardpoint and bushing (level 2) and
    metric with units, bounds, owner and description (:mod:`mdo_handling.catalogue`)."""
    from mdo_handling.catalogue import catalogue

    return catalogue()


def compare_runs(run_a: str | Path, run_b: str | Path) -> dict[str, Any]:
    """Side-by-side of two run folders (:func:`mdo_handling.compare.compare_runs`)."""
    from mdo_handling.compare import compare_runs as _compare

    return _compare(run_a, run_b)


def check_study(file: str | Path, profile: str | None = None) -> dict[str, Any]:
    """OpenMDAO configuration checks of a study's Problem (:mod:`mdo_handling.check`)."""
    from mdo_handling.check import check_study as _check

    return _check(str(file), profile)
