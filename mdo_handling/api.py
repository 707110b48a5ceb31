"""Public facade: what the CLI and users call."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from mdo_handling import ATTRIBUTES, __version__, registry
from mdo_handling.market import MarketData, load_market, market_report, reference_attributes
from mdo_handling.registry import metric_definitions
from mdo_handling.study import Problem, Study, StudyError, json_schema, load_study
from mdo_handling.study.runner import default_run_folder, report_run, run_study
from mdo_handling.vehicle import Vehicle, load_vehicle
from mdo_handling.vehicle.analysis import step_steer_report, vehicle_metrics

__all__ = [
    "ATTRIBUTES",
    "MarketData",
    "Study",
    "StudyError",
    "Vehicle",
    "__version__",
    "check_study",
    "compare_runs",
    "default_run_folder",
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
    from mdo_handling.vehicle.design import study_problem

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
