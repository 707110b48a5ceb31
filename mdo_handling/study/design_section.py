"""The ``design`` study section: settings of the vehicle design run (ATC over the vehicle).

Importing this module registers the shared section ``design`` in
:data:`mdo_handling.study.kinds.SHARED_SECTIONS`; study kinds that run the vehicle design
(:func:`mdo_handling.vehicle.design.run_vehicle_design`) list ``"design"`` among their
shared sections and register how their study becomes the design objective
(:func:`register_objective`), so that ``mdo-handling n2`` builds the same Problem.
The section lives in the study package so that kinds can use it without importing the
model builder (no import cycle).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from mdo_handling.atc import settings as atc_settings
from mdo_handling.study import checks
from mdo_handling.study import schema as s
from mdo_handling.study.kinds import SHARED_SECTIONS
from mdo_handling.study.schema import StudyError
from mdo_handling.variables import DESIGN_VARIABLES, TABLE_22_FREE
from mdo_handling.vehicle.file import DEFAULT_SUSPENSIONS

AXLES = ("front", "rear")

CASE_STUDY_1_FREE = TABLE_22_FREE
"""The 21 variables Table 22 leaves free (case study 1: steering, tire, front suspension)."""


POLISH_SCALINGS = ["none", "bounds"]
"""The values of the ``polish_scaling`` keys: :data:`mdo_handling.ga.polish.SCALINGS`
(spelled out here so that parsing a study does not import scipy.optimize)."""


def polish_scaling_key(polishes: str, ranges: str) -> s.Field:
    """The ``polish_scaling`` key of a section: the variables ``polishes`` work on."""
    return s.string(
        f"Variables {polishes} work on: 'none', the raw ones; 'bounds', the unit box of "
        f"their bounds, for variables of very different ranges ({ranges}). The shipped "
        "studies' measurements of both are in docs/performance.md, sections 12 and 13.",
        default="none", choices=POLISH_SCALINGS)


GA_SECTION = s.section({
    "pop_size": s.integer("Individuals per generation of each level-1 GA solve.", default=24,
                          minimum=2),
    "max_generations": s.integer("Generation limit per level-1 GA solve.", default=20,
                                 minimum=1),
    "stall_generations": s.integer("Stop a GA solve after this many generations without a "
                                   "relative improvement above function_tolerance.",
                                   default=10, minimum=1),
    "function_tolerance": s.number("Function tolerance of the stall rule (dissertation: "
                                   "1e-3).", default=1e-3, minimum=0.0),
    "warm_start_radius": s.number(
        "The GA's initial population about the previous design: Latin-hypercube rows in the "
        "box of half-width radius * (upper - lower) about it (0-1; 1: the whole box, "
        "which under a strong consistency penalty is far worse than the warm start).",
        default=0.1, minimum=0.0, maximum=1.0),
    "polish": s.string("SciPy method polishing each GA solve's best design ('none': off); "
                       "its forward-difference gradient fills one population run.",
                       default="none", choices=["none", "SLSQP", "L-BFGS-B"]),
    "polish_maxiter": s.integer("Iterations of the polish.", default=20, minimum=1),
    "polish_scaling": polish_scaling_key(
        "the level-1 polishes (the free variables' and the targets' step)",
        "the steering ratio spans 0.5, the tire's a3 968 N/deg"),
    "targets": s.string(
        "How level 1 moves its targets. 'gradient': the GA searches the free variables with "
        "the targets held, then a bounded L-BFGS-B step (forward differences in one "
        "population run) moves the coefficient targets under the objective and the "
        "consistency penalties, and the shared knuckle points are set in closed form "
        "(atc.BlockSubSolver). 'ga': the same blocks, but the coefficient targets are "
        "searched by a GA (target_generations, then the L-BFGS-B step as its polish). "
        "'genome': the targets are genes of the GA beside the free variables (the first "
        "wave's method; random target samples are penalized so hard that the GA barely "
        "moves).", default="gradient", choices=["gradient", "ga", "genome"]),
    "carry_population": s.boolean(
        "Start each level-1 GA solve from the final population of the previous one (half "
        "of it, the rest sampled about its best), so that the ATC iterations continue one "
        "search of the free variables instead of restarting it.", default=True),
    "target_generations": s.integer("'ga' targets: generations of the target GA per "
                                    "level-1 solve.", default=10, minimum=1),
    "target_maxiter": s.integer("'gradient' targets: L-BFGS-B iterations per level-1 "
                                "solve.", default=20, minimum=1),
}, "The GA sub-driver of the vehicle element (level 1).")

LEVEL2_SECTION = s.section({
    "kind": s.string("Sub-solver of the kinematics and compliance elements: the GA sub-driver "
                     "(a short vectorized GA, then an SLSQP polish whose forward-difference "
                     "gradients fill one population run), or SLSQP alone (one design per "
                     "model run).", default="ga", choices=["ga", "gradient"]),
    "pop_size": s.integer("GA: individuals per generation (also the rows of one polish "
                          "gradient).", default=24, minimum=2),
    "max_generations": s.integer("GA: generation limit.", default=3, minimum=1),
    "warm_start_radius": s.number("GA: initial population about the previous design, as "
                                  "design.ga.warm_start_radius.", default=0.1, minimum=0.0,
                                  maximum=1.0),
    "polish": s.string("GA: SciPy method polishing the GA's best ('none': off).",
                       default="SLSQP", choices=["none", "SLSQP", "L-BFGS-B"]),
    "maxiter": s.integer("Iterations of the polish / of the gradient solver.", default=40,
                         minimum=1),
    "polish_ftol": s.number("GA: the polish stops when the element's penalized objective, "
                            "divided by its value at the GA's best, improves by less than "
                            "this. An element's objective is its penalties alone, whose size "
                            "the weights set, so an absolute tolerance (SLSQP's 1e-6) would "
                            "stop it at gaps set by the weights (measured: 1.7 % on the "
                            "maximum-performance Comfort concept).", default=1e-3,
                            minimum=0.0),
    "polish_scaling": polish_scaling_key(
        "the elements' GA polishes", "knuckle-point offsets in -1..1 beside bushing ratios "
        "in bushing_ratio_bounds"),
    "tol": s.number("Gradient solver: SLSQP tolerance.", default=1e-8, minimum=0.0),
    "partition": s.string("How an axle's suspension is split into level-2 elements: 'split' "
                          "(the dissertation's Figure 13: a kinematics and a compliance "
                          "element, each with its own copy of the knuckle points, tied "
                          "through a level-1 target) or 'axle' (one element per axle holding "
                          "both components on one set of knuckle points, which are then "
                          "local variables and need no coordination).", default="split",
                          choices=["split", "axle"]),
}, "Sub-problem solver and partition of the level-2 elements.")

ALL_IN_ONE_SECTION = s.section({
    "pop_size": s.integer("Individuals per generation.", default=48, minimum=2),
    "max_generations": s.integer("Generation limit (without an evaluation budget).",
                                 default=150, minimum=1),
    "stall_generations": s.integer("Stop after this many generations without a relative "
                                   "improvement above function_tolerance.", default=50,
                                   minimum=1),
    "function_tolerance": s.number("Function tolerance of the stall rule.", default=1e-3,
                                   minimum=0.0),
    "polish": s.string("SciPy method polishing the GA's best design ('none': off).",
                       default="SLSQP", choices=["none", "SLSQP", "L-BFGS-B"]),
    "polish_maxiter": s.integer("Polish iterations (without an evaluation budget).",
                                default=40, minimum=1),
    "polish_scaling": polish_scaling_key(
        "the polishes of its GA runs", "the free level-1 variables beside the knuckle-point "
        "offsets in -1..1 and the bushing ratios"),
    "evaluations": s.integer("Evaluation budget (0: none); four fifths to the GA, the rest "
                             "to the polish.", default=0, minimum=0),
    "restarts": s.boolean("With an evaluation budget: when the GA stalls with more than "
                          "stall_generations generations of the budget left, restart it "
                          "(new seed, new Latin-hypercube population with the best design so "
                          "far as a member) until the budget is spent, so that an equal-budget "
                          "comparison spends equal budgets.", default=True),
    "compare": s.boolean("With method 'atc': also run the all-in-one optimization with the "
                         "cascade's number of model evaluations and report both side by "
                         "side (the cascade's yardstick; doubles the cost).", default=False),
}, "The all-in-one optimization (design.method: all_in_one; the cascade's yardstick).")

DESIGN_SECTION = s.section({
    "method": s.string(
        "How the vehicle is designed: two-level analytical target cascading ('atc': the "
        "vehicle at level 1, each redesigned axle's kinematics and compliance at level 2) "
        "or one optimization over the free level-1 variables and the knuckle points and "
        "bushings of every redesigned axle through the same components ('all_in_one', the "
        "dissertation's AiO alternative of §2.3).", default="atc",
        choices=["atc", "all_in_one"]),
    "vehicle": s.path("Vehicle YAML (studies/vehicles/...), relative to the study file."),
    "free_variables": s.list_of(
        s.string(choices=sorted(DESIGN_VARIABLES)),
        "Level-1 subsystem variables the optimizer may change (catalogue ids). The "
        "coefficients of a redesigned axle are always free (they are level-2 targets).",
        default=list(CASE_STUDY_1_FREE)),
    "bounds": s.mapping_of(s.list_of(s.number(), min_items=2),
                           "Overrides of the catalogue bounds (Table 22): id -> [lower, upper] "
                           "in the catalogue's units.", default={}),
    "redesigned_axles": s.list_of(s.string(choices=list(AXLES)),
                                  "Axles with level-2 elements (kinematics + compliance).",
                                  default=["front"]),
    "suspensions": s.section({axle: s.string(f"Suspension type of the {axle} axle "
                                             "(registered name; '' = the vehicle file's).",
                                             default="")
                              for axle in AXLES},
                             "Suspension type per axle (registered names), replacing the "
                             "vehicle file's (its 'suspensions' section)."),
    "movable_points": s.mapping_of(s.list_of(s.string()), "Design points per axle (default: "
                                   "the suspension type's knuckle points).", default={}),
    "packaging": s.mapping_of(s.number(minimum=0.1), "Packaging half-width (mm) of the "
                              "movable points per axle (default: the suspension type's).",
                              default={}),
    "bushing_ratio_bounds": s.list_of(s.number(minimum=1e-3), "Bounds of the bushing "
                                      "stiffnesses as multiples of the reference (assumed; "
                                      "Table 19 spans 0.23-2.76).", default=[0.2, 4.0],
                                      min_items=2),
    "initial_targets": s.string("Start of the level-1 targets: the coefficients of the "
                                "reference hardpoints and bushings ('components', a consistent "
                                "start) or the vehicle file's values ('vehicle', Table 10); both "
                                "clipped to the bounds.", default="components",
                                choices=["components", "vehicle"]),
    "coefficient_bounds": s.string(
        "Bounds of the cascaded kinematic and compliance coefficients: Table 22's as given "
        "('table22'), or Table 22's widened to also hold its band about the Table 10 value "
        "moved onto the reference components' value ('recentred'), so that the realizable "
        "reference design lies inside them (docs/vehicle_design.md). Explicit 'bounds' "
        "overrides win.", default="recentred", choices=["recentred", "table22"]),
    "ga": GA_SECTION,
    "level2": LEVEL2_SECTION,
    "all_in_one": ALL_IN_ONE_SECTION,
    "atc": atc_settings.SECTION,
}, "The vehicle design run (ATC over the vehicle and its suspension components).",
    check=lambda value, ctx, keypath: check_design(value, ctx, keypath))


def _check_bounds(sec: Mapping[str, Any], ctx: s.Context, keypath: tuple) -> None:
    from components.vehicle_metrics.parameters import DESIGN_INPUTS

    for i, name in enumerate(sec["free_variables"]):
        if name not in DESIGN_INPUTS:
            ctx.add((*keypath, "free_variables", i), f"{name!r} is not an input of the "
                    "vehicle model, so it cannot be a free variable")
    for name, pair in sec["bounds"].items():
        where = (*keypath, "bounds", name)
        if name not in DESIGN_VARIABLES:
            checks.known(ctx, (*keypath, "bounds"), {name: name}, sorted(DESIGN_VARIABLES),
                         "variable")
        elif len(pair) != 2 or not pair[0] < pair[1]:
            ctx.add(where, f"expected [lower, upper] with lower < upper, got {pair}")
    pair = sec["bushing_ratio_bounds"]
    if len(pair) != 2 or not pair[0] <= 1.0 <= pair[1] or not pair[0] < pair[1]:
        ctx.add((*keypath, "bushing_ratio_bounds"), f"expected [lower, upper] with lower < "
                f"1 < upper (1: the reference bushings), got {pair}")


def _check_axles(sec: Mapping[str, Any], ctx: s.Context, keypath: tuple,
                 vehicle: Any = None) -> None:
    from mdo_handling.vehicle.file import check_suspension_types

    checks.unique(ctx, (*keypath, "redesigned_axles"), sec["redesigned_axles"], "axle")
    for key in ("movable_points", "packaging"):
        checks.known(ctx, (*keypath, key), {a: a for a in sec[key]}, list(AXLES), "axle")
    names = suspension_names(sec, vehicle)
    for axle, cls in check_suspension_types(ctx, (*keypath, "suspensions"), names).items():
        points = sec["movable_points"].get(axle) or []
        checks.known(ctx, (*keypath, "movable_points", axle), points,
                     list(cls.point_names), f"point of {names[axle]!r}")


def suspension_names(sec: Mapping[str, Any], vehicle: Any = None) -> dict[str, str]:
    """The suspension type of each axle: the section's, else the vehicle file's.

    ``vehicle`` is the loaded vehicle file (None: it did not load, the defaults stand in;
    its own check reports why).
    """
    names = dict(sec["suspensions"])
    vehicle_types = vehicle.suspensions if vehicle is not None else DEFAULT_SUSPENSIONS
    return {axle: name or vehicle_types[axle] for axle, name in names.items()}


def check_design(sec: Mapping[str, Any], ctx: s.Context, keypath: tuple) -> None:
    """Everything the vehicle design run rejects before it starts (see the section)."""
    vehicle = checks.vehicle_file(ctx, sec["vehicle"])
    _check_bounds(sec, ctx, keypath)
    _check_axles(sec, ctx, keypath, vehicle)

SHARED_SECTIONS.setdefault("design", DESIGN_SECTION)

OBJECTIVE_BUILDERS: dict[str, Callable[[Any], dict[str, Any]]] = {}
"""``study kind -> objective_of(study)`` for the kinds that run the vehicle design (the N2
verb builds the same Problem the kind runs); see :func:`register_objective`."""


def register_objective(kind: str, builder: Callable[[Any], dict[str, Any]]) -> None:
    """Register how a study kind turns its study into the objective of the vehicle design."""
    OBJECTIVE_BUILDERS[kind] = builder



def expand_section(section: Mapping[str, Any], base_dir: str | Path = ".") -> dict[str, Any]:
    """Validate a ``design`` section and fill in its defaults (paths relative to base_dir).

    Raises
    ------
    StudyError
        With every problem found.
    """
    ctx = s.Context("design section", base_dir=Path(base_dir))
    out = s.validate(dict(section), DESIGN_SECTION, ctx, ("design",))
    if ctx.problems:
        raise StudyError(ctx.problems)
    return out


def _is_expanded(section: Mapping[str, Any]) -> bool:
    return all(k in section for k in DESIGN_SECTION.fields)


