"""Faulty third-party metric plugins, installed as real distributions (entry points).

A NaN, a raise, a wrong shape, a non-number and a duplicate id: each is either an
infeasible design (counted) or a stopped run (exit 1) naming the distribution, the entry
point and the metric; never a "finished" run with NaN in it. The distributions are real
``*.dist-info`` folders on ``sys.path`` (the pattern of ``tests/test_plugins.py``), found by
``importlib.metadata`` like any installed plugin.
"""

from __future__ import annotations

import importlib
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from mdo_handling import registry
from mdo_handling.cli import main

ROOT = Path(__file__).resolve().parents[1]
VEHICLE = str(ROOT / "studies" / "vehicles" / "rwd_coupe_reference.yaml")

FAULTY = '''
import numpy as np
from mdo_handling.plugin_api import Metric


class _Base(Metric):
    units = "unitless"
    description = "a faulty test metric"
    attributes = {"sporty": +1}
    reference_value = 1.0


class NanMetric(_Base):
    id = "nan_metric"

    def compute(self, responses):
        return np.full(np.shape(responses["speed"]), np.nan)


class RaisingMetric(_Base):
    id = "raising_metric"

    def compute(self, responses):
        raise ZeroDivisionError("the plugin divided by zero")


class WrongShapeMetric(_Base):
    id = "wrong_shape_metric"

    def compute(self, responses):
        return np.zeros(len(np.atleast_1d(responses["speed"])) + 2)


class TextMetric(_Base):
    id = "text_metric"

    def compute(self, responses):
        return ["fast"] * len(np.atleast_1d(responses["speed"]))


class CopyOfUndersteer(_Base):
    id = "understeer_gradient"
'''


@pytest.fixture
def install(tmp_path, monkeypatch):
    """Install a distribution registering ``entries`` (name -> class) for this test."""

    def _install(dist: str, entries: dict[str, str]) -> None:
        module = dist.replace("-", "_") + "_mod"
        info = tmp_path / f"{dist.replace('-', '_')}-1.0.dist-info"
        info.mkdir()
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 1.0\n")
        (info / "entry_points.txt").write_text("[mdo_handling.metrics]\n" + "".join(
            f"{name} = {module}:{cls}\n" for name, cls in entries.items()))
        (tmp_path / f"{module}.py").write_text(FAULTY)
        monkeypatch.syspath_prepend(str(tmp_path))
        importlib.invalidate_caches()
        registry.clear_cache()

    yield _install
    registry.clear_cache()
    for name in [m for m in sys.modules if m.endswith("_plugin_mod")]:
        del sys.modules[name]


@pytest.mark.parametrize("cls, entry, what", [
    ("NanMetric", "nan_metric", "returned nan"),
    ("RaisingMetric", "raising_metric", "raised ZeroDivisionError: the plugin divided"),
    ("WrongShapeMetric", "wrong_shape_metric", "returned shape (3,); expected (1,)"),
    ("TextMetric", "text_metric", "returned list, not numbers"),
])
def test_a_faulty_metric_stops_the_single_design_naming_the_plugin(install, capsys, cls,
                                                                    entry, what):
    install("faulty-plugin", {entry: cls})
    assert main(["metrics", VEHICLE, "--json"]) == 1
    captured = capsys.readouterr()
    assert captured.out == ""  # no half JSON, no NaN literal
    err = captured.err
    assert what in err and "Traceback" not in err
    assert f"metric {entry!r}" in err
    assert f"mdo_handling.metrics:{entry} = faulty_plugin_mod:{cls}" in err
    assert "(faulty-plugin 1.0)" in err


def test_a_nan_metric_makes_population_designs_infeasible_and_counted(install):
    from mdo_handling.api import metric_definitions
    from mdo_handling.population import evaluate_metrics
    from mdo_handling.vehicle import load_vehicle

    install("nan-plugin", {"nan_metric": "NanMetric"})
    metrics = metric_definitions()
    assert "nan_metric" in [m.id for m in metrics]
    base = load_vehicle(VEHICLE).model_inputs()
    pm = evaluate_metrics(base, ["steering_ratio"], np.array([[14.0], [16.4], [18.0]]),
                          metrics)
    assert pm.infeasible.tolist() == [True, True, True]
    assert np.isnan(pm.values).all()  # flagged, not silently averaged


def test_a_nan_metric_never_gives_a_finished_run(install, tmp_path, capsys):
    install("nan-plugin", {"nan_metric": "NanMetric"})
    out = tmp_path / "run"
    code = main(["run", str(ROOT / "studies" / "brand_concepts.yaml"), "--profile", "fast",
                 "--out", str(out), "-q"])
    err = capsys.readouterr().err
    assert code == 1 and "metric 'nan_metric'" in err and "(nan-plugin 1.0)" in err
    status = json.loads((out / "status.json").read_text())
    assert status["state"] == "failed" and "nan_metric" in status["reason"]
    assert not (out / "results.json").exists()


def test_duplicate_metric_ids_under_other_entry_point_names(install, capsys):
    install("copycat-plugin", {"understeer_copy": "CopyOfUndersteer"})
    assert main(["plugins"]) == 2
    err = capsys.readouterr().err
    assert "declare the id 'understeer_gradient'" in err
    assert "mdo_handling.metrics:understeer_copy" in err and "(copycat-plugin 1.0)" in err
    assert "mdo_handling.metrics:understeer_gradient" in err and "mdo-handling" in err


def test_json_output_is_strict(capsys):
    from mdo_handling import strict_json

    text = strict_json.dumps({"a": float("nan"), "b": [np.inf, 1.5], "c": np.float64(2)})
    assert json.loads(text, parse_constant=lambda c: pytest.fail(c)) == {
        "a": None, "b": [None, 1.5], "c": 2.0}
    assert main(["metrics", VEHICLE, "--json"]) == 0
    json.loads(capsys.readouterr().out, parse_constant=lambda c: pytest.fail(c))
