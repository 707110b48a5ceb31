"""DOE batches survive an interruption: ``--resume`` keeps them and gives the same values.

A real (small) ``doe_sensitivity`` run is interrupted after its second DOE batch, the way
``tests/test_resume.py`` interrupts a concept run (a progress line raises
``KeyboardInterrupt``); the resumed run keeps the two batches (their files untouched),
evaluates the rest, and its ``results.json`` equals an uninterrupted run's (timings aside).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from mdo_handling import api
from mdo_handling.population import BatchStore, evaluate_metrics
from mdo_handling.progress import Progress
from mdo_handling.registry import metric_definitions
from mdo_handling.runfolder import RunFolder
from mdo_handling.vehicle import load_vehicle
from tests.study_copies import shipped_study_copy, without_keys

STUDIES = Path(__file__).resolve().parents[1] / "studies"

SMALL = """  small:                       # 8 DOE batches of 32 designs, 40 Sobol' designs
    doe_sensitivity:
      samples: 256
      batch_size: 32
      workers: 1
      variables: [steering_ratio, tire_a3, roll_stiffness_dist_front]
      sobol_indices: {base_samples: 8}
"""

RUN_TO_RUN = ("date", "command_line", "timing", "seconds")
"""What differs run to run: the provenance's date and command line, and wall times."""


def _values(results):
    return without_keys(results, RUN_TO_RUN)


def _study(tmp_path: Path) -> Path:
    return shipped_study_copy(tmp_path, SMALL, "doe_sensitivity")


def test_interrupted_doe_resumes_with_its_finished_batches(tmp_path, monkeypatch):
    study = _study(tmp_path)
    whole = api.run_study(study, tmp_path / "whole", profile="small", quiet=True)

    call = Progress.__call__

    def stop_after_the_second_batch(self, message):
        call(self, message)
        if message == "evaluated 64/256 designs":
            raise KeyboardInterrupt

    out = tmp_path / "resumed"
    monkeypatch.setattr(Progress, "__call__", stop_after_the_second_batch)
    with pytest.raises(KeyboardInterrupt):
        api.run_study(study, out, profile="small", quiet=True)
    assert json.loads((out / "status.json").read_text())["state"] == "interrupted"
    kept = sorted((out / "batches" / "doe").glob("*.npz"))
    assert [p.name for p in kept] == ["00000000-00000032.npz", "00000032-00000064.npz"]
    before = {p.name: p.read_bytes() for p in kept}

    messages: list[str] = []
    monkeypatch.setattr(Progress, "__call__", lambda self, m: messages.append(m))
    api.run_study(study, out, profile="small", quiet=True, resume=True)
    assert "kept 2 of 8 batches finished before" in messages
    evaluated = [m for m in messages if m.startswith("evaluated ") and m.endswith("/256 designs")]
    assert evaluated[0] == "evaluated 96/256 designs" and len(evaluated) == 6
    assert {p.name: p.read_bytes() for p in kept} == before  # not recomputed
    assert len(list((out / "batches" / "doe").glob("*.npz"))) == 8
    assert json.loads((out / "status.json").read_text())["state"] == "finished"

    expected = json.loads((whole / "results.json").read_text())
    got = json.loads((out / "results.json").read_text())
    assert _values(got) == _values(expected)
    assert got["spearman"] == expected["spearman"] and "sobol" in got


def test_a_kept_batch_is_used_only_for_the_same_inputs(tmp_path):
    """Resuming with other designs (or another vehicle) computes the batches again."""
    vehicle = load_vehicle(STUDIES / "vehicles" / "rwd_coupe_reference.yaml")
    base = vehicle.model_inputs()
    metrics = metric_definitions()
    designs = np.array([[14.0], [16.4], [18.0], [15.0]])
    first = evaluate_metrics(base, ["steering_ratio"], designs, metrics, batch_size=2,
                             store=BatchStore(RunFolder(tmp_path), "doe"))
    files = sorted((tmp_path / "batches" / "doe").glob("*.npz"))
    assert len(files) == 2

    resuming = RunFolder(tmp_path, resuming=True)
    store = BatchStore(resuming, "doe")
    again = evaluate_metrics(base, ["steering_ratio"], designs, metrics, batch_size=2,
                             store=store)
    assert store.kept == 2
    np.testing.assert_array_equal(again.values, first.values)

    other = designs.copy()
    other[3, 0] = 15.5  # the second batch differs
    store = BatchStore(resuming, "doe")
    changed = evaluate_metrics(base, ["steering_ratio"], other, metrics, batch_size=2,
                               store=store)
    assert store.kept == 1
    fresh = evaluate_metrics(base, ["steering_ratio"], other, metrics, batch_size=2)
    np.testing.assert_array_equal(changed.values, fresh.values)

    heavier = {**base, "mass_total": base["mass_total"] * 1.1}
    store = BatchStore(resuming, "doe")
    evaluate_metrics(heavier, ["steering_ratio"], other, metrics, batch_size=2, store=store)
    assert store.kept == 0
    # not resuming: nothing is taken from the folder
    store = BatchStore(RunFolder(tmp_path), "doe")
    evaluate_metrics(base, ["steering_ratio"], other, metrics, batch_size=2, store=store)
    assert store.kept == 0
