"""Study kind ``doe_sensitivity``: Sobol' DOE, metric-vs-metric Spearman, Sobol' indices.

Case study 6 (§5.6, Table 25, Figures 47 and 48): a quasi-random design of experiments over
Table 25's ranges, every metric evaluated in vectorized batches (each kept in the run
folder as it finishes, ``batches/``, so ``--resume`` keeps the finished ones), the Spearman rank
correlation between metrics (target vs target) with ``|r| > 0.6`` highlighted and the table
of strong pairs; beyond the dissertation, the variance-based (Sobol') sensitivity indices of
each metric with respect to each design variable. See ``docs/study_pareto_doe.md``.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from mdo_handling.study import schema as s
from mdo_handling.study.kinds import StudyKind, register_kind
from mdo_handling.variables import DESIGN_VARIABLES

TABLE_25_VARIABLES = (
    "roll_stiffness_total", "roll_stiffness_dist_front", "wheel_rate_front", "wheel_rate_rear",
    "shock_damping_front", "shock_damping_rear", "lat_force_compliance_steer_front",
    "lat_force_compliance_steer_rear", "lat_force_camber_compliance_front",
    "lat_force_camber_compliance_rear", "roll_camber_front", "roll_camber_rear",
    "roll_steer_front", "roll_steer_rear", "roll_center_height_front",
    "roll_center_height_rear", "anti_dive_angle_front", "anti_squat_angle_rear",
    "steering_ratio", "mechanical_trail", "kingpin_inclination", "caster_angle",
    "scrub_radius", "aligning_torque_compliance_steer_front",
    "aligning_torque_compliance_steer_rear", "tire_a3", "tire_a4", "relaxation_length",
    "pneumatic_trail",
)
"""The 29 subsystem-level variables of Table 25."""

FINDINGS = (
    ("sideslip_gain", "yaw_rate_time_constant", -1,
     "side-slip gain strongly correlated with the yaw-rate time constant", True),
    ("sideslip_gain", "lateral_accel_phase_lag", +1,
     "side-slip gain strongly correlated with the lateral-acceleration phase lag", True),
    ("yaw_rate_gain", "parking_torque", +1,
     "yaw-rate gain directly correlated with the static parking torque", True),
    ("yaw_rate_gain", "steering_torque_gain", +1,
     "yaw-rate gain directly correlated with the steering-torque gradient (per angle)", True),
    ("sideslip_gain", "on_center_torque_lag", 0,
     "side-slip gain correlated with the steering-torque time lag at 0.2 Hz", False),
    ("sideslip_gain", "yaw_rate_damping_ratio", +1,
     "side-slip gain directly correlated with the yaw-rate damping ratio", False),
    ("sideslip_gain", "yaw_moment_sensitivity", -1,
     "side-slip gain inversely correlated with the yaw-moment sensitivity", False),
    ("sideslip_gain", "roll_overshoot", +1,
     "side-slip gain directly correlated with the roll overshoot", False),
    ("sideslip_gain", "yaw_rate_increment_accel", -1,
     "side-slip gain inversely correlated with the yaw-rate increment out of a turn", False),
    ("understeer_gradient", "yaw_rate_damping_ratio", -1,
     "understeer gradient inversely correlated with the yaw-rate damping ratio", False),
)
"""The dissertation's findings (§5.6): metric a, metric b, sign (0: not stated), text, and
whether it is one of the strongest (the issue's acceptance) or a further statement.

Signs: "lower values of YRTC and higher values of LAPL ... are correlated with higher values
of SSG" (so SSG-YRTC inverse, SSG-LAPL direct); YRG "directly correlated" with SPT and STG;
the further statements as worded in §5.6 (the strength of those is not stated, a pair is
counted as holding when ``|r|`` exceeds the threshold with the stated sign).
"""

KEY_METRICS = (
    "understeer_gradient", "yaw_rate_gain", "sideslip_gain", "yaw_rate_time_constant",
    "yaw_rate_damping_ratio", "lateral_accel_phase_lag", "roll_overshoot",
    "steering_torque_gain", "on_center_torque_lag", "parking_torque",
    "yaw_moment_sensitivity", "yaw_rate_increment_accel",
)
"""The metrics Figure 47 discusses (its 'most important correlation results')."""

_VARIABLE = s.string(choices=sorted(DESIGN_VARIABLES))

SECTION = s.section(
    {
        "vehicle": s.path("Vehicle file (relative to this study)."),
        "variables": s.list_of(_VARIABLE, "Design variables varied over their Table 25 "
                               "range (catalogue doe_range).", default=list(TABLE_25_VARIABLES),
                               min_items=1),
        "samples": s.integer("Number of Sobol' designs (a power of two).", default=16384,
                             minimum=2),
        "threshold": s.number("|r| above which a pair is 'strong' (Figures 47, 48).",
                              default=0.6, minimum=0.0, maximum=1.0),
        "batch_size": s.integer(
            "Designs per vectorized model evaluation (1024: the vehicle model's throughput "
            "levels off there, 2,300 designs per second on a core against 1,600 at 256; "
            "the results do not depend on it beyond round-off).", default=1024, minimum=1),
        "workers": s.integer("Processes evaluating batches in parallel (same results).",
                             default=1, minimum=1),
        "sobol_indices": s.section({
            "enabled": s.boolean("Compute Sobol' indices of metrics w.r.t. variables.",
                                 default=True),
            "base_samples": s.integer("Base sample size n (power of two); the cost is "
                                      "n (k + 2) designs for k variables.", default=256,
                                      minimum=2),
        }, "Variance-based global sensitivity indices (beyond the dissertation)."),
    },
    "Sobol' DOE over Table 25 with Spearman correlations and Sobol' indices (case study 6).",
    default=s.REQUIRED,
    check=lambda sec, ctx, keypath: _check(sec, ctx, keypath),
)


def _check(sec: dict[str, Any], ctx: s.Context, keypath: tuple) -> None:
    """The vehicle file loads; no variable twice."""
    from mdo_handling.study import checks

    checks.vehicle_file(ctx, sec["vehicle"])
    checks.unique(ctx, (*keypath, "variables"), sec["variables"], "variable")


def batch_workers(section_workers: int) -> tuple[int, Any]:
    """Processes and MPI ranks evaluating the DOE's batches: the section's ``workers``, or
    the run's ``--workers`` when the section leaves it at 1; the unit's (or the run's) MPI
    ranks under ``mpirun``."""
    from mdo_handling.parallel.execution import current, work_comm

    comm = work_comm()
    if comm is not None:
        return 1, comm
    return (section_workers if section_workers > 1 else current().workers), None


def run(study, folder, progress) -> dict[str, Any]:
    """Sample, evaluate every metric, correlate and (optionally) compute Sobol' indices."""
    from mdo_handling.population import BatchStore, bounds, evaluate_metrics
    from mdo_handling.registry import metric_definitions
    from mdo_handling.sensitivity import (
        sobol_design,
        sobol_sensitivity,
        spearman_matrix,
        strong_pairs,
    )
    from mdo_handling.vehicle import load_vehicle

    sec = study.section
    names = list(sec["variables"])
    metrics = metric_definitions()
    ids = [m.id for m in metrics]
    vehicle = load_vehicle(sec["vehicle"])
    base = vehicle.model_inputs()
    box = bounds(names, "doe")
    designs = sobol_design(box, sec["samples"], study.seed)
    progress(f"DOE: {len(designs)} Sobol' designs of {len(names)} variables, "
             f"{len(ids)} metrics")
    t0 = time.perf_counter()
    workers, comm = batch_workers(sec["workers"])
    steering = vehicle.steering_system()
    pm = evaluate_metrics(base, names, designs, metrics, sec["batch_size"], progress,
                          workers, comm, store=BatchStore(folder, "doe"), steering=steering)
    doe_seconds = time.perf_counter() - t0
    r, varies = spearman_matrix(pm.values)
    pairs = strong_pairs(r, ids, sec["threshold"])
    results: dict[str, Any] = {
        "vehicle": str(vehicle.file),
        "variables": names,
        "bounds": box.tolist(),
        "samples": len(designs),
        "seed": study.seed,
        "threshold": sec["threshold"],
        "metrics": ids,
        "metric_units": {m.id: m.units for m in metrics},
        "infeasible": int(pm.infeasible.sum()),
        "infeasible_reasons": {k: int(v.sum()) for k, v in pm.reasons.items() if v.any()},
        "constant_metrics": [i for i, v in zip(ids, varies, strict=True) if not v],
        "spearman": r.tolist(),
        "strong_pairs": pairs,
        "timing": {"doe_seconds": doe_seconds, "workers": workers,
                   "mpi_ranks": 1 if comm is None else int(comm.size),
                   "designs_per_second": len(designs) / max(doe_seconds, 1e-9)},
        "metric_ranges": {i: [float(np.nanmin(pm.column(i))), float(np.nanmax(pm.column(i)))]
                          for i in ids},
    }
    results["findings"] = [_finding(a, b, sign, text, main, r, ids, sec["threshold"])
                           for a, b, sign, text, main in FINDINGS]
    if sec["sobol_indices"]["enabled"]:
        n_base = sec["sobol_indices"]["base_samples"]
        progress(f"Sobol' indices: {n_base} x ({len(names)} + 2) designs")
        fill = np.nanmean(pm.values, axis=0)
        counter = {"infeasible": 0, "designs": 0, "calls": 0}

        def func(x: np.ndarray) -> np.ndarray:
            counter["calls"] += 1  # SciPy evaluates its samples A, AB and B in turn
            out = evaluate_metrics(base, names, x.T, metrics, sec["batch_size"],
                                   workers=workers, comm=comm,
                                   store=BatchStore(folder, f"sobol_{counter['calls']}"),
                                   steering=steering)
            counter["infeasible"] += int(out.infeasible.sum())
            counter["designs"] += x.shape[1]
            # an infeasible design has no metric; it enters the variance at the DOE mean
            return np.where(np.isfinite(out.values), out.values, fill).T

        t1 = time.perf_counter()
        idx = sobol_sensitivity(func, box, n_base, study.seed)
        results["sobol"] = {
            "base_samples": n_base,
            "designs": counter["designs"],
            "infeasible": counter["infeasible"],
            "seconds": time.perf_counter() - t1,
            "first_order": _clean(idx["first_order"], varies),
            "total_order": _clean(idx["total_order"], varies),
            "confidence_level": 0.95,
            **{k: _clean(idx[k], varies) for k in ("first_order_low", "first_order_high",
                                                   "total_order_low", "total_order_high")},
        }
        results["findings_sobol"] = _steering_ratio_share(results, names, ids)
    return results


def _clean(indices: np.ndarray, varies: np.ndarray) -> list[list[float | None]]:
    """Indices as lists; a metric that is constant over the DOE has none (``None``)."""
    return [[float(v) if varies[i] and np.isfinite(v) else None for v in row]
            for i, row in enumerate(indices)]


def _finding(a: str, b: str, sign: int, text: str, main: bool, r: np.ndarray,
             ids: list[str], threshold: float) -> dict[str, Any]:
    value = float(r[ids.index(a), ids.index(b)])
    holds = bool(np.isfinite(value) and abs(value) > threshold
                 and (sign == 0 or np.sign(value) == sign))
    return {"a": a, "b": b, "expected_sign": sign, "text": text, "r": value, "holds": holds,
            "strongest": main}


def _steering_ratio_share(results: dict[str, Any], names: list[str], ids: list[str]
                          ) -> dict[str, Any]:
    """Total Sobol' index of the steering ratio on the yaw-rate gain, parking torque, STG."""
    if "steering_ratio" not in names:
        return {}
    j = names.index("steering_ratio")
    total = results["sobol"]["total_order"]
    return {m: total[ids.index(m)][j] for m in ("yaw_rate_gain", "parking_torque",
                                                 "steering_torque_gain")}


def report(folder, results: dict[str, Any]) -> None:
    """Write the correlation tables and heatmaps, the Sobol' tables and ``report.md``."""
    from mdo_handling.reporting.study_figures import (
        correlation_heatmap,
        index_heatmap,
        index_interval_chart,
    )
    from mdo_handling.reporting.tables import markdown_table

    ids = results["metrics"]
    r = np.array(results["spearman"], dtype=float)
    thr = results["threshold"]
    folder.write_table("spearman", ["metric", *ids], [[i, *row] for i, row in zip(
        ids, r.tolist(), strict=True)], 3)
    pair_rows = [[p["a"], p["b"], p["r"]] for p in results["strong_pairs"]]
    folder.write_table("strong_pairs", ["metric_a", "metric_b", "spearman_r"], pair_rows, 3)
    folder.write_figure("spearman_all", correlation_heatmap(
        r, ids, thr, "Spearman rank correlation between the metrics (Figure 48)"))
    key = [m for m in KEY_METRICS if m in ids]
    sub = np.array([[r[ids.index(a), ids.index(b)] for b in key] for a in key])
    folder.write_figure("spearman_key", correlation_heatmap(
        sub, key, thr, "Spearman rank correlation, key metrics (Figure 47)"))
    words = {1: "direct", -1: "inverse", 0: "correlated"}
    finding_rows = [[f["a"], f["b"], words[f["expected_sign"]],
                     "strongest" if f.get("strongest", True) else "further", f["r"],
                     "yes" if f["holds"] else "no"] for f in results["findings"]]
    finding_headers = ["metric_a", "metric_b", "dissertation", "finding", "spearman_r",
                       "holds"]
    folder.write_table("dissertation_findings", finding_headers, finding_rows, 3)
    t = results["timing"]
    lines = [
        "# DOE sensitivity of the handling metrics (case study 6)\n",
        f"{results['samples']} scrambled Sobol' designs (seed {results['seed']}) of "
        f"{len(results['variables'])} subsystem variables over their Table 25 ranges; "
        f"vehicle `{Path(results['vehicle']).name}`. Infeasible designs: {results['infeasible']}"
        + (f" ({results['infeasible_reasons']})" if results["infeasible_reasons"] else "")
        + f". Evaluation: {t['doe_seconds']:.1f} s ({t['designs_per_second']:.0f} designs/s, "
        f"all metrics, vectorized batches, {t.get('workers', 1)} process(es)).\n",
    ]
    if results["constant_metrics"]:
        lines.append("Constant over the DOE (they depend on vehicle parameters only, so they "
                     "have no rank correlation): " + ", ".join(results["constant_metrics"])
                     + ".\n")
    lines += [
        f"\n## Strong pairs (|r| > {thr:g})\n",
        markdown_table(["metric_a", "metric_b", "spearman_r"], pair_rows, 3)
        if pair_rows else "(none)",
        "\n![key metrics](figures/spearman_key.png)\n",
        "![all metrics](figures/spearman_all.png)\n",
        "\n## The dissertation's strongest findings\n",
        markdown_table(finding_headers, finding_rows, 3),
        "\n" + _reading(results),
    ]
    if "sobol" in results:
        names = results["variables"]
        so = results["sobol"]
        for order in ("first_order", "total_order"):
            rows = [[m, *row] for m, row in zip(ids, so[order], strict=True)]
            folder.write_table(f"sobol_{order}", ["metric", *names], rows, 3)
        total = np.array([[np.nan if v is None else v for v in row]
                          for row in so["total_order"]], dtype=float)
        folder.write_figure("sobol_total", index_heatmap(
            total, ids, names, "Total Sobol' index of each metric per design variable"))
        top = []
        for i, m in enumerate(ids):
            if np.all(~np.isfinite(total[i])):
                continue
            j = int(np.nanargmax(total[i]))
            top.append([m, names[j], float(total[i, j]), *_interval(so, i, j)])
        lines += [
            "\n## Sobol' indices (beyond the dissertation)\n",
            f"Saltelli (2010) estimator of `scipy.stats.sobol_indices`, base sample "
            f"{so['base_samples']}, {so['designs']} designs in {so['seconds']:.1f} s "
            f"(infeasible: {so['infeasible']}, entered at the DOE mean). Most influential "
            "variable of each metric (total index, with its 95 % bootstrap confidence "
            "interval from `SobolResult.bootstrap`, 999 resamples of the same evaluations; "
            "an estimate above 1 is estimator noise when its interval reaches below 1):\n",
            markdown_table(["metric", "variable", "total_index (-)", "95 % CI low (-)",
                            "95 % CI high (-)"], top, 3),
            "\n![Sobol total indices](figures/sobol_total.png)\n",
            "\n![Sobol total indices with confidence intervals](figures/sobol_total_ci.png)\n",
        ]
        if top:
            folder.write_figure("sobol_total_ci", index_interval_chart(
                top, "Largest total Sobol' index of each metric"))
        share = results.get("findings_sobol") or {}
        if share:
            lines.append("Total index of the steering ratio: " + ", ".join(
                f"{m} {v:.2f}" for m, v in share.items() if v is not None) + ".\n")
    folder.write_text("report.md", "\n".join(lines))


def _interval(sobol: dict[str, Any], i: int, j: int) -> list[float | str]:
    """The total index's confidence interval of metric ``i``, variable ``j`` (or n/a)."""
    lows, highs = sobol.get("total_order_low"), sobol.get("total_order_high")
    if lows is None or lows[i][j] is None or highs[i][j] is None:
        return ["n/a", "n/a"]
    return [float(lows[i][j]), float(highs[i][j])]


def _reading(results: dict[str, Any]) -> str:
    main = [f for f in results["findings"] if f.get("strongest", True)]
    further = [f for f in results["findings"] if not f.get("strongest", True)]
    holds = [f for f in main if f["holds"]]
    fails = [f for f in main if not f["holds"]]
    text = []
    if holds:
        text.append("Reproduced: " + "; ".join(f"{f['text']} (r = {f['r']:.2f})"
                                               for f in holds) + ".")
    if fails:
        text.append("Not reproduced: " + "; ".join(f"{f['text']} (r = {f['r']:.2f})"
                                                   for f in fails)
                    + ". See docs/study_pareto_doe.md for why.")
    if further:
        ok = sum(f["holds"] for f in further)
        text.append(f"Further statements of §5.6: {ok} of {len(further)} hold at |r| > "
                    f"{results['threshold']:g}" + (": not " + "; ".join(
                        f"{f['text']} (r = {f['r']:.2f})" for f in further if not f["holds"])
                        if ok < len(further) else "") + ".")
    return " ".join(text) + "\n"


KIND = register_kind(
    StudyKind("doe_sensitivity", SECTION, "Sobol' DOE over Table 25: Spearman correlations "
              "between metrics and Sobol' indices (case study 6).", run=run, report=report)
)
