"""GADriver on single-objective problems with known optima (closed forms in the tests)."""

import itertools

import numpy as np
import openmdao.api as om
import pytest

from mdo_handling.ga import GADriver, run_ga
from mdo_handling.ga.analytic import make_problem


def _rastrigin_closed_form(x):
    x = np.atleast_2d(x)
    return 10.0 * x.shape[1] + np.sum(x**2 - 10.0 * np.cos(2.0 * np.pi * x), axis=1)


def _run(kind, pop=40, gen=60, seed=0, vectorized=True, n_var=2, **opts):
    drv = GADriver(vectorized=vectorized, pop_size=pop, max_gen=gen, seed=seed, disp=False,
                   **opts)
    prob = make_problem(kind, drv, vec_size=pop if vectorized else 1, n_var=n_var)
    prob.run_driver()
    return prob, drv.ga_result


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_rastrigin_5d_reaches_global_optimum(seed):
    # Global minimum f = 0 at x = 0; the nearest local minima (x_i = +-1) have f ~ 1.
    prob, res = _run("rastrigin", pop=80, gen=200, seed=seed, n_var=5)
    x = res.best_design["p.x"]
    assert res.best_f[0] < 5e-3
    assert np.max(np.abs(x)) < 0.01
    assert res.best_objectives["p.f"][0, 0] == pytest.approx(_rastrigin_closed_form(x)[0])
    # the model is left at the best design, broadcast over the population rows
    assert np.allclose(prob.get_val("p.x"), x)


def test_rastrigin_polish_refines_to_optimum():
    _, res = _run("rastrigin", pop=80, gen=200, seed=3, n_var=5, polish_method="L-BFGS-B")
    assert res.polish["accepted"] and res.polish["f_after"] < res.polish["f_before"]
    assert res.best_f[0] < 1e-8
    assert np.max(np.abs(res.best_design["p.x"])) < 1e-5


def test_constrained_quadratic_feasible_optimum():
    # min x0^2 + x1^2 s.t. x0 + x1 >= 1: KKT gives x = (1/2, 1/2), f = 1/2.
    _, res = _run("quadratic_cut", pop=50, gen=100, seed=1)
    assert res.feasible
    assert res.best_constraints["p.g"][0, 0] >= 1.0 - 1e-6
    assert res.best_f[0] == pytest.approx(0.5, abs=1e-3)
    assert np.allclose(res.best_design["p.x"], 0.5, atol=0.02)


def test_penalty_constraint_handling_also_feasible():
    _, res = _run("quadratic_cut", pop=50, gen=100, seed=2, constraint_handling="penalty")
    assert res.feasible and res.best_f[0] == pytest.approx(0.5, abs=1e-3)


def test_equality_constrained_with_slsqp_polish():
    # Bracken & McCormick: x = ((sqrt(7) - 1)/2, (sqrt(7) + 1)/4), f = 1.3934651.
    x_star = np.array([(np.sqrt(7.0) - 1.0) / 2.0, (np.sqrt(7.0) + 1.0) / 4.0])
    f_star = (x_star[0] - 2.0) ** 2 + (x_star[1] - 1.0) ** 2
    _, res = _run("bracken_mccormick", pop=50, gen=60, seed=1, polish_method="SLSQP")
    assert res.feasible and res.polish["accepted"]
    assert res.best_f[0] == pytest.approx(f_star, abs=1e-6)
    assert np.allclose(res.best_design["p.x"][0], x_star, atol=1e-5)
    assert abs(res.best_constraints["p.h"][0, 0]) < 1e-6


def test_polish_rejected_when_end_point_infeasible():
    # Nelder-Mead sees only the bounds and walks to the unconstrained minimum (0, 0),
    # which violates x0 + x1 >= 1: the GA's design must be kept.
    _, res = _run("quadratic_cut", pop=30, gen=30, seed=4, polish_method="Nelder-Mead")
    assert not res.polish["accepted"] and not res.polish["feasible"]
    assert res.polish["f_after"] < res.polish["f_before"]
    assert res.feasible and res.best_f[0] == pytest.approx(res.polish["f_before"])


def test_same_seed_bitwise_identical_different_seeds_within_tolerance():
    _, a = _run("rastrigin", pop=40, gen=40, seed=11, n_var=3)
    _, b = _run("rastrigin", pop=40, gen=40, seed=11, n_var=3)
    _, c = _run("rastrigin", pop=40, gen=40, seed=12, n_var=3)
    assert np.array_equal(a.population_x, b.population_x)
    assert np.array_equal(a.best_design["p.x"], b.best_design["p.x"])
    assert a.history == b.history
    assert not np.array_equal(a.population_x, c.population_x)
    assert abs(a.best_f[0] - c.best_f[0]) < 0.05


def test_vectorized_and_per_individual_give_same_result():
    pv, v = _run("quadratic_cut", pop=16, gen=8, seed=5, vectorized=True)
    _ps, s = _run("quadratic_cut", pop=16, gen=8, seed=5, vectorized=False)
    assert np.array_equal(v.population_x, s.population_x)
    assert v.history == s.history
    assert v.n_evaluations == s.n_evaluations
    # one model run per generation versus one per individual (+ the final state run)
    assert v.n_model_runs == v.n_generations + 1
    assert s.n_model_runs == s.n_evaluations + 1
    assert pv.model.p.n_evaluated == 16 * v.n_model_runs


def test_generational_elitism_keeps_best_parents():
    _, res = _run("quadratic_cut", pop=30, gen=40, seed=6, elite_count=2)
    best = [h["best"] for h in res.history if h["best_cv"] == 0.0]
    # with elites carried over the best feasible objective never gets worse
    assert all(b1 <= b0 + 1e-15 for b0, b1 in itertools.pairwise(best))
    assert res.best_f[0] == pytest.approx(0.5, abs=2e-2)


def test_stall_criterion_stops_before_max_gen():
    S, tol = 10, 1e-3
    _, res = _run("quadratic_cut", pop=30, gen=500, seed=0, ftol=tol, stall_generations=S)
    assert res.stop_reason == "stall" and S < res.n_generations < 500
    best = [h["best"] for h in res.history]

    def avg_rel_change(g):  # §4.5 rule on 0-based generation index g
        return (best[g - S] - best[g]) / (S * max(1.0, abs(best[g])))

    # the rule holds at the stopping generation and at no earlier one
    assert avg_rel_change(len(best) - 1) <= tol
    assert all(avg_rel_change(g) > tol for g in range(S, len(best) - 1))


def test_run_ga_warm_start_keeps_best_and_diversity():
    drv = GADriver(vectorized=True, pop_size=20, max_gen=15, seed=0, disp=False)
    prob = make_problem("quadratic_cut", drv, vec_size=20)
    first = run_ga(prob, seed=3)
    second = run_ga(prob, seed=4, initial_population=first, max_gen=1)
    # generation 1 of the warm run already contains the previous best ...
    assert second.history[0]["best"] == pytest.approx(first.best_f[0])
    # ... and half of the population is fresh Latin-hypercube samples
    assert len(np.unique(second.population_x, axis=0)) > 10
    assert second.seed == 4


def test_warm_start_from_design_dict_in_model_units():
    drv = GADriver(vectorized=True, pop_size=10, max_gen=1, seed=0, disp=False)
    prob = make_problem("quadratic_cut", drv, vec_size=10)
    res = run_ga(prob, initial_population={"p.x": np.array([[0.5, 0.5]])})
    assert res.best_f[0] == pytest.approx(0.5, abs=1e-12)


def test_warm_start_radius_samples_the_population_about_the_warm_row():
    """Rows after the warm start lie in the box of half-width r * range about it."""
    drv = GADriver(vectorized=True, pop_size=20, max_gen=1, seed=0, disp=False,
                   warm_start_radius=0.1)
    prob = make_problem("quadratic_cut", drv, vec_size=20)
    lower, upper = -2.0, 2.0  # the bounds of make_problem("quadratic_cut")
    warm = np.array([[0.5, 0.7]])
    res = run_ga(prob, initial_population={"p.x": warm})
    X = res.population_x
    half = 0.1 * (upper - lower)
    assert np.all(X >= np.maximum(lower, warm - half) - 1e-12)
    assert np.all(X <= np.minimum(upper, warm + half) + 1e-12)
    assert len(np.unique(X, axis=0)) == 20  # still a Latin hypercube, not copies
    # without the radius the same seed spreads over the whole box
    wide = run_ga(make_problem("quadratic_cut", GADriver(
        vectorized=True, pop_size=20, max_gen=1, seed=0, disp=False), vec_size=20),
        initial_population={"p.x": warm})
    assert np.ptp(wide.population_x[:, 0]) > 4 * np.ptp(X[:, 0])


def test_array_duplicate_rule_is_pymoos():
    """engine.distinct_rows keeps exactly the rows pymoo's DefaultDuplicateElimination keeps."""
    from pymoo.core.duplicate import DefaultDuplicateElimination
    from pymoo.core.population import Population

    from mdo_handling.ga.engine import distinct_rows

    rng = np.random.default_rng(0)
    X = rng.uniform(-1.0, 1.0, (30, 3))
    X[[4, 9, 17]] = X[2]  # repeats of an earlier row
    parents = rng.uniform(-1.0, 1.0, (20, 3))
    parents[5] = X[11]  # an offspring equal to a parent
    kept = distinct_rows(X, parents)
    expected = DefaultDuplicateElimination().do(Population.new(X=X), Population.new(X=parents))
    np.testing.assert_array_equal(kept, expected.get("X"))
    assert len(kept) == 26


def _rosenbrock_problem(driver, pop: int, scaler: float):
    """Rosenbrock (minimum 0 at (1, 1)) as a population ExecComp, objective times ``scaler``."""
    import openmdao.api as om

    prob = om.Problem(reports=False)
    prob.model.add_subsystem("p", om.ExecComp(
        "f = (1 - x0)**2 + 100 * (x1 - x0**2)**2", f={"shape": (pop,)},
        x0={"shape": (pop,)}, x1={"shape": (pop,)}, has_diag_partials=True))
    for name in ("p.x0", "p.x1"):
        prob.model.add_design_var(name, lower=-2.0, upper=2.0)
    prob.model.add_objective("p.f", scaler=scaler)
    prob.driver = driver
    prob.setup()
    return prob


@pytest.mark.parametrize("relative_ftol", [None, 1e-12])
def test_polish_relative_ftol_stops_independently_of_the_objective_size(relative_ftol):
    """SLSQP's ftol (1e-6) is absolute: on an objective of size 1e-7 it stops after its
    first step, far from Rosenbrock's minimum (1, 1); with ``polish_relative_ftol`` it
    minimizes f / |f of the GA's best| and reaches it, as it does unscaled."""
    pop = 16
    ends = {}
    for scaler in (1.0, 1e-7):
        drv = GADriver(vectorized=True, pop_size=pop, max_gen=5, seed=2, disp=False,
                       polish_method="SLSQP", polish_maxiter=200,
                       polish_relative_ftol=relative_ftol)
        prob = _rosenbrock_problem(drv, pop, scaler)
        prob.run_driver()
        x = np.array([drv.ga_result.best_design[n][0] for n in ("p.x0", "p.x1")])
        ends[scaler] = np.max(np.abs(x - 1.0))
    assert ends[1.0] < 1e-3
    if relative_ftol is None:
        assert ends[1e-7] > 0.05
    else:
        assert ends[1e-7] < 1e-3


# the bounds of four of the vehicle element's level-1 variables (steering ratio, relaxation
# length, tire a3, a damper), a coupled quadratic bowl with its minimum inside them
SCALED_XL = np.array([0.3, 13.3, 1936.0, 100.0])
SCALED_XU = np.array([0.8, 39.9, 2904.0, 450.0])
SCALED_OPT = np.array([0.62, 31.0, 2250.0, 180.0])
SCALED_HESSIAN = np.array([[1.0, 0.3, 0.0, 0.0], [0.3, 1.0, 0.2, 0.0],
                           [0.0, 0.2, 1.0, 0.4], [0.0, 0.0, 0.4, 1.0]])


def _bowl(x):
    """``d A d``, ``d = (x - x*) / (xu - xl)``: the range-normalized quadratic, f* = 0."""
    d = (np.atleast_2d(x) - SCALED_OPT) / (SCALED_XU - SCALED_XL)
    return np.einsum("ni,ij,nj->n", d, SCALED_HESSIAN, d)


class _BowlComp(om.ExplicitComponent):
    def initialize(self):
        self.options.declare("vec_size", types=int)

    def setup(self):
        n = self.options["vec_size"]
        self.add_input("x", np.tile(SCALED_OPT, (n, 1)))
        self.add_output("f", np.zeros(n))
        self.declare_partials("f", "x", rows=np.repeat(np.arange(n), 4),
                              cols=np.arange(4 * n))

    def compute(self, inputs, outputs):
        outputs["f"] = _bowl(inputs["x"])

    def compute_partials(self, inputs, partials):
        span = SCALED_XU - SCALED_XL
        d = (inputs["x"] - SCALED_OPT) / span
        partials["f", "x"] = (2.0 * d @ SCALED_HESSIAN / span).ravel()


def _bowl_polish(scaling: str):
    pop = 8
    drv = GADriver(vectorized=True, pop_size=pop, max_gen=2, seed=5, disp=False,
                   polish_method="SLSQP", polish_maxiter=20, polish_scaling=scaling)
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("p", _BowlComp(vec_size=pop))
    prob.model.add_design_var("p.x", lower=np.tile(SCALED_XL, (pop, 1)),
                              upper=np.tile(SCALED_XU, (pop, 1)))
    prob.model.add_objective("p.f")
    prob.driver = drv
    prob.setup()
    prob.run_driver()
    return drv.ga_result


def test_polish_scaling_bounds_reaches_the_optimum_the_raw_variables_miss():
    """A GA of two generations leaves the design far from the bowl's minimum. With
    ``polish_scaling="bounds"`` SLSQP polishes it to the closed-form minimum (within its
    absolute ftol of 1e-6) in 20 iterations; on the raw variables (spans 0.5 to 968, the
    default) it stops, "successfully", at f = 0.011 from the same GA design. SciPy's SLSQP
    beside it, from one start with the same forward differences, does the same."""
    from scipy.optimize import minimize

    from mdo_handling.ga.polish import UnitBox

    raw, unit = _bowl_polish("none"), _bowl_polish("bounds")
    assert raw.polish["f_before"] == unit.polish["f_before"] > 1e-3  # the same GA
    assert raw.best_f[0] > 1e-3
    assert unit.polish["accepted"] and unit.best_f[0] < 1e-6
    assert np.allclose(unit.best_design["p.x"][0], SCALED_OPT,
                       rtol=0.0, atol=1e-3 * float(np.max(SCALED_XU - SCALED_XL)))

    def gradient(x, h=1e-6):  # the polish's forward differences
        step = h * np.maximum(1.0, np.abs(x))
        return (_bowl(x + np.diag(step)) - _bowl(x)[0]) / step

    x0 = np.array([0.5, 20.0, 2800.0, 400.0])
    ends = {}
    for scaled in (False, True):
        box = UnitBox(SCALED_XL, SCALED_XU, scaled=scaled)
        res = minimize(lambda s, b=box: _bowl(b.to_x(s))[0], box.to_s(x0),
                       jac=lambda s, b=box: b.gradient(gradient(b.to_x(s))),
                       method="SLSQP", bounds=box.bounds, options={"maxiter": 20})
        assert res.success
        ends[scaled] = res.fun
    assert ends[False] > 1e-3 and ends[True] < 1e-8


def test_unit_box_maps_the_bounds_onto_0_1_and_holds_a_fixed_variable():
    from mdo_handling.ga.polish import UnitBox

    box = UnitBox([0.3, -2.0, 5.0], [0.8, 2.0, 5.0])
    assert np.allclose(box.to_x([0.0, 0.0, 0.0]), [0.3, -2.0, 5.0])
    assert np.allclose(box.to_x([1.0, 0.75, 0.0]), [0.8, 1.0, 5.0])
    assert np.allclose(box.to_s(box.to_x([0.2, 0.4, 0.0])), [0.2, 0.4, 0.0])
    assert list(box.bounds.lb) == [0.0, 0.0, 0.0] and list(box.bounds.ub) == [1.0, 1.0, 0.0]
    raw = UnitBox([0.3, -2.0], [0.8, 2.0], scaled=False)  # the identity on the raw variables
    assert np.array_equal(raw.to_x([0.5, 1.5]), [0.5, 1.5])
    assert list(raw.bounds.lb) == [0.3, -2.0] and list(raw.bounds.ub) == [0.8, 2.0]


def test_an_unknown_polish_scaling_is_refused_naming_the_choices():
    with pytest.raises(ValueError, match="polish_scaling"):
        GADriver(polish_scaling="log")
