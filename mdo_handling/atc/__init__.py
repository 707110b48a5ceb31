"""Analytical target cascading (dissertation §3.1, §4.5, Eq. 3-4): hierarchy, AL penalty, driver.

Declare the hierarchy as data (:class:`Hierarchy` of :class:`Element` and :class:`Link`),
build the whole model with :class:`ATCModel`, and run it with :class:`ATCDriver` and a
sub-problem solver (:class:`GradientSubSolver`, or the GA sub-driver)::

    prob = om.Problem(ATCModel(hierarchy=h), driver=ATCDriver(subsolver=GradientSubSolver()))
    prob.setup()
    prob.run_driver()
    prob.driver.atc_result
"""

from mdo_handling.atc.driver import ATCDriver, ATCResult
from mdo_handling.atc.hierarchy import (
    Constraint,
    Element,
    Hierarchy,
    HierarchyError,
    Link,
    Response,
    Variable,
)
from mdo_handling.atc.model import ATCModel, ElementGroup, write_n2
from mdo_handling.atc.penalty import (
    ALPenaltyComp,
    al_penalty,
    update_multipliers,
    update_weights,
)
from mdo_handling.atc.solvers import (
    BlockSubSolver,
    GASubSolver,
    GradientSubSolver,
    SubSolver,
    coordination_target,
)

__all__ = [
    "ALPenaltyComp",
    "ATCDriver",
    "ATCModel",
    "ATCResult",
    "BlockSubSolver",
    "Constraint",
    "Element",
    "ElementGroup",
    "GASubSolver",
    "GradientSubSolver",
    "Hierarchy",
    "HierarchyError",
    "Link",
    "Response",
    "SubSolver",
    "Variable",
    "al_penalty",
    "coordination_target",
    "update_multipliers",
    "update_weights",
    "write_n2",
]
