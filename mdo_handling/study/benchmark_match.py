"""Study kind ``benchmark_match``: give a vehicle the handling metrics of a benchmark (#9).

Case study 4 of the dissertation (§5.4, Tables 16-20): vehicle B (the sporty RWD coupe) is
redesigned so that its metrics come as close as possible to those of vehicle A (a compact
FWD hatchback, Table 16). Objective: benchmark matching on normalized metric differences,
``sum_k u_k |m_k - b_k| / |b_k|`` (:mod:`components.brand_scoring`), through the two-level
vehicle ATC of :func:`mdo_handling.vehicle.design.run_vehicle_design` with both axles
redesigned (front double wishbone, rear five-link; wheel-side points only), steering and
tires free.

Run-folder outputs: ``tables/metrics`` (benchmark, original, optimized, whether each
metric moved toward the benchmark; Table 17), ``tables/subsystem`` (% change, Table 18),
``tables/bushings_front`` and ``tables/bushings_rear`` (Tables 19, 20),
``tables/consistency``, ``tables/published_comparison`` (with the study's ``published``
key: the dissertation's own Table 17 columns, which metrics moved toward the benchmark
there and here), the figures (tire cornering stiffness, geometry, bump curves and
bushings of both axles, ATC convergence), ``history.csv``, ``cases.sql`` and ``report.md``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from mdo_handling.study import StudyError, load_document
from mdo_handling.study import schema as s
from mdo_handling.study.design_section import register_objective
from mdo_handling.study.kinds import StudyKind, register_kind

BENCHMARK_FILE = s.section({
    "schema_version": s.integer("Version of the benchmark-file schema.", choices=[1]),
    "name": s.string("Benchmark vehicle name.", ""),
    "source": s.string("Where the values come from.", ""),
    "metrics": s.mapping_of(s.number(), "Metric values by metric id (the plugins' units)."),
}, "Handling metrics of a benchmark vehicle.", default=s.REQUIRED)

SECTION = s.section(
    {
        "benchmark": s.path("Benchmark metrics file (studies/vehicles/benchmark_*.yaml), "
                            "relative to this study."),
        "metrics": s.list_of(s.string(), "Metric ids to match (default: every metric of the "
                             "benchmark file that has a brand attribute).", default=[]),
        "weights": s.mapping_of(s.number(minimum=0.0), "Weight u_k per metric id (default 1).",
                                default={}),
        "published": s.path("The dissertation's metrics of vehicle B and the optimized "
                            "vehicle B (Table 17, concepts 'Vehicle B' and 'Optimized "
                            "vehicle B'), compared in the report.", default=None),
    },
    "Benchmark matching (case study 4).",
    default=s.REQUIRED,
    check=lambda sec, ctx, keypath: _check(sec, ctx, keypath),
)


def _check(sec: dict[str, Any], ctx: s.Context, keypath: tuple) -> None:
    """The benchmark file loads and has the matched metrics; weights name them; Table 17."""
    from mdo_handling.documents import reused
    from mdo_handling.study import checks

    bench = checks.loaded(ctx, lambda: reused(load_benchmark, sec["benchmark"],
                                              lambda: load_benchmark(sec["benchmark"])))
    if bench is not None:
        checks.unique(ctx, (*keypath, "metrics"), sec["metrics"], "metric")
        checks.known(ctx, (*keypath, "metrics"), sec["metrics"], list(bench["metrics"]),
                     "metric", f" (the metrics of the benchmark file {sec['benchmark']})")
        matched = sec["metrics"] or list(bench["metrics"])
        checks.known(ctx, (*keypath, "weights"), {k: k for k in sec["weights"]}, matched,
                     "metric", " (the matched metrics)")
    checks.loaded(ctx, lambda: load_table17(sec["published"]))


PUBLISHED_ORIGINAL = "Vehicle B"
PUBLISHED_OPTIMIZED = "Optimized vehicle B"

NOT_REACHED = ("yaw_rate_time_constant", "lateral_accel_phase_lag", "on_center_torque_lag",
               "yaw_moment_sensitivity")
"""Metrics §5.4 names as not moved toward vehicle A (the text after Table 17)."""

CATEGORIES = ("in both", "only here", "only in the dissertation", "in neither")
"""Where a metric moved toward the benchmark: here and in the dissertation, one, or none."""


def load_benchmark(file: str | Path) -> dict[str, Any]:
    """Read a benchmark metrics file; unknown metric ids are an error naming them."""
    from mdo_handling.registry import metric_definitions

    data = load_document(Path(file), BENCHMARK_FILE)
    known = {m.id for m in metric_definitions(with_attributes_only=False)}
    unknown = sorted(set(data["metrics"]) - known)
    if unknown:
        raise StudyError([s.Problem(str(file), None, "metrics",
                                    f"unknown metric id(s) {unknown}; known: "
                                    f"{', '.join(sorted(known))}")])
    return data


def objective_of(study) -> dict[str, Any]:
    """The benchmark-matching objective of a ``benchmark_match`` study."""
    from mdo_handling.registry import metric_definitions

    sec = study.section
    bench = load_benchmark(sec["benchmark"])
    scored = {m.id for m in metric_definitions(with_attributes_only=True)}
    ids = sec["metrics"] or [k for k in bench["metrics"] if k in scored]
    missing = [k for k in ids if k not in bench["metrics"]]
    if missing:
        raise StudyError([s.Problem(str(study.file), None, "benchmark_match.metrics",
                                    f"metric(s) {missing} are not in the benchmark file")])
    return {"kind": "benchmark", "metrics": {k: bench["metrics"][k] for k in ids},
            "weights": {k: float(sec["weights"].get(k, 1.0)) for k in ids},
            "benchmark_name": bench["name"], "benchmark_all": dict(bench["metrics"])}


def load_table17(file: str | Path | None) -> dict[str, Any] | None:
    """Read the dissertation's vehicle B and optimized vehicle B (Table 17).

    Parameters
    ----------
    file : path or None
        A ``published_concepts`` file (``studies/published/hazare2014_table17.yaml``).

    Returns
    -------
    dict or None
        :func:`~mdo_handling.study.concept_runs.load_published`'s result, None without a file.

    Raises
    ------
    StudyError
        On a malformed file, an unknown metric id or a missing concept.
    """
    from mdo_handling.study.concept_runs import load_published

    published = load_published(None if file is None else str(file))
    if published is None:
        return None
    missing = [n for n in (PUBLISHED_ORIGINAL, PUBLISHED_OPTIMIZED)
               if n not in published["concepts"]]
    if missing:
        raise StudyError([s.Problem(str(file), None, "concepts",
                                    f"missing concept(s) {missing}; the comparison needs "
                                    f"{PUBLISHED_ORIGINAL!r} and {PUBLISHED_OPTIMIZED!r}")])
    return published


def run(study, folder, progress) -> dict[str, Any]:
    """Run the vehicle ATC with the benchmark-matching objective."""
    from mdo_handling.vehicle.all_in_one import run_design

    objective = objective_of(study)
    published = load_table17(study.section["published"])
    progress(f"benchmark matching: {len(objective['metrics'])} metrics of "
             f"{objective['benchmark_name'] or 'the benchmark'}")
    results = run_design(
        study.data["design"], {k: objective[k] for k in ("kind", "metrics", "weights")},
        seed=study.seed, progress=progress, folder=folder)
    results["benchmark"] = {"name": objective["benchmark_name"],
                            "metrics": objective["benchmark_all"],
                            "matched": list(objective["metrics"])}
    results["published"] = published
    return results


def _toward(bench: float, before: float, after: float, tol: float = 1e-9) -> str:
    d0, d1 = abs(before - bench), abs(after - bench)
    if abs(d1 - d0) <= tol * max(1.0, abs(bench)):
        return "unchanged"
    return "toward" if d1 < d0 else "away"


def metric_rows(results: dict[str, Any]) -> list[list[Any]]:
    """Rows of Table 17: metric, units, benchmark, original, optimized, direction."""
    bench = results["benchmark"]["metrics"]
    ref, fin = results["reference"]["metrics"], results["final"]["metrics"]
    rows = []
    for k, b in bench.items():
        rows.append([k, results["units"].get(k) or "-", b, ref[k], fin[k],
                     abs(ref[k] - b) / abs(b), abs(fin[k] - b) / abs(b),
                     _toward(b, ref[k], fin[k])])
    return rows


def category(theirs: str, ours: str) -> str:
    """Return which of the two runs moved a metric toward the benchmark (:data:`CATEGORIES`).

    Parameters
    ----------
    theirs, ours : str
        The direction (``_toward``) in the dissertation and here.
    """
    return CATEGORIES[2 * (ours != "toward") + (theirs != "toward")]


PUBLISHED_HEADERS = ["metric", "units", "benchmark", "B (dissertation)",
                     "optimized (dissertation)", "moved (dissertation)", "B (here)",
                     "optimized (here)", "moved (here)", "agree"]


def published_rows(results: dict[str, Any]) -> list[list[Any]]:
    """Rows of ``tables/published_comparison``: each matched metric here and in Table 17.

    The dissertation's direction is judged from its own columns (vehicle B to optimized
    vehicle B), ours from our model's reference and final metrics, both against the
    benchmark file; "agree" says whether both or neither moved toward the benchmark.
    Metrics the published file lacks are left out.
    """
    concepts = results["published"]["concepts"]
    orig, opt = concepts[PUBLISHED_ORIGINAL], concepts[PUBLISHED_OPTIMIZED]
    bench = results["benchmark"]["metrics"]
    ref, fin = results["reference"]["metrics"], results["final"]["metrics"]
    rows = []
    for k in results["benchmark"]["matched"]:
        if k not in orig or k not in opt:
            continue
        theirs, ours = _toward(bench[k], orig[k], opt[k]), _toward(bench[k], ref[k], fin[k])
        agree = category(theirs, ours) in (CATEGORIES[0], CATEGORIES[3])
        rows.append([k, results["units"].get(k) or "-", bench[k], orig[k], opt[k], theirs,
                     ref[k], fin[k], ours, "yes" if agree else "no"])
    return rows


def agreement_summary(rows: list[list[Any]]) -> str:
    """Return "N of M metrics move toward the benchmark in both, N of M only here, ..."."""
    m = len(rows)
    n = [sum(category(r[5], r[8]) == c for r in rows) for c in CATEGORIES]
    both, *others = CATEGORIES
    return (f"{n[0]} of {m} metrics move toward the benchmark {both}, "
            + ", ".join(f"{k} of {m} {c}" for k, c in zip(n[1:], others, strict=True)) + ".")


def passes(bench: float, before: float, after: float) -> bool:
    """Whether a metric changed in the benchmark's direction but ended farther from it."""
    return (after - before) * (bench - before) > 0.0 and _toward(bench, before, after) == "away"


def published_section(folder: Any, results: dict[str, Any]) -> list[str]:
    """Write ``tables/published_comparison``; return the report's Table 17 section.

    Empty without published values (no ``published`` key in the study).
    """
    from mdo_handling.reporting.tables import markdown_table

    published = results.get("published")
    if not published:
        return []
    rows = published_rows(results)
    folder.write_table("published_comparison", PUBLISHED_HEADERS, rows, 4)
    by_id = {r[0]: r for r in rows}
    named = [f"- `{k}`: {by_id[k][5]} in the dissertation; here {by_id[k][8]} ("
             f"{'reached' if by_id[k][8] == 'toward' else 'not reached either'})."
             for k in NOT_REACHED if k in by_id]
    past_theirs = [r[0] for r in rows if passes(r[2], r[3], r[4])]
    past_ours = [r[0] for r in rows if passes(r[2], r[6], r[7])]
    return [
        "\n## Against the dissertation (Table 17)\n",
        f"{published['source'] or 'The published values'} (`{Path(published['file']).name}`): "
        "the dissertation's vehicle B and optimized vehicle B beside ours, each judged against "
        "the benchmark as in the metrics table (|optimized - benchmark| < |B - benchmark|): "
        "the dissertation's optimized vehicle from its own vehicle B column, ours from our "
        "model's vehicle B (`tables/published_comparison.md`).\n",
        markdown_table(PUBLISHED_HEADERS, rows, 4) + "\n",
        agreement_summary(rows) + "\n",
        "Named in §5.4 as not moved toward vehicle A (transient handling, on-centre lag, "
        "yaw-moment sensitivity):\n", "\n".join(named) + "\n",
        "Passed the benchmark (changed in its direction but ended farther from it, so "
        f"counted as away): in the dissertation {', '.join(past_theirs) or 'none'}; here "
        f"{', '.join(past_ours) or 'none'}.\n",
        "The benchmark is the benchmark file's vehicle A (Table 16); Table 17's vehicle-A "
        "yaw-rate gain (0.727, the understeer gradient repeated) is not used. Our model's "
        "vehicle B differs from the dissertation's in places (docs/vehicle_metrics.md; the "
        "on-centre torque lag and the yaw-rate increments even in sign), so the same "
        "direction may mean a different change.\n",
    ]


def report(folder, results: dict[str, Any]) -> None:
    """Write Tables 17-20, the consistency table, the figures and ``report.md``."""
    from components.tire import cornering_stiffness
    from mdo_handling import registry
    from mdo_handling.reporting.atc_figures import plot_atc_convergence
    from mdo_handling.reporting.numbers import bushing_change_row, percent_cell, units_label
    from mdo_handling.reporting.suspension_figures import write_suspension_figures
    from mdo_handling.reporting.tables import markdown_table
    from mdo_handling.reporting.tire_figures import cornering_stiffness_curves

    units = results["units"]
    m_head = ["metric", "units", "benchmark", "original", "optimized",
              "|orig - bench| / |bench|", "|opt - bench| / |bench|", "moved"]
    m_rows = metric_rows(results)
    folder.write_table("metrics", m_head, m_rows, 4)

    ref_vars, fin_vars = results["reference"]["variables"], results["final"]["variables"]
    s_head = ["variable", "units", "original", "optimized", "% change"]
    s_rows = [[k, units_label(units.get(k)), ref_vars[k], fin_vars[k],
               percent_cell(ref_vars[k], fin_vars[k])] for k in fin_vars]
    a3 = (ref_vars.get("tire_a3"), fin_vars.get("tire_a3"))
    a4 = (ref_vars.get("tire_a4"), fin_vars.get("tire_a4"))
    folder.write_table("subsystem", s_head, s_rows, 4)

    b_head = ["link", "original (N/mm)", "optimized (N/mm)", "% change"]
    bushing_md = {}
    for axle, lv in results["level2"].items():
        ref_b = results["reference"]["bushings"][axle]
        rows = [bushing_change_row(k, ref_b[k], v) for k, v in lv["bushings"].items()]
        folder.write_table(f"bushings_{axle}", b_head, rows, 1)
        bushing_md[axle] = markdown_table(b_head, rows, 1)
        susp = registry.suspensions().get(lv["suspension"])()
        designs = {
            "original": np.array([results["reference"]["hardpoints"][axle][p]
                                  for p in susp.point_names]) * 1e-3,
            "optimized": np.array([lv["hardpoints"][p] for p in susp.point_names]) * 1e-3,
        }
        stiff = {"original": [ref_b[n] for n in susp.link_names()],
                 "optimized": [lv["bushings"][n] for n in susp.link_names()]}
        write_suspension_figures(susp, designs, stiff, folder.path("figures"),
                                 prefix=f"{axle}_{susp.id}")

    cascade = results.get("method", "atc") == "atc"
    if cascade:  # the all-in-one design has no targets: consistent by construction
        c_head = ["variable", "units", "level-1 target", "level-2 response", "relative gap"]
        c_rows = []
        for axle, lv in results["level2"].items():
            for k, t in lv["targets"].items():
                c_rows.append([k, units.get(k) or "-", t, lv["responses"][k],
                               results["consistency"]["per_variable"][k]])
            hp_gap = results["consistency"]["per_variable"].get(f"hardpoints_{axle}")
            if hp_gap is not None:  # the split partition's shared knuckle points
                c_rows.append([f"hardpoints_{axle}", "packaging half-widths", "-", "-",
                               hp_gap])
        folder.write_table("consistency", c_head, c_rows, 4)

    if a3[0] is not None:
        fig = cornering_stiffness_curves({"original": (a3[0], a4[0]),
                                          "optimized": (a3[1], a4[1])})
        folder.write_figure("tire_cornering_stiffness", fig)
        fz = 3600.0
        c_ref = float(cornering_stiffness(fz, a3[0], a4[0]))
        c_opt = float(cornering_stiffness(fz, a3[1], a4[1]))
    if results["history"]:
        plot_atc_convergence(results["history"], folder.path("figures/atc_convergence.png"))

    toward = [r[0] for r in m_rows if r[-1] == "toward"]
    away = [r[0] for r in m_rows if r[-1] == "away"]
    same = [r[0] for r in m_rows if r[-1] == "unchanged"]
    cons = results["consistency"]
    status = ("converged" if results["converged"] else
              f"did NOT converge (stopped on {results['stop_reason']})")
    if cascade:
        run_line = (
            f"ATC {status} after {results['iterations']} outer iterations, "
            f"{results['subproblem_solves']} sub-problem solves, "
            f"{results['model_evaluations']} model evaluations "
            f"({results['infeasible_evaluations']} infeasible, penalized), "
            f"{results['wall_time_s']:.1f} s. Final consistency: max relative target/response "
            f"gap {cons['max_rel']:.3g} of each link's scale (the larger of |Table 10 value| "
            "and the reference components' value; tolerance of the ATC run "
            f"{results['tolerances']['consistency']:g}).\n")
    else:
        runs = len(results.get("ga", {}).get("runs", [])) or 1
        restarted = (f" in {runs} runs (restarted {runs - 1} times after stalling, until the "
                     "evaluation budget was spent)" if runs > 1 else "")
        run_line = (
            f"All-in-one GA over the component-level and free level-1 variables "
            f"(`design.method: all_in_one`): {results['iterations']} generations{restarted}, "
            f"the last stopped on "
            f"{results['stop_reason']}, {results['model_evaluations']} model evaluations "
            f"({results['infeasible_evaluations']} infeasible, penalized), "
            f"{results['wall_time_s']:.1f} s; every level is the same physical car (no "
            "targets to reconcile).\n")
    lines = [
        "# Benchmark matching (case study 4)\n",
        f"Vehicle `{Path(results['reference']['vehicle']).name}` redesigned toward "
        f"**{results['benchmark']['name'] or 'the benchmark'}** on "
        f"{len(results['benchmark']['matched'])} metrics; redesigned axles: "
        f"{', '.join(results['level2']) or 'none'} (wheel-side points and bushings).\n",
        run_line,
        f"Benchmark-matching objective: original (the vehicle file, Table 10) "
        f"{results['reference']['objective']:.4f}; the reference hardpoints and bushings "
        f"with the other variables of the file "
        f"{results['reference']['component_design']['objective']:.4f}; level-1 targets "
        f"{results['level1']['objective']:.4f}; final (re-evaluated from the component-level "
        f"design) {results['final']['objective']:.4f}.\n",
        "## Metrics (Table 17)\n", markdown_table(m_head, m_rows, 4),
        "\n## Reading\n",
        f"Moved toward the benchmark ({len(toward)}): {', '.join(toward) or 'none'}.\n",
        f"Moved away ({len(away)}): {', '.join(away) or 'none'}.\n",
        f"Unchanged ({len(same)}): {', '.join(same) or 'none'}.\n",
        "As §5.4 discusses, not every metric can follow: the objective sums the normalized "
        "differences, so metrics that conflict (less understeer makes the car quicker in "
        "transients, but vehicle A is both less understeering and slower) are traded "
        "against each other; the two vehicles differ in mass, inertia, geometry and driven "
        "axle, which the chassis variables cannot change (the static stability factor and "
        "the NHTSA stars depend on track and CG height only); and the packaging boxes of the "
        "wheel-side points limit the kinematic and compliance coefficients the components "
        "can deliver. Metrics whose model value differs from Table 8 in sign "
        "(docs/vehicle_metrics.md: on-centre torque lag, yaw-rate increments) are matched in "
        "this model's terms.\n",
    ]
    lines += published_section(folder, results)
    lines += ["\n## Subsystem variables (Table 18)\n", markdown_table(s_head, s_rows, 4)]
    for axle, md in bushing_md.items():
        table = "Table 19" if axle == "front" else "Table 20"
        lines += [f"\n## {axle.capitalize()} bushings ({table})\n", md,
                  f"\n![{axle} geometry](figures/{axle}_"
                  f"{results['level2'][axle]['suspension']}_geometry.png)\n",
                  f"![{axle} bump curves](figures/{axle}_"
                  f"{results['level2'][axle]['suspension']}_bump_curves.png)\n"]
    if cascade:
        lines += ["\n## Consistency of the final design\n", markdown_table(c_head, c_rows, 4)]
    from mdo_handling.reporting.method_comparison import comparison_section

    lines += comparison_section(folder, {"vehicle B": results})
    if a3[0] is not None:
        lines += ["\n## Tire\n",
                  f"Cornering stiffness at 3.6 kN: original {c_ref:.0f} N/deg, optimized "
                  f"{c_opt:.0f} N/deg (same tire front and rear, as in case study 4).\n",
                  "![tire](figures/tire_cornering_stiffness.png)\n"]
    if results["history"]:
        lines += ["\n![ATC convergence](figures/atc_convergence.png)\n"]
    folder.write_text("report.md", "\n".join(lines))


register_objective("benchmark_match", objective_of)

KIND = register_kind(
    StudyKind("benchmark_match", SECTION, "Redesign a vehicle toward a benchmark vehicle's "
              "handling metrics through the vehicle ATC (case study 4).", shared=["design"],
              run=run, report=report)
)
