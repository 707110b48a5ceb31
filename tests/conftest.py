"""Test-suite settings and the shipped studies' fast runs, shared by the whole session.

OpenMDAO's automatic reports are off and figures use a file backend. :func:`fast_run`
runs each shipped study once per session through the CLI (``mdo-handling run
studies/<name>.yaml --profile fast -q``, without a profile for a study that has none) and
keeps what it printed, so that every test module that checks a study's run folder reads
the same run instead of running the study again. The bandwidth study runs the
brand-concepts and maximum-performance studies with their fast profiles into ``oem/`` and
``aftermarket/``: those are the runs of these two studies.
"""

import contextlib
import io
import os
from dataclasses import dataclass
from pathlib import Path

import pytest

os.environ.setdefault("OPENMDAO_REPORTS", "0")
os.environ.setdefault("MPLBACKEND", "Agg")
# `mdo-handling run` defaults to one worker process per core; the suite already runs one
# test per core (pytest-xdist), and in-process tests patch code workers would not see.
os.environ["MDO_HANDLING_WORKERS"] = "1"

STUDIES = Path(__file__).resolve().parents[1] / "studies"
SUB_RUNS = {"brand_concepts": ("bandwidth", "oem"),
            "max_performance": ("bandwidth", "aftermarket")}
"""Studies whose fast run is a sub-run of another study's fast run."""

OWN_GROUP = ("architecture_bandwidth", "fwd_brand_concepts")
"""Studies whose fast runs go to the second xdist group (:func:`pytest_collection_modifyitems`)."""


@dataclass
class FastRun:
    """One CLI run of a shipped study: its folder, exit code and what it printed."""

    folder: Path
    exit_code: int
    stdout: str
    stderr: str
    argv: list[str]


@pytest.fixture(scope="session")
def fast_run(tmp_path_factory):
    """``fast_run(name)`` -> :class:`FastRun` of ``studies/<name>.yaml`` (run once)."""
    import yaml

    from mdo_handling.cli import main

    runs: dict[str, FastRun] = {}

    def get(name: str) -> FastRun:
        if name in SUB_RUNS:
            parent, sub = SUB_RUNS[name]
            run = get(parent)
            return FastRun(run.folder / sub, run.exit_code, run.stdout, run.stderr, run.argv)
        if name not in runs:
            study = STUDIES / f"{name}.yaml"
            profiles = yaml.safe_load(study.read_text(encoding="utf-8")).get("profiles") or {}
            out = tmp_path_factory.mktemp(f"fast_{name}") / "run"
            argv = ["run", str(study), "--out", str(out), "-q",
                    *(["--profile", "fast"] if "fast" in profiles else [])]
            stdout, stderr = io.StringIO(), io.StringIO()
            with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
                code = main(argv)
            runs[name] = FastRun(out, code, stdout.getvalue(), stderr.getvalue(), argv)
        return runs[name]

    return get


def pytest_collection_modifyitems(config, items):
    """Put every test that reads a shipped study's fast run on one xdist worker.

    With ``--dist loadgroup`` (the README's test command) the tests of one
    ``xdist_group`` run in one worker process, so the session fixture :func:`fast_run`
    runs each study once instead of once per worker.

    The studies of :data:`OWN_GROUP` (each a few minutes of fast runs, read only by their
    own parametrized tests) form a second group, so that two workers share the fast runs.
    """
    for item in items:
        if "fast_run" in getattr(item, "fixturenames", ()):
            params = getattr(getattr(item, "callspec", None), "params", {})
            group = "fast_runs_2" if params.get("name") in OWN_GROUP else "fast_runs"
            item.add_marker(pytest.mark.xdist_group(group))
