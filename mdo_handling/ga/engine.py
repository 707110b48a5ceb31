"""The generation loop of :class:`~mdo_handling.ga.driver.GADriver`: ask, evaluate, tell.

Two engines with one interface (``has_next``, ``ask``, ``tell``, ``pop_ids``, ``pop_x``,
``n_gen``):

* :class:`ArrayGA` (single objective) runs pymoo's GA on plain arrays. pymoo keeps each
  individual as an ``Individual`` object and every read or write of a population
  attribute loops over them in Python; for a generation of 100 that bookkeeping costs
  tens of milliseconds, while a vectorized model run of the whole generation costs about
  0.1 ms (measured in ``docs/performance.md``). The array engine keeps pymoo's operators
  and rules:

  - binary tournament as pymoo's ``TournamentSelection`` with ``comp_by_cv_and_fitness``
    draws it (pairs from random permutations of the population; if either is infeasible
    the smaller violation wins, else the smaller objective; ties by a coin);
  - pymoo's own SBX and polynomial-mutation kernels (``SBX._do``, ``PM._do``) on the
    parent arrays, crossover applied per mating with ``crossover_prob`` (pymoo's
    ``Crossover.do``), every offspring mutated (``PM(prob=1)``, per-variable
    ``prob_var``);
  - pymoo's duplicate rule (``DefaultDuplicateElimination``: Euclidean distance at most
    1e-16 to an earlier offspring or a current member), mating again until ``pop_size``
    distinct offspring exist or 100 matings were tried (pymoo's ``InfillCriterion``);
  - survival (mu + lambda) by (violation, objective) as pymoo's ``FitnessSurvival``, or
    generational keeping the ``n_elite`` best parents (MATLAB ``ga``'s elite count, §4.5).

* :class:`PymooEngine` (multi objective) drives a pymoo algorithm (NSGA-II, NSGA-III)
  through its ask-and-tell interface; its survivals (non-dominated sorting, crowding,
  niching) stay pymoo's.

Individuals are addressed by integer ids into the driver's
:class:`~mdo_handling.ga.archive.Archive`.
"""

from __future__ import annotations

import math

import numpy as np
from pymoo.problems.static import StaticProblem
from scipy.spatial.distance import cdist

DUPLICATE_EPS = 1e-16
"""pymoo's ``DefaultDuplicateElimination`` distance."""

MAX_MATINGS = 100
"""pymoo's ``InfillCriterion.n_max_iterations``."""


class AverageRelativeChange:
    """Stall rule of §4.5 for one objective.

    With ``b_g`` the best feasible fitness (driver-scaled objective, penalized when the
    penalty constraint handling is used) after generation ``g`` and ``S`` the stall
    generations, stop when

    ``(b_{g-S} - b_g) / (S * max(1, |b_g|)) <= tol``,

    i.e. the average per-generation change over the last ``S`` generations, relative to
    the current best (absolute below 1), is at most ``tol``. No stop before ``S + 1``
    generations or while no feasible design exists.
    """

    def __init__(self, tol: float, period: int):
        self.tol, self.period = float(tol), int(period)
        self.best: list[float] = []

    def update(self, best: float) -> bool:
        """Record the best feasible fitness of one generation; return True to stop."""
        self.best.append(float(best))
        if len(self.best) <= self.period:
            return False
        old, new = self.best[-1 - self.period], self.best[-1]
        if not (np.isfinite(old) and np.isfinite(new)):
            return False
        return (old - new) / (self.period * max(1.0, abs(new))) <= self.tol


def distinct_rows(X: np.ndarray, *others: np.ndarray) -> np.ndarray:
    """Rows of ``X`` that duplicate neither an earlier row of ``X`` nor a row of ``others``.

    pymoo's ``DefaultDuplicateElimination.do(pop, *others)``: Euclidean distance at most
    :data:`DUPLICATE_EPS` counts as a duplicate (one distance matrix against all rows; a
    row that duplicates only a dropped row is dropped too, as in pymoo, which compares
    with the earlier rows before dropping any).
    """
    if len(X) == 0:
        return X
    n = len(X)
    D = cdist(X, np.vstack([X, *others]))
    D[:, :n][np.triu(np.ones((n, n), dtype=bool))] = np.inf
    return X[~np.any(D <= DUPLICATE_EPS, axis=1)]


class ArrayGA:
    """pymoo's single-objective GA generation on arrays (see the module docstring).

    Parameters
    ----------
    problem : pymoo.core.problem.Problem
        Bounds ``xl``/``xu`` and ``n_var`` for the operators.
    pop_size : int
        Individuals kept per generation (offspring per generation likewise).
    crossover : pymoo.operators.crossover.sbx.SBX
        Crossover kernel (its ``_do`` on ``(2, n_matings, n_var)`` parents).
    crossover_prob : float
        Probability that a mating is crossed (else the children copy the parents).
    mutation : pymoo.operators.mutation.pm.PM
        Mutation kernel (its ``_do`` on offspring rows); applied to every offspring.
    eliminate_duplicates : bool
        Drop offspring equal to an earlier offspring or a current member.
    n_elite : int or None
        None: (mu + lambda) survival; ``e``: generational survival keeping ``e`` parents.
    max_gen : int
        Generations including the initial population.
    stall : AverageRelativeChange
        The stall rule.
    seed : int or None
        Seed of the engine's generator (selection, crossover, mutation draws).
    """

    def __init__(self, problem, pop_size: int, crossover, crossover_prob: float, mutation,
                 eliminate_duplicates: bool, n_elite: int | None, max_gen: int,
                 stall: AverageRelativeChange, seed: int | None):
        self.problem = problem
        self.pop_size = int(pop_size)
        self.crossover, self.crossover_prob = crossover, float(crossover_prob)
        self.mutation = mutation
        self.eliminate_duplicates = bool(eliminate_duplicates)
        self.n_elite = n_elite
        self.max_gen = int(max_gen)
        self.stall = stall
        self.rng = np.random.default_rng(seed)
        self.n_gen = 0
        self.stalled = False
        self.pop_x = np.zeros((0, problem.n_var))
        self.pop_ids = np.zeros(0, dtype=int)
        self._fit = np.zeros(0)
        self._cv = np.zeros(0)
        self._initial: np.ndarray | None = None
        self._asked: np.ndarray | None = None

    def set_initial(self, X0: np.ndarray) -> None:
        """Set the initial population (duplicates removed as pymoo's initialization does)."""
        X0 = np.asarray(X0, dtype=float)
        self._initial = distinct_rows(X0) if self.eliminate_duplicates else X0

    def has_next(self) -> bool:
        """Whether another generation runs (maximum generation count, stall rule)."""
        return self.n_gen < self.max_gen and not self.stalled

    def ask(self) -> np.ndarray:
        """Return the genome rows to evaluate next (the initial population, then offspring)."""
        if self.n_gen == 0:
            self._asked = self._initial
        else:
            self._asked = self._offspring(self.pop_size)
        return self._asked

    def tell(self, ids: np.ndarray, fitness: np.ndarray, cv: np.ndarray) -> None:
        """Take the evaluated rows of the last :meth:`ask` and form the next population.

        ``fitness`` is the objective the GA ranks by ``(n,)`` (penalized under the penalty
        handling), ``cv`` the violation it ranks by (``<= 0`` feasible).
        """
        X, ids = self._asked, np.asarray(ids, dtype=int)
        fitness, cv = np.asarray(fitness, float).ravel(), np.asarray(cv, float).ravel()
        if self.n_gen == 0:
            self.pop_x, self.pop_ids, self._fit, self._cv = X, ids, fitness, cv
        else:
            keep = self._survivors(fitness, cv)
            self.pop_x = np.vstack([self.pop_x, X])[keep]
            self.pop_ids = np.concatenate([self.pop_ids, ids])[keep]
            self._fit = np.concatenate([self._fit, fitness])[keep]
            self._cv = np.concatenate([self._cv, cv])[keep]
        self.n_gen += 1
        feasible = self._fit[self._cv <= 0.0]
        self.stalled = self.stall.update(feasible.min() if feasible.size else np.inf)

    # -----------------------------------------------------------------------------------
    def _survivors(self, fitness: np.ndarray, cv: np.ndarray) -> np.ndarray:
        """Indices into ``parents + offspring`` of the next population."""
        n_par, n = len(self._fit), self.pop_size
        F = np.concatenate([self._fit, fitness])
        CV = np.concatenate([self._cv, cv])
        if self.n_elite is None:
            return np.lexsort([F, CV])[:n]
        parents = np.lexsort([self._fit, self._cv])
        offspring = n_par + np.lexsort([fitness, cv])
        n_elite = min(self.n_elite, n)
        keep = np.concatenate([parents[:n_elite], offspring[: n - n_elite]])
        if len(keep) < n:
            keep = np.concatenate([keep, parents[n_elite: n_elite + n - len(keep)]])
        return keep

    def _tournament(self, n_select: int) -> np.ndarray:
        """Binary tournament winners, ``(n_select, 2)`` indices into the population."""
        n = len(self.pop_x)
        n_random = n_select * 2 * 2
        perms = [self.rng.permutation(n) for _ in range(math.ceil(n_random / n))]
        a, b = np.concatenate(perms)[:n_random].reshape(-1, 2).T
        cv, f = self._cv, self._fit
        infeasible = (cv[a] > 0.0) | (cv[b] > 0.0)
        va = np.where(infeasible, cv[a], f[a])
        vb = np.where(infeasible, cv[b], f[b])
        coin = self.rng.random(a.size) < 0.5
        winner = np.where(va < vb, a, np.where(vb < va, b, np.where(coin, a, b)))
        return winner.reshape(n_select, 2)

    def _mate(self, n_offsprings: int) -> np.ndarray:
        """Offspring rows of tournament selection, SBX and polynomial mutation."""
        n_matings = math.ceil(n_offsprings / 2)
        parents = self.pop_x[self._tournament(n_matings)].swapaxes(0, 1)  # (2, m, n_var)
        children = parents.copy()
        cross = self.rng.random(n_matings) < self.crossover_prob
        if cross.any():
            Q = self.crossover._do(self.problem, parents, random_state=self.rng)
            children[:, cross] = Q[:, cross]
        children = children.reshape(-1, parents.shape[-1])
        return self.mutation._do(self.problem, children, random_state=self.rng)

    def _offspring(self, n: int) -> np.ndarray:
        """``n`` offspring (fewer if no distinct ones appear within 100 matings)."""
        off = np.zeros((0, self.problem.n_var))
        for _ in range(MAX_MATINGS):
            if len(off) >= n:
                break
            # a tenth more than missing, so that the few duplicates rarely cost another round
            new = self._mate(math.ceil(1.1 * (n - len(off))))
            if self.eliminate_duplicates:
                new = distinct_rows(new, self.pop_x, off)
            off = np.vstack([off, new[: n - len(off)]])
        return off


class PymooEngine:
    """A pymoo algorithm (set up) driven by ask and tell with the driver's evaluations.

    Parameters
    ----------
    algorithm : pymoo.core.algorithm.Algorithm
        Set-up algorithm (``algorithm.setup(problem, termination=..., seed=...)`` done).
    problem : pymoo.core.problem.Problem
        The problem it was set up with.
    """

    def __init__(self, algorithm, problem):
        self.algorithm, self.problem = algorithm, problem
        self._asked = None
        self.n_gen = 0
        self.pop_x = np.zeros((0, problem.n_var))
        self.pop_ids = np.zeros(0, dtype=int)

    def has_next(self) -> bool:
        """pymoo's own termination test."""
        return self.algorithm.has_next()

    def ask(self) -> np.ndarray:
        """Return the genome rows pymoo asks to evaluate."""
        self._asked = self.algorithm.ask()
        return self._asked.get("X")

    def tell(self, ids: np.ndarray, F: np.ndarray, G: np.ndarray | None = None,
             H: np.ndarray | None = None) -> None:
        """Hand pymoo the objectives ``F`` and constraints ``G <= 0``, ``H = 0`` of the asked
        rows, tagged with their archive ids."""
        pop = self._asked
        kwargs = {"F": F} if G is None else {"F": F, "G": G, "H": H}
        self.algorithm.evaluator.eval(StaticProblem(self.problem, **kwargs), pop)
        pop.set("ga_id", np.asarray(ids, dtype=int))
        self.algorithm.tell(infills=pop)
        self.n_gen += 1
        self.pop_x = self.algorithm.pop.get("X")
        self.pop_ids = np.asarray(self.algorithm.pop.get("ga_id"), dtype=int).ravel()
