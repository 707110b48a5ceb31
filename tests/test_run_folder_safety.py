"""Run folders that cannot be corrupted: refusals, --force, --resume checks, the lock,
SIGTERM, two runs at once, file modes under the umask, quiet broken pipes."""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mdo_handling.cli import main
from mdo_handling.runfolder import LOCK_NAME

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "studies" / "market_targets.yaml"


def _files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*"))
            if p.is_file()}


def _run(out: Path, *extra: str, study: Path = STUDY) -> int:
    return main(["run", str(study), "--out", str(out), "-q", *extra])


@pytest.fixture
def finished(tmp_path) -> Path:
    out = tmp_path / "run"
    assert _run(out) == 0
    return out


def test_rerun_into_a_finished_folder_is_refused_and_changes_nothing(finished, capsys):
    before = _files(finished)
    assert _run(finished) == 2
    err = capsys.readouterr().err
    assert "holds a run of this study (state: finished)" in err and "--resume" in err
    assert _files(finished) == before


def test_force_empties_the_folder_first(finished, capsys):
    (finished / "tables" / "left_over.csv").write_text("old study\n")
    assert _run(finished, "--force") == 0
    assert not (finished / "tables" / "left_over.csv").exists()
    assert json.loads((finished / "status.json").read_text())["state"] == "finished"
    assert not (finished / LOCK_NAME).exists()


def test_a_folder_that_holds_no_run_is_never_touched(tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("years of work")
    for flags in ((), ("--force",), ("--resume",)):
        assert _run(out, *flags) == 2
        assert "holds no run" in capsys.readouterr().err
    assert [p.name for p in out.iterdir()] == ["thesis.tex"]


def test_a_run_of_another_study_is_refused_even_with_force(finished, tmp_path, capsys):
    other = tmp_path / "other_study.yaml"
    shutil.copy(STUDY, other)
    text = other.read_text().replace("market/autopacific_2013.yaml",
                                     str(ROOT / "studies" / "market" / "autopacific_2013.yaml"))
    other.write_text(text)
    for flags in ((), ("--force",), ("--resume",)):
        assert _run(finished, *flags, study=other) == 2
        assert "not of this study" in capsys.readouterr().err
    assert (finished / "report.md").exists()


def test_resume_needs_the_same_settings_and_a_readable_status(finished, capsys):
    assert _run(finished, "--resume", "--seed", "3") == 2
    err = capsys.readouterr().err
    assert "cannot resume" in err and "seed" in err
    (finished / "status.json").write_text('{"state": "interr')
    assert _run(finished, "--resume") == 2
    err = capsys.readouterr().err
    assert f"{finished / 'status.json'}" in err and "use --force" in err
    assert _run(finished, "--force") == 0


def test_a_live_lock_stops_a_second_run_and_a_stale_one_is_taken_over(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    host = socket.gethostname()
    (out / LOCK_NAME).write_text(json.dumps({"pid": os.getpid(), "host": host,
                                             "started": "earlier"}))
    assert _run(out) == 2
    err = capsys.readouterr().err
    assert f"another run (pid {os.getpid()} on {host}" in err and LOCK_NAME in err
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (out / LOCK_NAME).write_text(json.dumps({"pid": dead.pid, "host": host, "started": "x"}))
    assert _run(out) == 0
    assert not (out / LOCK_NAME).exists()
    assert json.loads((out / "status.json").read_text())["state"] == "finished"


def _cli(args: list[str], **kw) -> subprocess.Popen:
    env = dict(os.environ, OPENMDAO_REPORTS="0", MPLBACKEND="Agg")
    return subprocess.Popen([sys.executable, "-m", "mdo_handling.cli", *args], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def test_two_runs_into_one_folder_at_once(tmp_path):
    out = tmp_path / "run"
    procs = [_cli(["run", str(STUDY), "--out", str(out), "-q"]) for _ in range(2)]
    results = [(p.wait(timeout=300), p.stderr.read()) for p in procs]
    codes = sorted(code for code, _ in results)
    assert codes == [0, 2], results
    loser = next(err for code, err in results if code == 2)
    assert "another run" in loser or "holds a run of this study" in loser
    assert json.loads((out / "status.json").read_text())["state"] == "finished"
    json.loads((out / "results.json").read_text())
    assert not (out / LOCK_NAME).exists() and not list(out.rglob("*.tmp"))


def test_sigterm_is_handled_like_ctrl_c(tmp_path):
    out = tmp_path / "run"
    study = ROOT / "studies" / "brand_concepts.yaml"
    proc = _cli(["run", str(study), "--profile", "fast", "--out", str(out), "-q"])
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and not (out / "study.expanded.yaml").exists():
        assert proc.poll() is None, proc.stderr.read()
        time.sleep(0.2)
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    code = proc.wait(timeout=600)  # the machine may be loaded
    err = proc.stderr.read()
    assert code == 143, err
    assert "interrupted: terminated by SIGTERM" in err and "Traceback" not in err
    status = json.loads((out / "status.json").read_text())
    assert status["state"] == "interrupted" and status["reason"] == "terminated by SIGTERM"
    assert not list(out.rglob("*.tmp")) and not (out / LOCK_NAME).exists()


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o027, 0o640)])
def test_files_honour_the_umask(tmp_path, umask, mode):
    old = os.umask(umask)
    try:
        out = tmp_path / "run"
        assert _run(out) == 0
    finally:
        os.umask(old)
    modes = {name: (out / name).stat().st_mode & 0o777 for name in _files(out)}
    assert modes and set(modes.values()) == {mode}, modes


def test_a_closed_stdout_ends_quietly():
    env = dict(os.environ, OPENMDAO_REPORTS="0")
    for args in (["market", str(ROOT / "studies" / "market" / "autopacific_2013.yaml"),
                  "--json"], ["schema"]):
        proc = subprocess.Popen([sys.executable, "-m", "mdo_handling.cli", *args], env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        proc.stdout.close()  # the reader is gone before anything is written (`| head`)
        code = proc.wait(timeout=300)
        assert code == 141 and proc.stderr.read() == "", args
