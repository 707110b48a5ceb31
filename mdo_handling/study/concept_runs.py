"""Run one ATC vehicle design per concept and keep what finished (case studies 1 and 2).

Each concept (a brand, a trade-off weight set) is one call of
:func:`mdo_handling.vehicle.all_in_one.run_design` (the study's ``design.method``, and the
all-in-one yardstick when ``design.all_in_one.compare`` asks for it) on the study's shared
``design`` section with its own objective and its own seed. As each concept finishes, its
result is written to ``concepts/<slug>.json`` (atomically) and ``status.json`` records the
step, so a run interrupted between concepts (Ctrl-C) leaves the finished concepts readable
and says which they are. The concepts are independent units
(:func:`mdo_handling.parallel.run_units`): with ``--workers N`` or under ``mpirun`` they
run side by side, and the parent (rank 0) writes their files. The ATC history
(``history.csv``) and recorder database (``cases.sql``) of a concept go to
``concepts/<slug>/``.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from mdo_handling import ATTRIBUTES


def concept_seeds(seed: int, names: list[str]) -> dict[str, int]:
    """Return one independent seed per concept, spawned from the study's seed.

    :class:`numpy.random.SeedSequence` spawning gives streams that do not overlap, and the
    same study seed always gives the same concept seeds (in the order of ``names``).
    """
    children = np.random.SeedSequence(seed).spawn(len(names))
    return {n: int(c.generate_state(1, dtype=np.uint32)[0]) for n, c in
            zip(names, children, strict=True)}


def goal_objective(targets: Mapping[str, float], weights: Mapping[str, float]) -> dict[str, Any]:
    """Return the weighted goal-programming objective (Eq. 5) of ``run_vehicle_design``."""
    return {"kind": "goal", "targets": {a: float(targets[a]) for a in ATTRIBUTES},
            "weights": {a: float(weights[a]) for a in ATTRIBUTES}}


def reference_vehicle_attributes(vehicle_file: str) -> dict[str, Any]:
    """Return the reference vehicle's metrics (our model) and attributes normalized by them.

    The attributes (Eq. 2) of a vehicle normalized by itself are case study 1's step one
    (-0.231, -0.5, -0.5, -0.333 for the metric plugins of Table 5); they come from the
    model's own metrics of the vehicle file, so they stay right for any metric whose
    normalization is not a plain ratio.
    """
    from mdo_handling.vehicle.analysis import vehicle_metrics

    vm = vehicle_metrics(vehicle_file)
    return {"metrics": {mid: float(m["value"]) for mid, m in vm["metrics"].items()},
            "attributes": dict(vm["attributes"])}


def run_concepts(study: Any, folder: Any, progress: Callable[[str], None],
                 objectives: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """Run ``run_vehicle_design`` once per concept; return name -> result.

    Parameters
    ----------
    study : Study
        The validated study (its ``design`` section and seed are used).
    folder : RunFolder
        The run folder.
    progress : callable
        Progress lines.
    objectives : mapping
        Concept name -> objective (the contract's ``{"kind": "goal", ...}``).

    With a folder whose ``collect_only`` is true (a partial report), only the finished
    concepts are returned and nothing is run; the folder's ``kept`` and ``missing`` lists
    name the concepts.
    """
    from mdo_handling.parallel import Unit, run_units
    from mdo_handling.reporting.concepts import slug

    names = list(objectives)
    slugs = [slug(n) for n in names]
    if len(set(slugs)) != len(slugs):
        raise ValueError(f"concept names {names} give clashing file names {slugs}")
    seeds = concept_seeds(study.seed, names)
    results: dict[str, dict[str, Any]] = {}
    todo: list[Unit] = []
    for k, (name, s) in enumerate(zip(names, slugs, strict=True)):
        kept = _finished_concept(folder, s, name, seeds[name], objectives[name])
        collect_only = getattr(folder, "collect_only", False)  # a partial report
        if kept is not None:
            progress(f"concept {k + 1}/{len(names)}: {name} finished before, kept")
            results[name] = kept
            if collect_only:
                folder.kept.append(f"concept {name}")
            continue
        if collect_only:
            folder.missing.append(f"concept {name}")
            continue
        if folder.resuming:  # an interrupted attempt's history and recorder start over
            shutil.rmtree(folder.root / "concepts" / s, ignore_errors=True)
        todo.append(Unit(key=name, function=design_concept,
                         args=(study.data["design"], dict(objectives[name]), seeds[name]),
                         subfolder=f"concepts/{s}", label=name,
                         announce=f"concept {k + 1}/{len(names)}: {name} (seed {seeds[name]})"))

    def write(unit: Unit, res: dict[str, Any]) -> None:
        name = unit.key
        folder.write_json(f"concepts/{slug(name)}.json", {
            "name": name, "seed": seeds[name], "objective": objectives[name], "result": res})
        folder.step_done(f"concept {name}")

    results.update(run_units(todo, folder, progress, write))
    # in study order; a partial report's missing concepts are absent
    return {name: results[name] for name in names if name in results}


def design_concept(design: Mapping[str, Any], objective: Mapping[str, Any], seed: int, *,
                   progress: Callable[[str], None], folder: Any) -> dict[str, Any]:
    """One concept's design (the unit of :func:`run_concepts`, run wherever it is sent)."""
    from mdo_handling.vehicle.all_in_one import run_design

    return run_design(design, dict(objective), seed=seed, progress=progress, folder=folder)


def _finished_concept(folder: Any, slug: str, name: str, seed: int,
                      objective: Mapping[str, Any]) -> dict[str, Any] | None:
    """The result of a concept an earlier run of this study finished (``--resume``).

    Kept only if it was run with the same seed and objective (JSON-equal), so that the
    resumed run's results equal an uninterrupted run's.
    """
    from mdo_handling import strict_json

    done = folder.finished_unit(f"concepts/{slug}.json")
    if not isinstance(done, dict) or "result" not in done:
        return None
    same = (done.get("name"), done.get("seed"), done.get("objective")) == (
        name, seed, json.loads(strict_json.dumps(objective)))
    return done["result"] if same else None


def totals(concepts: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """Return the summed cost of the concepts (wall time, ATC iterations, evaluations)."""
    return {
        "wall_time_s": float(sum(r["wall_time_s"] for r in concepts.values())),
        "iterations": int(sum(r["iterations"] for r in concepts.values())),
        "model_evaluations": int(sum(r["model_evaluations"] for r in concepts.values())),
        "converged": {n: bool(r["converged"]) for n, r in concepts.items()},
    }


def load_published(file: str | None) -> dict[str, Any] | None:
    """Read a published-concepts file (the dissertation's Tables 9, 13) with Table 8 beside.

    Returns ``{"source", "concepts": {name: {metric_id: value}}, "table8": {id: value}}``
    or None without a file.

    Raises
    ------
    StudyError
        On a malformed file or an unknown metric id (naming the file and key).
    """
    if file is None:
        return None
    from mdo_handling.registry import metric_definitions
    from mdo_handling.study import Problem, StudyError, load_document
    from mdo_handling.study import schema as s

    declaration = s.section({
        "schema_version": s.integer("Version of the file's schema.", choices=[1]),
        "kind": s.string("Must be 'published_concepts'.", choices=["published_concepts"]),
        "source": s.string("Where the numbers come from.", default=""),
        "concepts": s.mapping_of(s.mapping_of(s.number(), "metric id -> value"),
                                 "Concept name -> published metric values."),
    }, "Published metric values of concepts.")
    data = load_document(file, declaration)
    table8 = {m.id: m.reference_value for m in metric_definitions(with_attributes_only=False)}
    unknown = sorted({k for c in data["concepts"].values() for k in c} - set(table8))
    if unknown:
        raise StudyError([Problem(str(file), None, "concepts",
                                  f"unknown metric id(s) {', '.join(unknown)}")])
    return {"source": data["source"], "file": str(file), "concepts": data["concepts"],
            "table8": table8}
