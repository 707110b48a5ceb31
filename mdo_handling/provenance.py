"""Provenance of a run: what produced it, and whether its budget was the study's own.

Every run folder's ``results.json``, ``status.json`` and report carry the same provenance
record (:func:`collect`): tool version, git commit of the source tree when run from a
checkout, SHA-256 of the study file, profile, seed(s), date, platform and command line.

A profile that lowers any budget of the study (a number made smaller, a list made
shorter, e.g. ``--profile fast``: fewer generations, fewer brands) makes the run
*budget-limited* (:func:`budget_reductions`): its report opens with a banner and its
findings are not judged, since a smoke run must not read like a result.
"""

from __future__ import annotations

import hashlib
import platform
import shlex
import subprocess
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from mdo_handling import __version__

COMMAND_LINE: list[str] = []
"""The command line of the run, set by the CLI (:func:`set_command_line`); ``sys.argv``
when empty (a run from Python)."""


def set_command_line(argv: Sequence[str]) -> None:
    """Record the command line that :func:`collect` writes (``mdo-handling`` and its args)."""
    COMMAND_LINE[:] = list(argv)


def git_commit(where: str | Path | None = None) -> str | None:
    """Return the commit (with ``-dirty`` when the tree has changes) of the source checkout.

    ``None`` when the package is not run from a git checkout (an installed wheel) or git is
    not available.
    """
    root = Path(where) if where is not None else Path(__file__).resolve().parent.parent
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"],
                              capture_output=True, text=True, timeout=10, check=True)
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain",
                                "--untracked-files=no"], capture_output=True, text=True,
                               timeout=10, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return head.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")


def file_sha256(file: str | Path) -> str:
    """Return the SHA-256 hex digest of ``file``'s bytes."""
    return hashlib.sha256(Path(file).read_bytes()).hexdigest()


def _walk_reductions(base: Any, applied: Any, path: str, out: list[dict[str, Any]]) -> None:
    if isinstance(base, Mapping) and isinstance(applied, Mapping):
        for key in applied:
            if key in base and key != "profiles":
                _walk_reductions(base[key], applied[key], f"{path}.{key}" if path else key,
                                 out)
        return
    if isinstance(base, bool) or isinstance(applied, bool):
        return
    if path.endswith(".profile") and isinstance(applied, str) and applied and applied != base:
        # a sub-study run with a profile (bandwidth): its own budget is lowered
        out.append({"key": path, "study": base or "(none)", "run": applied})
        return
    if isinstance(base, int | float) and isinstance(applied, int | float):
        if applied < base:
            out.append({"key": path, "study": base, "run": applied})
    elif isinstance(base, list) and isinstance(applied, list) and len(applied) < len(base):
        out.append({"key": path, "study": f"{len(base)} entries", "run": f"{len(applied)} "
                    "entries"})


def budget_reductions(full: Mapping[str, Any], applied: Mapping[str, Any]
                      ) -> list[dict[str, Any]]:
    """Return every budget that ``applied`` (the study with a profile) lowers from ``full``.

    A budget is lowered when a number is smaller (generations, population, samples,
    iterations), a list shorter (brands, weight sets, variables) or a sub-study is run with
    a profile of its own (a ``profile`` key, as in bandwidth). Each entry is
    ``{"key": dotted.path, "study": full value, "run": value run}``.
    """
    out: list[dict[str, Any]] = []
    _walk_reductions(full, applied, "", out)
    return out


def collect(study: Any, profile: str | None, seeds: Mapping[str, int] | None = None,
            argv: Sequence[str] | None = None) -> dict[str, Any]:
    """Return the provenance record of a run of ``study`` (a validated :class:`Study`).

    Parameters
    ----------
    study : Study
        The study as run (profile and seed applied).
    profile : str, optional
        The profile applied.
    seeds : mapping, optional
        Further seeds (e.g. one per concept) to record beside the study's.
    argv : sequence of str, optional
        The command line; defaults to ``sys.argv``.
    """
    from mdo_handling.study import load_study

    reductions: list[dict[str, Any]] = []
    if profile is not None:
        full = load_study(study.file)
        reductions = budget_reductions(full.data, study.data)
    argv = list(argv if argv is not None else COMMAND_LINE or sys.argv)
    return {
        "tool": "mdo-handling",
        "version": __version__,
        "git_commit": git_commit(),
        "study_file": study.file.name,
        "study_sha256": file_sha256(study.file),
        "kind": study.kind,
        "profile": profile,
        "seed": study.seed,
        "seeds": dict(seeds or {}),
        "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "platform": f"{platform.system()} {platform.release()} {platform.machine()}, "
                    f"Python {platform.python_version()}",
        "command_line": shlex.join([Path(argv[0]).name, *argv[1:]]) if argv else "",
        "budget_limited": bool(reductions),
        "budget_reductions": reductions,
    }


def budget_limited(results: Mapping[str, Any]) -> bool:
    """True when ``results`` (a run's ``results.json``) came from a budget-limited run."""
    return bool(results.get("provenance", {}).get("budget_limited"))


def judged(results: Mapping[str, Any]) -> bool:
    """Whether a report judges its findings: not on a budget-limited run, nor on the
    partial results of a run that did not finish (``results["partial"]``)."""
    return not budget_limited(results) and not results.get("partial")


def banner_markdown(provenance: Mapping[str, Any]) -> str:
    """Return the budget banner (empty for a full-budget run) as a Markdown block quote."""
    if not provenance.get("budget_limited"):
        return ""
    lowered = "; ".join(f"`{r['key']}` {r['run']} (study: {r['study']})"
                        for r in provenance["budget_reductions"])
    return (f"> **budget-limited run: profile `{provenance['profile']}` lowers the study's "
            f"budget** ({lowered}). This run checks the machinery; its numbers are not "
            "results, and its findings are not judged.\n")


def provenance_rows(provenance: Mapping[str, Any]) -> list[list[str]]:
    """Rows ``[field, value]`` of the provenance table of a report."""
    seeds = ", ".join(f"{k} {v}" for k, v in provenance.get("seeds", {}).items())
    return [
        ["tool", f"{provenance['tool']} {provenance['version']}"],
        ["git commit", provenance.get("git_commit") or "(not a git checkout)"],
        ["study file", f"{provenance['study_file']} (sha256 "
                       f"{provenance['study_sha256'][:16]}...)"],
        ["profile", provenance.get("profile") or "(none: the study's own settings)"],
        ["seed", str(provenance["seed"]) + (f" (per concept: {seeds})" if seeds else "")],
        ["date", provenance["date"]],
        ["platform", provenance["platform"]],
        ["command line", f"`{provenance['command_line']}`"],
    ]


def header_markdown(provenance: Mapping[str, Any]) -> str:
    """Return the banner (if any) and the provenance table that open every report."""
    from mdo_handling.reporting.tables import markdown_table

    return (banner_markdown(provenance) + "\n" + "**Provenance**\n\n"
            + markdown_table(["", "value"], provenance_rows(provenance)) + "\n")


def stamp_report(text: str, provenance: Mapping[str, Any]) -> str:
    """Insert :func:`header_markdown` after the first heading of a report's Markdown."""
    head, sep, rest = text.partition("\n")
    if not head.startswith("#"):
        return header_markdown(provenance) + "\n" + text
    return head + sep + "\n" + header_markdown(provenance) + rest


def concept_seeds(results: Mapping[str, Any]) -> dict[str, int]:
    """Return concept -> base seed of a concept study's results (empty for other kinds)."""
    concepts = results.get("concepts")
    if not isinstance(concepts, Mapping):
        return {}
    return {name: int(res["seeds"]["base"]) for name, res in concepts.items()
            if isinstance(res, Mapping) and "seeds" in res}
