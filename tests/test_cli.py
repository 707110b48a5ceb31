"""The `mdo-handling` console script: version, help, market, exit codes."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from mdo_handling import __version__
from mdo_handling.cli import main

MARKET = "studies/market/autopacific_2013.yaml"


def test_console_script_version_and_help():
    beside = Path(sys.executable).parent / "mdo-handling"
    exe = str(beside) if beside.exists() else shutil.which("mdo-handling")
    assert exe, "console script not installed"
    out = subprocess.run([exe, "--version"], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == f"mdo-handling {__version__}"
    out = subprocess.run([exe, "--help"], capture_output=True, text=True, check=True)
    for verb in ("validate", "schema", "plugins", "market"):
        assert verb in out.stdout


def test_market_json(capsys):
    assert main(["market", MARKET, "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["reference_brand"] == "Reference"
    assert report["reference_attributes"]["sporty"] == pytest.approx(-3 / 13)
    bmw = report["brands"]["BMW"]
    assert bmw["dna_weights"]["sporty"] == pytest.approx(4.31 / 17.01)
    assert bmw["desired_targets"]["sporty"] == pytest.approx(-3 / 13 * (1 - 0.103))
    assert bmw["percent_difference_source"] == "published"
    assert set(report["tradeoff_weights"]) == {"Sporty", "Fun-to-Drive", "Comfort", "Safety"}


def test_market_from_study_with_vehicle_metrics(capsys):
    assert main(["market", "studies/market_targets.yaml", "--brand", "Lexus"]) == 0
    text = capsys.readouterr().out
    assert "Lexus" in text and "BMW" not in text and "-0.231" in text


def test_bad_input_exit_code_2(capsys, tmp_path):
    assert main(["market", str(tmp_path / "missing.yaml")]) == 2
    assert "cannot read file" in capsys.readouterr().err
    assert main(["market", MARKET, "--brand", "Mazda"]) == 2
    assert "unknown brand(s) Mazda" in capsys.readouterr().err


def test_reports_flag_turns_openmdao_reports_on(tmp_path, monkeypatch, capsys):
    from mdo_handling import om_reports

    monkeypatch.setenv(om_reports.ENV, "0")  # both restored after the test
    monkeypatch.setenv("OPENMDAO_REPORTS", "0")
    monkeypatch.chdir(tmp_path)
    vehicle = str(Path(__file__).resolve().parents[1] / "studies" / "vehicles"
                  / "rwd_coupe_reference.yaml")
    assert main(["metrics", vehicle, "--json"]) == 0
    assert not list(tmp_path.rglob("n2.html"))  # off by default
    assert main(["--reports", "metrics", vehicle, "--json"]) == 0
    assert list(tmp_path.rglob("reports/n2.html"))  # OpenMDAO's own N2 report
    capsys.readouterr()
