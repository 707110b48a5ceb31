"""pymoo operator, algorithm and stopping-criterion construction for :class:`GADriver`.

* Single objective: pymoo's GA (binary tournament on constraint violation then fitness,
  SBX crossover, polynomial mutation) run on arrays by
  :class:`~mdo_handling.ga.engine.ArrayGA` with the operators of :func:`build_operators`.
  Survival is (mu + lambda) by default, which keeps the best design found (full
  elitism); ``elite_count = e`` switches to a generational scheme that carries only the
  ``e`` best parents over (as in MATLAB's ``ga``, which the dissertation used, §4.5).
* Two or three objectives: NSGA-II (Deb et al. 2002).
* Many objectives: NSGA-III (Deb & Jain 2014) with reference directions from
  ``pymoo.util.ref_dirs.get_reference_directions`` ("energy", Riesz s-energy, Blank et al.
  2021; "das-dennis"; or "multi-layer": a boundary and an inner Das-Dennis layer), at
  least one per objective (:func:`reference_direction_count`).
* Stopping (§4.5: "the genetic algorithm will run until the average relative change in the
  fitness function value over stall generations is less than the specified function
  tolerance", 1e-3 over 50 generations, plus a maximum generation count). Single
  objective: :class:`~mdo_handling.ga.engine.AverageRelativeChange` (our reading of that
  rule).
  Multi-objective: pymoo's ``RobustTermination`` over ``stall_generations`` of
  ``MultiObjectiveSpaceTermination`` (normalized ideal/nadir/IGD movement of the
  non-dominated set at most ``ftol`` in every one of those generations).
"""

from __future__ import annotations

import math

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.algorithms.moo.nsga3 import NSGA3
from pymoo.operators.crossover.sbx import SBX
from pymoo.operators.mutation.pm import PM
from pymoo.termination.collection import TerminationCollection
from pymoo.termination.ftol import MultiObjectiveSpaceTermination
from pymoo.termination.max_gen import MaximumGenerationTermination
from pymoo.termination.robust import RobustTermination
from pymoo.util.ref_dirs import get_reference_directions

ALGORITHMS = ("auto", "ga", "nsga2", "nsga3")
REF_DIR_METHODS = ("energy", "das-dennis", "multi-layer")


def reference_direction_count(method: str, n_obj: int, n_ref_dirs: int | None,
                              pop_size: int) -> int:
    """Number of reference directions the driver asks ``method`` for, checked.

    Parameters
    ----------
    method : str
        One of :data:`REF_DIR_METHODS` (the ``ref_dirs`` option).
    n_obj : int
        Objectives.
    n_ref_dirs : int or None
        The ``n_ref_dirs`` option; None means ``pop_size``.
    pop_size : int
        The ``pop_size`` option.

    Returns
    -------
    int
        ``n_ref_dirs``, or ``pop_size`` when it is None.

    Raises
    ------
    ValueError
        For an unknown method, or fewer directions than objectives. With fewer points
        than objectives pymoo 0.6.2's ``"energy"`` method crashes
        (``AttributeError: 'NoneType' object has no attribute 'integers'``: its starting
        points come from ``ReductionBasedReferenceDirectionFactory``, which seeds the
        selection with the boundary points of the Das-Dennis partition count nearest
        ``n_points``; below ``n_obj`` points that count is 0, there are no boundary
        points, and ``select_points_with_maximum_distance`` must draw a first point with
        a random state it is not given), and no Das-Dennis layer fits. It is an error,
        not silently raised to ``n_obj``, because that is what users of both libraries
        meet elsewhere: OpenMDAO validates driver options and refuses invalid values
        rather than rewriting them, and pymoo leaves the number of directions (NSGA-III's
        niche count, which sets how many front members it spreads out) to the user and
        never changes it. One direction per objective is also the least that makes
        sense: these methods start from the ``n_obj`` corners of the simplex (each
        objective's extreme); with fewer directions some extreme gets none. A count
        above ``pop_size`` is allowed (pymoo prints a warning).
    """
    if method not in REF_DIR_METHODS:
        raise ValueError(f"ref_dirs must be one of {REF_DIR_METHODS}, got {method!r}.")
    n_points = pop_size if n_ref_dirs is None else n_ref_dirs
    if n_points < n_obj:
        given = (f"n_ref_dirs={n_ref_dirs}" if n_ref_dirs is not None
                 else f"n_ref_dirs=None, so pop_size={pop_size}")
        raise ValueError(
            f"GADriver: ref_dirs={method!r} needs n_ref_dirs >= n_obj = {n_obj} (at least "
            f"one reference direction per objective); got {given}. Set n_ref_dirs to at "
            f"least {n_obj} (it may exceed pop_size), or pass the directions as an array "
            f"(n, {n_obj})."
        )
    return n_points


def reference_directions(method: str, n_obj: int, n_points: int, seed: int | None):
    """Return about ``n_points`` reference directions on the unit simplex (``n_obj`` dims).

    ``"energy"`` gives exactly ``n_points`` (Riesz s-energy, seeded); the Das-Dennis
    variants use the largest partition count whose direction count fits ``n_points``.
    ``n_points`` must be at least ``n_obj`` (see :func:`reference_direction_count`).
    """
    if method not in REF_DIR_METHODS:
        raise ValueError(f"ref_dirs must be one of {REF_DIR_METHODS}, got {method!r}.")
    if n_points < n_obj:
        raise ValueError(f"{method!r} reference directions: n_points={n_points} is fewer "
                         f"than the objectives; at least n_obj = {n_obj} are needed.")
    if method == "energy":
        return get_reference_directions("energy", n_obj, n_points, seed=seed)

    def count(p):
        return math.comb(p + n_obj - 1, n_obj - 1)

    if method == "das-dennis":
        p = 1
        while count(p + 1) <= n_points:
            p += 1
        return get_reference_directions("das-dennis", n_obj, n_partitions=p)
    # multi-layer: boundary layer p1 plus an inner layer p2 = p1 - 1 scaled by 0.5
    p = 1
    while count(p + 1) + count(p) <= n_points:
        p += 1
    layers = [get_reference_directions("das-dennis", n_obj, n_partitions=p, scaling=1.0)]
    if p > 1:
        layers.append(
            get_reference_directions("das-dennis", n_obj, n_partitions=p - 1, scaling=0.5)
        )
    return get_reference_directions("multi-layer", *layers)


def choose_algorithm(name: str, n_obj: int) -> str:
    """Resolve ``"auto"``: GA for one objective, NSGA-II for 2-3, NSGA-III beyond."""
    if name not in ALGORITHMS:
        raise ValueError(f"algorithm must be one of {ALGORITHMS}, got {name!r}.")
    if name == "auto":
        return "ga" if n_obj == 1 else ("nsga2" if n_obj <= 3 else "nsga3")
    if name == "ga" and n_obj != 1:
        raise ValueError(f"algorithm 'ga' is single-objective, the problem has {n_obj}.")
    if name != "ga" and n_obj == 1:
        raise ValueError(f"algorithm {name!r} is multi-objective, the problem has 1 objective.")
    return name


def build_operators(opts) -> tuple[SBX, PM]:
    """SBX crossover and polynomial mutation of the driver options ``opts``."""
    crossover = SBX(prob=opts["crossover_prob"], eta=opts["crossover_eta"])
    mutation = PM(prob=1.0, prob_var=opts["mutation_prob"], eta=opts["mutation_eta"])
    return crossover, mutation


def build_algorithm(name: str, n_obj: int, n_var: int, opts, sampling, seed: int | None):
    """Instantiate the multi-objective pymoo algorithm for the driver options ``opts``.

    Parameters
    ----------
    name : str
        Resolved algorithm name ``"nsga2"`` or ``"nsga3"`` (see :func:`choose_algorithm`;
        the single-objective GA is :class:`~mdo_handling.ga.engine.ArrayGA`).
    n_obj, n_var : int
        Objectives and genome length per individual.
    opts : OptionsDictionary
        The driver options.
    sampling : ndarray
        Initial population (genome rows).
    seed : int or None
        Seed for the reference directions.

    Raises
    ------
    ValueError
        For options that do not fit the algorithm, among them fewer reference directions
        than objectives (:func:`reference_direction_count`).
    """
    crossover, mutation = build_operators(opts)
    common = dict(
        pop_size=opts["pop_size"], sampling=sampling, crossover=crossover, mutation=mutation,
        eliminate_duplicates=opts["eliminate_duplicates"],
    )
    if name == "ga":
        raise ValueError("the single-objective GA runs on arrays (engine.ArrayGA), not as a "
                         "pymoo algorithm object.")
    if opts["elite_count"] is not None:
        raise ValueError("elite_count applies to the single-objective GA only; NSGA-II and "
                         "NSGA-III are (mu + lambda) elitist by construction.")
    if name == "nsga2":
        return NSGA2(**common)
    ref = opts["ref_dirs"]
    if isinstance(ref, str):
        n_points = reference_direction_count(ref, n_obj, opts["n_ref_dirs"], opts["pop_size"])
        ref = reference_directions(ref, n_obj, n_points, seed)
    ref = np.asarray(ref, dtype=float)
    if ref.ndim != 2 or ref.shape[1] != n_obj:
        raise ValueError(f"ref_dirs must have shape (n, {n_obj}), got {ref.shape}.")
    return NSGA3(ref_dirs=ref, **common)


def build_termination(n_obj: int, ftol: float, stall_generations: int, max_gen: int):
    """Multi-objective stall (ftol over ``stall_generations``) or maximum generation count."""
    stall = RobustTermination(MultiObjectiveSpaceTermination(tol=ftol, only_feas=True),
                              period=stall_generations)
    return TerminationCollection(MaximumGenerationTermination(max_gen), stall)
