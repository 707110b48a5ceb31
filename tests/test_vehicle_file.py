"""Vehicle description file: Table 7/10 values, validation errors, overrides, CLI verbs."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from components.vehicle_metrics.parameters import ALL_INPUTS, REFERENCE_SI
from mdo_handling.cli import main
from mdo_handling.study import StudyError
from mdo_handling.variables import DESIGN_VARIABLES
from mdo_handling.vehicle import load_vehicle

REFERENCE = Path(__file__).resolve().parents[1] / "studies/vehicles/rwd_coupe_reference.yaml"


def test_reference_file_holds_table7_and_table10():
    v = load_vehicle(REFERENCE)
    assert v.values["mass_total"] == 1378.0
    assert v.values["yaw_inertia"] == 1936.0
    assert v.values["cg_to_front_axle"] + v.values["cg_to_rear_axle"] == pytest.approx(2.706)
    # Table 10; the suspension coefficients are those of the reference components
    # bottom-up (tests/test_reference_vehicle.py), within 1 % of Table 10 (the rear camber
    # compliance 3.6 %, docs/suspension.md)
    for name, var in DESIGN_VARIABLES.items():
        tol = 0.04 if name == "lat_force_camber_compliance_rear" else 0.011
        assert v.values[name] == pytest.approx(var.default, rel=tol), name
    assert v.drive_layout == "rwd"


def test_reference_si_constant_equals_the_file():
    p = load_vehicle(REFERENCE).model_inputs()
    assert set(p) == set(ALL_INPUTS)
    for k, v in p.items():
        assert v[0] == pytest.approx(REFERENCE_SI[k], rel=1e-12), k
    assert p["roll_stiffness_total"][0] == pytest.approx(1641.0 * 180.0 / np.pi)
    assert p["speed"][0] == pytest.approx(80.0 / 3.6)


def test_bad_value_names_file_line_and_key(tmp_path):
    text = REFERENCE.read_text().replace("  wheelbase: 2.706", "  wheelbase: -2.706")
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    with pytest.raises(StudyError) as info:
        load_vehicle(bad)
    line = next(i for i, s in enumerate(text.splitlines(), 1) if "wheelbase: -2.706" in s)
    assert f"bad.yaml:{line}: vehicle.wheelbase" in str(info.value)
    assert "outside the allowed range" in str(info.value)


def test_inconsistent_geometry_is_reported(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(REFERENCE.read_text().replace("cg_to_rear_axle: 1.445", "cg_to_rear_axle: 1.6"))
    with pytest.raises(StudyError, match="must equal the wheelbase"):
        load_vehicle(bad)


def test_overrides_and_unknown_names():
    v = load_vehicle(REFERENCE, {"steering_ratio": 14.0, "speed": 100.0})
    p = v.model_inputs()
    assert p["steering_ratio"][0] == 14.0
    assert p["speed"][0] == pytest.approx(100.0 / 3.6)
    with pytest.raises(KeyError, match="did you mean steering_ratio"):
        load_vehicle(REFERENCE, {"steer_ratio": 14.0})
    with pytest.raises(StudyError, match="steering_ratio"):
        load_vehicle(REFERENCE, {"steering_ratio": -1.0})


def test_cli_metrics_json_and_what_if(capsys):
    assert main(["metrics", str(REFERENCE), "--json"]) == 0
    ref = json.loads(capsys.readouterr().out)
    m = ref["metrics"]
    assert m["roll_gain"]["units"] == "deg/G"
    assert m["roll_gain"]["value"] == pytest.approx(3.57, rel=0.01)
    assert m["nhtsa_stars"]["value"] == 5.0
    # Against itself every normalized metric is one: case study 1, step one.
    expected = {"sporty": -3 / 13, "fun_to_drive": -0.5, "comfort": -0.5, "safety": -1 / 3}
    for a, value in expected.items():
        assert ref["attributes"][a] == pytest.approx(value, abs=1e-9)
    assert main(["metrics", str(REFERENCE), "--set", "steering_ratio=14", "--json"]) == 0
    quick = json.loads(capsys.readouterr().out)
    # Quicker steering: higher yaw-rate gain (B.21 scales with 1/ratio), reference kept.
    gain = quick["metrics"]["yaw_rate_gain"]
    assert gain["reference"] == pytest.approx(m["yaw_rate_gain"]["value"])
    assert gain["value"] > gain["reference"]
    assert quick["attributes"]["sporty"] > ref["attributes"]["sporty"]


def test_cli_bad_input_exit_codes(capsys):
    assert main(["metrics", str(REFERENCE), "--set", "steering_ratio"]) == 2
    assert "NAME=VALUE" in capsys.readouterr().err
    assert main(["metrics", str(REFERENCE), "--set", "roll_stiffness_total=50"]) == 2
    err = capsys.readouterr().err
    assert "roll_stiffness_total = 50.0 N*m/deg is not above W_s*H" in err


def test_cli_step_steer_writes_histories_and_plot(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["step-steer", str(REFERENCE), "--out", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    rows = list(csv.reader((out / "step_steer.csv").open()))
    assert rows[0][0] == "time [s]" and rows[0][3] == "lateral_accel [G]"
    last = [float(x) for x in rows[-1]]
    assert last[3] == pytest.approx(0.4, rel=1e-3)
    assert last[2] == pytest.approx(report["steady_state"]["yaw_rate"], rel=1e-3)
    assert last[4] == pytest.approx(report["steady_state"]["roll_angle"], rel=1e-3)
    png = out / "figures" / "step_steer.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    shutil.rmtree(out)


def test_cli_metrics_against_another_reference(tmp_path, capsys):
    other = tmp_path / "quick_steering.yaml"
    other.write_text(REFERENCE.read_text().replace("steering_ratio: 16.4", "steering_ratio: 14.0"))
    assert main(["metrics", str(REFERENCE), "--reference", str(other), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    gain = report["metrics"]["yaw_rate_gain"]
    assert gain["reference"] > gain["value"]  # the other car steers quicker
    assert report["attributes"]["sporty"] < report["reference_attributes"]["sporty"]
    assert report["reference"].endswith("quick_steering.yaml")


def test_step_steer_overshoot_equals_the_metric(tmp_path, capsys):
    assert main(["step-steer", str(REFERENCE), "--out", str(tmp_path), "--json"]) == 0
    step = json.loads(capsys.readouterr().out)
    assert main(["metrics", str(REFERENCE), "--json"]) == 0
    metrics = json.loads(capsys.readouterr().out)["metrics"]
    assert step["overshoot_percent"]["roll_angle"] == pytest.approx(
        metrics["roll_overshoot"]["value"], rel=1e-9)
