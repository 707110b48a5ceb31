"""Interrupt a real brand-concepts run between concepts, resume it, compare with an
uninterrupted run: every value of ``results.json`` equal (wall times aside)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mdo_handling import api
from mdo_handling.progress import Progress
from tests.study_copies import shipped_study_copy, without_keys

TINY = """  tiny:                        # the smallest real budget: one ATC iteration
    brand_concepts:
      brands: [MINI, Lexus]
    design:
      ga: {pop_size: 4, max_generations: 1, stall_generations: 1}
      level2: {pop_size: 4, max_generations: 1, maxiter: 2}
      atc: {max_iter: 1}
"""


def _study(tmp_path: Path) -> Path:
    return shipped_study_copy(tmp_path, TINY)


RUN_TO_RUN = ("wall_time_s", "date", "command_line")
"""The values that differ run to run: wall times, and the provenance's date and command line."""


def _values(results):
    """``results`` without :data:`RUN_TO_RUN` (the seeds and study hash stay compared)."""
    return without_keys(results, RUN_TO_RUN)


@pytest.mark.slow
def test_interrupted_and_resumed_run_equals_the_uninterrupted_one(tmp_path, monkeypatch):
    study = _study(tmp_path)
    whole = api.run_study(study, tmp_path / "whole", profile="tiny", quiet=True)

    call = Progress.__call__

    def stop_before_the_second_concept(self, message):
        if message.startswith("concept 2/2"):
            raise KeyboardInterrupt
        call(self, message)

    out = tmp_path / "resumed"
    monkeypatch.setattr(Progress, "__call__", stop_before_the_second_concept)
    with pytest.raises(KeyboardInterrupt):
        api.run_study(study, out, profile="tiny", quiet=True)
    status = json.loads((out / "status.json").read_text())
    assert status["state"] == "interrupted"
    assert (out / "concepts" / "mini.json").exists()
    assert not (out / "concepts" / "lexus.json").exists()
    mini_before = (out / "concepts" / "mini.json").read_bytes()

    messages = []
    monkeypatch.setattr(Progress, "__call__", lambda self, m: messages.append(m))
    api.run_study(study, out, profile="tiny", quiet=True, resume=True)
    assert "concept 1/2: MINI finished before, kept" in messages
    assert "concept 2/2: Lexus (seed" in " ".join(messages)
    assert (out / "concepts" / "mini.json").read_bytes() == mini_before  # not recomputed
    status = json.loads((out / "status.json").read_text())
    assert status["state"] == "finished" and status["resumed"]
    assert [s["step"] for s in status["steps"]].count("concept MINI") == 1

    expected = json.loads((whole / "results.json").read_text())
    got = json.loads((out / "results.json").read_text())
    assert _values(got) == _values(expected)
    assert got["concepts"]["Lexus"]["final"] == expected["concepts"]["Lexus"]["final"]
