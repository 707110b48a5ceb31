"""``ATCDriver``: analytical target cascading with augmented-Lagrangian coordination.

The driver runs on a Problem whose model is an :class:`~mdo_handling.atc.model.ATCModel`.
Each outer iteration solves the sub-problem of every element (Eq. 4; see
:mod:`~mdo_handling.atc.subproblem`) level by level, then updates the multipliers and
weights of every link (:mod:`~mdo_handling.atc.penalty`):

* ``scheme="alternating"`` (single pass; Tosserams et al. 2006, the alternating-direction
  method of multipliers): one pass over the levels per multiplier update.
* ``scheme="nested"`` (method of multipliers): passes are repeated with fixed multipliers and
  weights until the element designs stop changing (``inner_tol``, ``inner_max_iter``), then
  the multipliers and weights are updated.

``order`` chooses top-down (level 1 first) or bottom-up passes. Siblings never depend on each
other inside a pass: an element reads only its parent's targets and its children's
responses, so the elements of one level are solved from the same information.

Convergence (checked after every outer iteration, before the update) requires all of

* ``max |c| <= tol_consistency`` (consistency),
* ``max |c_k - c_(k-1)| <= tol_change`` (its change),
* ``max |2 w o w o c| <= tol_multiplier * max(1, max |v|)``: the multiplier update is small;
* the dual residual (Boyd et al. 2011, §3.3) ``max |2 w o w o (t_k - t_(k-1))| <= tol_dual *
  max(1, max |v|)``: the targets no longer move under the objectives' pull. Weights that grew
  too fast make ``c`` and its change small while the sub-problems are frozen at a consistent
  but wrong point; there the dual residual stays large, so such a run is not reported as
  converged (DESIGN.md §5).
* ``|f_k - f_(k-1)| <= tol_objective * max_j |f_j|`` (the objective ``sum f_ij`` of the whole
  model, ``j`` over the run's iterations, the start included): the design has stopped
  improving. A stochastic sub-solver that barely moves the targets in one iteration (the
  dual residual small) while the objective still falls is not at an optimum; the first
  iteration is compared with the start. With ``objective_window`` ``m > 1`` the change is
  taken over the last ``m`` iterations, ``|f_k - f_(k-m)|`` (the start where ``k < m``): a
  design that creeps by less than the tolerance per iteration but keeps improving over
  several is not declared converged, while a design that only scatters about its optimum is.

With ``objective_floor`` set (a value the objective cannot go below, plus the loss one
accepts: e.g. a small positive number for Eq. 5's weighted absolute deviations, which are
never negative), an iteration whose objective is at or below it needs only the consistency
criteria: the design is then optimal to within the floor whatever the multipliers do, and
the multiplier, dual and objective-change criteria, which measure the remaining pull of
the objective, are not asked (with a GA's noise they could not settle at a consistent
design that already meets its targets).

All criteria must hold on ``patience`` consecutive outer iterations (``"auto"``: 1 for a
deterministic sub-solver, 2 for the GA, whose next solves draw new seeds).

With ``extrapolation`` ``omega > 0``, an outer iteration whose step of the targets that
enter their element's analysis continues the previous one (cosine of at least
:data:`EXTRAPOLATION_COSINE` between the two steps, every target scaled by its bounds; the
local variables and coordination-only targets, which a GA scatters, are not compared) and
lowered the whole-model objective is followed by an
over-relaxation of the outer fixed-point iteration (the extrapolation of a monotone
sequence, e.g. Kelley, "Iterative Methods for Linear and Nonlinear Equations", SIAM 1995,
ch. 4): every element's design moves a further ``omega`` times the step, within its
bounds, and the children's responses are re-evaluated there before the next iteration.
Where the penalty lets the targets advance only by about the gap per iteration along a
direction in which the objective keeps improving (a creep, docs/case_studies.md), the
design then advances ``1 + omega`` times as far per iteration; where the steps turn or the
objective rises it is not applied. The dual residual of the next iteration includes the
extrapolated step, so a run cannot be declared converged while extrapolating.

The tolerances default to ``"auto"``: the sub-solver's :attr:`SubSolver.default_tolerances`
(tight for the gradient solver, above the noise floor for the GA).

A run that reaches ``max_iter`` first is reported with ``reason="iteration_limit"`` and
``converged=False`` (and the driver's ``result.success`` is ``False``).
"""

from __future__ import annotations

import contextlib
import io
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from openmdao.core.driver import Driver, RecordingDebugging

from mdo_handling import strict_json
from mdo_handling.atc.hierarchy import Element, Hierarchy
from mdo_handling.atc.history import physical_history, write_csv_atomic
from mdo_handling.atc.model import ATCModel, element_path
from mdo_handling.atc.penalty import balance_weights, update_multipliers, update_weights
from mdo_handling.atc.solvers import (
    BlockSubSolver,
    GASubSolver,
    SubSolver,
    coordination_target,
)
from mdo_handling.atc.subproblem import ElementSubproblem, SolveRecord

EXTRAPOLATION_COSINE = 0.9
"""Smallest cosine between two successive design steps (bound-scaled) for which the
``extrapolation`` option over-relaxes the outer iteration."""


def _cosine(a: np.ndarray, b: np.ndarray | None) -> float:
    """Cosine of the angle between two steps (0 when either is missing or zero)."""
    if b is None or a.size == 0:
        return 0.0
    na, nb = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    return float(a @ b) / (na * nb) if na > 0.0 and nb > 0.0 else 0.0


@dataclass
class ATCResult:
    """Outcome of an ATC run.

    Attributes
    ----------
    converged : bool
        Whether every convergence criterion was met.
    reason : str
        ``"converged"`` or ``"iteration_limit"``.
    iterations : int
        Outer iterations run.
    solves : int
        Sub-problem solves.
    evaluations : int
        Designs evaluated by the elements' analyses inside sub-problems.
    gradient_evaluations : int
        Partial-derivative evaluations inside sub-problems (gradient solver).
    design : dict
        Final design of every element, ``{element: {variable: array}}``.
    responses : dict
        Final responses re-evaluated in the whole model from each element's own design,
        keyed by link name.
    consistency : dict
        Final ``c = t - r`` of every link.
    objective : float
        ``sum_ij f_ij`` at the final design.
    weights_at_cap : bool
        Whether any weight reached ``w_max``.
    history : list of dict
        One row per outer iteration (see :class:`ATCDriver`).
    solve_log : list of SolveRecord
        One row per sub-problem solve (element, iteration, seed, cost, objective).
    """

    converged: bool = False
    reason: str = "not run"
    iterations: int = 0
    solves: int = 0
    evaluations: int = 0
    gradient_evaluations: int = 0
    design: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    responses: dict[str, np.ndarray] = field(default_factory=dict)
    consistency: dict[str, np.ndarray] = field(default_factory=dict)
    objective: float = float("nan")
    weights_at_cap: bool = False
    history: list[dict[str, Any]] = field(default_factory=list)
    solve_log: list[SolveRecord] = field(default_factory=list)


class ATCDriver(Driver):
    """Coordinate the element sub-problems of an :class:`ATCModel` (Eq. 3-4).

    Options are listed in :meth:`_declare_options`; results are in :attr:`atc_result` after
    ``run_driver``. Every outer iteration evaluates the whole model at the elements' current
    designs and records one case (design variables, responses, consistency ``c__*``,
    multipliers ``v__*`` and weights ``w__*``; the case's ``msg`` is a JSON object with the
    iteration and the cumulative solves and evaluations); the history goes to
    ``history.csv`` and the sub-problem log to ``atc_solves.csv`` in ``run_folder`` when given.
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.supports["optimization"] = True
        self.supports["inequality_constraints"] = True
        self.supports["equality_constraints"] = True
        self.supports["gradients"] = False
        self.supports["multiple_objectives"] = False
        self.supports._read_only = True
        self.atc_result = ATCResult()
        self._subproblems: dict[str, ElementSubproblem] = {}
        self._case_msg = ""
        self._initial_weight_max: float | None = None  # set by run(): the largest initial w
        # The whole model holds one design: record every output (consistency, multipliers,
        # weights and responses, not only the design variables and the objective).
        self.recording_options["includes"] = ["*"]

    def _declare_options(self) -> None:
        opt = self.options
        opt.declare("subsolver", default=None, types=(SubSolver, type(None)),
                    desc="sub-problem solver (default: GASubSolver())")
        opt.declare("element_subsolvers", default={}, types=dict,
                    desc="sub-solver per element name, overriding 'subsolver' for that element "
                    "(e.g. the GA on a non-smooth top level, SLSQP on smooth component "
                    "levels); the 'auto' tolerances stay those of 'subsolver'")
        opt.declare("scheme", default="alternating", values=("alternating", "nested"),
                    desc="single-pass (alternating) or nested (method of multipliers)")
        opt.declare("order", default="top_down", values=("top_down", "bottom_up"),
                    desc="order of the levels within a pass")
        opt.declare("max_iter", default=50, types=int, lower=1, desc="outer iteration limit")
        opt.declare("inner_max_iter", default=20, types=int, lower=1,
                    desc="passes per outer iteration (nested scheme)")
        opt.declare("inner_tol", default=1e-6, types=float, lower=0.0,
                    desc="nested scheme: stop passes when no design entry moves more")
        tol_types = (float, str, type(None))
        opt.declare("tol_consistency", default="auto", types=tol_types,
                    desc="convergence: max |c| ('auto': the sub-solver's default)")
        opt.declare("tol_change", default="auto", types=tol_types,
                    desc="convergence: max |c_k - c_(k-1)| ('auto': the sub-solver's default)")
        opt.declare("tol_multiplier", default="auto", types=tol_types,
                    desc="convergence: max |2 w w c| relative to max(1, max |v|); None skips, "
                    "'auto': the sub-solver's default")
        opt.declare("tol_dual", default="auto", types=tol_types,
                    desc="convergence: dual residual max |2 w w (t_k - t_(k-1))| relative to "
                    "max(1, max |v|); None skips, 'auto': the sub-solver's default")
        opt.declare("tol_objective", default="auto", types=tol_types,
                    desc="convergence: |f_k - f_(k-1)| relative to the largest |f| of the run; "
                    "None skips, 'auto': the sub-solver's default")
        opt.declare("objective_window", default=1, types=int, lower=1,
                    desc="convergence: tol_objective compares f_k with f_(k-m), m this many "
                    "iterations back (the start where k < m); 1: the previous iteration")
        opt.declare("objective_floor", default=None, types=(float, type(None)),
                    desc="convergence: an objective at or below this value (its lower bound "
                    "plus an accepted loss) needs only the consistency criteria; None: off")
        opt.declare("patience", default="auto", types=(int, str),
                    desc="convergence: the criteria must hold on this many consecutive outer "
                    "iterations ('auto': the sub-solver's default_patience, 2 for the GA)")
        opt.declare("initial_weight", default=1.0, types=float, lower=0.0,
                    desc="initial penalty weight of every consistency entry")
        opt.declare("beta", default=1.0, types=float, lower=1.0,
                    desc="weight growth factor (1 keeps weights constant)")
        opt.declare("gamma", default=0.5, types=float, lower=0.0, upper=1.0,
                    desc="weights grow where |c| > gamma |c_previous|")
        opt.declare("w_max", default=1e3, types=float, lower=0.0, desc="cap on the weights")
        opt.declare("hold_consistent", default=False, types=bool,
                    desc="weights of entries already within tol_consistency stop growing "
                    "(penalty.update_weights' hold_below; False: the classic rule)")
        opt.declare("weight_balance", default=0.0, types=float, lower=0.0,
                    desc="residual balancing (penalty.balance_weights): the weight of an "
                    "entry within tol_consistency whose target moved more than "
                    "weight_balance x its gap in the last iteration is divided by "
                    "balance_factor (0: off)")
        opt.declare("balance_factor", default=2.0, types=float, lower=1.0,
                    desc="division factor of weight_balance")
        opt.declare("w_min", default=1e-3, types=float, lower=0.0,
                    desc="floor of the weights that weight_balance lowers")
        opt.declare("weight_step", default=None, types=(float, type(None)), lower=1e-12,
                    desc="None: every initial weight is initial_weight. A number d: the "
                    "initial weights of a target that enters its element's objective are "
                    "sqrt(|df/dt| / (2 d)), so that its first penalized step is about d "
                    "(forward differences at the start; Michalek & Papalambros 2005 set the "
                    "weights from the objective's sensitivity); the element's coordination-"
                    "only targets get the geometric mean of those weights")
        opt.declare("extrapolation", default=0.0, types=float, lower=0.0,
                    desc="over-relaxation of the outer iteration: after an iteration whose "
                    "design step continues the previous one and lowered the objective, "
                    "every design moves a further extrapolation x that step (0: off)")
        opt.declare("seed", default=0, types=int, desc="base seed of the sub-problem RNGs")
        opt.declare("run_folder", default=None, types=(str, Path, type(None)),
                    desc="folder for history.csv and atc_solves.csv")
        opt.declare("history_columns", default=None, types=(dict, type(None)),
                    desc="link name -> atc.history.LinkColumns: history.csv gives those "
                    "links in physical units under readable names (None: the scaled "
                    "values as t:/r:/c:/v:/w:<link>[i])")
        opt.declare("progress", default=False, types=bool, desc="progress lines on stderr")

    def _get_name(self) -> str:
        return "ATCDriver"

    def _setup_driver(self, problem: Any) -> None:
        super()._setup_driver(problem)
        self._subproblems = {}  # rebuilt lazily with the current hierarchy and sub-solver

    def _get_recorder_metadata(self, case_name: str) -> dict:
        meta = super()._get_recorder_metadata(case_name)
        meta["msg"] = self._case_msg
        return meta

    def get_exit_status(self) -> str:
        """Return ``"converged"``, ``"iteration_limit"`` or ``"not run"``."""
        return self.atc_result.reason

    # -- helpers ---------------------------------------------------------------------------
    @property
    def hierarchy(self) -> Hierarchy:
        """The hierarchy of the model the driver runs on."""
        model = self._problem().model
        if not isinstance(model, ATCModel):
            raise TypeError("ATCDriver needs a Problem whose model is an ATCModel, got "
                            f"{type(model).__name__}")
        return model.options["hierarchy"]

    @property
    def subsolver(self) -> SubSolver:
        """The sub-problem solver (a :class:`GASubSolver` unless one was given)."""
        if self.options["subsolver"] is None:
            self.options["subsolver"] = GASubSolver()
        return self.options["subsolver"]

    def tolerance(self, name: str) -> float | None:
        """Return the convergence tolerance ``tol_<name>`` in force (``'auto'`` resolved).

        ``'auto'`` takes the sub-solver's :attr:`~SubSolver.default_tolerances`, which sit
        above its noise floor (DESIGN.md §5); for a stochastic sub-solver the multiplier and
        dual tolerances are multiplied by ``max(1, initial_weight**2)``, since both criteria
        scale a gap or a target step by ``2 w o w`` while the noise floor lies in the gap and
        the step. ``None`` (multiplier, dual and objective criteria only) skips the
        criterion.
        """
        value = self.options[f"tol_{name}"]
        if value == "auto":
            tol = self.subsolver.default_tolerances[name]
            if name in ("multiplier", "dual") and self.subsolver.stochastic:
                # a stochastic solver's tolerances derive from its noise floor in c and in
                # t_k - t_(k-1) (at unit weights); both criteria carry the factor 2 w o w
                w0 = (self.options["initial_weight"] if self._initial_weight_max is None
                      else self._initial_weight_max)
                tol *= max(1.0, w0 ** 2)
            return tol
        if value is None:
            if name in ("consistency", "change"):
                raise ValueError(f"ATCDriver option tol_{name}: None is not allowed; give a "
                                 "positive number or 'auto'")
            return None
        if isinstance(value, str) or value < 0.0:
            raise ValueError(f"ATCDriver option tol_{name}: expected a number >= 0, 'auto' or "
                             f"None, got {value!r}")
        return float(value)

    @property
    def patience(self) -> int:
        """Consecutive outer iterations on which the criteria must hold (``'auto'`` resolved).

        A stochastic sub-solver that finds nothing better in one outer iteration leaves the
        design (and so every criterion) still; the next iteration's solves draw new seeds.
        Like the GA's own stall rule (§3.4: the change over *stall generations*), the GA
        sub-solver's default asks for two iterations in a row.
        """
        value = self.options["patience"]
        if value == "auto":
            return self.subsolver.default_patience
        if isinstance(value, str) or value < 1:
            raise ValueError(f"ATCDriver option patience: expected an integer >= 1 or 'auto', "
                             f"got {value!r}")
        return int(value)

    def subsolver_of(self, el: Element) -> SubSolver:
        """The sub-problem solver of element ``el`` (``element_subsolvers`` or the default)."""
        return self.options["element_subsolvers"].get(el.name, self.subsolver)

    def _subproblem(self, el: Element, block: str = "all", solver: SubSolver | None = None,
                    free: tuple[str, ...] | None = None) -> ElementSubproblem:
        key = f"{el.name}:{block}"
        if key not in self._subproblems:
            solver = self.subsolver_of(el) if solver is None else solver
            self._subproblems[key] = ElementSubproblem(
                self.hierarchy, el, solver.vec_size, solver.make_driver(), free=free,
                counted_rows=solver.counted_rows)
        return self._subproblems[key]

    def element_seed(self, element_index: int, iteration: int, inner: int) -> int:
        """Seed of one sub-problem solve, derived from the base seed (reproducible)."""
        seq = np.random.SeedSequence([self.options["seed"], element_index, iteration, inner])
        return int(seq.generate_state(1)[0])

    @staticmethod
    def _check_finite(where: str, values: dict[str, np.ndarray]) -> None:
        """Raise ``FloatingPointError`` naming the first non-finite variable, never pass NaN on."""
        for name, value in values.items():
            if not np.all(np.isfinite(value)):
                raise FloatingPointError(f"ATC {where}: {name} = {np.ravel(value)} is not "
                                         "finite; check the element's analysis and bounds")

    def _log(self, text: str) -> None:
        if self.options["progress"]:
            print(text, file=sys.stderr)

    # -- initial weights from the objective's sensitivity ------------------------------------
    def _sensitivity_weights(self, design, responses, w):
        """Initial weights ``sqrt(|df/dt| / (2 d))`` of targets that enter an objective.

        ``df/dt`` is the forward difference of the element's own objective with respect to
        each entry of its analysis targets at the start (one population run per element,
        step ``1e-4 max(1, |t|)``); entries whose sensitivity is below 1 % of the element's
        largest get that 1 % (a target the objective ignores still needs a weight). The
        element's coordination-only targets get the geometric mean of its weights. Weights
        are capped at ``w_max``.
        """
        h, opt = self.hierarchy, self.options
        d = opt["weight_step"]
        w = {k: v.copy() for k, v in w.items()}
        for el in h.elements:
            analysis = [t for t in el.targets if t.path is not None]
            if el.objective is None or not analysis:
                continue
            n = sum(t.size for t in analysis)
            sp = ElementSubproblem(h, el, n + 1, Driver(), free=())
            zeros = {lk.name: np.zeros_like(v) for lk, v in (
                (lk, w[lk.name]) for lk in (*h.links_to_parent(el.name),
                                            *h.links_to_children(el.name)))}
            parent_t = {lk.name: design[lk.parent][lk.target]
                        for lk in h.links_to_parent(el.name)}
            sp.set_coordination(parent_t, responses, zeros, zeros)
            sp.set_design(design[el.name])
            row, steps = 1, {}
            for t in analysis:
                base = design[el.name][t.name]
                values = np.broadcast_to(base, (n + 1, *t.dims)).copy()
                flat = values.reshape(n + 1, -1)
                step = 1e-4 * np.maximum(1.0, np.abs(base.ravel()))
                upper = np.ravel(t.array(t.upper))
                step = np.where(base.ravel() + step > upper, -step, step)
                for j in range(t.size):
                    flat[row + j, j] += step[j]
                steps[t.name] = (row, step)
                row += t.size
                sp.problem.set_val(f"element.design.{t.name}", values, units=t.units)
            sp.problem.run_model()
            f0 = sp.objective(0)[0]
            sens = {}
            for t in analysis:
                first, step = steps[t.name]
                g = np.array([(sp.objective(first + j)[0] - f0) / step[j]
                              for j in range(t.size)])
                sens[t.name] = np.abs(g).reshape(t.dims)
            top = max(float(np.max(g)) for g in sens.values())
            auto = {}
            for t in analysis:
                g = np.maximum(sens[t.name], 0.01 * top) if top > 0.0 else np.ones(t.dims)
                auto[t.name] = np.minimum(np.sqrt(g / (2.0 * d)), opt["w_max"])
            mean = float(np.exp(np.mean(np.log(np.concatenate(
                [np.ravel(a) for a in auto.values()])))))
            coordination_only = False
            for lk in h.links_to_children(el.name):
                target = el.variable(lk.target)
                coordination_only |= target.name not in auto
                w[lk.name] = (auto[target.name].copy() if target.name in auto
                              else np.full(target.dims, min(mean, opt["w_max"])))
            self._log(f"ATC initial weights of {el.name!r} from the objective's sensitivity "
                      f"(step {d:g}): {min(float(np.min(a)) for a in auto.values()):.3g} to "
                      f"{max(float(np.max(a)) for a in auto.values()):.3g}"
                      + (f", coordination targets {mean:.3g}" if coordination_only else ""))
        return w

    # -- whole-model evaluation --------------------------------------------------------------
    def _evaluate_model(self, design: dict[str, dict[str, np.ndarray]],
                        v: dict[str, np.ndarray], w: dict[str, np.ndarray],
                        message: str) -> None:
        prob = self._problem()
        h = self.hierarchy
        for el in h.elements:
            for var in el.variables:
                prob.set_val(f"{element_path(el)}.design.{var.name}",
                             design[el.name][var.name][None], units=var.units)
        for lk in h.links:
            prob.set_val(f"atc_coordination.v__{lk.name}", v[lk.name])
            prob.set_val(f"atc_coordination.w__{lk.name}", w[lk.name])
        self._case_msg = message
        with RecordingDebugging(self._get_name(), self.iter_count, self):
            self._run_solve_nonlinear()
        self.iter_count += 1
        self._case_msg = ""

    def _record_generations(self, element: str, block: str, iteration: int, inner: int,
                            seed: int, driver: Any) -> None:
        """Record one case per generation of a GA sub-solve, and one for its outcome.

        The cases go to this driver's recorders (the run's ``cases.sql``), so that
        ``om.CaseReader`` shows the whole run: the whole-model cases of the ATC iterations
        and, between them, the generations of every GA solve inside them. A generation
        case carries no variable values (the sub-problem is another model); its ``msg`` is
        the GA's population summary as JSON (``generation``, ``n_evaluations``, ``best``,
        ``mean``, ``feasible``, ``pop_size``, ...) with ``element``, ``block``,
        ``atc_iteration``, ``pass`` and ``seed``; the solve's last case has ``final: true``
        with its ``stop_reason``. Its iteration coordinate is
        ``rank0:ATCDriver|<n>|GA.<element>.<block>|<generation>``.
        """
        result = getattr(driver, "ga_result", None)
        if result is None or not self._rec_mgr._recorders:
            return
        where = {"element": element, "block": block, "atc_iteration": iteration,
                 "pass": inner, "seed": seed}
        final = {"final": True, "generation": result.n_generations,
                 "n_evaluations": result.n_evaluations,
                 "best": np.ravel(result.best_f).tolist(), "feasible_best": result.feasible,
                 "stop_reason": result.stop_reason}
        empty = {"input": {}, "output": {}, "residual": {}}
        self._recording_iter.push((self._get_name(), self.iter_count))
        try:
            for k, summary in enumerate([*result.history, final], start=1):
                self._recording_iter.push((f"GA.{element}.{block}", k))
                try:
                    self._case_msg = strict_json.dumps({**where, **summary})
                    self._rec_mgr.record_iteration(
                        self, {key: dict(v) for key, v in empty.items()},
                        self._get_recorder_metadata(self._get_name()))
                finally:
                    self._recording_iter.pop()
        finally:
            self._recording_iter.pop()
            self._case_msg = ""

    def _model_responses(self) -> dict[str, np.ndarray]:
        prob = self._problem()
        h = self.hierarchy
        out = {}
        for lk in h.links:
            child = h[lk.child]
            resp = child.response(lk.response)
            value = prob.get_val(f"{element_path(child)}.analysis.{resp.path}",
                                 units=resp.units)
            out[lk.name] = np.reshape(value[0], resp.dims).copy()
        return out

    def _model_objective(self) -> float:
        prob = self._problem()
        total = prob.get_val("atc_consistency.objective")[0]
        return float(total - prob.get_val("atc_consistency.penalty")[0])

    # -- one sub-problem solve ---------------------------------------------------------------
    def _solve(self, el: Element, index: int, iteration: int, inner: int,
               design: dict[str, dict[str, np.ndarray]], responses: dict[str, np.ndarray],
               v: dict[str, np.ndarray], w: dict[str, np.ndarray]) -> SolveRecord:
        solver = self.subsolver_of(el)
        seed = self.element_seed(index, iteration, inner)
        if not isinstance(solver, BlockSubSolver):
            return self._solve_block(el, "all", solver, None, seed, iteration, inner, design,
                                     responses, v, w)
        self._coordination_targets(el, design, responses, v, w)
        blocks = solver.blocks(el)
        records = []
        for b, (name, sub, free) in enumerate(blocks):
            block_seed = int(np.random.SeedSequence([seed, b]).generate_state(1)[0])
            records.append(self._solve_block(el, name, sub, free, block_seed, iteration, inner,
                                             design, responses, v, w))
        if not records:  # only coordination targets: evaluate the element once
            records.append(self._solve_block(el, "all", solver.local, (), seed, iteration,
                                             inner, design, responses, v, w, run=False))
        last = records[-1]
        return SolveRecord(el.name, iteration, inner, seed,
                           sum(r.evaluations for r in records),
                           sum(r.gradient_evaluations for r in records), last.objective,
                           last.penalized_objective, all(r.success for r in records))

    def _coordination_targets(self, el: Element, design, responses, v, w) -> None:
        """Set ``el``'s coordination-only targets to their exact penalty minimizer."""
        h = self.hierarchy
        for t in el.targets:
            if t.path is not None:
                continue
            terms = [(responses[lk.name], v[lk.name], w[lk.name])
                     for lk in h.links_to_children(el.name) if lk.target == t.name]
            if terms:
                design[el.name][t.name] = coordination_target(
                    t.array(t.lower), t.array(t.upper), terms)

    def _solve_block(self, el: Element, block: str, solver: SubSolver,
                     free: tuple[str, ...] | None, seed: int, iteration: int, inner: int,
                     design: dict[str, dict[str, np.ndarray]], responses: dict[str, np.ndarray],
                     v: dict[str, np.ndarray], w: dict[str, np.ndarray],
                     run: bool = True) -> SolveRecord:
        h = self.hierarchy
        sp = self._subproblem(el, block, solver, free)
        targets = {lk.name: design[lk.parent][lk.target] for lk in h.links_to_parent(el.name)}
        sp.set_coordination(targets, responses, v, w)
        sp.set_design(design[el.name])
        ev0, gr0 = sp.counts
        success = True
        if run:
            warm = {f"element.design.{k}": val[None] for k, val in design[el.name].items()
                    if k in sp.free}
            solver.prepare(sp.problem.driver, seed, warm)
            # ScipyOptimizeDriver prints failures on stdout unconditionally; the outcome of
            # every solve is kept in the solve log instead (stdout is for the CLI's results).
            with contextlib.redirect_stdout(io.StringIO()):
                outcome = sp.problem.run_driver()
            success = bool(outcome.success)
            self._record_generations(el.name, block, iteration, inner, seed,
                                     sp.problem.driver)
            best = sp.design(solver.best_row(sp.problem))
            # Re-evaluate at the best design so that the responses belong to it.
            sp.set_design(best)
        sp.problem.run_model()
        design[el.name] = sp.design(0)
        responses.update(sp.responses(0))
        f, total = sp.objective(0)
        self._check_finite(f"element {el.name!r} (iteration {iteration}, seed {seed})",
                           {**sp.responses(0), **design[el.name], "objective": np.array(total)})
        ev1, gr1 = sp.counts
        return SolveRecord(el.name, iteration, inner, seed, ev1 - ev0, gr1 - gr0, f, total,
                           success)

    def _pass(self, iteration: int, inner: int, design, responses, v, w) -> list[SolveRecord]:
        h = self.hierarchy
        levels = h.levels if self.options["order"] == "top_down" else h.levels[::-1]
        index = {el.name: i for i, el in enumerate(h.elements)}
        records = []
        for elements in levels:
            for el in elements:
                rec = self._solve(el, index[el.name], iteration, inner, design, responses, v, w)
                records.append(rec)
                self._log(f"ATC iteration {iteration}.{inner} element {el.name}: "
                          f"objective {rec.objective:.6g} (penalized {rec.penalized_objective:.6g}"
                          f"), {rec.evaluations} evaluations, seed {rec.seed}")
        return records

    # -- main loop -------------------------------------------------------------------------
    def run(self) -> bool:
        """Run ATC; return ``True`` when it failed to converge (OpenMDAO convention)."""
        opt = self.options
        h = self.hierarchy
        self.result.reset()
        res = self.atc_result = ATCResult()
        design = {el.name: {var.name: var.array(var.initial) for var in el.variables}
                  for el in h.elements}
        v = {lk.name: np.zeros(h[lk.parent].variable(lk.target).dims) for lk in h.links}
        w = {lk.name: np.full(h[lk.parent].variable(lk.target).dims, opt["initial_weight"])
             for lk in h.links}
        self._initial_weight_max = opt["initial_weight"]

        self._evaluate_model(design, v, w, json.dumps({"iteration": 0, "solves": 0,
                                                       "evaluations": 0,
                                                       "gradient_evaluations": 0}))
        responses = self._model_responses()
        self._check_finite("initial design", responses)
        if opt["weight_step"] is not None:
            w = self._sensitivity_weights(design, responses, w)
            self._initial_weight_max = max(float(np.max(x)) for x in w.values()) if w else 1.0
        f_prev = self._model_objective()
        f_scale = abs(f_prev)
        f_history = [f_prev]  # the whole-model objective at the start and every iteration

        def consistency(resp: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
            return {lk.name: design[lk.parent][lk.target] - resp[lk.name] for lk in h.links}

        def max_abs(values: dict[str, np.ndarray]) -> float:
            return max((float(np.max(np.abs(x))) for x in values.values()), default=0.0)

        c_prev = consistency(responses)
        d_prev = {e: {n: x.copy() for n, x in d.items()} for e, d in design.items()}
        step_prev = None
        streak = 0
        t_prev = {lk.name: design[lk.parent][lk.target].copy() for lk in h.links}
        for k in range(1, opt["max_iter"] + 1):
            passes = 1 if opt["scheme"] == "alternating" else opt["inner_max_iter"]
            for inner in range(passes):
                before = {e: {n: x.copy() for n, x in d.items()} for e, d in design.items()}
                records = self._pass(k, inner, design, responses, v, w)
                res.solve_log += records
                moved = max((float(np.max(np.abs(design[e][n] - before[e][n])))
                             for e in design for n in design[e]), default=0.0)
                if opt["scheme"] == "nested" and moved <= opt["inner_tol"]:
                    break
            res.iterations = k
            # Whole model at the elements' own designs: responses from component-level design.
            cost = {"iteration": k, "passes": inner + 1, "solves": len(res.solve_log),
                    "evaluations": sum(r.evaluations for r in res.solve_log),
                    "gradient_evaluations": sum(r.gradient_evaluations for r in res.solve_log)}
            self._evaluate_model(design, v, w, json.dumps(cost))
            model_resp = self._model_responses()
            c = consistency(model_resp)
            c_norm = max_abs(c)
            c_change = max_abs({n: c[n] - c_prev[n] for n in c})
            dv = {n: 2.0 * w[n] * w[n] * c[n] for n in c}
            dv_rel = max_abs(dv) / max(1.0, max_abs(v))
            t_now = {lk.name: design[lk.parent][lk.target].copy() for lk in h.links}
            dual = max_abs({n: 2.0 * w[n] * w[n] * (t_now[n] - t_prev[n]) for n in c})
            dual_rel = dual / max(1.0, max_abs(v))
            objective = self._model_objective()
            f_scale = max(f_scale, abs(objective))
            f_back = f_history[max(0, len(f_history) - opt["objective_window"])]
            f_history.append(objective)
            f_change = abs(objective - f_back) / f_scale if f_scale > 0.0 else 0.0
            res.solves = len(res.solve_log)
            res.evaluations = sum(r.evaluations for r in res.solve_log)
            res.gradient_evaluations = sum(r.gradient_evaluations for r in res.solve_log)
            row: dict[str, Any] = {
                "iteration": k, "passes": inner + 1, "objective": objective,
                "consistency_norm": c_norm, "consistency_change": c_change,
                "multiplier_change": dv_rel, "dual_residual": dual_rel,
                "objective_change": f_change, "solves": res.solves,
                "evaluations": res.evaluations,
                "gradient_evaluations": res.gradient_evaluations,
            }
            for lk in h.links:
                row[f"t:{lk.name}"] = np.ravel(design[lk.parent][lk.target]).copy()
                row[f"r:{lk.name}"] = np.ravel(model_resp[lk.name]).copy()
                row[f"c:{lk.name}"] = np.ravel(c[lk.name]).copy()
                row[f"v:{lk.name}"] = np.ravel(v[lk.name]).copy()
                row[f"w:{lk.name}"] = np.ravel(w[lk.name]).copy()
            res.history.append(row)
            self._log(f"ATC iteration {k}: objective {objective:.6g} (change {f_change:.2e}), "
                      f"max|c| {c_norm:.3e}, change {c_change:.3e}, multiplier change "
                      f"{dv_rel:.3e}, dual residual {dual_rel:.3e}")
            tol_mult = self.tolerance("multiplier")
            tol_dual = self.tolerance("dual")
            tol_obj = self.tolerance("objective")
            floor = opt["objective_floor"]
            at_floor = floor is not None and objective <= floor
            row["at_objective_floor"] = at_floor
            met = (c_norm <= self.tolerance("consistency")
                   and c_change <= self.tolerance("change")
                   and (at_floor or ((tol_mult is None or dv_rel <= tol_mult)
                                     and (tol_dual is None or dual_rel <= tol_dual)
                                     and (tol_obj is None or f_change <= tol_obj))))
            streak = streak + 1 if met else 0
            row["criteria_met"] = streak
            row["extrapolated"] = False
            if streak >= self.patience:
                res.converged, res.reason = True, "converged"
                break
            v = {n: update_multipliers(v[n], w[n], c[n]) for n in c}
            hold = self.tolerance("consistency") if opt["hold_consistent"] else 0.0
            w = {n: update_weights(w[n], c[n], c_prev[n], opt["beta"], opt["gamma"],
                                   opt["w_max"], hold) for n in c}
            if opt["weight_balance"] > 0.0:
                # analysis targets only: a coordination-only target (knuckle points two
                # siblings share) moves with its children, and lowering its weight would
                # loosen the tie between them
                w.update({lk.name: balance_weights(
                    w[lk.name], c[lk.name], t_now[lk.name] - t_prev[lk.name],
                    opt["weight_balance"], opt["balance_factor"],
                    self.tolerance("consistency"), opt["w_min"])
                    for lk in h.links if h[lk.parent].variable(lk.target).path is not None})
            step = self._scaled_step(design, d_prev)
            if (opt["extrapolation"] > 0.0 and k < opt["max_iter"] and objective < f_prev
                    and _cosine(step, step_prev) >= EXTRAPOLATION_COSINE):
                self._extrapolate(design, d_prev, responses, v, w, k)
                row["extrapolated"] = True
            d_prev = {e: {n: x.copy() for n, x in d.items()} for e, d in design.items()}
            c_prev, t_prev, f_prev, step_prev = c, t_now, objective, step
        else:
            res.converged, res.reason = False, "iteration_limit"

        res.design = design
        res.responses = model_resp
        res.consistency = c
        res.objective = objective
        res.weights_at_cap = any(np.any(x >= opt["w_max"]) for x in w.values())
        self._write_run_folder()
        self._log(f"ATC {res.reason} after {res.iterations} iterations, {res.solves} solves, "
                  f"{res.evaluations} evaluations")
        return not res.converged

    def _scaled_step(self, design, d_prev) -> np.ndarray:
        """The change of the targets that enter their element's analysis in the last
        iteration, each over its bound range (all targets where none does). Local
        variables and coordination-only targets (e.g. knuckle points two siblings share),
        which a stochastic sub-solver scatters, are left out."""
        h = self.hierarchy
        analysed = [lk for lk in h.links if h[lk.parent].variable(lk.target).path is not None]
        parts = []
        for lk in analysed or h.links:
            var = h[lk.parent].variable(lk.target)
            span = np.maximum(var.array(var.upper) - var.array(var.lower), 1e-300)
            parts.append(np.ravel((design[lk.parent][lk.target] - d_prev[lk.parent][lk.target])
                                  / span))
        return np.concatenate(parts) if parts else np.zeros(0)

    def _extrapolate(self, design, d_prev, responses, v, w, iteration: int) -> None:
        """Move every design a further ``extrapolation`` x its last step (within bounds) and
        re-evaluate the responses of every element with a parent there."""
        omega = self.options["extrapolation"]
        h = self.hierarchy
        for el in h.elements:
            for var in el.variables:
                x = design[el.name][var.name]
                moved = x + omega * (x - d_prev[el.name][var.name])
                design[el.name][var.name] = np.clip(moved, var.array(var.lower),
                                                    var.array(var.upper))
        index = {el.name: i for i, el in enumerate(h.elements)}
        for el in h.elements:
            if not h.links_to_parent(el.name):
                continue
            solver = self.subsolver_of(el)
            block, free = ("local", tuple(x.name for x in el.local_vars)) if isinstance(
                solver, BlockSubSolver) else ("all", None)
            sub = solver.local if isinstance(solver, BlockSubSolver) else solver
            # inner -1 in the solve log: the evaluation at the extrapolated design
            rec = self._solve_block(el, block, sub, free, self.element_seed(
                index[el.name], iteration, 0), iteration, -1, design, responses, v, w,
                run=False)
            self.atc_result.solve_log.append(rec)
        self._log(f"ATC iteration {iteration}: extrapolated by {omega:g} x the last step")

    def _write_run_folder(self) -> None:
        folder = self.options["run_folder"]
        if folder is None:
            return
        write_csv_atomic(Path(folder) / "history.csv", physical_history(
            self.atc_result.history, self.options["history_columns"]))
        write_csv_atomic(Path(folder) / "atc_solves.csv", self.atc_result.solve_log)
