"""Block-coordinate sub-problem solves (``BlockSubSolver``) against independent optima.

* The closed-form coordination target against a numerical minimization of the same
  penalty (scipy, bounded).
* ATC with the GA over the top's local variables and a gradient step on its targets,
  on the quadratic problem whose shared variable is a pure coordination target, against
  the all-in-one optimum computed with BFGS (tests/atc_problems.py).
"""

import numpy as np
import openmdao.api as om
import pytest
from scipy.optimize import minimize_scalar

from mdo_handling.atc import (
    ATCDriver,
    ATCModel,
    BlockSubSolver,
    GASubSolver,
    GradientSubSolver,
    coordination_target,
)
from tests.atc_problems import (
    quadratic_coordination_all_in_one,
    quadratic_coordination_hierarchy,
    quadratic_design,
)

pytestmark = [pytest.mark.filterwarnings("ignore::UserWarning"),
              pytest.mark.filterwarnings("ignore::RuntimeWarning")]


@pytest.mark.parametrize("bounds", [(-5.0, 5.0), (-5.0, 0.1)])
def test_coordination_target_is_the_bounded_minimizer(bounds):
    rng = np.random.default_rng(3)
    terms = [(rng.normal(size=4), rng.normal(size=4), rng.uniform(0.5, 2.0, size=4))
             for _ in range(3)]
    t = coordination_target(np.full(4, bounds[0]), np.full(4, bounds[1]), terms)
    for i in range(4):
        def pen(x, i=i):
            return sum(v[i] * (x - r[i]) + (w[i] * (x - r[i])) ** 2 for r, v, w in terms)
        ref = minimize_scalar(pen, bounds=bounds, method="bounded",
                              options={"xatol": 1e-12}).x
        assert t[i] == pytest.approx(ref, abs=1e-7)


def run(hierarchy, **options):
    prob = om.Problem(ATCModel(hierarchy=hierarchy), reports=False)
    prob.driver = ATCDriver(**options)
    prob.setup()
    prob.run_driver()
    return prob.driver.atc_result


def test_block_solver_matches_all_in_one_with_coordination_target():
    x_star, f_star = quadratic_coordination_all_in_one()
    local = GASubSolver(pop_size=16, max_gen=15, polish_method="SLSQP", polish_maxiter=50)
    step = GASubSolver(pop_size=3, max_gen=1, polish_method="L-BFGS-B", polish_maxiter=50,
                       warm_start_radius=0.0)
    res = run(quadratic_coordination_hierarchy(),
              subsolver=GradientSubSolver(),
              element_subsolvers={"top": BlockSubSolver(local=local, targets=step)},
              max_iter=60, initial_weight=1.0, seed=2)
    assert res.converged
    assert quadratic_design(res) == pytest.approx(x_star, abs=2e-3)
    assert res.objective == pytest.approx(f_star, rel=1e-3)
    # the coordination target lies between the two copies (closed form, no evaluations)
    top_solves = [r for r in res.solve_log if r.element == "top"]
    assert all(r.evaluations > 0 for r in top_solves)
    assert res.design["a"]["s"] == pytest.approx(res.design["top"]["s"], abs=1e-3)
    assert res.design["b"]["s"] == pytest.approx(res.design["top"]["s"], abs=1e-3)


def test_block_solver_blocks_leave_out_empty_ones():
    h = quadratic_coordination_hierarchy()
    solver = BlockSubSolver(local=GASubSolver(), targets=GASubSolver(), sweeps=2)
    blocks = solver.blocks(h["top"])
    assert [(b, free) for b, _, free in blocks] == [("local", ("x0",)), ("targets", ("a", "b")),
                                                    ("local", ("x0",)), ("targets", ("a", "b"))]
    child = BlockSubSolver(local=GASubSolver())
    assert child.blocks(h["a"]) == [("local", child.local, ("u", "s"))]
    # without a target solver the targets are held (only the local block runs)
    assert [b for b, _, _ in BlockSubSolver(local=GASubSolver()).blocks(h["top"])] == ["local"]
