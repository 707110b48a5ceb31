"""The ``atc`` study-file section (coordination and sub-solver settings) and its driver.

:mod:`mdo_handling.study.kinds` registers :data:`SECTION` as the shared section ``atc``, so
that a study kind that runs ATC lists ``"atc"`` among its shared sections (the study
package calls down into this module, never the reverse). :func:`driver_from_settings`
turns the validated section into an :class:`~mdo_handling.atc.driver.ATCDriver`. An
absent tolerance takes the sub-solver's default (the driver's ``"auto"``); a tolerance of
``0`` for ``tol_multiplier`` or ``tol_dual`` is not allowed (it could never be met); to
skip one of these criteria in Python pass ``None`` to the driver option.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from mdo_handling import schema as s
from mdo_handling.atc.driver import ATCDriver
from mdo_handling.atc.solvers import GASubSolver, GradientSubSolver, SubSolver

SUBSOLVER_SECTION = s.section({
    "kind": s.string("Sub-problem solver: the GA sub-driver or a gradient-based SciPy method.",
                     default="ga", choices=["ga", "gradient"]),
    "method": s.string("Gradient solver: scipy.optimize.minimize method.", default="SLSQP",
                       choices=["SLSQP", "L-BFGS-B", "trust-constr", "COBYLA"]),
    "tol": s.number("Gradient solver: method tolerance.", default=1e-10, minimum=0.0),
    "maxiter": s.integer("Gradient solver: iterations per solve.", default=200, minimum=1),
    "pop_size": s.integer("GA: individuals per generation.", default=40, minimum=2),
    "max_gen": s.integer("GA: generation limit per solve.", default=60, minimum=1),
    "vectorized": s.boolean("GA: evaluate a whole generation per model run.", default=True),
    "warm_start": s.boolean("GA: seed the initial population with the previous design.",
                            default=True),
    "ftol": s.number("GA: function tolerance of the stall criterion.", default=1e-3,
                     minimum=0.0),
    "stall_generations": s.integer("GA: stall generations.", default=50, minimum=1),
    "polish_method": s.string("GA: SciPy method polishing the best design ('none': off).",
                              default="none", choices=["none", "SLSQP", "L-BFGS-B"]),
}, "How each element's sub-problem is solved.")

SECTION = s.section({
    "scheme": s.string("Coordination: single pass per multiplier update, or nested passes "
                       "(method of multipliers).", default="alternating",
                       choices=["alternating", "nested"]),
    "order": s.string("Order of the levels within a pass.", default="top_down",
                      choices=["top_down", "bottom_up"]),
    "max_iter": s.integer("Outer iteration limit.", default=50, minimum=1),
    "inner_max_iter": s.integer("Nested scheme: passes per outer iteration.", default=20,
                                minimum=1),
    "inner_tol": s.number("Nested scheme: stop passes when no design entry moves more.",
                          default=1e-6, minimum=0.0),
    "tol_consistency": s.number("Convergence: max |c| (absent: the sub-solver's default).",
                                default=None, minimum=0.0),
    "tol_change": s.number("Convergence: max |c_k - c_(k-1)| (absent: the sub-solver's "
                           "default).", default=None, minimum=0.0),
    "tol_multiplier": s.number("Convergence: max |2 w w c| / max(1, max |v|) (absent: the "
                               "sub-solver's default).", default=None, minimum=1e-12),
    "tol_dual": s.number("Convergence: dual residual max |2 w w (t_k - t_(k-1))| / "
                         "max(1, max |v|) (absent: the sub-solver's default).", default=None,
                         minimum=1e-12),
    "tol_objective": s.number("Convergence: |f_k - f_(k-1)| / max |f| of the run (absent: "
                              "the sub-solver's default).", default=None, minimum=1e-12),
    "objective_window": s.integer("Convergence: tol_objective compares the objective with "
                                  "the one this many iterations back (the start in the first "
                                  "ones): a design still creeping by less than the tolerance "
                                  "per iteration is not declared converged (1: the previous "
                                  "iteration).", default=1, minimum=1),
    "objective_floor": s.number("Convergence: an objective at or below this value (its "
                                "lower bound plus an accepted loss; Eq. 5 is never negative) "
                                "needs only the consistency criteria (absent: off).",
                                default=None),
    "patience": s.integer("Convergence: consecutive outer iterations on which every "
                          "criterion must hold (absent: the sub-solver's default, 2 for the "
                          "GA, 1 for the gradient solver).", default=None, minimum=1),
    "initial_weight": s.number("Initial penalty weight.", default=1.0, minimum=0.0),
    "beta": s.number("Weight growth factor (1 keeps the weights constant).", default=1.0,
                     minimum=1.0),
    "gamma": s.number("Weights grow where |c| > gamma |c_previous|.", default=0.5,
                      minimum=0.0, maximum=1.0),
    "w_max": s.number("Cap on the weights.", default=1e3, minimum=0.0),
    "hold_consistent": s.boolean("Weights of entries already within tol_consistency stop "
                                 "growing (for a stochastic sub-solver whose gaps scatter "
                                 "below the tolerance; false: the classic rule).",
                                 default=False),
    "weight_step": s.number("Initial weights from the objective's sensitivity: the weight "
                            "of a target entry that enters its element's objective is "
                            "sqrt(|df/dt| / (2 step)), so its first penalized step is about "
                            "'step' (absent: every weight starts at initial_weight).",
                            default=None, minimum=1e-12),
    "extrapolation": s.number("Over-relaxation of the outer iteration: after an iteration "
                              "whose design step continues the previous one (cosine >= 0.9, "
                              "bound-scaled) and lowered the objective, every design moves a "
                              "further 'extrapolation' x that step within its bounds (0: "
                              "off; docs/atc.md).", default=0.0, minimum=0.0, maximum=10.0),
    "weight_balance": s.number("Residual balancing: the weight of an entry within "
                               "tol_consistency whose target moved more than this many times "
                               "its gap in the last iteration is divided by balance_factor, so "
                               "that a target creeping along a direction its child follows "
                               "takes longer steps (0: off; docs/atc.md).", default=0.0,
                               minimum=0.0),
    "balance_factor": s.number("Division factor of weight_balance.", default=2.0,
                               minimum=1.0),
    "w_min": s.number("Floor of the weights that weight_balance lowers.", default=1e-3,
                      minimum=0.0),
    "subsolver": SUBSOLVER_SECTION,
}, "Analytical target cascading: coordination and sub-problem solver (docs/atc.md).")

DRIVER_KEYS = ("scheme", "order", "max_iter", "inner_max_iter", "inner_tol",
                "tol_consistency", "tol_change", "tol_multiplier", "tol_dual",
                "tol_objective", "objective_window", "objective_floor", "initial_weight",
                "beta", "gamma", "w_max", "weight_step", "hold_consistent", "extrapolation",
                "weight_balance", "balance_factor", "w_min")
"""Options of an :class:`ATCDriver` that the ``atc`` section sets (every vehicle-design driver
copies them all)."""


def subsolver_from_settings(settings: Mapping[str, Any]) -> SubSolver:
    """Return the sub-solver a validated ``atc.subsolver`` section describes."""
    if settings["kind"] == "gradient":
        return GradientSubSolver(method=settings["method"], tol=float(settings["tol"]),
                                 maxiter=int(settings["maxiter"]))
    polish = settings["polish_method"]
    return GASubSolver(pop_size=int(settings["pop_size"]), max_gen=int(settings["max_gen"]),
                       vectorized=bool(settings["vectorized"]),
                       warm_start=bool(settings["warm_start"]), ftol=float(settings["ftol"]),
                       stall_generations=int(settings["stall_generations"]),
                       polish_method=None if polish == "none" else polish)


def driver_from_settings(settings: Mapping[str, Any], seed: int = 0,
                         run_folder: str | Path | None = None,
                         progress: bool = False) -> ATCDriver:
    """Return an :class:`ATCDriver` configured by a validated ``atc`` section.

    Parameters
    ----------
    settings : mapping
        The ``atc`` section with defaults filled in (as :func:`mdo_handling.study.load_study`
        returns it).
    seed : int
        The study's seed (base of every sub-problem seed).
    run_folder : path-like, optional
        Where ``history.csv`` and ``atc_solves.csv`` go.
    progress : bool
        Progress lines on stderr.
    """
    options = {key: settings[key] for key in DRIVER_KEYS}
    options["patience"] = "auto" if settings["patience"] is None else int(settings["patience"])
    for key in ("max_iter", "inner_max_iter", "objective_window"):
        options[key] = int(options[key])
    options["hold_consistent"] = bool(options["hold_consistent"])
    for key in set(DRIVER_KEYS) - {"scheme", "order", "max_iter", "inner_max_iter",
                                     "objective_window", "hold_consistent"}:
        if options[key] is None and key in ("weight_step", "objective_floor"):
            continue
        absent = options[key] is None and key.startswith("tol_")
        options[key] = "auto" if absent else float(options[key])
    return ATCDriver(subsolver=subsolver_from_settings(settings["subsolver"]), seed=int(seed),
                     run_folder=None if run_folder is None else str(run_folder),
                     progress=progress, **options)
