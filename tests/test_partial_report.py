"""``mdo-handling report DIR`` on a run that did not finish: a partial report that says so.

The concept run is real (the tiny budget of :mod:`tests.test_resume`), interrupted between
its two concepts the way ``tests/test_resume.py`` does it; the report then shows the
finished concept alone under a banner naming what finished and what did not, writes no
``results.json``, and the run can still be resumed to its whole report.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mdo_handling import api
from mdo_handling.cli import main
from mdo_handling.progress import Progress
from mdo_handling.study import KINDS
from tests.test_resume import _study

STUDIES = Path(__file__).resolve().parents[1] / "studies"


def _interrupt_before_second_concept(monkeypatch) -> None:
    call = Progress.__call__

    def stop(self, message):
        if message.startswith("concept 2/2"):
            raise KeyboardInterrupt
        call(self, message)

    monkeypatch.setattr(Progress, "__call__", stop)


@pytest.mark.slow
def test_partial_report_of_an_interrupted_concept_run(tmp_path, monkeypatch, capsys):
    study = _study(tmp_path)
    out = tmp_path / "run"
    _interrupt_before_second_concept(monkeypatch)
    with pytest.raises(KeyboardInterrupt):
        api.run_study(study, out, profile="tiny", quiet=True)
    monkeypatch.undo()
    status_before = (out / "status.json").read_text()

    assert main(["report", str(out), "--json"]) == 0
    captured = capsys.readouterr()
    assert "wrote a partial report" in captured.err and "interrupted" in captured.err
    assert json.loads(captured.out)["state"] == "interrupted"
    report = (out / "report.md").read_text(encoding="utf-8")
    title, _, rest = report.partition("\n")
    assert title.startswith("# ")
    banner = rest.lstrip().splitlines()[0]
    assert banner.startswith("> **partial report: the run did not finish** (interrupted")
    assert "Finished (1 of 2): concept MINI." in banner
    assert "Not finished: concept Lexus." in banner
    assert "--resume" in banner
    assert "## Findings (not judged: partial report)" in report
    assert "**Provenance**" in report  # the run's provenance, from status.json
    # Lexus has its objective (targets and weights) and its target row, no design
    assert "converged: MINI " in report and "Lexus no" not in report
    assert "Lexus yes" not in report
    attributes = report.split("## Attributes")[1].split("## Findings")[0]
    assert "\n| MINI |" in attributes and "\n| Lexus target |" in attributes
    assert "\n| Lexus |" not in attributes
    assert "partial report" in (out / "report.html").read_text(encoding="utf-8")
    assert not (out / "results.json").exists()
    assert (out / "status.json").read_text() == status_before  # still the interrupted run
    findings = json.loads((out / "findings.json").read_text())
    assert all(not f["judged"] for f in findings)

    # the run resumes over the partial report, and its report is then the whole one
    api.run_study(study, out, profile="tiny", quiet=True, resume=True)
    assert json.loads((out / "status.json").read_text())["state"] == "finished"
    assert main(["report", str(out)]) == 0
    assert "rebuilt report" in capsys.readouterr().err
    report = (out / "report.md").read_text(encoding="utf-8")
    assert "partial report" not in report and "| Lexus" in report


def test_partial_report_of_a_run_that_kept_nothing(tmp_path, monkeypatch, capsys):
    """A kind without units (market_targets) interrupted: the banner and the steps."""
    def interrupted(study, folder, progress):
        raise KeyboardInterrupt

    monkeypatch.setattr(KINDS["market_targets"], "run", interrupted)
    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        api.run_study(STUDIES / "market_targets.yaml", out, quiet=True)
    monkeypatch.undo()
    assert main(["report", str(out)]) == 0
    report = (out / "report.md").read_text(encoding="utf-8")
    assert report.startswith("# market_targets study: partial report\n")
    assert "> **partial report: the run did not finish** (interrupted" in report
    assert ("Finished: the steps `study.expanded.yaml`. Not finished: the results of the "
            "whole study. This kind's report needs the whole run") in report
    assert (out / "report.html").is_file() and not (out / "results.json").exists()


def test_report_of_a_failed_concept_run_keeps_its_reason(tmp_path, monkeypatch, capsys):
    """A failed run is reported partially too, with the failure's reason in the banner."""
    import mdo_handling.study.concept_runs as concept_runs

    def broken(*args, **kwargs):
        raise RuntimeError("model diverged")

    monkeypatch.setattr(concept_runs, "reference_vehicle_attributes", lambda f: {
        "metrics": {}, "attributes": {"sporty": -3 / 13, "fun_to_drive": -0.5,
                                      "comfort": -0.5, "safety": -1 / 3}})
    import mdo_handling.vehicle.all_in_one as aio

    monkeypatch.setattr(aio, "run_design", broken)
    out = tmp_path / "run"
    assert main(["run", str(STUDIES / "brand_concepts.yaml"), "--profile", "fast",
                 "--out", str(out), "-q"]) == 1
    capsys.readouterr()
    assert main(["report", str(out)]) == 0
    report = (out / "report.md").read_text(encoding="utf-8")
    assert "(failed: RuntimeError: model diverged)" in report
    assert ("Finished (0 of 2): none of its units. Not finished: concept MINI, "
            "concept Lexus.") in report
