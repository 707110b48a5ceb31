"""Study kind ``architecture_bandwidth`` (issue 15): architectures by their bandwidth."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from components.vehicle_metrics.model import evaluate
from mdo_handling import ATTRIBUTES
from mdo_handling.study import StudyError, load_study
from mdo_handling.study.runner import run_study
from mdo_handling.vehicle import load_vehicle
from plugins.suspensions.twist_beam import TwistBeam
from tests.study_copies import shipped_study_copy

STUDY = """\
schema_version: 1
kind: architecture_bandwidth
name: test
seed: 2
architecture_bandwidth:
  study: {base}
  profile: one_concept
  architectures:
{architectures}
"""

REAR = {"five_link": "    five_link: {suspensions: {rear: five_link}, redesigned_axles: [rear]}",
        "twist_beam": "    twist_beam: {label: twist beam, suspensions: {rear: twist_beam}, "
                      "redesigned_axles: [rear]}"}


def write_study(folder: Path, *keys: str, extra: str = "") -> Path:
    base = shipped_study_copy(folder, "", name="max_performance")  # its one_concept profile
    path = folder / "architectures.yaml"
    lines = ("\n".join(REAR[k] for k in keys) + extra).lstrip("\n")
    path.write_text(STUDY.format(base=base, architectures=lines), encoding="utf-8")
    return path


def test_an_unknown_type_is_named_at_its_architecture(tmp_path):
    path = write_study(tmp_path, "five_link", extra=(
        "\n    strut: {suspensions: {rear: twist_bean}, redesigned_axles: [rear]}"))
    with pytest.raises(StudyError) as err:
        load_study(path)
    messages = [(p.key, p.message) for p in err.value.problems]
    assert len(messages) == 1, messages
    key, message = messages[0]
    assert key == "architecture_bandwidth.architectures.strut.suspensions"
    assert "twist_bean" in message and "twist_beam" in message


def test_architectures_on_the_fwd_compact_and_one_vehicle_for_all(tmp_path):
    """An architecture may name the vehicle (the FWD compact's twist beam against a solid
    axle on the same car validates); two vehicles in one comparison are refused."""
    fwd = Path(__file__).resolve().parents[1] / "studies" / "vehicles" / \
        "fwd_compact_reference.yaml"
    both = (f"\n    twist: {{vehicle: {fwd}, suspensions: {{front: macpherson, rear: twist_beam}}, "
            "redesigned_axles: [rear]}\n"
            f"    solid: {{vehicle: {fwd}, suspensions: {{front: macpherson, rear: solid_axle}}, "
            "redesigned_axles: [rear]}")
    study = load_study(write_study(tmp_path, extra=both))
    assert set(study.section["architectures"]) == {"twist", "solid"}
    with pytest.raises(StudyError, match="same vehicle"):
        load_study(write_study(tmp_path, "five_link", extra=both))


def test_one_architecture_is_not_a_comparison(tmp_path):
    with pytest.raises(StudyError, match="at least two architectures"):
        load_study(write_study(tmp_path, "twist_beam"))


@pytest.mark.slow
def test_rear_architectures_compared_on_one_scale(tmp_path):
    run = run_study(write_study(tmp_path, "five_link", "twist_beam"), out=tmp_path / "run",
                    quiet=True)
    res = json.loads((run / "results.json").read_text())
    archs = res["architectures"]
    assert list(archs) == ["five_link", "twist_beam"]
    five, twist = archs["five_link"], archs["twist_beam"]
    assert five["suspensions"] == {"rear": "five_link"}
    assert twist["suspensions"] == {"rear": "twist_beam"}
    # one yardstick: both normalized by the same reference vehicle
    assert five["reference_attributes"] == twist["reference_attributes"]
    # the five-link is the vehicle file's own rear axle: its reference car is that vehicle
    for a in ATTRIBUTES:
        assert five["architecture_reference_attributes"][a] == pytest.approx(
            five["reference_attributes"][a], rel=1e-4)
    # the twist beam's reference car: the vehicle file with the twist beam's coefficients,
    # evaluated here directly by the vehicle model (no ATC, no groups)
    sub = json.loads((run / "twist_beam" / "results.json").read_text())
    concept = sub["concepts"]["Sporty"]
    assert set(concept["level2"]["rear"]["hardpoints"]) >= {"bushing_center", "shear_center"}
    assert set(concept["level2"]["rear"]["bushings"]) == {
        "bushing_radial_horizontal", "bushing_radial_vertical", "bushing_axial"}
    ref_metrics = concept["reference"]["component_design"]["metrics"]
    assert ref_metrics != concept["reference"]["vehicle_file"]["metrics"]
    # the report's reference column is the twist-beam car, not the file's five-link car
    assert concept["reference"]["metrics"] == ref_metrics
    for name, value in concept["reference"]["component_responses"]["rear"].items():
        assert concept["reference"]["variables"][name] == value
        assert concept["reference"]["vehicle_file"]["variables"][name] != value, name
    susp = TwistBeam()
    P = susp.reference_hardpoints()[None]
    kin = susp.kinematics(P, np.array([0.0]), "rear", np.array([0.0])).values
    links, spring, _ = susp.reference_stiffness()
    inputs = load_vehicle(concept["reference"]["vehicle"]).model_inputs()
    tire = inputs["tire_vertical_stiffness"]  # N/m: one tire in both models
    comp, status, _ = susp.compliance(P, links[None] * 1e3, np.array([spring * 1e3]), tire)
    assert status[0] == 0
    for name, value in {"roll_camber_rear": kin["roll_camber"], "roll_steer_rear":
                        kin["roll_steer"], "roll_center_height_rear": kin["roll_center_height"],
                        "anti_squat_angle_rear": kin["anti_pitch_angle"],
                        **{f"{k}_rear": comp[k] for k in ("lat_force_compliance_steer",
                                                          "lat_force_camber_compliance",
                                                          "aligning_torque_compliance_steer")}
                        }.items():
        inputs[name] = np.array([float(value[0])])  # SI: rad, m, rad/N
    direct = evaluate(inputs)
    for k in ("understeer_gradient", "roll_gain", "yaw_rate_gain", "sideslip_gain"):
        assert ref_metrics[k] == pytest.approx(float(direct[k][0]), rel=1e-6), k
    for a in ATTRIBUTES:
        lo, hi = twist["band"]["min"][a], twist["band"]["max"][a]
        assert lo <= hi
        assert np.isfinite(lo) and np.isfinite(hi)
    assert twist["totals"]["model_evaluations"] > 0
    for name in ("architecture_bandwidth", "architecture_cost", "architecture_reference_cars"):
        assert (run / "tables" / f"{name}.csv").is_file()
    assert (run / "figures" / "architecture_bandwidth.png").is_file()
    report = (run / "report.md").read_text()
    assert "twist beam" in report and "model evaluations" in report
    assert (run / "twist_beam" / "figures").is_dir()
