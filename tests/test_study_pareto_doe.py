"""Study kinds pareto_selection and doe_sensitivity: fast profiles through the CLI."""

import json
from pathlib import Path

import numpy as np
import pytest

from mdo_handling.cli import main

ROOT = Path(__file__).resolve().parents[1]
PARETO = ROOT / "studies" / "pareto_selection.yaml"
DOE = ROOT / "studies" / "doe_sensitivity.yaml"
ATTRS = ("sporty", "fun_to_drive", "comfort", "safety")


def _files(root):
    return sorted(str(p.relative_to(root)) for p in root.rglob("*") if p.is_file())


def _tables(*stems):
    return [f"tables/{s}.{ext}" for s in stems for ext in ("csv", "md")]


@pytest.fixture(scope="module")
def doe_run(fast_run):
    run = fast_run("doe_sensitivity")  # the session's CLI run of the fast profile
    assert run.exit_code == 0, run.stderr
    return run.folder


@pytest.fixture(scope="module")
def pareto_run(fast_run):
    run = fast_run("pareto_selection")
    assert run.exit_code == 0, run.stderr
    return run.folder


def test_doe_fast_profile_writes_every_table_and_figure(doe_run):
    expected = sorted([
        "figures/sobol_total.png", "figures/sobol_total_ci.png", "figures/spearman_all.png",
        "figures/spearman_key.png", "report.html", "report.md", "results.json", "status.json",
        "study.expanded.yaml",
        *_tables("dissertation_findings", "sobol_first_order", "sobol_total_order",
                 "spearman", "strong_pairs"),
        # the finished batches, kept for --resume: the DOE's 256 designs in one batch,
        # SciPy's Sobol' samples A (32), B (32) and AB (32 x 6 variables), in that order
        "batches/doe/00000000-00000256.npz", "batches/sobol_1/00000000-00000032.npz",
        "batches/sobol_2/00000000-00000032.npz", "batches/sobol_3/00000000-00000192.npz",
    ])
    assert _files(doe_run) == expected
    for png in doe_run.glob("figures/*.png"):
        assert png.read_bytes()[:4] == b"\x89PNG"
    res = json.loads((doe_run / "results.json").read_text())
    assert res["samples"] == 256 and res["infeasible"] == 0
    ids = res["metrics"]
    assert len(ids) == 20
    r = np.array(res["spearman"], dtype=float)
    varying = [i for i, m in enumerate(ids) if m not in res["constant_metrics"]]
    np.testing.assert_allclose(r[np.ix_(varying, varying)], r[np.ix_(varying, varying)].T)
    np.testing.assert_allclose(np.diag(r)[varying], 1.0)
    # the six fast-profile variables leave these four metrics constant
    assert set(res["constant_metrics"]) == {"roll_gain", "turning_circle_diameter",
                                            "pitch_gradient", "static_stability_factor"}
    strong = {(p["a"], p["b"]): p["r"] for p in res["strong_pairs"]}
    for i, a in enumerate(ids):
        for j in range(i + 1, len(ids)):
            if np.isfinite(r[i, j]) and abs(r[i, j]) > 0.6:
                assert strong[(a, ids[j])] == pytest.approx(r[i, j])
    assert len(strong) == sum(1 for i in range(len(ids)) for j in range(i + 1, len(ids))
                              if np.isfinite(r[i, j]) and abs(r[i, j]) > 0.6)
    rows = (doe_run / "tables" / "strong_pairs.csv").read_text().splitlines()
    assert rows[0] == "metric_a,metric_b,spearman_r" and len(rows) == len(strong) + 1
    # Sobol' indices: the steering ratio alone sets the parking torque (A.1 ~ 1 / ratio)
    so = res["sobol"]
    assert so["designs"] == 32 * (6 + 2)
    j = res["variables"].index("steering_ratio")
    k = ids.index("parking_torque")
    assert so["total_order"][k][j] == pytest.approx(1.0, abs=0.1)
    others = [v for jj, v in enumerate(so["total_order"][k]) if jj != j]
    assert max(abs(v) for v in others) < 1e-9
    assert all(v is None for v in so["total_order"][ids.index("roll_gain")])
    # its 95 % bootstrap interval (SobolResult.bootstrap) holds the estimate and the exact
    # value 1 (an estimate above 1 is the estimator's noise at 32 base samples)
    lo, hi = so["total_order_low"][k][j], so["total_order_high"][k][j]
    assert lo <= so["total_order"][k][j] <= hi and lo < 1.0 < hi
    report = (doe_run / "report.md").read_text()
    assert "## The dissertation's strongest findings" in report
    assert "![key metrics](figures/spearman_key.png)" in report


def test_doe_report_rebuilds_from_results(doe_run):
    (doe_run / "report.md").unlink()
    (doe_run / "figures" / "sobol_total.png").unlink()
    assert main(["report", str(doe_run)]) == 0
    assert (doe_run / "report.md").is_file() and (doe_run / "figures/sobol_total.png").is_file()


def test_doe_rejects_a_sample_count_that_is_not_a_power_of_two(tmp_path, capsys):
    study = tmp_path / "doe.yaml"
    text = DOE.read_text().replace("samples: 16384", "samples: 1000").replace(
        "vehicles/rwd_coupe_reference.yaml", str(ROOT / "studies/vehicles/"
                                                 "rwd_coupe_reference.yaml"))
    study.write_text(text)
    assert main(["run", str(study), "--out", str(tmp_path / "run"), "-q"]) == 1
    assert "samples = 1000: a Sobol' design needs a power of two" in capsys.readouterr().err


# Signs of Table 8's reference values: K3 side-slip gain, K7 phase lag, K17 rough-road increment
# are negative. Normalization K = 1 + s (m - r)/|r| equals m/r whenever sign(r) = s and keeps
# Table 5's direction otherwise (components/brand_scoring.py); K17 is |m/r|.
TABLE_8_SIGN = np.array([-1.0 if k in (3, 7, 17) else 1.0 for k in range(1, 21)])


def _normalized(values, ref):
    K = 1.0 + TABLE_8_SIGN * (values - ref) / np.abs(ref)
    K[:, 16] = np.abs(values[:, 16] / ref[16])
    return K


def _table5_attributes(K):
    """Case study 5's attribute formulas (with K4 -> K7 and abs(K17), plugins' docstring)."""
    k = {i + 1: K[:, i] for i in range(20)}
    sporty = (-k[1] + k[2] - k[3] - k[4] + k[9] + k[10] - k[11] + k[16] + k[6] - k[5] - k[7]
              - k[8] - k[19]) / 13
    fun = (-k[5] - k[4] - k[7] - k[19] - k[3] - k[11] + k[6] + k[10]) / 8
    comfort = (-k[9] - k[10] - k[14] - k[12] - k[15] - k[13] + k[11] + k[5]) / 8
    safety = (k[20] + k[1] - k[16] - np.abs(k[17]) - k[18] - k[8]) / 6
    return np.column_stack([sporty, fun, comfort, safety])


def test_pareto_fast_profile_picks_minimize_eq5_over_the_pareto_set(pareto_run):
    expected = sorted([
        "report.html", "report.md", "results.json", "status.json", "study.expanded.yaml",
        "cases_metrics.sql", "cases_attributes.sql",
        *(f"figures/pareto_{m}_{w}.png" for m in ("metrics", "attributes")
          for w in ("metrics", "attributes")),
        *_tables(*(f"{t}_{m}" for t in ("picks", "pick_designs", "pick_metrics", "pareto_set")
                   for m in ("metrics", "attributes"))),
    ])
    assert _files(pareto_run) == expected
    res = json.loads((pareto_run / "results.json").read_text())
    ref = np.array([res["reference_metrics"][m] for m in res["metrics"]])
    assert res["reference_attributes"]["sporty"] == pytest.approx(-3 / 13)
    assert res["reference_attributes"]["comfort"] == pytest.approx(-0.5)
    assert list(res["brands"]) == ["BMW", "MINI", "Toyota", "Lexus", "Volvo"]
    for mode in ("metrics", "attributes"):
        m = res["modes"][mode]
        values = np.array(m["metrics"])
        A = np.array(m["attributes"])
        assert m["pareto_size"] == len(values) >= 2
        np.testing.assert_allclose(A, _table5_attributes(_normalized(values, ref)), atol=1e-12)
        for brand, pick in m["picks"].items():
            y = np.array(list(res["brands"][brand]["targets"].values()))
            w = np.array(list(res["brands"][brand]["weights"].values()))
            f = [sum(w[j] * abs(a[j] - y[j]) for j in range(4)) for a in A]
            assert pick["index"] == int(np.argmin(f))
            assert pick["goal_deviation"] == pytest.approx(min(f), abs=1e-14)
            design = np.array(m["designs"][pick["index"]])
            np.testing.assert_allclose(list(pick["design"].values()), design)
        if mode == "attributes":
            # the objectives (maximized attributes): no member dominates another
            ge = np.all(A[None, :, :] >= A[:, None, :], axis=2)
            gt = np.any(A[None, :, :] > A[:, None, :], axis=2)
            assert not np.any(ge & gt)
        # every design of the set is within Table 22's bounds
        from mdo_handling.population import bounds
        box = bounds(res["variables"])
        designs = np.array(m["designs"])
        assert np.all(designs >= box[:, 0] - 1e-12) and np.all(designs <= box[:, 1] + 1e-12)
    rows = (pareto_run / "tables" / "pareto_set_metrics.csv").read_text().splitlines()
    assert rows[0].split(",")[:5] == ["index", *ATTRS]
    assert len(rows) == res["modes"]["metrics"]["pareto_size"] + 1
    picks = (pareto_run / "tables" / "picks_metrics.csv").read_text().splitlines()
    assert picks[0] == "brand,pareto_index,goal_deviation,sporty,fun_to_drive,comfort,safety"
    assert [row.split(",")[0] for row in picks[1:]] == list(res["brands"])


def test_pareto_picks_are_reproducible_with_the_seed(pareto_run, tmp_path):
    from mdo_handling.runfolder import RunFolder
    from mdo_handling.study import KINDS, load_study

    study = load_study(PARETO, "fast")
    study.data["pareto_selection"]["objectives"] = ["attributes"]
    again = KINDS["pareto_selection"].run(study, RunFolder(tmp_path), lambda msg: None)
    first = json.loads((pareto_run / "results.json").read_text())["modes"]["attributes"]
    second = again["modes"]["attributes"]
    assert second["designs"] == first["designs"]
    assert {b: p["index"] for b, p in second["picks"].items()} == {
        b: p["index"] for b, p in first["picks"].items()}


def test_goal_programming_selection_on_a_small_set():
    from mdo_handling.pareto import select_by_goal_programming

    A = np.array([[0.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 1.0]])
    targets = np.array([[0.9, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.8]])
    weights = np.array([[0.25] * 4, [0.1, 0.1, 0.4, 0.4]])
    picks, dev = select_by_goal_programming(A, targets, weights)
    assert picks.tolist() == [1, 2]
    assert dev[0].tolist() == pytest.approx([0.225, 0.025, 0.725])
    assert dev[1].tolist() == pytest.approx([0.72, 0.82, 0.08])


@pytest.mark.slow
def test_full_size_doe_reproduces_the_dissertation_findings(tmp_path):
    """4096 Sobol' designs of all 29 Table 25 variables, no Sobol' indices."""
    from mdo_handling.runfolder import RunFolder
    from mdo_handling.study import KINDS, load_study

    study = load_study(DOE)
    study.data["doe_sensitivity"]["samples"] = 4096
    study.data["doe_sensitivity"]["sobol_indices"]["enabled"] = False
    res = KINDS["doe_sensitivity"].run(study, RunFolder(tmp_path), lambda msg: None)
    assert len(res["variables"]) == 29 and res["samples"] == 4096
    found = {(f["a"], f["b"]): f for f in res["findings"]}
    # side-slip gain vs yaw-rate time constant (inverse) and vs phase lag (direct)
    assert found[("sideslip_gain", "yaw_rate_time_constant")]["r"] < -0.6
    assert found[("sideslip_gain", "lateral_accel_phase_lag")]["r"] > 0.6
    # yaw-rate gain vs parking torque and steering-torque gradient: direct, strong
    assert found[("yaw_rate_gain", "parking_torque")]["r"] > 0.6
    assert found[("yaw_rate_gain", "steering_torque_gain")]["r"] > 0.6
    assert all(f["holds"] for f in res["findings"] if f["strongest"])
