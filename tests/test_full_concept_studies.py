"""Case studies 1 and 2 with the shipped studies' full settings: consistency and findings.

The shipped ``studies/brand_concepts.yaml`` (all five brands) and
``studies/max_performance.yaml`` (the four weight sets of Table 12) run through the CLI once
each with their full GA and ATC budgets, as two processes at once (marked ``full``: not in
the default run, ``python -m pytest -q -m full``; about 15 minutes on two cores). Every concept must
converge by the ATC driver's criteria (or stop on the iteration limit still consistent),
its level-2 responses must match its level-1 targets within the driver's consistency
tolerance (recomputed here from the stored targets and responses), and the dissertation's
qualitative findings are checked on the attributes re-evaluated from the component-level
design:

* §5.1 (text after Figure 14): MINI best in sporty and fun-to-drive, Lexus best in comfort,
  Volvo best in safety, Toyota least sporty (and least fun-to-drive; MINI least safe and
  least comfortable): each holds or the report explains it with numbers
  (``test_brand_findings_of_the_dissertation``);
* §5.2 (Figure 27): each maximum-performance concept is the best in its own attribute
  (at least three of the four).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mdo_handling.study.brand_concepts import FINDINGS
from mdo_handling.study.max_performance import focus
from mdo_handling.variables import DESIGN_VARIABLES

pytestmark = [pytest.mark.slow, pytest.mark.full]
STUDIES = Path(__file__).resolve().parents[1] / "studies"


@pytest.fixture(scope="module")
def full_runs(tmp_path_factory) -> dict[str, Path]:
    """Both shipped studies through the CLI, as two processes at once (one per core)."""
    base = tmp_path_factory.mktemp("full")
    runs = {}
    for kind in ("brand_concepts", "max_performance"):
        out = base / kind
        runs[kind] = (out, subprocess.Popen(
            [sys.executable, "-m", "mdo_handling.cli", "run", str(STUDIES / f"{kind}.yaml"),
             "--out", str(out), "-q"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
            text=True, env={**os.environ, "OPENMDAO_REPORTS": "0"}))
    for kind, (_, proc) in runs.items():
        stdout, stderr = proc.communicate()
        assert proc.returncode == 0, (kind, stdout[-2000:], stderr[-2000:])
    return {kind: out for kind, (out, _) in runs.items()}


@pytest.fixture(scope="module")
def brand_folder(full_runs) -> Path:
    return full_runs["brand_concepts"]


@pytest.fixture(scope="module")
def brand_run(brand_folder) -> dict:
    return json.loads((brand_folder / "results.json").read_text())


@pytest.fixture(scope="module")
def brand_findings(brand_folder) -> dict:
    report = (brand_folder / "report.md").read_text()
    found = json.loads((brand_folder / "findings.json").read_text())
    for f in found:
        assert f["statement"] in report and f["reason"] in report
    return {f["statement"]: f for f in found}


@pytest.fixture(scope="module")
def max_performance_run(full_runs) -> dict:
    return json.loads((full_runs["max_performance"] / "results.json").read_text())


def _check_converged_consistently(results: dict) -> None:
    for name, res in results["concepts"].items():
        # converged by every criterion, or stopped on the iteration limit still consistent
        # (gaps within the tolerance below): the cascade of issue 13 converged in 4-11
        # iterations in every measured concept, but its level-1 GA is stochastic
        assert res["converged"] or res["stop_reason"] == "iteration_limit", name
        tol = res["tolerances"]["consistency"]
        assert tol == pytest.approx(1e-2)
        level2 = res["level2"]["front"]
        ref = res["reference"]["component_responses"]["front"]
        scale = {i: max(abs(DESIGN_VARIABLES[i].default), abs(ref[i])) for i in ref}
        assert res["consistency"]["scale"] == pytest.approx(scale, rel=1e-12)
        gaps = [abs(level2["targets"][i] - level2["responses"][i]) / scale[i]
                for i in level2["targets"]]
        assert max(gaps) <= tol, name
        # the split partition's shared knuckle points (the axle partition has one set)
        assert res["consistency"]["per_variable"].get("hardpoints_front", 0.0) <= tol, name
        if "hardpoints_front" not in res["consistency"]["per_variable"]:
            assert level2["hardpoint_copy_gap_mm"] == 0.0, name
        # the design moved from the consistent start (the reference components)
        assert res["final"]["objective"] < res["reference"]["component_design"]["objective"]


def _ranking(results: dict, attribute: str, best: bool) -> str:
    values = {n: r["final"]["attributes"][attribute] for n, r in results["concepts"].items()}
    return max(values, key=values.get) if best else min(values, key=values.get)


def test_every_brand_concept_converges_consistently(brand_run):
    assert list(brand_run["concepts"]) == ["BMW", "MINI", "Toyota", "Lexus", "Volvo"]
    _check_converged_consistently(brand_run)


@pytest.mark.parametrize(("concept", "attribute", "best"), FINDINGS)
def test_brand_findings_of_the_dissertation(brand_run, brand_findings, concept, attribute,
                                            best):
    """Each finding holds, or the report explains it with numbers.

    Which findings hold depends on the model (issue 14 changed the metrics; the reference
    became one car in issue 13); docs/case_studies.md lists them for the full run. A finding
    that does not hold must be explained: the attribute values of the concepts and, on the
    concept's own Eq. 5, its design against the winner's.
    """
    winner = _ranking(brand_run, attribute, best)
    found = brand_findings[f"{concept} concept is {'best' if best else 'least'} in {attribute}"]
    assert found["holds"] == (winner == concept)
    if winner != concept:
        # a finding our model does not reproduce is explained in the report with the
        # attribute values and, where the winner's design scores on the concept's own
        # Eq. 5, with both objectives (the trade-off or the search decided it)
        values = brand_run["concepts"]
        assert f"{attribute}:" in found["reason"] and winner in found["reason"]
        if "own_objective" in found:
            assert found["own_objective"] == pytest.approx(
                values[concept]["final"]["objective"], rel=1e-9)
            assert np.isfinite(found["winner_objective"])


def test_every_max_performance_concept_converges_consistently(max_performance_run):
    assert list(max_performance_run["concepts"]) == ["Sporty", "Fun-to-Drive", "Comfort",
                                                     "Safety"]
    _check_converged_consistently(max_performance_run)
    # one element per axle and the windowed stationarity test (studies/max_performance.yaml,
    # measured 2026-12-24): every weight set is declared converged, in 15-40 iterations
    for name, res in max_performance_run["concepts"].items():
        assert res["converged"], (name, res["stop_reason"])
        assert res["level2"]["front"]["hardpoint_copy_gap_mm"] == 0.0, name


def test_each_max_performance_concept_is_best_in_its_own_attribute(max_performance_run):
    """§5.2: each concept is best in the attribute its weight set favours (0.7 of it)."""
    held = [name for name, objective in max_performance_run["objectives"].items()
            if _ranking(max_performance_run, focus(objective["weights"]), True) == name]
    assert len(held) >= 3, held
