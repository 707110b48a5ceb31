"""The all-in-one (AiO) vehicle design: one optimization over the component-level variables.

The dissertation's alternative to ATC (§2.3): the objective of the vehicle design (Eq. 5 or
the benchmark deviation) optimized directly over the level-1 free variables and, for every
redesigned axle, the knuckle points and bushing stiffnesses, through the same components as
the cascade (kinematics and compliance element groups -> the axle's coefficients -> the
level-1 vehicle group). No targets, no consistency: every design is one physical car. The
coefficients are kept within the study's bounds (the cascade's target bounds) as
constraints, so both methods search the same design space.

It is a user feature (``design.method: all_in_one``) and the yardstick of the cascade
(``benchmarks/bench_cascade_vs_aio.py``): at the same number of model evaluations a cascade
that designs the chassis should come close to it.

The model is one OpenMDAO Problem evaluated for a whole GA population per run::

    design (IndepVarComp: free variables, u_<axle>, bushings_<axle>)
    kinematics_<axle>, compliance_<axle>   (the level-2 element groups, shared u)
    vehicle                                 (the level-1 element group)
    total                                   (vehicle objective + level-2 penalties)

solved by :class:`~mdo_handling.ga.GADriver` (vectorized) with an optional SLSQP polish.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import openmdao.api as om

from mdo_handling.study.design_section import _is_expanded
from mdo_handling.vehicle.design import (
    VehicleDesignSetup,
    _quiet_unitless,
    _units,
    expand_section,
    recorded_problem,
    result_blocks,
)
from mdo_handling.vehicle.elements import (
    ComplianceElementGroup,
    KinematicsElementGroup,
    VehicleElementGroup,
)


def all_in_one_problem(setup: VehicleDesignSetup, pop_size: int, seed: int, max_gen: int,
                       polish: str | None, polish_maxiter: int, stall_generations: int,
                       ftol: float, folder: Any = None,
                       start: Mapping[str, np.ndarray] | None = None,
                       polish_scaling: str = "none") -> om.Problem:
    """Return the set-up all-in-one Problem of ``setup`` with its GA driver.

    Parameters
    ----------
    setup : VehicleDesignSetup
        The vehicle design (variables, bounds, element specifications, objective).
    pop_size, max_gen, stall_generations, ftol : int, int, int, float
        GA settings (one model run per generation).
    seed : int
        GA seed.
    polish : str or None
        SciPy method polishing the GA's best design.
    polish_maxiter : int
        Polish iterations.
    folder : RunFolder, optional
        Gets the recorder database ``cases.sql``.
    start : mapping, optional
        The initial population's first member, ``{design variable: (1, k)}`` in model
        units (default: the reference design, the knuckle points and bushings unchanged).
    polish_scaling : str
        The variables the polish works on (:data:`mdo_handling.ga.polish.SCALINGS`).

    Under ``mpirun``, when the study unit has several ranks, each generation's rows are
    split over them (the model holds ``ceil(pop_size / ranks)`` rows); the result is the
    one-rank result.
    """
    from mdo_handling.ga import GADriver
    from mdo_handling.parallel.execution import population_comm, population_share

    comm = population_comm()  # the unit's MPI ranks share each generation's rows
    n = population_share(pop_size, comm)
    model = om.Group()
    ivc = om.IndepVarComp()
    for name in setup.local:
        lo, hi = setup.bounds[name]
        x0 = float(np.clip(setup.reference_values[name], lo, hi))
        ivc.add_output(name, np.full(n, x0), units=_units(name))
    lo_r, hi_r = setup.section["bushing_ratio_bounds"][:2]
    for axle in setup.axles:
        specs = setup.axle_specs[axle]
        d = len(setup.suspensions[axle].design_points())
        ivc.add_output(f"u_{axle}", np.zeros((n, d, 3)))
        ivc.add_output(f"bushings_{axle}", np.ones((n, len(specs["compliance"].free_links))))
    model.add_subsystem("design", ivc)
    penalties = ["fv"]
    for axle in setup.axles:
        specs = setup.axle_specs[axle]
        model.add_subsystem(f"kinematics_{axle}", KinematicsElementGroup(
            spec=specs["kinematics"], vec_size=n))
        model.add_subsystem(f"compliance_{axle}", ComplianceElementGroup(
            spec=specs["compliance"], vec_size=n))
        model.connect(f"design.u_{axle}", [f"kinematics_{axle}.u", f"compliance_{axle}.u"])
        model.connect(f"design.bushings_{axle}", f"compliance_{axle}.bushings.ratio")
        penalties += [f"fk_{axle}", f"fc_{axle}"]
    model.add_subsystem("vehicle", VehicleElementGroup(spec=setup.vehicle_spec, vec_size=n))
    for name in setup.local:
        model.connect(f"design.{name}", f"vehicle.subsystem.{name}")
    for axle in setup.axles:
        for kind in ("kinematics", "compliance"):
            for i in setup.axle_specs[axle][kind].ids:
                model.connect(f"{kind}_{axle}.responses.{i}", f"vehicle.subsystem.{i}")
    expr = "f = " + " + ".join(penalties)
    model.add_subsystem("total", om.ExecComp(expr, shape=(n,), **{
        k: {"shape": (n,)} for k in ["f", *penalties]}, has_diag_partials=True))
    model.connect("vehicle.objective.objective", "total.fv")
    for axle in setup.axles:
        model.connect(f"kinematics_{axle}.objective.objective", f"total.fk_{axle}")
        model.connect(f"compliance_{axle}.objective.objective", f"total.fc_{axle}")

    for name in setup.local:
        lo, hi = setup.bounds[name]
        model.add_design_var(f"design.{name}", lower=lo, upper=hi, units=_units(name))
    for axle in setup.axles:
        model.add_design_var(f"design.u_{axle}", lower=-1.0, upper=1.0)
        model.add_design_var(f"design.bushings_{axle}", lower=lo_r, upper=hi_r)
        for kind in ("kinematics", "compliance"):
            for i in setup.axle_specs[axle][kind].ids:
                lo, hi = sorted(np.array(setup.bounds[i]) / setup.scale[i])
                model.add_constraint(f"{kind}_{axle}.responses.{i}", lower=float(lo),
                                     upper=float(hi))
    model.add_objective("total.f")
    driver = GADriver(pop_size=pop_size, max_gen=max_gen, vectorized=True, seed=seed,
                      stall_generations=stall_generations, ftol=ftol, polish_method=polish,
                      polish_maxiter=polish_maxiter, polish_scaling=polish_scaling,
                      disp=False, rows_per_run=n, population_comm=comm)
    if start is None:
        start = {f"design.{name}": np.array([[float(np.clip(setup.reference_values[name],
                                                            *setup.bounds[name]))]])
                 for name in setup.local}
        for axle in setup.axles:
            d = len(setup.suspensions[axle].design_points())
            start[f"design.u_{axle}"] = np.zeros((1, d * 3))
            start[f"design.bushings_{axle}"] = np.ones(
                (1, len(setup.axle_specs[axle]["compliance"].free_links)))
    driver.options["initial_population"] = dict(start)
    return recorded_problem(model, driver, folder)


def budget_settings(evaluations: int, pop_size: int, polish: str | None,
                    n_var: int | None = None) -> tuple[int, int]:
    """Split a budget of model evaluations into GA generations and polish iterations.

    Evaluations count population rows computed, as the ATC's do (a model run of a
    population of ``pop_size`` costs ``pop_size`` evaluations, also when the polish's line
    search uses only one of its rows). Four fifths go to the GA
    (``max_gen = 0.8 E / pop``), the rest to the polish, an iteration of which costs about
    the runs of one forward-difference gradient (its ``n_var + 1`` rows in
    ``ceil((n_var + 1) / pop)`` runs; one run when ``n_var`` is not given) and two
    line-search runs.
    """
    if polish is None:
        return max(1, evaluations // pop_size), 1
    max_gen = max(1, int(0.8 * evaluations) // pop_size)
    rest = max(0, evaluations - max_gen * pop_size)
    stencil_runs = 1 if n_var is None else -(-(n_var + 1) // pop_size)
    return max_gen, max(1, rest // ((stencil_runs + 2) * pop_size))


def run_all_in_one(study_section: Mapping[str, Any], objective: Mapping[str, Any], *,
                   seed: int, progress: Callable[[str], Any] = print, folder: Any = None,
                   base_dir: str | Path = ".", evaluations: int | None = None
                   ) -> dict[str, Any]:
    """Run the all-in-one vehicle design; return every level's design (JSON-serializable).

    Parameters
    ----------
    study_section : mapping
        The ``design`` section (expanded or raw); its ``all_in_one`` subsection sets the GA.
    objective : mapping
        As for :func:`~mdo_handling.vehicle.design.run_vehicle_design`.
    seed : int
        GA seed.
    evaluations : int, optional
        Evaluation budget (overrides ``all_in_one.evaluations``); split by
        :func:`budget_settings`. With a budget and ``all_in_one.restarts``, a GA that stops
        on its stall rule with more than ``stall_generations`` generations of the budget
        left restarts with the seed ``SeedSequence([seed, k]).generate_state(1)[0]`` (run
        ``k``) from a new Latin-hypercube population whose first member is the best design
        so far, until the budget is spent (restarting on stagnation, as the restart
        strategies of evolutionary algorithms do, e.g. Auger & Hansen 2005, IPOP-CMA-ES,
        without the growing population). Only the first run records to ``cases.sql``.

    Returns
    -------
    dict
        The keys of :func:`~mdo_handling.vehicle.design.run_vehicle_design` that apply
        (``method = "all_in_one"``, ``converged`` = the GA finished with a feasible design,
        ``model_evaluations`` (population rows computed, as the ATC counts them),
        ``designs_evaluated`` (rows asked for), ``reference``, ``level1`` (= ``final``),
        ``level2`` with the hardpoints, bushings and their coefficients, ``final``,
        ``units``), plus ``ga`` (generations, stop reason, polish, and ``runs``: seed,
        generations, stop reason, best objective and evaluations of every run).
    """
    t0 = time.perf_counter()
    section = (dict(study_section) if _is_expanded(study_section)
               else expand_section(study_section, base_dir))
    setup = VehicleDesignSetup(section, objective)
    aio = section["all_in_one"]
    polish = None if aio["polish"] == "none" else aio["polish"]
    pop = int(aio["pop_size"])
    budget = evaluations if evaluations is not None else aio["evaluations"]
    n_var = len(setup.local) + sum(
        3 * len(setup.suspensions[a].design_points())
        + len(setup.axle_specs[a]["compliance"].free_links) for a in setup.axles)
    if budget:
        max_gen, polish_maxiter = budget_settings(int(budget), pop, polish, n_var)
    else:
        max_gen, polish_maxiter = int(aio["max_generations"]), int(aio["polish_maxiter"])
    progress(f"all-in-one vehicle design: {n_var} variables ({len(setup.local)} free "
             f"level-1 variables, knuckle points and bushings of "
             f"{', '.join(setup.axles) or 'no axle'}), population {pop}, {max_gen} "
             f"generations, polish {polish or 'none'} ({polish_maxiter} iterations)")
    stall = int(aio["stall_generations"])
    segments: list[dict[str, Any]] = []
    ga, start, used, run_seed = None, None, 0, int(seed)
    while True:
        prob = all_in_one_problem(setup, pop, run_seed, max_gen, polish, polish_maxiter, stall,
                                  float(aio["function_tolerance"]),
                                  folder=folder if not segments else None, start=start,
                                  polish_scaling=aio["polish_scaling"])
        with _quiet_unitless():
            prob.run_driver()
        run = prob.driver.ga_result
        prob.cleanup()
        used += int(run.n_model_runs) * pop
        segments.append({"seed": run_seed, "generations": int(run.n_generations),
                         "stop_reason": run.stop_reason, "best": float(run.best_f[0]),
                         "model_evaluations": int(run.n_model_runs) * pop,
                         "designs_evaluated": int(run.n_evaluations)})
        if ga is None or (run.feasible, -run.best_f[0]) >= (ga.feasible, -ga.best_f[0]):
            ga = run
        left = int(budget) - used if budget else 0
        if not (aio["restarts"] and budget and run.stop_reason == "stall"):
            break
        max_gen, polish_maxiter = budget_settings(left, pop, polish, n_var)
        if max_gen <= stall:  # too little left for a search that can stall again
            break
        # restart: a new seed and a new Latin-hypercube population with the best design
        # so far as its first member
        run_seed = int(np.random.SeedSequence([int(seed), len(segments)]).generate_state(1)[0])
        start = {k: np.asarray(v)[:1] for k, v in ga.best_design.items()}
        progress(f"all-in-one vehicle design: stalled after {run.n_generations} generations "
                 f"(best {run.best_f[0]:.6g}); restart {len(segments)} with seed {run_seed}, "
                 f"{max_gen} generations left")
    best = {k: np.asarray(v)[0] for k, v in ga.best_design.items()}
    local = {n: float(np.ravel(best[f"design.{n}"])[0]) for n in setup.local}
    axles = {a: (np.reshape(best[f"design.u_{a}"], (-1, 3)),
                 np.ravel(best[f"design.bushings_{a}"])) for a in setup.axles}
    blocks = result_blocks(setup, local, axles)
    polished = ga.polish or {}
    comps = setup.penalty_comps()
    return {
        "method": "all_in_one", "converged": bool(ga.feasible),
        "stop_reason": segments[-1]["stop_reason"],
        "iterations": sum(g["generations"] for g in segments),
        "model_evaluations": used,
        "designs_evaluated": sum(g["designs_evaluated"] for g in segments),
        "subproblem_solves": len(segments),
        "infeasible_evaluations": int(sum(c.infeasible_total for c in comps)),
        "wall_time_s": time.perf_counter() - t0, "seeds": {"base": int(seed)},
        "ga": {"pop_size": pop, "generations": sum(g["generations"] for g in segments),
               "stop_reason": segments[-1]["stop_reason"], "polish": polished or None,
               "feasible": bool(ga.feasible), "runs": segments},
        **blocks,
        "level1": {k: blocks["final"][k] for k in ("variables", "objective", "metrics",
                                                    "attributes")},
        # one physical design: the coefficients are the components', no target/response gap
        "consistency": {"max_abs": 0.0, "max_rel": 0.0, "per_variable": {}, "scale": {}},
        "objective": dict(objective),
        "free_variables": list(setup.free), "cascaded_variables": list(setup.cascaded),
        "bounds": {n: list(setup.bounds[n]) for n in setup.free},
        "widened_bounds": setup.widened_bounds,
        "history": [],
    }


def component_moves(result: Mapping[str, Any]) -> dict[str, Any]:
    """How far a design's component level moved from the reference components.

    Returns the largest hardpoint move (mm) with its point, the largest bushing change (%)
    with its link (rigid links left out) and the largest coefficient change (%) with its
    id, over every redesigned axle.
    """
    ref = result.get("reference", {})
    hp, bush, coef = (0.0, ""), (0.0, ""), (0.0, "")
    if not {"hardpoints", "bushings", "component_responses"} <= set(ref):
        return {"hardpoint_mm": 0.0, "hardpoint": "", "bushing_pct": 0.0, "bushing": "",
                "coefficient_pct": 0.0, "coefficient": ""}
    for axle, lv in result.get("level2", {}).items():
        for point, xyz in lv["hardpoints"].items():
            move = float(np.linalg.norm(np.subtract(xyz, ref["hardpoints"][axle][point])))
            hp = max(hp, (move, f"{axle} {point}"))
        for link, k in lv["bushings"].items():
            k0 = ref["bushings"][axle][link]
            if k0 < 1e8:
                bush = max(bush, (abs(k / k0 - 1.0) * 100.0, f"{axle} {link}"))
        for i, val in lv["responses"].items():
            r0 = ref["component_responses"][axle][i]
            if r0 != 0.0:
                coef = max(coef, (abs(val / r0 - 1.0) * 100.0, i))
    return {"hardpoint_mm": hp[0], "hardpoint": hp[1], "bushing_pct": bush[0],
            "bushing": bush[1], "coefficient_pct": coef[0], "coefficient": coef[1]}


def yardstick_seed(seed: int) -> int:
    """Seed of the all-in-one comparison run of a design run with ``seed`` (independent)."""
    return int(np.random.SeedSequence([seed, 13]).generate_state(1)[0])


def run_design(study_section: Mapping[str, Any], objective: Mapping[str, Any], *,
               seed: int, progress: Callable[[str], Any] = print, folder: Any = None,
               base_dir: str | Path = ".") -> dict[str, Any]:
    """Run the vehicle design; with ``all_in_one.compare`` also its all-in-one yardstick.

    The design runs with ``design.method`` (:func:`~mdo_handling.vehicle.design.
    run_vehicle_design`). With ``design.all_in_one.compare: true`` and the cascade as the
    method, the all-in-one optimization of the same objective then runs with the cascade's
    number of model evaluations (its own seed, :func:`yardstick_seed`), and the result gets
    ``all_in_one``: its objective, attributes, metrics, variables, component level
    (``level2``), evaluations, wall time and :func:`component_moves`, and ``moves`` (the
    cascade's component moves), for the side-by-side table of the report.
    """
    from mdo_handling.vehicle.design import run_vehicle_design

    section = (dict(study_section) if _is_expanded(study_section)
               else expand_section(study_section, base_dir))
    res = run_vehicle_design(section, objective, seed=seed, progress=progress, folder=folder)
    res["moves"] = component_moves(res)
    if section["method"] != "atc" or not section["all_in_one"]["compare"]:
        return res
    progress(f"all-in-one yardstick with the cascade's {res['model_evaluations']} "
             "evaluations")
    aio = run_all_in_one(section, objective, seed=yardstick_seed(seed), progress=progress,
                         evaluations=int(res["model_evaluations"]))
    res["all_in_one"] = {
        "seed": yardstick_seed(seed), "model_evaluations": aio["model_evaluations"],
        "wall_time_s": aio["wall_time_s"], "converged": aio["converged"],
        "final": aio["final"], "level2": aio["level2"], "ga": aio["ga"],
        "moves": component_moves(aio),
    }
    return res
