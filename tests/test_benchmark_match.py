"""Study kind ``benchmark_match`` (case study 4) and the ``mdo-handling n2`` verb."""

from __future__ import annotations

import base64
import csv
import json
import re
import zlib
from pathlib import Path

import pytest

from mdo_handling.cli import main
from mdo_handling.runfolder import RunFolder
from mdo_handling.study import StudyError, load_study
from mdo_handling.study.benchmark_match import (
    NOT_REACHED,
    _toward,
    agreement_summary,
    category,
    load_benchmark,
    load_table17,
    objective_of,
    published_rows,
    published_section,
)
from tests.test_vehicle_design import direct_final_metrics

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "studies" / "benchmark_match.yaml"
VEHICLE_A = ROOT / "studies" / "vehicles" / "benchmark_vehicle_a.yaml"
TABLE17 = ROOT / "studies" / "published" / "hazare2014_table17.yaml"


def test_vehicle_a_file_holds_table_16():
    data = load_benchmark(VEHICLE_A)
    m = data["metrics"]
    assert len(m) == 21
    assert (m["understeer_gradient"], m["yaw_rate_gain"], m["roll_gain"]) == (0.727, 0.491, 2.39)
    assert (m["yaw_moment_sensitivity"], m["nhtsa_stars"]) == (3.327, 4)


def test_bad_benchmark_file_names_the_metric(tmp_path):
    bad = tmp_path / "b.yaml"
    bad.write_text("schema_version: 1\nmetrics: {understeer_gradient: 1.0, roll_gian: 2.0}\n")
    with pytest.raises(StudyError, match="roll_gian"):
        load_benchmark(bad)


def test_objective_matches_every_scored_metric_with_unit_weights():
    obj = objective_of(load_study(STUDY))
    assert obj["kind"] == "benchmark"
    assert len(obj["metrics"]) == 20 and "nhtsa_stars" not in obj["metrics"]
    assert set(obj["weights"].values()) == {1.0}


def test_direction_toward_the_benchmark():
    assert _toward(1.0, 2.0, 1.5) == "toward"
    assert _toward(1.0, 2.0, -0.5) == "away"
    assert _toward(-1.0, -2.0, -2.0) == "unchanged"


def test_table17_file_holds_the_dissertation_columns():
    pub = load_table17(TABLE17)
    b, opt = pub["concepts"]["Vehicle B"], pub["concepts"]["Optimized vehicle B"]
    assert set(b) == set(opt) == set(load_benchmark(VEHICLE_A)["metrics"])
    # by hand from Table 17: understeer gradient, yaw moment sensitivity, rough-road increment
    assert (b["understeer_gradient"], opt["understeer_gradient"]) == (1.197, 0.990)
    assert (b["yaw_moment_sensitivity"], opt["yaw_moment_sensitivity"]) == (2.301, 2.115)
    assert (b["yaw_rate_increment_rough_road"], opt["yaw_rate_increment_rough_road"]) == (
        -1.95, -0.97)
    # Table 17's vehicle B column is Table 8 (the reference vehicle)
    assert b == {k: v for k, v in pub["table8"].items() if k in b}
    assert load_study(STUDY).section["published"] == str(TABLE17)


def test_table17_directions_match_the_text_of_section_5_4():
    """The metrics §5.4 names as not reached are the ones that move away in Table 17,
    with the side-slip gain, which passes vehicle A's value (-1.34 -> -0.99, A -1.29)."""
    pub = load_table17(TABLE17)["concepts"]
    a = load_benchmark(VEHICLE_A)["metrics"]
    moved = {k: _toward(a[k], pub["Vehicle B"][k], pub["Optimized vehicle B"][k]) for k in a}
    assert {k for k, d in moved.items() if d == "away"} == {*NOT_REACHED, "sideslip_gain"}
    assert {k for k, d in moved.items() if d == "unchanged"} == {
        "static_stability_factor", "nhtsa_stars"}


def test_table17_file_without_the_optimized_column_is_refused(tmp_path):
    bad = tmp_path / "t.yaml"
    bad.write_text("schema_version: 1\nkind: published_concepts\n"
                   "concepts: {Vehicle B: {understeer_gradient: 1.197}}\n")
    with pytest.raises(StudyError, match="Optimized vehicle B"):
        load_table17(bad)
    bad.write_text("schema_version: 1\nkind: published_concepts\n"
                   "concepts: {Vehicle B: {understeer_gradent: 1.197}}\n")
    with pytest.raises(StudyError, match="understeer_gradent"):
        load_table17(bad)
    assert load_table17(None) is None


def _small_results() -> dict:
    """Benchmark A, the dissertation's B and optimized B, ours: four metrics by hand."""
    return {
        "units": {"m1": "deg/G"},
        "benchmark": {"metrics": {"m1": 1.0, "m2": 1.0, "m3": -2.0, "m4": 0.5},
                      "matched": ["m1", "m2", "m3", "m4"]},
        # m1: 3 -> 2 toward; m2: 3 -> 5 away; m3: -4 -> 1 passes A (|3| > |2|), away;
        # m4: -1 -> 0.6 across zero toward A (|0.1| < |1.5|)
        "published": {"source": "Table X", "file": "x/table_x.yaml", "concepts": {
            "Vehicle B": {"m1": 3.0, "m2": 3.0, "m3": -4.0, "m4": -1.0},
            "Optimized vehicle B": {"m1": 2.0, "m2": 5.0, "m3": 1.0, "m4": 0.6}}},
        # ours: m1 toward, m2 toward, m3 away, m4 unchanged
        "reference": {"metrics": {"m1": 2.0, "m2": 0.0, "m3": -3.0, "m4": 2.0}},
        "final": {"metrics": {"m1": 1.5, "m2": 0.5, "m3": -6.0, "m4": 2.0}},
    }


def test_direction_against_the_dissertation_on_a_small_example(tmp_path):
    res = _small_results()
    rows = {r[0]: r for r in published_rows(res)}
    assert rows["m1"][1:] == ["deg/G", 1.0, 3.0, 2.0, "toward", 2.0, 1.5, "toward", "yes"]
    assert [rows[k][5] for k in ("m2", "m3", "m4")] == ["away", "away", "toward"]
    assert [rows[k][8] for k in ("m2", "m3", "m4")] == ["toward", "away", "unchanged"]
    assert [rows[k][9] for k in ("m2", "m3", "m4")] == ["no", "yes", "no"]
    assert [category(rows[k][5], rows[k][8]) for k in ("m1", "m2", "m3", "m4")] == [
        "in both", "only here", "in neither", "only in the dissertation"]
    assert agreement_summary(list(rows.values())) == (
        "1 of 4 metrics move toward the benchmark in both, 1 of 4 only here, "
        "1 of 4 only in the dissertation, 1 of 4 in neither.")
    md = "".join(published_section(RunFolder(tmp_path), res))
    assert md.startswith("\n## Against the dissertation (Table 17)")
    assert "in the dissertation m3; here none." in md  # m3 passes A, m4 crosses zero
    table = _rows(tmp_path / "tables" / "published_comparison.csv")
    assert [r["metric"] for r in table] == ["m1", "m2", "m3", "m4"]
    assert float(table[2]["optimized (dissertation)"]) == 1.0
    assert published_section(RunFolder(tmp_path / "none"), {**res, "published": None}) == []


def test_n2_verb_writes_the_diagram_and_checks_the_level(tmp_path, capsys):
    out = tmp_path / "n2.html"
    assert main(["n2", str(STUDY), "--out", str(out), "--level", "2"]) == 0
    html = out.read_text(encoding="utf-8")
    assert 'initialPath = "level2"' in html
    packed = re.search(r'compressedModel = "([^"]+)"', html).group(1)
    tree = json.loads(zlib.decompress(base64.b64decode(packed)))["tree"]
    levels = {c["name"]: c for c in tree["children"]}
    assert {"level1", "level2", "atc_coordination", "atc_consistency"} <= set(levels)
    assert [c["name"] for c in levels["level2"]["children"]] == [
        "kinematics_front", "compliance_front", "kinematics_rear", "compliance_rear"]
    vehicle = levels["level1"]["children"][0]
    analysis = next(c for c in vehicle["children"] if c["name"] == "analysis")
    assert {"subsystem", "tire", "steering", "vehicle", "brand", "objective"} <= {
        c["name"] for c in analysis["children"]}
    assert main(["n2", str(STUDY), "--out", str(tmp_path / "x.html"), "--level", "3"]) == 2
    assert "level must be between 1 and 2" in capsys.readouterr().err


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.mark.slow
def test_fast_profile_through_the_cli(fast_run):
    run = fast_run("benchmark_match")  # the session's CLI run of the fast profile
    assert run.exit_code == 0, run.stderr
    out = run.folder
    status = json.loads((out / "status.json").read_text())
    assert status["state"] == "finished"
    res = json.loads((out / "results.json").read_text())
    # Table 17: three columns and the direction of every metric
    rows = _rows(out / "tables" / "metrics.csv")
    assert len(rows) == 21
    for r in rows:
        k = r["metric"]
        assert float(r["benchmark"]) == res["benchmark"]["metrics"][k]
        assert float(r["original"]) == pytest.approx(res["reference"]["metrics"][k])
        assert float(r["optimized"]) == pytest.approx(res["final"]["metrics"][k])
        assert r["moved"] in ("toward", "away", "unchanged")
    ssf = next(r for r in rows if r["metric"] == "static_stability_factor")
    assert ssf["moved"] == "unchanged"  # T / 2h: no chassis variable changes it
    # Table 18 with % change, Tables 19 and 20
    sub = _rows(out / "tables" / "subsystem.csv")
    assert {r["variable"] for r in sub} == set(res["free_variables"])
    for r in sub:
        before, after = float(r["original"]), float(r["optimized"])
        assert float(r["% change"]) == pytest.approx(100 * (after - before) / abs(before))
    front = _rows(out / "tables" / "bushings_front.csv")
    rear = _rows(out / "tables" / "bushings_rear.csv")
    assert [r["link"] for r in front][-1] == "tie_rod" and len(front) == len(rear) == 5
    assert front[-1]["optimized (N/mm)"] == "rigid"  # the 1e9 N/mm tie rod
    for name in ("tire_cornering_stiffness", "atc_convergence",
                 "front_double_wishbone_geometry", "front_double_wishbone_bump_curves",
                 "front_double_wishbone_bushings", "rear_five_link_geometry",
                 "rear_five_link_bump_curves", "rear_five_link_bushings"):
        assert (out / "figures" / f"{name}.png").read_bytes()[:4] == b"\x89PNG", name
    report = (out / "report.md").read_text()
    assert "Moved toward the benchmark" in report and "Table 19" in report
    # against the dissertation's own Table 17 columns, rebuilt from results.json alone
    pub = _rows(out / "tables" / "published_comparison.csv")
    moved_here = {r["metric"]: r["moved"] for r in rows}
    assert [r["metric"] for r in pub] == res["benchmark"]["matched"]
    for r in pub:
        k = r["metric"]
        assert float(r["optimized (dissertation)"]) == (
            res["published"]["concepts"]["Optimized vehicle B"][k])
        assert r["moved (here)"] == moved_here[k]
        assert r["agree"] == ("yes" if (r["moved (here)"] == "toward") == (
            r["moved (dissertation)"] == "toward") else "no")
    assert next(r for r in pub if r["metric"] == "understeer_gradient")[
        "moved (dissertation)"] == "toward"  # Table 17: 1.197 -> 0.990, A 0.727
    assert "## Against the dissertation (Table 17)" in report
    counts = re.search(r"(\d+) of 20 metrics move toward the benchmark in both, (\d+) of 20 "
                       r"only here, (\d+) of 20 only in the dissertation, (\d+) of 20 in "
                       r"neither\.", report)
    assert sum(int(n) for n in counts.groups()) == 20
    assert all(f"- `{k}`: away in the dissertation" in report for k in NOT_REACHED)
    (out / "tables" / "published_comparison.csv").unlink()
    assert main(["report", str(out)]) == 0
    assert _rows(out / "tables" / "published_comparison.csv") == pub
    assert (out / "report.md").read_text() == report
    # consistency table and the re-evaluated final design
    cons = _rows(out / "tables" / "consistency.csv")
    assert len(cons) == len(res["cascaded_variables"]) + 2
    assert max(float(r["relative gap"]) for r in cons) == pytest.approx(
        res["consistency"]["max_rel"])
    direct = direct_final_metrics(res)
    for k, v in direct.items():
        assert res["final"]["metrics"][k] == pytest.approx(v, rel=1e-8, abs=1e-10), k
    assert 1 <= res["iterations"] <= 2
    assert res["stop_reason"] in ("converged", "iteration_limit")
    assert res["converged"] == (res["stop_reason"] == "converged")
    assert (out / "history.csv").is_file() and (out / "cases.sql").is_file()


@pytest.mark.slow
def test_the_all_in_one_method_runs_to_a_report(tmp_path):
    """``design.method: all_in_one`` on case study 4: the run finishes with its tables and a
    report that says how the design was found (no targets, so no consistency table)."""
    from mdo_handling import api
    from tests.study_copies import shipped_study_copy

    study = shipped_study_copy(tmp_path, """  aio_micro:
    design:
      method: all_in_one
      all_in_one: {pop_size: 4, max_generations: 1, stall_generations: 1, polish: none}
""", name="benchmark_match")
    out = api.run_study(study, tmp_path / "run", profile="aio_micro", quiet=True)
    status = json.loads((out / "status.json").read_text(encoding="utf-8"))
    assert status["state"] == "finished"
    results = json.loads((out / "results.json").read_text(encoding="utf-8"))
    assert results["method"] == "all_in_one" and results["model_evaluations"] > 0
    report = (out / "report.md").read_text(encoding="utf-8")
    assert "All-in-one GA" in report and f"{results['model_evaluations']} model" in report
    assert "Consistency of the final design" not in report
    assert not (out / "tables" / "consistency.csv").exists()
    assert (out / "tables" / "bushings_rear.csv").is_file()
