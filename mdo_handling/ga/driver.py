"""``GADriver``: a population-at-once genetic-algorithm driver for OpenMDAO, built on pymoo.

The genetic algorithms of the dissertation's framework (§4.5 "Genetic Algorithms", case
study 5) as an ``om.Driver``: it reads the Problem's design variables (bounds, scaling),
objectives and constraints exactly as OpenMDAO declares them and runs pymoo's GA (on plain
arrays, :class:`~mdo_handling.ga.engine.ArrayGA`), NSGA-II or NSGA-III through an
ask-and-tell loop (:mod:`mdo_handling.ga.engine`). With ``vectorized=True`` one model run
evaluates a whole generation (see :mod:`mdo_handling.ga.layout` for the contract);
otherwise each individual is one model run, so any OpenMDAO model works.

Under MPI the rows of each generation can be split over ranks: every rank holds the same
Problem (each on its own ``MPI.COMM_SELF``) and the same driver, with the option
``population_comm`` the communicator of those ranks; each rank evaluates its slice of the
rows, the responses are gathered everywhere (:mod:`mdo_handling.ga.evaluation`), and every
rank takes the GA's decisions on the same gathered population with the same seed, so the
run equals the one-rank run bit for bit. Build the model with
``rows_per_run = ceil(pop_size / ranks)`` population rows so that each rank evaluates only
its share. (OpenMDAO's own route, a Problem spanning the ranks split by ``_setup_comm`` as
``SimpleGADriver(run_parallel=True)`` does, needs PETSc's distributed vectors for any
Problem on more than one rank; this driver takes that route too when the Problem's
communicator has several ranks and ``run_parallel`` is on.)

Options, stopping criteria, recording and the vectorization contract: ``docs/ga.md``.
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np
from openmdao.core.driver import Driver, RecordingDebugging
from pymoo.core.problem import Problem as PymooProblem
from scipy.stats import qmc

from mdo_handling.ga.algorithms import (
    ALGORITHMS,
    build_algorithm,
    build_operators,
    build_termination,
    choose_algorithm,
)
from mdo_handling.ga.archive import Archive
from mdo_handling.ga.engine import ArrayGA, AverageRelativeChange, PymooEngine
from mdo_handling.ga.evaluation import ModelEvaluator
from mdo_handling.ga.layout import GenomeLayout
from mdo_handling.ga.polish import SCALINGS, polish
from mdo_handling.ga.results import GAResult, first_front, write_run_folder
from mdo_handling.progress import report_generation

EQUALITY_TOL = 1.0e-4
"""Equality constraints within this distance count as satisfied (pymoo's ``cv_eq`` eps)."""


def constraint_violation(G: np.ndarray, H: np.ndarray, ieq_tol: float = 0.0) -> np.ndarray:
    """Total violation per row: ``sum max(0, g - ieq_tol) + sum max(0, |h| - EQUALITY_TOL)``.

    This is pymoo's ``calc_cv`` measure (its default equality eps) with the inequality
    tolerance applied as a shift of ``g``.
    """
    cv = np.maximum(0.0, G - ieq_tol).sum(axis=1) if G.size else np.zeros(G.shape[0])
    if H.size:
        cv = cv + np.maximum(0.0, np.abs(H) - EQUALITY_TOL).sum(axis=1)
    return cv


class GADriver(Driver):
    """Genetic-algorithm driver (single- and multi-objective) on pymoo.

    After ``run_driver()`` the model holds the best design (single objective) or the
    compromise Pareto member (multi-objective), and ``driver.ga_result`` is a
    :class:`~mdo_handling.ga.results.GAResult`; ``driver.pareto`` holds the Pareto set
    (``designs``, ``objectives``, ``constraints`` in model units and the driver-scaled
    ``F``): the whole first non-dominated front of the final population, feasible designs
    first (:func:`~mdo_handling.ga.results.first_front`).

    Parameters
    ----------
    **kwargs : dict
        Driver options.
    """

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.supports._read_only = False
        self.supports["optimization"] = True
        self.supports["inequality_constraints"] = True
        self.supports["equality_constraints"] = True
        self.supports["two_sided_constraints"] = True
        self.supports["linear_constraints"] = True
        self.supports["multiple_objectives"] = True
        self.supports["gradients"] = False
        self.supports["integer_design_vars"] = False
        self.supports["distributed_design_vars"] = False
        self.supports["active_set"] = False
        self.supports._read_only = True
        self.ga_result: GAResult | None = None
        self.pareto: dict = {}
        self._case_msg = ""
        self._population_comm = None
        self.population_split: dict = {}

    def _declare_options(self):
        d = self.options.declare
        d("pop_size", default=100, types=int, lower=2, desc="Individuals per generation.")
        d("max_gen", default=100, types=int, lower=1,
          desc="Maximum number of generations (the initial population counts as one).")
        d("ftol", default=1e-3, types=(int, float), lower=0.0,
          desc="Function tolerance (driver-scaled) for the stall criterion.")
        d("stall_generations", default=50, types=int, lower=1,
          desc="Stop when the objective moved by at most ftol per generation this long.")
        d("algorithm", default="auto", values=ALGORITHMS,
          desc="'auto' = GA (1 objective), NSGA-II (2-3), NSGA-III (more).")
        d("vectorized", default=False, types=bool,
          desc="The model evaluates pop_size individuals per run (population leading axis).")
        d("rows_per_run", default=None, types=int, allow_none=True, lower=1,
          desc="Vectorized: the model's population rows, if fewer than pop_size (a generation "
               "then takes several model runs; under MPI, ceil(pop_size / ranks)).")
        d("run_parallel", default=True, types=bool,
          desc="Under MPI, split each generation's rows over the Problem's ranks (each rank "
               "its own model copy); the decisions are the same on every rank.")
        d("population_comm", default=None, allow_none=True,
          desc="An mpi4py communicator whose ranks (each with this Problem on its own "
               "COMM_SELF) share each generation's rows; None: the Problem's own ranks.")
        d("seed", default=0, types=int, allow_none=True,
          desc="Seed of every random choice of the run (None draws fresh entropy).")
        d("elite_count", default=None, types=int, allow_none=True, lower=0,
          desc="None: (mu+lambda) survival; e: generational survival keeping e best parents.")
        d("crossover_prob", default=0.9, types=(int, float), lower=0.0, upper=1.0,
          desc="Probability of SBX crossover of a mating pair.")
        d("crossover_eta", default=15.0, types=(int, float), lower=0.0,
          desc="SBX distribution index (larger: children closer to parents).")
        d("mutation_prob", default=None, types=(int, float), allow_none=True, lower=0.0, upper=1.0,
          desc="Per-variable polynomial mutation probability (None: 1/n_var).")
        d("mutation_eta", default=20.0, types=(int, float), lower=0.0,
          desc="Polynomial mutation distribution index.")
        d("eliminate_duplicates", default=True, types=bool,
          desc="Drop offspring identical to existing individuals.")
        d("constraint_handling", default="feasibility", values=("feasibility", "penalty"),
          desc="'feasibility': Deb's rules (feasible first, then least violation); "
               "'penalty': minimize f + penalty_parameter * violation.")
        d("penalty_parameter", default=1e3, types=(int, float), lower=0.0,
          desc="Static penalty factor for constraint_handling='penalty'.")
        d("feasibility_tol", default=1e-6, types=(int, float), lower=0.0,
          desc="Inequality constraints (driver-scaled) up to this value count as satisfied; "
               "equalities within 1e-4 (pymoo's default).")
        d("ref_dirs", default="energy",
          desc="NSGA-III reference directions: 'energy', 'das-dennis', 'multi-layer' or an "
               "array (n, n_obj).")
        d("n_ref_dirs", default=None, types=int, allow_none=True, lower=1,
          desc="Number of reference directions (None: pop_size); at least the number of "
               "objectives, else run_driver raises a ValueError.")
        d("initial_population", default=None, allow_none=True,
          desc="Warm start: a GAResult, {design var: (n, k) model units} or genome rows.")
        d("warm_start_fraction", default=0.5, types=(int, float), lower=0.0, upper=1.0,
          desc="At most this share of the initial population comes from the warm start; "
               "the rest is Latin-hypercube sampled to keep diversity.")
        d("warm_start_radius", default=None, types=(int, float), allow_none=True, lower=0.0,
          upper=1.0,
          desc="None: the rows after the warm start are Latin-hypercube sampled over the whole "
               "box; r: over the box of half-width r * (upper - lower) about the first warm "
               "row (clipped to the bounds), a local search about a restart.")
        d("polish_method", default=None, types=str, allow_none=True,
          desc="scipy.optimize.minimize method polishing the best design (single objective).")
        d("polish_maxiter", default=100, types=int, lower=1, desc="Polish iteration limit.")
        d("polish_relative_ftol", default=None, types=float, allow_none=True, lower=0.0,
          desc="None: the SciPy method's own stopping tolerance. A number: the polish "
               "minimizes the objective divided by |f| of the GA's best and stops when it "
               "improves by less than this (SLSQP's and L-BFGS-B's ftol), so the stop no "
               "longer depends on the objective's magnitude (ga.polish.polish).")
        d("polish_scaling", default="none", values=SCALINGS,
          desc="'none': the polish works on the raw variables; 'bounds': on the unit box "
               "of their bounds (ga.polish.UnitBox), for variables of very different "
               "ranges.")
        d("run_folder", default=None, allow_none=True,
          desc="Folder for ga_history.csv, ga_pareto.csv and ga_best.json.")
        d("disp", default=True, types=bool, desc="Print one progress line per generation "
          "on stderr.")

    def _get_name(self):
        return "GADriver"

    def _setup_comm(self, comm):
        """One model per rank: with ``run_parallel`` and several ranks, the Problem's
        communicator shares the populations and the model gets a one-rank communicator."""
        self._population_comm = None
        if self.options["run_parallel"] and comm is not None and getattr(comm, "size", 1) > 1:
            self._population_comm = comm
            return comm.Split(comm.rank)
        return comm

    def _rows_per_run(self) -> int:
        """Individuals per model run."""
        opts = self.options
        if not opts["vectorized"]:
            return 1
        rows = opts["rows_per_run"] or opts["pop_size"]
        if rows > opts["pop_size"]:
            raise ValueError(f"GADriver: rows_per_run={rows} exceeds pop_size="
                             f"{opts['pop_size']}; allowed: 1 to pop_size")
        return rows

    def _get_recorder_metadata(self, case_name):
        meta = super()._get_recorder_metadata(case_name)
        meta["msg"] = self._case_msg
        return meta

    # ---------------------------------------------------------------------------------------
    def _check_population_axis(self):
        """With ``vectorized=True`` each un-indexed design variable's source has leading
        dimension ``rows_per_run`` (default ``pop_size``)."""
        pop = self._rows_per_run()
        model = self._problem().model
        for name, meta in self._designvars.items():
            if meta.get("indices") is not None:
                continue
            shape = model._var_allprocs_abs2meta["output"][meta["source"]]["shape"]
            if not shape or shape[0] != pop:
                raise ValueError(
                    f"GADriver(vectorized=True, rows per model run {pop}): design variable "
                    f"'{name}' has shape {shape}; its leading (population) dimension must be "
                    f"{pop} (pop_size, or rows_per_run when given)."
                )

    def _initial_population(self, layout: GenomeLayout, rng: np.random.Generator):
        """Latin-hypercube sample of ``pop_size`` rows, the first ones from the warm start.

        With ``warm_start_radius`` the sampled rows lie in a box about the first warm row.
        """
        n = self.options["pop_size"]
        unit = qmc.LatinHypercube(d=layout.n_var, rng=rng).random(n)
        X = layout.xl + unit * (layout.xu - layout.xl)
        warm = self.options["initial_population"]
        if warm is None:
            return X, 0
        if isinstance(warm, GAResult):
            W = np.asarray(warm.population_x, dtype=float)
        elif isinstance(warm, dict):
            W = layout.scale_design(warm)
        else:
            W = np.atleast_2d(np.asarray(warm, dtype=float))
        if W.ndim != 2 or W.shape[1] != layout.n_var:
            raise ValueError(
                f"initial_population has shape {W.shape}; genome rows need {layout.n_var} "
                "columns (or pass a GAResult or a {design variable: rows} dict)."
            )
        if not np.all(np.isfinite(W)):
            raise ValueError("initial_population contains non-finite values.")
        n_warm = min(W.shape[0], max(1, math.floor(self.options["warm_start_fraction"] * n)))
        X[:n_warm] = np.clip(W[:n_warm], layout.xl, layout.xu)
        radius = self.options["warm_start_radius"]
        if radius is not None:
            half = radius * (layout.xu - layout.xl)
            lo = np.maximum(layout.xl, X[0] - half)
            hi = np.minimum(layout.xu, X[0] + half)
            X[n_warm:] = lo + unit[n_warm:] * (hi - lo)
        return X, n_warm

    def _set_rows(self, layout: GenomeLayout, x: np.ndarray):
        """Set one genome row in the model (broadcast over the population rows when vectorized)."""
        chunk = np.repeat(np.asarray(x, dtype=float)[None, :], layout.rows, axis=0)
        dv_vec = self._vectors["design_var"]
        dv_vec.set_data(layout.to_driver_vector(chunk), driver_scaling=True)
        self._set_design_vars(driver_scaling=True)

    def _record_state(self, layout: GenomeLayout, x: np.ndarray, summary: dict,
                      always: bool = False):
        """Run the model at ``x`` and record one case whose ``msg`` is ``summary`` as JSON."""
        if not (always or self._rec_mgr._recorders):
            return
        self._set_rows(layout, x)
        self._case_msg = json.dumps(summary)
        with RecordingDebugging(self._get_name(), self.iter_count, self):
            self._run_solve_nonlinear()
        self.iter_count += 1
        self._n_extra_runs += 1
        self._case_msg = ""

    def _ranked(self, ids: np.ndarray) -> np.ndarray:
        """Positions in ``ids`` by (true violation, first unpenalized objective)."""
        return np.lexsort([self._archive.take(ids, "F")[:, 0], self._archive.take(ids, "cv")])

    def _summary(self, gen, engine, evaluator, ev, n_obj) -> dict:
        pop = engine.pop_ids
        F, cv = self._archive.take(pop, "F"), self._archive.take(pop, "cv")
        feas = cv <= 0.0
        Fs = F[feas] if feas.any() else F
        if n_obj == 1:
            best_i = self._ranked(pop)[0]
            best = float(F[best_i, 0])
            mean = float(Fs[:, 0].mean())
        else:
            best = Fs.min(axis=0).tolist()
            mean = Fs.mean(axis=0).tolist()
        return {
            "generation": gen, "n_evaluations": evaluator.n_evaluations,
            "best": best, "mean": mean, "feasible": int(feas.sum()), "pop_size": len(pop),
            "best_cv": float(cv.min()), "failed": int(ev.failed.sum()),
            "n_nondominated": len(first_front(F, cv, engine.pop_x)),
        }

    def _progress(self, s: dict):
        report_generation(s, self.options["max_gen"])  # the run's live line (progress.py)
        if not self.options["disp"]:
            return
        best = s["best"] if isinstance(s["best"], float) else np.asarray(s["best"])
        print(f"[GADriver] gen {s['generation']:4d}  evals {s['n_evaluations']:7d}  "
              f"best {np.array2string(np.asarray(best), precision=6)}  "
              f"feasible {s['feasible']}/{s['pop_size']}", file=sys.stderr)

    # ---------------------------------------------------------------------------------------
    def run(self):
        """Run the GA; return True (failure) if no feasible design was found."""
        self.result.reset()
        self._check_for_missing_objective()
        opts = self.options
        rows = self._rows_per_run()
        if opts["vectorized"]:
            self._check_population_axis()
        scaler = self._autoscaler
        layout = GenomeLayout(self._designvars, self._objs, self._cons,
                              scaler.get_bounds_scaling("design_var"),
                              scaler.get_bounds_scaling("constraint") if self._cons else {},
                              rows)
        alg_name = choose_algorithm(opts["algorithm"], layout.n_obj)
        if opts["polish_method"] and layout.n_obj > 1:
            raise ValueError(f"polish_method={opts['polish_method']!r} applies to single-"
                             f"objective runs; the problem has {layout.n_obj} objectives.")
        seed = opts["seed"]
        rng = np.random.default_rng(seed)
        X0, n_warm = self._initial_population(layout, rng)
        # under a population communicator the ranks share what one rank's model run of a
        # whole population would compute (vectorized), so the runs count as a serial run's
        evaluator = ModelEvaluator(self, layout, opts["population_comm"]
                                   or self._population_comm,
                                   chunk_rows=opts["pop_size"] if opts["vectorized"] else None)
        self._archive = Archive(layout.n_obj, layout.n_con)
        self._n_extra_runs = 0
        penalty = opts["constraint_handling"] == "penalty"
        tol = opts["feasibility_tol"]
        problem = PymooProblem(
            n_var=layout.n_var, n_obj=layout.n_obj,
            n_ieq_constr=0 if penalty else layout.n_ieq + 1,
            n_eq_constr=0 if penalty else layout.n_eq, xl=layout.xl, xu=layout.xu,
        )
        engine = self._engine(alg_name, layout, problem, X0, seed)
        history = []
        gen = 0
        while engine.has_next():
            ev = evaluator(engine.ask())
            cv = constraint_violation(ev.G, ev.H, tol)
            ids = self._archive.add(ev, cv)
            if penalty:
                fitness = ev.F + opts["penalty_parameter"] * cv[:, None]
                if alg_name == "ga":
                    engine.tell(ids, fitness[:, 0], np.zeros_like(cv))
                else:
                    engine.tell(ids, fitness)
            elif alg_name == "ga":
                engine.tell(ids, ev.F[:, 0], cv)
            else:
                engine.tell(ids, ev.F, ev.G - tol, ev.H)
            gen += 1
            summary = self._summary(gen, engine, evaluator, ev, layout.n_obj)
            history.append(summary)
            self._progress(summary)
            best_x = engine.pop_x[self._ranked(engine.pop_ids)[0]]
            self._record_state(layout, best_x, summary)

        stop = "max_gen" if engine.n_gen >= opts["max_gen"] else "stall"
        result = self._collect(engine, layout, evaluator, history, stop, alg_name, seed)

        if opts["polish_method"] and layout.n_obj == 1:
            x0 = result.population_x[0]
            pres = polish(evaluator, x0, float(result.best_f[0]), layout.xl, layout.xu,
                          opts["polish_method"], opts["polish_maxiter"], tol, EQUALITY_TOL,
                          relative_ftol=opts["polish_relative_ftol"],
                          scaling=opts["polish_scaling"])
            result.polish = {k: v for k, v in vars(pres).items() if k != "x"}
            result.n_evaluations = evaluator.n_evaluations
            if pres.accepted:
                ev = evaluator(pres.x[None, :])
                self._fill_best(result, layout, pres.x, ev.F[0], ev.F_model, ev.C_model, True)
                result.population_x = np.vstack([pres.x, result.population_x[:-1]])
                result.population_f = np.vstack([ev.F[0], result.population_f[:-1]])
                result.population_cv = np.concatenate([[0.0], result.population_cv[:-1]])
            result.n_evaluations = evaluator.n_evaluations

        final = {"final": True, "generation": gen, "n_evaluations": result.n_evaluations,
                 "best": result.best_f.tolist(), "feasible_best": result.feasible,
                 "stop_reason": stop, "n_warm_start": n_warm}
        self._record_state(layout, self._best_x, final, always=True)
        result.n_model_runs = evaluator.n_model_runs + self._n_extra_runs
        comm = evaluator.comm
        self.population_split = {"ranks": 1 if comm is None else int(comm.size),
                                 "rows_per_run": rows,
                                 "bytes_gathered": evaluator.bytes_gathered}
        if opts["run_folder"] is not None:
            result.files = write_run_folder(result, opts["run_folder"])
        self.ga_result = result
        self.pareto = {"designs": result.pareto_designs, "objectives": result.pareto_objectives,
                       "constraints": result.pareto_constraints, "F": result.pareto_f}
        return not result.feasible

    def _engine(self, alg_name: str, layout: GenomeLayout, problem, X0: np.ndarray,
                seed: int | None):
        """The generation loop: pymoo's GA on arrays (one objective) or a pymoo algorithm."""
        opts = self.options
        if alg_name == "ga":
            crossover, mutation = build_operators(opts)
            engine = ArrayGA(problem, opts["pop_size"], crossover, opts["crossover_prob"],
                             mutation, opts["eliminate_duplicates"], opts["elite_count"],
                             opts["max_gen"],
                             AverageRelativeChange(opts["ftol"], opts["stall_generations"]),
                             seed)
            engine.set_initial(X0)
            return engine
        algorithm = build_algorithm(alg_name, layout.n_obj, layout.n_var, opts, X0, seed)
        termination = build_termination(layout.n_obj, opts["ftol"], opts["stall_generations"],
                                        opts["max_gen"])
        algorithm.setup(problem, termination=termination, seed=seed, verbose=False)
        return PymooEngine(algorithm, problem)

    # ---------------------------------------------------------------------------------------
    def _fill_best(self, result, layout, x, f, F_model, C_model, feasible):
        self._best_x = np.asarray(x, dtype=float)
        result.best_f = np.asarray(f, dtype=float).ravel()
        result.best_design = layout.design_dict(layout.unscale_design(self._best_x[None, :]))
        result.best_objectives = {b.name: F_model[:1, b.start:b.stop] for b in layout.obj_blocks}
        result.best_constraints = {b.name: C_model[:1, b.start:b.stop]
                                   for b in layout.con_blocks}
        result.feasible = bool(feasible)

    def _collect(self, engine, layout, evaluator, history, stop, alg_name, seed) -> GAResult:
        order = self._ranked(engine.pop_ids)
        pop, P_X = engine.pop_ids[order], engine.pop_x[order]
        arc = self._archive
        P_F, P_cv = arc.take(pop, "F"), arc.take(pop, "cv")
        if layout.n_obj == 1:
            rows = np.arange(1)
        else:
            # the whole first front of the final population, not pymoo's algorithm.opt
            # (NSGA-III keeps there only the members nearest the reference directions)
            rows = first_front(P_F, P_cv, P_X)
        front, FX = pop[rows], P_X[rows]
        FF = arc.take(front, "F")
        FFm, FCm = arc.take(front, "F_model"), arc.take(front, "C_model")
        result = GAResult(
            best_design={}, best_objectives={}, best_constraints={}, best_f=np.zeros(0),
            feasible=False,
            pareto_designs=layout.design_dict(layout.unscale_design(FX)),
            pareto_objectives={b.name: FFm[:, b.start:b.stop] for b in layout.obj_blocks},
            pareto_constraints={b.name: FCm[:, b.start:b.stop] for b in layout.con_blocks},
            pareto_f=FF, history=history, population_x=P_X, population_f=P_F,
            population_cv=P_cv, n_generations=len(history),
            n_evaluations=evaluator.n_evaluations, n_model_runs=0, stop_reason=stop,
            algorithm=alg_name, seed=seed,
        )
        if layout.n_obj == 1:
            i = 0
        else:
            span = FF.max(axis=0) - FF.min(axis=0)
            span[span <= 0.0] = 1.0
            i = int(np.argmin(np.linalg.norm((FF - FF.min(axis=0)) / span, axis=1)))
        cv_i = arc.take(front, "cv")[i]
        self._fill_best(result, layout, FX[i], FF[i], FFm[i:i + 1], FCm[i:i + 1], cv_i <= 0.0)
        return result
