"""`mdo-handling run` / `report`: one run folder, atomic files, status, interruption."""

import json
from pathlib import Path

import pytest

from mdo_handling import api
from mdo_handling.cli import main
from mdo_handling.runfolder import RunFolder, write_atomic
from mdo_handling.study import KINDS

STUDY = Path(__file__).resolve().parents[1] / "studies" / "market_targets.yaml"
EXPECTED = [
    "figures/targets_spider.png", "report.html", "report.md", "results.json", "status.json",
    "study.expanded.yaml", "tables/desired_targets.csv", "tables/desired_targets.md",
    "tables/dna_weights.csv", "tables/dna_weights.md", "tables/percent_difference.csv",
    "tables/percent_difference.md",
]


def _files(root):
    return sorted(str(p.relative_to(root)) for p in root.rglob("*") if p.is_file())


def test_run_writes_the_run_folder_and_report_rebuilds_it(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", str(STUDY), "--out", str(out), "--seed", "5", "-q"]) == 0
    assert _files(out) == EXPECTED
    status = json.loads((out / "status.json").read_text())
    assert status["state"] == "finished"
    assert [s["step"] for s in status["steps"]] == ["study.expanded.yaml", "results.json",
                                                    "report"]
    results = json.loads((out / "results.json").read_text())
    assert results["brands"]["MINI"]["desired_targets"]["sporty"] == pytest.approx(
        -3 / 13 * (1 - 0.184))
    csv = (out / "tables" / "desired_targets.csv").read_text().splitlines()
    assert csv[0] == "brand,sporty,fun_to_drive,comfort,safety" and csv[2].startswith("MINI,")
    report = (out / "report.md").read_text()
    assert "Highest desired target per attribute: sporty: **MINI**" in report
    assert (out / "figures" / "targets_spider.png").read_bytes()[:4] == b"\x89PNG"
    assert "seed: 5" in (out / "study.expanded.yaml").read_text()
    # rebuild the report from results alone
    (out / "report.md").unlink()
    (out / "figures" / "targets_spider.png").unlink()
    assert main(["report", str(out)]) == 0
    assert _files(out) == EXPECTED


def test_report_of_a_folder_that_is_not_a_run(tmp_path, capsys):
    assert main(["report", str(tmp_path)]) == 2
    assert "not found: is this a finished run folder?" in capsys.readouterr().err


def test_interrupted_run_leaves_status_and_no_partial_files(tmp_path, monkeypatch):
    kind = KINDS["market_targets"]

    def interrupted(study, folder, progress):
        folder.write_json("partial.json", {"done": 1})
        raise KeyboardInterrupt

    monkeypatch.setattr(kind, "run", interrupted)
    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        api.run_study(STUDY, out, quiet=True)
    status = json.loads((out / "status.json").read_text())
    assert status["state"] == "interrupted"
    assert _files(out) == ["partial.json", "status.json", "study.expanded.yaml"]
    assert not list(out.rglob("*.tmp"))


def test_failed_run_exit_code_1_and_status(tmp_path, monkeypatch, capsys):
    def broken(study, folder, progress):
        raise RuntimeError("model diverged")

    monkeypatch.setattr(KINDS["market_targets"], "run", broken)
    out = tmp_path / "run"
    assert main(["run", str(STUDY), "--out", str(out), "-q"]) == 1
    assert "model diverged" in capsys.readouterr().err
    status = json.loads((out / "status.json").read_text())
    assert status["state"] == "failed" and "model diverged" in status["reason"]


def test_atomic_write_keeps_the_old_file_when_writing_fails(tmp_path, monkeypatch):
    target = tmp_path / "results.json"
    write_atomic(target, "old")

    def disk_full(fd):
        raise OSError("disk full")

    monkeypatch.setattr("mdo_handling.atomic.os.fsync", disk_full)
    with pytest.raises(OSError, match="disk full"):
        write_atomic(target, "new")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["results.json"]


def test_tables_are_written_as_csv_and_markdown(tmp_path):
    folder = RunFolder(tmp_path)
    folder.write_table("t", ["a", "b"], [["x", 1.23456]], digits=2)
    assert (tmp_path / "tables" / "t.csv").read_text() == "a,b\nx,1.23456\n"
    assert "| x | 1.23 |" in (tmp_path / "tables" / "t.md").read_text()
