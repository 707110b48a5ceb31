"""Concept report (Tables 9-11, Figures 14-26) and bandwidth pieces on synthetic results."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from mdo_handling.reporting import concepts as rc
from mdo_handling.runfolder import RunFolder
from tests.concept_results import brand_concepts, concept_result


def test_percent_change_and_slug():
    assert rc.percent_change(16.4, 17.3) == pytest.approx(100 * (17.3 - 16.4) / 16.4)
    assert rc.percent_change(0.0, 1.0) is None
    assert rc.slug("Fun-to-Drive") == "fun_to_drive"
    assert rc.slug("MINI") == "mini"


def test_variable_groups_follow_figures_16_to_18():
    assert rc.variable_group("steering_ratio") == "steering"
    assert rc.variable_group("caster_angle") == "steering"
    assert rc.variable_group("roll_camber_front") == "kinematics"
    assert rc.variable_group("anti_dive_angle_front") == "kinematics"
    assert rc.variable_group("lat_force_compliance_steer_front") == "compliance"
    assert rc.variable_group("wheel_rate_front") == "compliance"
    assert rc.variable_group("tire_a3") == "tire"


def test_variable_bushing_and_hardpoint_rows_hand_computed():
    res = concept_result(1.05, {"sporty": -0.2, "fun_to_drive": -0.4, "comfort": -0.5,
                                "safety": -0.3})
    rows = {r[0]: r for r in rc.variable_rows(res)}
    # steering ratio 16.4 -> 17.22: +5 %; an unchanged variable: 0 %
    assert rows["steering_ratio"][2:] == pytest.approx([16.4, 17.22, 5.0])
    assert rows["caster_angle"][1] == "deg" and rows["caster_angle"][4] == pytest.approx(5.0)
    assert rows["wheel_rate_front"][4] == pytest.approx(0.0)
    bush = {r[1]: r for r in rc.bushing_rows(res)}
    assert bush["lower_front"][2:] == pytest.approx([661.0, 694.05, 5.0])  # reference x 1.05
    assert bush["tie_rod"][2:] == ["rigid", "rigid", "-"]  # 1e9 N/mm: a rigid link
    hp = {r[1]: r for r in rc.hardpoint_rows(res)}
    shift = 10.0 * 0.05 * 10  # every coordinate of the two moved points, mm
    assert hp["lower_outer"][-1] == pytest.approx(math.sqrt(3) * shift)
    assert len(hp) == 2


def test_metric_rows_put_reference_beside_concepts():
    concepts = brand_concepts()
    headers, rows = rc.metric_rows(concepts)
    assert headers[:3] == ["metric", "units", "reference"]
    assert headers[3:] == list(concepts)
    ug = next(r for r in rows if r[0] == "understeer_gradient")
    assert ug[1] == "deg/G"
    assert ug[2] == pytest.approx(1.5)
    assert ug[3 + list(concepts).index("MINI")] == pytest.approx(1.5 * 1.10)


def test_rank_finding_holds_and_explains_failure():
    concepts = brand_concepts()
    ok = rc.rank_finding(concepts, "MINI", "sporty", best=True)
    assert ok["holds"] and ok["winner"] == "MINI"
    least = rc.rank_finding(concepts, "Toyota", "sporty", best=False)
    assert least["holds"]
    targets = {n: {"sporty": -0.1, "fun_to_drive": 0, "comfort": -0.5, "safety": 0}
               for n in concepts}
    targets["Volvo"]["comfort"] = -0.3
    bad = rc.rank_finding(concepts, "Volvo", "comfort", best=True, targets=targets)
    assert not bad["holds"] and bad["winner"] == "Lexus"
    # Lexus -0.40 against its target -0.5: +0.100; Volvo -0.46 against -0.3: -0.160
    assert "Lexus +0.100" in bad["reason"] and "Volvo -0.160" in bad["reason"]
    assert "By the targets the best is Volvo (the ranking was lost" in bad["reason"]
    targets["Volvo"]["comfort"] = -0.6
    other = rc.rank_finding(concepts, "Volvo", "comfort", best=True, targets=targets)
    assert "(the targets already differ from the dissertation)" in other["reason"]
    missing = rc.rank_finding(concepts, "Saab", "sporty", best=True)
    assert not missing["holds"]


def test_failed_finding_compares_the_designs_on_the_concepts_own_objective():
    """Eq. 5 of Volvo's objective at Volvo's design and at the winner's (Lexus), by hand."""
    concepts = brand_concepts()
    goal = {"targets": {"sporty": -0.25, "fun_to_drive": -0.50, "comfort": -0.30,
                        "safety": -0.25},
            "weights": {"sporty": 0.25, "fun_to_drive": 0.25, "comfort": 0.2, "safety": 0.3}}
    # Volvo (-0.25, -0.51, -0.46, -0.25): 0 + 0.25 * 0.01 + 0.2 * 0.16 + 0 = 0.0345
    # Lexus (-0.26, -0.50, -0.40, -0.29): 0.25 * 0.01 + 0 + 0.2 * 0.10 + 0.3 * 0.04 = 0.0345
    assert rc.goal_deviation(concepts["Volvo"]["final"]["attributes"], goal) == \
        pytest.approx(0.0345)
    goal["weights"]["safety"] = 0.5  # Lexus' design now costs Volvo 0.0425
    bad = rc.rank_finding(concepts, "Volvo", "comfort", True, objectives={"Volvo": goal})
    assert not bad["holds"] and bad["winner"] == "Lexus"
    assert bad["own_objective"] == pytest.approx(0.0345)
    assert bad["winner_objective"] == pytest.approx(0.0425)
    assert "Volvo's own objective prefers its design" in bad["reason"]
    goal["weights"] = {"sporty": 0.0, "fun_to_drive": 0.0, "comfort": 1.0, "safety": 0.0}
    missed = rc.rank_finding(concepts, "Volvo", "comfort", True, objectives={"Volvo": goal})
    assert missed["own_objective"] == pytest.approx(0.16)
    assert missed["winner_objective"] == pytest.approx(0.10)
    assert "the search missed it" in missed["reason"]


def test_suspension_for_matches_the_axle_and_points():
    from plugins.suspensions.double_wishbone import DoubleWishbone

    sus = rc.suspension_for("front", DoubleWishbone.point_names)
    assert sus.id == "double_wishbone"
    with pytest.raises(LookupError, match="no suspension plugin"):
        rc.suspension_for("front", ["not_a_point"])


def test_write_concept_report_writes_every_table_and_figure(tmp_path):
    folder = RunFolder(tmp_path)
    concepts = brand_concepts()
    found = [rc.rank_finding(concepts, "MINI", "sporty", True)]
    out = rc.write_concept_report(folder, concepts, title="Brand concepts", targets=None,
                                  findings=found, intro="intro text")
    for stem in ("attributes", "metrics", "runs", *(f"{rc.slug(n)}_{t}" for n in concepts
                                                    for t in ("variables", "bushings",
                                                              "hardpoints"))):
        assert stem in out["tables"]
        assert (tmp_path / "tables" / f"{stem}.csv").is_file()
        assert (tmp_path / "tables" / f"{stem}.md").is_file()
    expected = {"attribute_spider", "attribute_chart", "steering_variables",
                "kinematics_variables", "compliance_variables", "tire_cornering_stiffness",
                "front_suspension_geometry", "front_suspension_bump_curves",
                "front_suspension_bushings"}
    assert set(out["figures"]) == expected
    for stem in expected:
        png = tmp_path / "figures" / f"{stem}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = (tmp_path / "report.md").read_text()
    assert "## Findings" in report and "MINI concept is best in sporty" in report
    for stem in expected:
        assert f"figures/{stem}.png" in report
    with open(tmp_path / "tables" / "attributes.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[1][0] == "reference" and float(rows[1][1]) == pytest.approx(-0.231)
    assert [r[0] for r in rows[2:]] == list(concepts)


def test_bump_curves_of_moved_knuckle_differ_from_reference(tmp_path):
    """Figure 21's data: a moved lower ball joint changes bump steer (plugin kinematics)."""
    from plugins.suspensions.double_wishbone import DoubleWishbone

    dw = DoubleWishbone()
    res = concept_result(1.10, {"sporty": 0, "fun_to_drive": 0, "comfort": 0, "safety": 0})
    P = rc._hardpoint_array(dw, res["reference"]["hardpoints"]["front"],
                            res["level2"]["front"]["hardpoints"], "mm")
    ref = dw.reference_hardpoints()
    i = dw.point_index("lower_outer")
    assert P[i] - ref[i] == pytest.approx(np.full(3, 0.01))  # 10 mm in m
    travel = np.array([-0.04, 0.0, 0.04])
    kin = dw.kinematics(np.stack([ref, P]), travel)
    assert not np.allclose(kin.values["bump_steer"][0], kin.values["bump_steer"][1])


def test_bandwidth_band_and_report(tmp_path):
    from mdo_handling.study import bandwidth

    concepts = brand_concepts()
    b = bandwidth.band(concepts)
    assert b["max"]["sporty"] == pytest.approx(-0.15) and b["argmax"]["sporty"] == "MINI"
    assert b["min"]["sporty"] == pytest.approx(-0.28) and b["argmin"]["sporty"] == "Toyota"
    ref = {"sporty": -0.231, "fun_to_drive": -0.5, "comfort": -0.5, "safety": -0.333}
    slim = {n: {"final": {"attributes": r["final"]["attributes"]}, "converged": True}
            for n, r in concepts.items()}
    narrow = {n: {"final": {"attributes": {a: v * 0.5 + ref[a] * 0.5 for a, v in
                                           r["final"]["attributes"].items()}},
                  "converged": n != "MINI"} for n, r in concepts.items()}
    results = {"kind": "bandwidth", "diagrams": {
        "oem": {"source": "x/results.json", "reference_attributes": ref, "concepts": narrow,
                "band": bandwidth.band(narrow)},
        "aftermarket": {"source": "y/results.json", "reference_attributes": ref,
                        "concepts": slim, "band": bandwidth.band(slim)}}}
    bandwidth.report(RunFolder(tmp_path), results)
    for name in ("oem", "aftermarket"):
        assert (tmp_path / "figures" / f"{name}_bandwidth.png").is_file()
        assert (tmp_path / "tables" / f"{name}_bandwidth.csv").is_file()
    text = (tmp_path / "report.md").read_text()
    assert "aftermarket band is wider in 4 of 4 attributes" in text
    assert "not converged: MINI" in text


def test_concept_seeds_are_reproducible_and_distinct():
    from mdo_handling.study.concept_runs import concept_seeds

    a = concept_seeds(7, ["BMW", "MINI", "Volvo"])
    assert a == concept_seeds(7, ["BMW", "MINI", "Volvo"])
    assert len(set(a.values())) == 3
    assert a != concept_seeds(8, ["BMW", "MINI", "Volvo"])


def test_direction_agreement_with_the_dissertation_hand_counted(tmp_path):
    concepts = {n: r for n, r in brand_concepts().items() if n in ("MINI", "BMW")}
    # ours: MINI understeer +10 %, yaw-rate gain -9.1 %; BMW +5 %, -4.8 %
    published = {"source": "Table 9", "table8": {"understeer_gradient": 1.0,
                                                 "yaw_rate_gain": 0.3},
                 "concepts": {"MINI": {"understeer_gradient": 1.2, "yaw_rate_gain": 0.33},
                              "BMW": {"understeer_gradient": 1.005, "yaw_rate_gain": 0.3}}}
    rows = {r[0]: r[1:] for r in rc.direction_agreement(concepts, published)}
    assert rows["MINI"] == [2, 1, 1, 0, 0]
    assert rows["BMW"] == [0, 0, 0, 2, 0]
    md = rc.write_published_comparison(RunFolder(tmp_path), concepts, published, "Table 9")
    assert "1 of 2 move the same way" in md
    with open(tmp_path / "tables" / "published_metrics.csv") as fh:
        table = list(csv.reader(fh))
    assert table[0][:6] == ["metric", "units", "reference (ours)", "Table 8", "BMW ours",
                            "BMW Table 9"]
    ug = next(r for r in table if r[0] == "understeer_gradient")
    assert float(ug[3]) == 1.0 and float(ug[5]) == pytest.approx(1.005)


def test_published_files_hold_tables_9_and_13():
    from pathlib import Path

    from mdo_handling.study.concept_runs import load_published

    root = Path(__file__).resolve().parents[1] / "studies" / "published"
    t9 = load_published(str(root / "hazare2014_table9.yaml"))
    assert list(t9["concepts"]) == ["MINI", "Lexus", "BMW", "Toyota", "Volvo"]
    assert t9["concepts"]["Volvo"]["understeer_gradient"] == pytest.approx(1.942)
    assert t9["concepts"]["MINI"]["roll_overshoot"] == pytest.approx(8.6)
    assert len(t9["concepts"]["BMW"]) == 21
    t13 = load_published(str(root / "hazare2014_table13.yaml"))
    assert t13["concepts"]["Comfort"]["yaw_rate_time_constant"] == pytest.approx(176)
    assert t13["concepts"]["Fun-to-Drive"]["sideslip_gain"] == pytest.approx(0.11)


def test_zero_reference_gives_na_not_a_number():
    res = concept_result(1.05, {"sporty": 0, "fun_to_drive": 0, "comfort": 0, "safety": 0})
    res["reference"]["variables"]["roll_steer_front"] = 0.0
    rows = {r[0]: r for r in rc.variable_rows(res)}
    assert rows["roll_steer_front"][4] == "n/a"
    res["reference"]["bushings"]["front"]["lower_front"] = 0.0
    bush = {r[1]: r for r in rc.bushing_rows(res)}
    assert bush["lower_front"][4] == "n/a"
