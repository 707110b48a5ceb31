"""Sub-problem solvers of the ATC driver: any OpenMDAO driver, behind one small interface.

A :class:`SubSolver` tells the ATC driver how many population rows an element's sub-problem
model needs (:attr:`SubSolver.vec_size`), builds the OpenMDAO driver that solves it
(:meth:`SubSolver.make_driver`), prepares it before each solve with the seed of that element
and iteration and the warm start (:meth:`SubSolver.prepare`) and reads the best design back
(:meth:`SubSolver.best_row`). The ATC driver always puts the previous design of the element
into every population row before a solve, so a deterministic solver starts from there and a
population-based one can seed its initial population with it.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping

import numpy as np
import openmdao.api as om
from openmdao.core.driver import Driver


class SubSolver(ABC):
    """Base class: how the ATC driver drives an element's sub-problem."""

    name: str = "base"
    stochastic: bool = False

    @property
    def default_tolerances(self) -> dict[str, float]:
        """Convergence tolerances of the ATC driver's ``"auto"`` setting for this solver.

        Keys ``consistency``, ``change``, ``multiplier``, ``dual`` and ``objective`` (see
        :class:`~mdo_handling.atc.driver.ATCDriver`). The base values suit a deterministic
        solver that solves each sub-problem to high accuracy.
        """
        return {"consistency": 1e-4, "change": 1e-4, "multiplier": 1e-2, "dual": 1e-3,
                "objective": 1e-3}

    @property
    def default_patience(self) -> int:
        """Consecutive outer iterations the ATC criteria must hold on (``patience='auto'``)."""
        return 2 if self.stochastic else 1

    @property
    def vec_size(self) -> int:
        """Population rows of a sub-problem's model (1 unless the solver is vectorized)."""
        return 1

    @property
    def counted_rows(self) -> int:
        """Designs one model run of a sub-problem counts as in the ATC's evaluation count:
        ``vec_size``, unless the rows of a run are shared over MPI ranks."""
        return self.vec_size

    @abstractmethod
    def make_driver(self) -> Driver:
        """Return a new OpenMDAO driver for one element's sub-problem."""

    @abstractmethod
    def prepare(self, driver: Driver, seed: int,
                warm_start: Mapping[str, np.ndarray]) -> None:
        """Configure ``driver`` before a solve (seed, warm start).

        Parameters
        ----------
        driver : openmdao.core.driver.Driver
            The driver returned by :meth:`make_driver` for this element.
        seed : int
            The seed of this element and iteration (logged by the ATC driver).
        warm_start : mapping
            The element's previous design, keyed by the sub-problem's design-variable names
            (``element.design.<name>``), each of shape ``(1, *shape)``.
        """

    def best_row(self, problem: om.Problem) -> int:
        """Return the population row holding the solver's best design (after a run)."""
        return 0


class GradientSubSolver(SubSolver):
    """A gradient-based SciPy method through OpenMDAO's ``ScipyOptimizeDriver``.

    Uses the analytic total derivatives of the sub-problem (the penalty's partials and the
    element's own), for smooth problems. Deterministic: the seed is ignored.

    Parameters
    ----------
    method : str
        A ``scipy.optimize.minimize`` method that OpenMDAO supports (``"SLSQP"`` handles the
        local constraints; ``"L-BFGS-B"`` bound constraints only).
    tol : float
        The method's tolerance.
    maxiter : int
        Maximum iterations per sub-problem solve.
    """

    name = "gradient"

    def __init__(self, method: str = "SLSQP", tol: float = 1e-10, maxiter: int = 200) -> None:
        self.method = method
        self.tol = tol
        self.maxiter = maxiter

    def make_driver(self) -> Driver:
        """Return a ``ScipyOptimizeDriver`` with this solver's settings."""
        return om.ScipyOptimizeDriver(optimizer=self.method, tol=self.tol, maxiter=self.maxiter,
                                      disp=False, singular_jac_behavior="ignore")

    def prepare(self, driver: Driver, seed: int,
                warm_start: Mapping[str, np.ndarray]) -> None:
        """Nothing to configure: SciPy starts from the design the ATC driver put in the model.

        The method is deterministic, so ``seed`` is not used (it is still logged).
        """


class GASubSolver(SubSolver):
    """The GA sub-driver (:class:`mdo_handling.ga.GADriver`) on each element's sub-problem.

    The sub-problem's model is built with ``vec_size = pop_size`` when ``vectorized`` (one
    model run per generation), otherwise with one row (one model run per individual).
    Before every solve the GA gets the seed of that element and iteration and, with
    ``warm_start``, the element's previous design as a member of its initial population (the
    GA samples the rest by Latin hypercube, keeping diversity). After the run the GA leaves
    its best design in every population row.

    Parameters
    ----------
    pop_size, max_gen : int
        Population size and generation limit of each sub-problem solve.
    vectorized : bool
        Evaluate a whole generation per model run.
    warm_start : bool
        Seed the initial population with the previous design of the element.
    carry_population : bool
        Start each solve from the final population of this element's previous solve (best
        first; the GA's ``warm_start_fraction`` of it, the rest sampled about the best), so
        that consecutive solves continue one search instead of restarting it (DESIGN.md §5:
        warm-start while keeping diversity). The first solve starts as ``warm_start`` says.
    **ga_options
        Any other :class:`~mdo_handling.ga.GADriver` option (``ftol``,
        ``stall_generations``, ``polish_method``, ``crossover_eta``, ...).
    """

    name = "ga"
    stochastic = True

    def __init__(self, pop_size: int = 40, max_gen: int = 60, vectorized: bool = True,
                 warm_start: bool = True, carry_population: bool = False,
                 **ga_options: object) -> None:
        self.pop_size = pop_size
        self.max_gen = max_gen
        self.vectorized = vectorized
        self.warm_start = warm_start
        self.carry_population = carry_population
        self.ga_options = {"disp": False, **ga_options}

    @property
    def default_tolerances(self) -> dict[str, float]:
        """Tolerances above the GA's noise floor (DESIGN.md §5).

        Without polish the GA's best design scatters by about 1e-2 between seeds on the
        analytic test problems (30-40 individuals, 40-60 generations), so consistency and
        its change are judged at 1e-2 and the relative multiplier/dual criteria at 2e-2. A
        local polish brings the scatter to about 1e-4: 5e-4, 5e-4, 1e-2 and 1e-3.
        """
        if self.ga_options.get("polish_method"):
            return {"consistency": 5e-4, "change": 5e-4, "multiplier": 1e-2, "dual": 1e-3,
                    "objective": 1e-3}
        return {"consistency": 1e-2, "change": 1e-2, "multiplier": 2e-2, "dual": 2e-2,
                "objective": 1e-2}

    def population_comm(self) -> object | None:
        """The MPI ranks sharing each generation: the communicator of the study unit being
        computed when the solver is vectorized, else None
        (:func:`mdo_handling.parallel.execution.population_comm`; one rank: no split)."""
        if not self.vectorized:
            return None
        from mdo_handling.parallel.execution import population_comm

        return population_comm()

    @property
    def vec_size(self) -> int:
        """``pop_size`` when vectorized (its share, ``ceil(pop_size / ranks)``, when the
        generations are split over MPI ranks), else 1."""
        if not self.vectorized:
            return 1
        from mdo_handling.parallel.execution import population_share

        return population_share(self.pop_size, self.population_comm())

    @property
    def counted_rows(self) -> int:
        """``pop_size`` when vectorized, else 1: the ranks sharing a generation together
        make the model runs of one rank, and count as it does."""
        return self.pop_size if self.vectorized else 1

    def make_driver(self) -> Driver:
        """Return a :class:`~mdo_handling.ga.GADriver` with this solver's settings (its
        generations split over the unit's MPI ranks, :meth:`population_comm`)."""
        from mdo_handling.ga import GADriver

        split = {"rows_per_run": self.vec_size,
                 "population_comm": self.population_comm()} if self.vectorized else {}
        return GADriver(pop_size=self.pop_size, max_gen=self.max_gen,
                        vectorized=self.vectorized, **split, **self.ga_options)

    def prepare(self, driver: Driver, seed: int,
                warm_start: Mapping[str, np.ndarray]) -> None:
        """Set the GA's seed and (with ``warm_start``) its initial population."""
        driver.options["seed"] = seed
        previous = getattr(driver, "ga_result", None)
        if self.carry_population and previous is not None:
            # the previous final population (driver-scaled genome, best first); its best is
            # the element's current design, since the other blocks of a BlockSubSolver move
            # only the other variables
            driver.options["initial_population"] = previous
        else:
            driver.options["initial_population"] = dict(warm_start) if self.warm_start else None


class BlockSubSolver(SubSolver):
    """Solve an element's sub-problem by blocks of variables (block-coordinate descent).

    One solve of element ``ij``'s sub-problem (Eq. 4) becomes, in this order:

    1. **Coordination-only targets** (a target with no input path: it enters only the
       penalties, like the knuckle points that two sibling elements share): the exact
       minimizer of ``sum_k v_k (t - r_k) + w_k^2 (t - r_k)^2`` over the ``k`` children
       tied to it, ``t = sum_k (2 w_k^2 r_k - v_k) / sum_k 2 w_k^2``, clipped to the bounds
       (no model evaluation).
    2. **Local variables** by ``local`` (e.g. the GA), with every target held.
    3. **Targets that enter the element's analysis** by ``targets`` (e.g. a bounded
       quasi-Newton step with batched forward differences), with the local variables held.

    A population-based solver then never samples targets at random: under a consistency
    penalty such samples cost far more than any local variable can win back, so a GA whose
    genome holds the targets barely improves even the local variables (DESIGN.md §7). The
    targets instead take the gradient step the objective and the penalties ask for. Blocks
    2 and 3 may be repeated (``sweeps``).

    Parameters
    ----------
    local : SubSolver
        Solver of the local variables (block 2).
    targets : SubSolver or None
        Solver of the analysis targets (block 3); ``None`` holds them (then only the
        multipliers and the children move them).
    sweeps : int
        Repetitions of blocks 2-3 per solve.
    """

    name = "block"

    def __init__(self, local: SubSolver, targets: SubSolver | None = None,
                 sweeps: int = 1) -> None:
        self.local = local
        self.targets = targets
        self.sweeps = int(sweeps)
        self.stochastic = local.stochastic or (targets is not None and targets.stochastic)

    @property
    def default_tolerances(self) -> dict[str, float]:
        """The local solver's tolerances (the noisier block decides the noise floor)."""
        return self.local.default_tolerances

    @property
    def vec_size(self) -> int:
        """Rows of the local block's sub-problem."""
        return self.local.vec_size

    @property
    def counted_rows(self) -> int:
        """The local block's count per model run."""
        return self.local.counted_rows

    def make_driver(self) -> Driver:
        """The local block's driver (the ATC driver builds one sub-problem per block)."""
        return self.local.make_driver()

    def prepare(self, driver: Driver, seed: int,
                warm_start: Mapping[str, np.ndarray]) -> None:
        """Delegated per block by the ATC driver."""
        self.local.prepare(driver, seed, warm_start)

    def blocks(self, element) -> list[tuple[str, SubSolver, tuple[str, ...]]]:
        """``(block name, solver, free variable names)`` of blocks 2-3 of ``element``.

        Blocks with no variable are left out.
        """
        local = tuple(v.name for v in element.local_vars)
        analysis = tuple(t.name for t in element.targets if t.path is not None)
        out = []
        if local:
            out.append(("local", self.local, local))
        if analysis and self.targets is not None:
            out.append(("targets", self.targets, analysis))
        return out * self.sweeps


def coordination_target(lower: np.ndarray, upper: np.ndarray,
                        terms: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> np.ndarray:
    """Exact minimizer of ``sum_k v_k (t - r_k) + w_k^2 (t - r_k)^2`` within the bounds.

    Parameters
    ----------
    lower, upper : numpy.ndarray
        Bounds of the target (entry-wise).
    terms : list of (r, v, w)
        Response, multiplier and weight of every link tied to the target.

    The penalty is a separable convex quadratic, so the entry-wise unconstrained minimizer
    ``sum_k (2 w_k^2 r_k - v_k) / sum_k 2 w_k^2`` clipped to the bounds is the bounded
    minimizer. Entries whose weights are all zero keep the mean response.
    """
    num = sum(2.0 * w * w * r - v for r, v, w in terms)
    den = sum(2.0 * w * w for _, _, w in terms)
    mean = sum(r for r, _, _ in terms) / len(terms)
    t = np.where(den > 0.0, num / np.where(den > 0.0, den, 1.0), mean)
    return np.clip(t, lower, upper)
