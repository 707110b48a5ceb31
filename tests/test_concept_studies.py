"""End to end: the shipped case-study files with their fast profiles through the CLI.

One CLI run of ``studies/bandwidth.yaml --profile fast`` runs the shipped brand-concepts
and maximum-performance studies with their fast profiles into ``oem/`` and
``aftermarket/`` (the same call as ``mdo-handling run studies/<kind>.yaml --profile fast``
with the study's seed), so the three run folders are checked from one run of each study.
The checks recompute what they can independently of the run: the consistency gaps from the
stored targets and responses, the metrics from the vehicle file with the final variables
(``mdo-handling metrics``' code path, not the ATC model), the findings from the stored
attributes.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from mdo_handling import ATTRIBUTES
from mdo_handling.cli import main
from mdo_handling.reporting.concepts import slug
from mdo_handling.variables import DESIGN_VARIABLES

pytestmark = pytest.mark.slow
STUDIES = Path(__file__).resolve().parents[1] / "studies"
FIGURES = ("attribute_spider", "attribute_chart", "steering_variables",
           "kinematics_variables", "compliance_variables", "tire_cornering_stiffness",
           "front_suspension_geometry", "front_suspension_bump_curves",
           "front_suspension_bushings")


@pytest.fixture(scope="module")
def bandwidth_run(fast_run):
    """The shipped bandwidth study, fast profile, through the CLI (the session's run)."""
    run = fast_run("bandwidth")
    assert run.exit_code == 0, run.stderr
    return run.folder


def _results(folder: Path) -> dict:
    return json.loads((folder / "results.json").read_text())


def _check_concept_folder(folder: Path, kind: str) -> dict:
    results = _results(folder)
    assert results["kind"] == kind
    status = json.loads((folder / "status.json").read_text())
    assert status["state"] == "finished"
    steps = [s["step"] for s in status["steps"]]
    names = list(results["concepts"])
    assert steps == ["study.expanded.yaml", *(f"concept {n}" for n in names), "results.json",
                     "report"]
    for n in names:
        s = slug(n)
        stored = json.loads((folder / "concepts" / f"{s}.json").read_text())
        assert stored["result"]["final"] == results["concepts"][n]["final"]
        for f in ("history.csv", "cases.sql"):
            assert (folder / "concepts" / s / f).stat().st_size > 0
        for t in ("variables", "bushings", "hardpoints"):
            for ext in ("csv", "md"):
                assert (folder / "tables" / f"{s}_{t}.{ext}").is_file()
    for t in ("attributes", "metrics", "runs"):
        assert (folder / "tables" / f"{t}.csv").is_file()
    report = (folder / "report.md").read_text()
    for f in FIGURES:
        assert (folder / "figures" / f"{f}.png").read_bytes()[:4] == b"\x89PNG"
        assert f"figures/{f}.png" in report
    assert "## Findings" in report
    return results


def _check_consistency(results: dict, max_gap: float | None = 0.15) -> None:
    """Level-2 responses against level-1 targets, recomputed from the stored values.

    ``max_gap`` bounds every relative gap of the fast run (``None``: no bound).
    """
    for name, res in results["concepts"].items():
        level2 = res["level2"]["front"]
        assert set(level2["targets"]) == set(level2["responses"])
        ref = res["reference"]["component_responses"]["front"]
        for i in level2["targets"]:  # |Table 10 value|, or the realized one where larger
            assert res["consistency"]["scale"][i] == max(abs(DESIGN_VARIABLES[i].default),
                                                         abs(ref[i]))
        gaps = {i: abs(level2["targets"][i] - level2["responses"][i])
                / res["consistency"]["scale"][i] for i in level2["targets"]}
        for i, g in gaps.items():
            assert res["consistency"]["per_variable"][i] == pytest.approx(g, abs=1e-12), name
        # the final design carries the level-2 responses, not the targets
        for i, r in level2["responses"].items():
            assert res["final"]["variables"][i] == pytest.approx(r, rel=1e-12)
        if res["converged"]:
            assert res["consistency"]["max_abs"] <= res["tolerances"]["consistency"]
        # the run starts consistent (the reference components) and stays near it even on
        # the fast budget: every relative gap within 15 %. Since issue 13 the sensitivity
        # weights let a target move about 10 % in its first iteration, and two iterations
        # of a tiny GA do not always close that; the full runs: 1 %. Measured on the
        # bandwidth study's fast profile, seeds 0-3, largest gap of MINI / Lexus: at
        # 59f59ff 2.9/0.1, 0.1/0.3, 2.7/5.1, 0.01/0.05 %; after the frequency metrics'
        # Newton refinement (outputs changed by 1e-11) 2.6/10.4, 0.1/0.3, 2.7/9.6,
        # 0.01/0.1 %, Lexus's roll-centre height each time: the path of two ATC
        # iterations, not the model, decides where a gap ends.
        if max_gap is not None:
            assert max(gaps.values()) < max_gap, (name, gaps)


def _check_metrics_reevaluated(results: dict, vehicle: str) -> None:
    """Final metrics = the vehicle file with the final variables, by the metrics CLI code."""
    from mdo_handling.vehicle.analysis import vehicle_metrics

    for name, res in list(results["concepts"].items())[:1]:
        vm = vehicle_metrics(vehicle, overrides=res["final"]["variables"])
        for mid, m in vm["metrics"].items():
            assert res["final"]["metrics"][mid] == pytest.approx(m["value"], rel=1e-6,
                                                                 abs=1e-9), (name, mid)
        for a in ATTRIBUTES:
            assert res["final"]["attributes"][a] == pytest.approx(vm["attributes"][a],
                                                                  abs=1e-9)


def _check_findings(folder: Path, results: dict, expected: list[tuple[str, str, bool]]):
    found = json.loads((folder / "findings.json").read_text())
    assert [f["statement"] for f in found] == [
        f"{c} concept is {'best' if b else 'least'} in {a}" for c, a, b in expected]
    for f, (c, a, best) in zip(found, expected, strict=True):
        values = {n: r["final"]["attributes"][a] for n, r in results["concepts"].items()}
        winner = max(values, key=values.get) if best else min(values, key=values.get)
        assert f["holds"] == (winner == c)
    report = (folder / "report.md").read_text()
    for f in found:
        assert f["statement"] in report


def test_brand_concepts_fast(bandwidth_run):
    folder = bandwidth_run / "oem"
    results = _check_concept_folder(folder, "brand_concepts")
    assert list(results["concepts"]) == ["MINI", "Lexus"]
    ref = results["reference_attributes"]
    assert [ref[a] for a in ATTRIBUTES] == pytest.approx([-3 / 13, -0.5, -0.5, -1 / 3])
    # Table 2's MINI % differences on the reference attributes (case study 1, step three)
    t = results["objectives"]["MINI"]["targets"]
    assert t["sporty"] == pytest.approx(-3 / 13 * (1 - 0.184))
    assert t["comfort"] == pytest.approx(-0.5 * (1 + 0.129))
    assert results["objectives"]["MINI"]["weights"]["fun_to_drive"] == pytest.approx(
        4.78 / (4.63 + 4.78 + 3.16 + 3.93))
    _check_consistency(results)
    vehicle = next(iter(results["concepts"].values()))["reference"]["vehicle"]
    _check_metrics_reevaluated(results, vehicle)
    _check_findings(folder, results, [("MINI", "sporty", True), ("MINI", "fun_to_drive", True),
                                      ("Lexus", "comfort", True), ("MINI", "safety", False),
                                      ("MINI", "comfort", False)])


def test_max_performance_fast(bandwidth_run):
    folder = bandwidth_run / "aftermarket"
    results = _check_concept_folder(folder, "max_performance")
    assert list(results["concepts"]) == ["Sporty", "Comfort"]
    goal = results["objectives"]["Sporty"]["targets"]
    assert goal["sporty"] == pytest.approx(-3 / 13 + 5 * 3 / 13)  # 500 % better
    assert results["objectives"]["Comfort"]["weights"] == {
        "sporty": 0.1, "fun_to_drive": 0.1, "comfort": 0.7, "safety": 0.1}
    # no bound on the gaps of this fast run: the 500 % aspiration pulls the targets beyond
    # what the components reach, and two ATC iterations do not pull them back (measured:
    # Sporty 10 % on lateral-force camber compliance, Comfort 21 % on aligning-torque
    # compliance steer); the full-setting runs converge (tests/test_full_concept_studies.py)
    _check_consistency(results, max_gap=None)
    _check_findings(folder, results, [("Sporty", "sporty", True), ("Comfort", "comfort", True)])


def test_bandwidth_fast_and_reuse(bandwidth_run, tmp_path):
    results = _results(bandwidth_run)
    assert json.loads((bandwidth_run / "status.json").read_text())["state"] == "finished"
    for name, sub in (("oem", "oem"), ("aftermarket", "aftermarket")):
        d = results["diagrams"][name]
        concepts = _results(bandwidth_run / sub)["concepts"]
        for a in ATTRIBUTES:
            values = [c["final"]["attributes"][a] for c in concepts.values()]
            assert d["band"]["min"][a] == pytest.approx(min(values))
            assert d["band"]["max"][a] == pytest.approx(max(values))
        assert (bandwidth_run / "figures" / f"{name}_bandwidth.png").is_file()
        assert (bandwidth_run / "tables" / f"{name}_bandwidth.csv").is_file()
    assert "figures/oem_bandwidth.png" in (bandwidth_run / "report.md").read_text()
    # reuse the finished runs instead of recomputing them
    study = tmp_path / "bw.yaml"
    study.write_text(
        "schema_version: 1\nkind: bandwidth\nbandwidth:\n"
        f"  oem: {{run: {bandwidth_run / 'oem' / 'results.json'}}}\n"
        f"  aftermarket: {{run: {bandwidth_run / 'aftermarket' / 'results.json'}}}\n")
    out = tmp_path / "reuse"
    assert main(["run", str(study), "--out", str(out), "-q"]) == 0
    again = _results(out)
    assert again["diagrams"]["oem"]["band"] == results["diagrams"]["oem"]["band"]
    assert not (out / "oem").exists()


def test_report_rebuilds_the_brand_run_without_rerunning(bandwidth_run, tmp_path):
    folder = tmp_path / "copy"
    shutil.copytree(bandwidth_run / "oem", folder)
    before = sorted(p.relative_to(folder) for p in folder.rglob("*") if p.is_file())
    shutil.rmtree(folder / "figures")
    shutil.rmtree(folder / "tables")
    (folder / "report.md").unlink()
    assert main(["report", str(folder)]) == 0
    after = sorted(p.relative_to(folder) for p in folder.rglob("*") if p.is_file())
    assert after == before


def test_bandwidth_without_a_source_is_an_error(tmp_path, capsys):
    study = tmp_path / "bw.yaml"
    study.write_text("schema_version: 1\nkind: bandwidth\nbandwidth: {oem: {}, "
                     "aftermarket: {}}\n")
    assert main(["run", str(study), "--out", str(tmp_path / "o"), "-q"]) == 2
    assert "bandwidth.oem: give 'run'" in capsys.readouterr().err


def test_wrong_kind_of_reused_run_is_an_error(bandwidth_run, tmp_path, capsys):
    study = tmp_path / "bw.yaml"
    study.write_text(
        "schema_version: 1\nkind: bandwidth\nbandwidth:\n"
        f"  oem: {{run: {bandwidth_run / 'aftermarket' / 'results.json'}}}\n"
        f"  aftermarket: {{run: {bandwidth_run / 'aftermarket' / 'results.json'}}}\n")
    assert main(["run", str(study), "--out", str(tmp_path / "o"), "-q"]) == 2
    assert "expected 'brand_concepts'" in capsys.readouterr().err


def test_numbers_are_finite(bandwidth_run):
    for sub in ("oem", "aftermarket"):
        for res in _results(bandwidth_run / sub)["concepts"].values():
            vals = [*res["final"]["metrics"].values(), *res["final"]["attributes"].values(),
                    *res["final"]["variables"].values()]
            assert np.all(np.isfinite(vals))


def test_report_in_a_fresh_process(bandwidth_run, tmp_path):
    """``mdo-handling report`` must know the lazily registered kinds without a run first."""
    import subprocess
    import sys

    folder = tmp_path / "copy"
    shutil.copytree(bandwidth_run / "aftermarket", folder)
    (folder / "report.md").unlink()
    code = ("import sys; from mdo_handling.cli import main; "
            f"sys.exit(main(['report', {str(folder)!r}]))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert "Maximum-performance concepts" in (folder / "report.md").read_text()
