"""Scale-out (issue 17): ``--workers N`` and ``mpirun -n K`` give the serial run's values;
a GA solve whose generations are split over 2 MPI ranks equals the 1-rank solve bit for bit.

The end-to-end runs use a two-brand ``brand_concepts`` study with the smallest real budget
(the all-in-one method, one GA generation: most of a run is the fixed cost of setting up
the vehicle model). The MPI tests run for real when mpi4py and ``mpiexec`` are installed
(``pip install ".[mpi]"``, as ``.ci/run`` does) and are skipped, saying so, otherwise.
"""

from __future__ import annotations

import importlib.util
import itertools
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mdo_handling import api
from mdo_handling.ga.evaluation import row_slices
from mdo_handling.schema import StudyError
from tests.study_copies import shipped_study_copy

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "studies"

MICRO = """  micro:                       # two concepts at the smallest real budget
    brand_concepts:
      brands: [MINI, Lexus]
    design:
      method: all_in_one
      all_in_one: {pop_size: 4, max_generations: 1, stall_generations: 1, polish: none}
  micro3:                      # three concepts on two ranks: a group asks for the third
    brand_concepts:
      brands: [MINI, Lexus, Volvo]
    design:
      method: all_in_one
      all_in_one: {pop_size: 4, max_generations: 1, stall_generations: 1, polish: none}
"""

HAVE_MPI = importlib.util.find_spec("mpi4py") is not None and shutil.which("mpiexec")
needs_mpi = pytest.mark.skipif(not HAVE_MPI, reason="MPI tests need mpi4py and mpiexec "
                               "(pip install '.[mpi]': mpi4py and the mpich wheel)")


def _study(folder: Path) -> Path:
    return shipped_study_copy(folder, MICRO)


def _values(results):
    """``results`` without what legitimately differs between two runs of one seed: wall
    times, and the provenance's date, command line and parallel settings."""
    if isinstance(results, dict):
        return {k: (_values(v) if k != "provenance" else
                    {p: w for p, w in v.items() if p not in ("date", "command_line",
                                                             "parallel")})
                for k, v in results.items() if k != "wall_time_s"}
    if isinstance(results, list):
        return [_values(v) for v in results]
    return results


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]),
        "OPENMDAO_REPORTS": "0", "MPLBACKEND": "Agg"}


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    """The serial run of the micro study: its folder and results."""
    folder = tmp_path_factory.mktemp("scale_out")
    study = _study(folder)
    out = api.run_study(study, folder / "serial", profile="micro", quiet=True)
    return study, json.loads((out / "results.json").read_text(encoding="utf-8"))


# -- options and messages ------------------------------------------------------------------
@pytest.mark.parametrize("bad", [0, -2, 1.5, True])
def test_workers_must_be_a_positive_integer(tmp_path, bad):
    with pytest.raises(StudyError) as err:
        api.run_study(STUDIES / "market_targets.yaml", tmp_path / "out", workers=bad)
    text = str(err.value)
    assert "--workers" in text and "at least 1" in text
    assert not (tmp_path / "out").exists()  # refused before the folder is touched


def test_cli_workers_zero_exits_2_naming_the_option(tmp_path, capsys):
    from mdo_handling.cli import main

    code = main(["run", str(STUDIES / "market_targets.yaml"), "--out", str(tmp_path / "o"),
                 "--workers", "0"])
    assert code == 2
    assert "--workers" in capsys.readouterr().err


def test_cli_workers_default_to_the_usable_cores(monkeypatch):
    from mdo_handling.parallel.execution import WORKERS_VARIABLE, default_workers

    monkeypatch.delenv(WORKERS_VARIABLE, raising=False)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1, 2}, raising=False)
    assert default_workers() == 3
    monkeypatch.setenv(WORKERS_VARIABLE, "5")
    assert default_workers() == 5
    monkeypatch.setenv("PMI_SIZE", "2")  # under mpirun the ranks are the workers
    assert default_workers() == 1


def test_cli_records_the_default_workers_in_the_provenance(tmp_path, monkeypatch):
    from mdo_handling.cli import main
    from mdo_handling.parallel.execution import WORKERS_VARIABLE

    monkeypatch.setenv(WORKERS_VARIABLE, "2")  # market_targets has one unit: no process
    out = tmp_path / "o"
    assert main(["run", str(STUDIES / "market_targets.yaml"), "--out", str(out), "-q"]) == 0
    status = json.loads((out / "status.json").read_text(encoding="utf-8"))
    assert status["provenance"]["parallel"] == {"workers": 2, "mpi_ranks": 1}


@pytest.mark.parametrize("bad", ["0", "two", "-1"])
def test_a_bad_workers_variable_exits_2_naming_it(tmp_path, capsys, monkeypatch, bad):
    from mdo_handling.cli import main
    from mdo_handling.parallel.execution import WORKERS_VARIABLE

    monkeypatch.setenv(WORKERS_VARIABLE, bad)
    code = main(["run", str(STUDIES / "market_targets.yaml"), "--out", str(tmp_path / "o")])
    assert code == 2
    err = capsys.readouterr().err
    assert WORKERS_VARIABLE in err and repr(bad) in err and "at least 1" in err
    assert not (tmp_path / "o").exists()


def test_mpirun_without_mpi4py_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setenv("PMI_SIZE", "2")
    monkeypatch.setitem(sys.modules, "mpi4py", None)  # import mpi4py fails
    with pytest.raises(StudyError) as err:
        api.run_study(STUDIES / "market_targets.yaml", tmp_path / "out", quiet=True)
    text = str(err.value)
    assert "2 ranks" in text and "mdo-handling[mpi]" in text and "--workers" in text
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("workers, units, starts", [(2, 5, True), (2, 1, False),
                                                     (1, 5, False)])
def test_prepare_units_starts_workers_only_for_a_parallel_run(monkeypatch, workers, units,
                                                               starts):
    from mdo_handling.parallel import Execution, executing, local, prepare_units

    started = []
    monkeypatch.setattr(local, "start_fork_server", lambda: started.append(True))
    with executing(Execution(workers=workers)):
        prepare_units(units)
    assert started == ([True] if starts else [])


@pytest.mark.parametrize("n,size", [(0, 2), (1, 2), (7, 2), (20, 3), (5, 8), (100, 16)])
def test_row_slices_cover_the_rows_once_in_order(n, size):
    slices = row_slices(n, size)
    assert len(slices) == size and slices[0][0] == 0 and slices[-1][1] == n
    assert all(a[1] == b[0] for a, b in itertools.pairwise(slices))
    counts = [stop - start for start, stop in slices]
    assert max(counts) - min(counts) <= 1 and counts == sorted(counts, reverse=True)


# -- same answer -------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.xdist_group("scale_out")  # one xdist worker: the serial run is made once
def test_workers_2_gives_the_serial_values(serial, tmp_path, monkeypatch):
    study, expected = serial
    messages = []
    from mdo_handling.progress import Progress

    monkeypatch.setattr(Progress, "__call__", lambda self, m: messages.append(m))
    from mdo_handling.parallel import local

    started, start = [], local.start_fork_server
    monkeypatch.setattr(local, "start_fork_server",
                        lambda: (started.append(len(messages)), start())[-1])
    out = api.run_study(study, tmp_path / "w2", profile="micro", quiet=True, workers=2)
    got = json.loads((out / "results.json").read_text(encoding="utf-8"))
    assert got["provenance"]["parallel"] == {"workers": 2, "mpi_ranks": 1}
    assert _values(got) == _values(expected)
    # the workers' progress lines reach the parent, tagged with their concept
    assert any(m.startswith("concept 2/2: Lexus (seed") for m in messages)
    assert any(m.startswith("MINI: ") for m in messages)
    # the workers' fork server started before the reference vehicle was computed
    assert len(started) == 1 and messages[started[0]].startswith("reference vehicle")
    # the parent wrote each concept's files, and the status lists each concept once
    for name in ("mini", "lexus"):
        assert (out / "concepts" / f"{name}.json").is_file()
        assert (out / "concepts" / name / "cases.sql").stat().st_size > 0
    steps = [s["step"] for s in json.loads((out / "status.json").read_text())["steps"]]
    assert steps.count("concept MINI") == steps.count("concept Lexus") == 1
    assert not list(out.rglob("*.tmp*"))


@pytest.mark.slow
@pytest.mark.xdist_group("scale_out")
@needs_mpi
def test_mpirun_2_gives_the_serial_values(serial, tmp_path):
    study, expected = serial
    out = tmp_path / "mpi2"
    proc = subprocess.run(["mpiexec", "-n", "2", sys.executable, "-m", "mdo_handling.cli",
                           "run", str(study), "--profile", "micro", "--out", str(out), "-q"],
                          capture_output=True, text=True, env=_env(), timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    got = json.loads((out / "results.json").read_text(encoding="utf-8"))
    assert got["provenance"]["parallel"] == {"workers": 1, "mpi_ranks": 2}
    assert _values(got) == _values(expected)
    assert (out / "concepts" / "lexus" / "cases.sql").stat().st_size > 0
    assert json.loads((out / "status.json").read_text())["state"] == "finished"


@pytest.mark.slow
@pytest.mark.xdist_group("scale_out")
@needs_mpi
def test_mpirun_hands_out_more_units_than_ranks_and_gives_the_serial_values(serial,
                                                                           tmp_path):
    study, _ = serial
    expected = json.loads((api.run_study(study, tmp_path / "serial3", profile="micro3",
                                         quiet=True) / "results.json").read_text())
    out = tmp_path / "mpi3"
    proc = subprocess.run(["mpiexec", "-n", "2", sys.executable, "-m", "mdo_handling.cli",
                           "run", str(study), "--profile", "micro3", "--out", str(out)],
                          capture_output=True, text=True, env=_env(), timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    got = json.loads((out / "results.json").read_text(encoding="utf-8"))
    assert _values(got) == _values(expected)
    assert list(got["concepts"]) == ["MINI", "Lexus", "Volvo"]
    steps = [s["step"] for s in json.loads((out / "status.json").read_text())["steps"]]
    assert [steps.count(f"concept {b}") for b in ("MINI", "Lexus", "Volvo")] == [1, 1, 1]
    for brand in ("MINI", "Lexus", "Volvo"):  # every concept's lines reach rank 0's output
        assert f"{brand}: " in proc.stderr


@pytest.mark.slow
@needs_mpi
def test_a_ga_solve_on_2_ranks_equals_the_1_rank_solve_bit_for_bit(tmp_path):
    """Generic GA solves, the Pareto GA, and a whole vehicle ATC and all-in-one design (GA
    at both levels) whose generations are split over 2 ranks: every value equal to the
    1-rank solve, including the evaluation counts."""
    case = str(ROOT / "tests" / "ga_split_case.py")
    one, two = tmp_path / "one.npz", tmp_path / "two.npz"
    for command, out in (([sys.executable, case], one),
                         (["mpiexec", "-n", "2", sys.executable, case], two)):
        proc = subprocess.run([*command, str(out)], capture_output=True, text=True,
                              env=_env(), timeout=300)
        assert proc.returncode == 0, proc.stderr[-3000:]
    a, b = np.load(one), np.load(two)
    assert sorted(a.files) == sorted(b.files)
    for prefix in ("rastrigin", "zdt1", "vehicle"):
        assert int(a[f"{prefix}.ranks"]) == 1 and int(b[f"{prefix}.ranks"]) == 2
        assert int(b[f"{prefix}.bytes_gathered"]) > 0
    for method in ("atc", "all_in_one"):  # a vehicle design whose unit has 2 ranks
        assert int(a[f"{method}.ranks"]) == 1 and int(b[f"{method}.ranks"]) == 2
        one_rank = json.loads(str(a[f"{method}.result"]))
        assert one_rank["model_evaluations"] > 0 and one_rank["final"]["objective"] > 0
    for key in a.files:
        if key.endswith((".ranks", ".bytes_gathered")):
            continue
        assert a[key].dtype == b[key].dtype and a[key].shape == b[key].shape, key
        assert a[key].tobytes() == b[key].tobytes(), key  # bit for bit
