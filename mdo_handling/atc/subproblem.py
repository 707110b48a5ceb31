"""The sub-problem of one ATC element as its own OpenMDAO Problem (Eq. 4).

Sub-problem of element ``ij``::

    min_{x_ij, t_(i+1)k}  f_ij(x_ij, t) + pi(t_ij - r_ij) + sum_k pi(t_(i+1)k - r_(i+1)k)
    s.t.                  g_ij <= 0, h_ij = 0

with the parent's target ``t_ij``, the children's responses ``r_(i+1)k`` and the multipliers
and weights of every link held fixed (set by the ATC driver before each solve). The model is
``element`` (an :class:`~mdo_handling.atc.model.ElementGroup`) and ``atc`` (an
:class:`~mdo_handling.atc.penalty.ALPenaltyComp` over the links the element touches). The
design variables are ``element.design.<name>``, the objective is ``atc.objective``, so any
OpenMDAO driver solves it; the :mod:`~mdo_handling.atc.solvers` choose and configure it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import openmdao.api as om
from openmdao.core.driver import Driver

from mdo_handling.atc.hierarchy import Element, Hierarchy
from mdo_handling.atc.model import ElementGroup
from mdo_handling.atc.penalty import ALPenaltyComp
from mdo_handling.om_reports import problem_reports
from mdo_handling.parallel.execution import problem_comm


@dataclass
class SolveRecord:
    """Cost and outcome of one sub-problem solve."""

    element: str
    iteration: int
    inner: int
    seed: int
    evaluations: int
    gradient_evaluations: int
    objective: float
    penalized_objective: float
    success: bool


class ElementSubproblem:
    """Build, parameterize and solve one element's sub-problem.

    Parameters
    ----------
    hierarchy : Hierarchy
        The hierarchy the element belongs to.
    element : Element
        The element.
    vec_size : int
        Population rows of the sub-problem's model (1 for gradient solvers, the population
        size for a vectorized GA).
    driver : om.Driver
        The driver that solves it.
    free : sequence of str, optional
        Names of the element's variables that are design variables of this sub-problem
        (default: all); the others are held at the values :meth:`set_design` puts in.
    counted_rows : int, optional
        Designs one model run counts as in :attr:`counts` (default ``vec_size``; the
        population size when MPI ranks share each run's rows).
    """

    def __init__(self, hierarchy: Hierarchy, element: Element, vec_size: int,
                 driver: Driver, free: Sequence[str] | None = None,
                 counted_rows: int | None = None) -> None:
        self.element = element
        self.vec_size = vec_size
        self.counted_rows = vec_size if counted_rows is None else int(counted_rows)
        self.free = tuple(v.name for v in element.variables) if free is None else tuple(free)
        self.up = hierarchy.links_to_parent(element.name)
        self.down = hierarchy.links_to_children(element.name)
        links = [(lk.name, element.response(lk.response).dims,
                  element.response(lk.response).units) for lk in self.up]
        links += [(lk.name, element.variable(lk.target).dims, element.variable(lk.target).units)
                  for lk in self.down]

        model = om.Group()
        model.add_subsystem("element", ElementGroup(element=element, vec_size=vec_size))
        objectives = ["self"] if element.objective is not None else []
        model.add_subsystem("atc", ALPenaltyComp(vec_size=vec_size, links=links,
                                                   objectives=objectives))
        if element.objective is not None:
            model.connect(f"element.analysis.{element.objective}", "atc.f__self")
        for lk in self.up:
            model.connect(f"element.analysis.{element.response(lk.response).path}",
                          f"atc.r__{lk.name}")
        for lk in self.down:
            model.connect(f"element.design.{lk.target}", f"atc.t__{lk.name}")
        for var in element.variables:
            if var.name not in self.free:
                continue
            shape = (vec_size, *var.dims)
            model.add_design_var(f"element.design.{var.name}",
                                 lower=np.broadcast_to(var.array(var.lower), shape),
                                 upper=np.broadcast_to(var.array(var.upper), shape),
                                 units=var.units)
        for con in element.constraints:
            model.add_constraint(f"element.analysis.{con.path}", lower=con.lower,
                                 upper=con.upper, equals=con.equals, units=con.units)
        model.add_objective("atc.objective")

        self.problem = om.Problem(model, driver=driver, reports=problem_reports(),
                                  comm=problem_comm())
        self.problem.setup()
        self.problem.final_setup()
        self.penalty = model.atc

    # -- parameters ------------------------------------------------------------------------
    def set_coordination(self, targets: Mapping[str, np.ndarray],
                         responses: Mapping[str, np.ndarray],
                         multipliers: Mapping[str, np.ndarray],
                         weights: Mapping[str, np.ndarray]) -> None:
        """Fix the parent's targets, children's responses, multipliers and weights.

        ``targets`` and ``responses`` are keyed by link name (only the links of this element
        are read); values have the shape of one design.
        """
        N = self.vec_size
        p = self.problem
        for lk in self.up:
            p.set_val(f"atc.t__{lk.name}", np.broadcast_to(targets[lk.name],
                                                           (N, *np.shape(targets[lk.name]))))
        for lk in self.down:
            p.set_val(f"atc.r__{lk.name}", np.broadcast_to(
                responses[lk.name], (N, *np.shape(responses[lk.name]))))
        for lk in (*self.up, *self.down):
            p.set_val(f"atc.v__{lk.name}", multipliers[lk.name])
            p.set_val(f"atc.w__{lk.name}", weights[lk.name])

    def set_design(self, design: Mapping[str, np.ndarray]) -> None:
        """Put one design (every row of the population) into the sub-problem's variables."""
        for var in self.element.variables:
            value = var.array(design[var.name])
            self.problem.set_val(f"element.design.{var.name}",
                                 np.broadcast_to(value, (self.vec_size, *var.dims)))

    def design(self, row: int = 0) -> dict[str, np.ndarray]:
        """Return the design held in population row ``row``."""
        return {var.name: np.array(self.problem.get_val(f"element.design.{var.name}")[row])
                for var in self.element.variables}

    def responses(self, row: int = 0) -> dict[str, np.ndarray]:
        """Return the responses to the parent, keyed by link name, of population row ``row``."""
        out = {}
        for lk in self.up:
            resp = self.element.response(lk.response)
            value = self.problem.get_val(f"element.analysis.{resp.path}", units=resp.units)
            out[lk.name] = np.reshape(value[row], resp.dims).copy()
        return out

    def objective(self, row: int = 0) -> tuple[float, float]:
        """Return ``(f_ij, f_ij + penalties)`` of population row ``row``."""
        total = float(self.problem.get_val("atc.objective")[row])
        return total - float(self.problem.get_val("atc.penalty")[row]), total

    @property
    def counts(self) -> tuple[int, int]:
        """Model evaluations (population rows computed, ``counted_rows`` per model run) and
        gradient evaluations so far."""
        runs = self.penalty.evaluations // self.vec_size
        return runs * self.counted_rows, self.penalty.gradient_evaluations

