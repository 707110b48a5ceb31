"""Ctrl-C between concepts: the finished concepts stay readable and status.json says so."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mdo_handling import api
from tests.concept_results import brand_concepts

STUDY = Path(__file__).resolve().parents[1] / "studies" / "brand_concepts.yaml"


def test_interrupt_after_the_first_concept(tmp_path, monkeypatch):
    import mdo_handling.study.concept_runs as concept_runs
    import mdo_handling.vehicle.design as vd

    synthetic = brand_concepts()
    calls = []

    def fake_design(section, objective, *, seed, progress, folder):
        calls.append((objective, seed))
        if len(calls) == 2:
            (folder.root / "history.csv").write_text("iteration\n1\n")
            raise KeyboardInterrupt
        return synthetic["MINI"]

    monkeypatch.setattr(vd, "run_vehicle_design", fake_design)
    monkeypatch.setattr(concept_runs, "reference_vehicle_attributes", lambda f: {
        "metrics": {}, "attributes": {"sporty": -3 / 13, "fun_to_drive": -0.5,
                                      "comfort": -0.5, "safety": -1 / 3}})
    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        api.run_study(STUDY, out=out, quiet=True)
    status = json.loads((out / "status.json").read_text())
    assert status["state"] == "interrupted"
    assert [s["step"] for s in status["steps"]] == ["study.expanded.yaml", "concept BMW"]
    done = json.loads((out / "concepts" / "bmw.json").read_text())
    assert done["name"] == "BMW"
    assert done["result"]["final"] == synthetic["MINI"]["final"]
    # the BMW objective: Table 2's % differences and Table 3's weights
    assert done["objective"]["targets"]["sporty"] == pytest.approx(-3 / 13 * (1 - 0.103))
    assert done["objective"]["weights"]["sporty"] == pytest.approx(
        4.31 / (4.31 + 4.63 + 3.65 + 4.42))
    assert not (out / "results.json").exists()
    assert not (out / "concepts" / "mini.json").exists()
    assert not list(out.rglob("*.tmp"))
    # each concept had its own seed
    assert calls[0][1] != calls[1][1]


def test_n2_builds_the_first_concept_objective():
    from mdo_handling.study import load_study
    from mdo_handling.study.design_section import OBJECTIVE_BUILDERS

    brand = load_study(STUDY, "fast")  # brands: MINI, Lexus
    obj = OBJECTIVE_BUILDERS["brand_concepts"](brand)
    assert obj["kind"] == "goal"
    assert obj["targets"]["sporty"] == pytest.approx(-3 / 13 * (1 - 0.184))
    assert obj["weights"]["fun_to_drive"] == pytest.approx(4.78 / (4.63 + 4.78 + 3.16 + 3.93))
    maxp = load_study(STUDY.with_name("max_performance.yaml"), "fast")  # Sporty, Comfort
    obj = OBJECTIVE_BUILDERS["max_performance"](maxp)
    assert obj["weights"] == {"sporty": 0.7, "fun_to_drive": 0.1, "comfort": 0.1,
                              "safety": 0.1}
    assert obj["targets"]["sporty"] == pytest.approx(12 / 13)  # 500 % better than -3/13
    assert obj["targets"]["safety"] == pytest.approx(4 / 3)
