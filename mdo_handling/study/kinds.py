"""Study kinds and the top-level schema they share.

A kind adds its own section (a key named after the kind) and the shared sections it uses,
through :func:`register_kind`, without touching the others. The top-level schema is
assembled from the registered kinds, so ``mdo-handling schema`` always exports all of them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from mdo_handling import schema as s
from mdo_handling.atc import settings as atc_settings

SCHEMA_VERSION = 1

COMMON_FIELDS: dict[str, s.Field] = {
    "schema_version": s.integer("Version of the study-file schema.", choices=[SCHEMA_VERSION]),
    "kind": s.string("What the study does (one of the registered study kinds)."),
    "name": s.string("Human-readable study name.", default=""),
    "description": s.string("Free text.", default=""),
    "seed": s.integer("Seed of every random number stream in the run.", default=0, minimum=0),
    "profiles": s.mapping_of(
        s.Field("any"), "Named overrides merged over the study (e.g. 'fast' for CI), "
        "selected with --profile NAME.", default={},
    ),
}

SHARED_SECTIONS: dict[str, s.Field] = {"atc": atc_settings.SECTION}
"""Sections several kinds use (vehicle, ga, atc, ...), registered by their issues' code."""


@dataclass
class StudyKind:
    """A registered study kind.

    Attributes
    ----------
    name : str
        Value of the study's ``kind`` key; also the name of its own section.
    section : schema.Field
        Declaration of the kind's own section.
    description : str
        One sentence for listings and the JSON Schema.
    shared : list of str
        Names of shared sections the kind accepts.
    run : callable, optional
        ``run(study, folder, progress) -> results``: does the work and returns the results
        (JSON-serializable) that ``report`` needs; the framework writes ``results.json``.
    report : callable, optional
        ``report(folder, results)``: writes tables, figures and ``report.md`` from the
        results alone, so that ``mdo-handling report RUN_DIR`` can rebuild them.
    partial : bool
        ``run`` keeps finished units and can collect them alone: given a folder whose
        ``collect_only`` is true (:class:`mdo_handling.study.partial.CollectingFolder`), it
        computes nothing new and returns the results of the finished units, which
        ``report`` renders as the partial report of an unfinished run.
    """

    name: str
    section: s.Field
    description: str
    shared: list[str] = field(default_factory=list)
    run: Callable[..., Any] | None = None
    report: Callable[..., Any] | None = None
    partial: bool = False

    def top_level(self) -> s.Field:
        """Return the declaration of a whole study file of this kind."""
        fields = dict(COMMON_FIELDS)
        fields["kind"] = s.string(COMMON_FIELDS["kind"].description, choices=sorted(KINDS))
        for name in self.shared:
            fields[name] = SHARED_SECTIONS[name]
        fields[self.name] = self.section
        return s.section(fields, self.description)


KINDS: dict[str, StudyKind] = {}


def register_kind(kind: StudyKind) -> StudyKind:
    """Register ``kind``; a second kind with the same name is an error."""
    if kind.name in KINDS:
        raise ValueError(f"study kind {kind.name!r} is already registered")
    missing = [n for n in kind.shared if n not in SHARED_SECTIONS]
    if missing:
        raise ValueError(f"study kind {kind.name!r} uses unknown shared sections {missing}")
    KINDS[kind.name] = kind
    return kind


def json_schema() -> dict:
    """Return the JSON Schema of every study kind (``oneOf`` on ``kind``)."""
    variants = []
    for kind in KINDS.values():
        variant = s.to_json_schema(kind.top_level())
        variant["properties"]["kind"] = {"const": kind.name, "description": kind.description}
        variant["required"] = sorted({*variant.get("required", []), "kind", "schema_version"})
        variants.append(variant)
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "mdo-handling study file",
        "oneOf": variants,
    }
