"""Helpers of the end-to-end tests: a shipped study copied with extra profiles, and results
without the values that differ run to run."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

STUDIES = Path(__file__).resolve().parents[1] / "studies"
DATA_FOLDERS = ("market/", "vehicles/", "published/")


def shipped_study_copy(folder: Path, profiles: str, name: str = "brand_concepts") -> Path:
    """Write ``studies/<name>.yaml`` into ``folder`` with ``profiles`` appended (YAML text
    indented under the study's ``profiles:``) and its data paths made absolute."""
    text = (STUDIES / f"{name}.yaml").read_text(encoding="utf-8")
    for sub in DATA_FOLDERS:
        text = text.replace(f" {sub}", f" {STUDIES / sub}/")
    path = folder / f"{name}.yaml"
    path.write_text(text + profiles, encoding="utf-8")
    return path


def without_keys(results: Any, keys: Iterable[str]) -> Any:
    """``results`` with every mapping entry named in ``keys`` removed, at any depth."""
    keys = frozenset(keys)
    if isinstance(results, dict):
        return {k: without_keys(v, keys) for k, v in results.items() if k not in keys}
    if isinstance(results, list):
        return [without_keys(v, keys) for v in results]
    return results
