"""ATC on analytic hierarchical problems against their all-in-one optima (computed here).

Tolerances: the gradient sub-solver reaches the all-in-one design within 2e-3 (every design
entry) and the objective within 1e-3 relative; the GA sub-solver without polish within 3e-2
(its noise floor with 30 individuals x 40 generations); the GA with a SLSQP polish within
2e-3 / 1e-3 like the gradient solver. The GA runs use the driver's "auto" tolerances, which
the GA sub-solver sets above its noise floor (1e-2, or 5e-4 with polish; DESIGN.md §5).
"""

import json
from dataclasses import replace

import numpy as np
import openmdao.api as om
import pytest

from mdo_handling.atc import (
    ATCDriver,
    ATCModel,
    GASubSolver,
    GradientSubSolver,
    Hierarchy,
    write_n2,
)
from mdo_handling.atc.history import read_history_csv
from mdo_handling.reporting.atc_figures import plot_atc_convergence
from tests.atc_problems import (
    chain_all_in_one,
    chain_hierarchy,
    creep_hierarchy,
    drift_hierarchy,
    geometric_all_in_one,
    geometric_design,
    geometric_hierarchy,
    quadratic_all_in_one,
    quadratic_design,
    quadratic_hierarchy,
)

pytestmark = [pytest.mark.filterwarnings("ignore::UserWarning"),
              pytest.mark.filterwarnings("ignore::RuntimeWarning")]


def run_atc(hierarchy, recorder=None, **options):
    prob = om.Problem(ATCModel(hierarchy=hierarchy), reports=False)
    prob.driver = ATCDriver(**options)
    if recorder is not None:
        prob.driver.add_recorder(recorder)
    prob.setup()
    prob.run_driver()
    return prob, prob.driver.atc_result


@pytest.fixture(scope="module")
def quadratic_optimum():
    return quadratic_all_in_one()


@pytest.fixture(scope="module")
def geometric_optimum():
    return geometric_all_in_one()


def test_all_in_one_references_are_the_literature_values(geometric_optimum):
    _, f = geometric_optimum
    assert f == pytest.approx(17.59, abs=0.01)  # Kim et al. 2003, Tosserams et al. 2006


@pytest.mark.parametrize(("scheme", "order"), [("alternating", "top_down"),
                                               ("alternating", "bottom_up"),
                                               ("nested", "top_down")])
def test_quadratic_gradient_matches_all_in_one(quadratic_optimum, scheme, order):
    x_star, f_star = quadratic_optimum
    extra = {"beta": 2.0, "gamma": 0.4} if scheme == "nested" else {}
    _, res = run_atc(quadratic_hierarchy(), subsolver=GradientSubSolver(), scheme=scheme,
                     order=order, **extra)
    assert res.converged and res.reason == "converged"
    assert quadratic_design(res) == pytest.approx(x_star, abs=2e-3)
    assert res.objective == pytest.approx(f_star, rel=1e-3)
    assert max(np.max(np.abs(c)) for c in res.consistency.values()) <= 1e-4
    # both copies of the linking variable agree with the parent's target
    assert res.design["a"]["s"] == pytest.approx(res.design["top"]["s"], abs=1e-4)
    assert res.design["b"]["s"] == pytest.approx(res.design["top"]["s"], abs=1e-4)


def test_geometric_gradient_matches_all_in_one(geometric_optimum, tmp_path):
    z_star, f_star = geometric_optimum
    recorder = om.SqliteRecorder(str(tmp_path / "cases.sql"))
    prob, res = run_atc(geometric_hierarchy(), recorder=recorder,
                        subsolver=GradientSubSolver(), initial_weight=2.0,
                        run_folder=str(tmp_path))
    assert res.converged
    assert geometric_design(res) == pytest.approx(z_star[2:], abs=2e-3)
    assert res.objective == pytest.approx(f_star, rel=1e-3)
    # the whole model re-evaluated at the elements' own designs is consistent
    c = prob.get_val("atc_consistency.c__c2__z11")
    assert abs(c[0, 0]) <= 1e-4
    # history in the run folder and one recorded case per evaluation of the whole model
    rows = read_history_csv(tmp_path / "history.csv")
    assert len(rows) == res.iterations
    assert rows[-1]["consistency_norm"] == pytest.approx(res.history[-1]["consistency_norm"])
    assert {"t:c1__z3[0]", "r:c1__z3[0]", "c:c1__z3[0]", "v:c1__z3[0]", "w:c1__z3[0]",
            "objective", "evaluations"} <= set(rows[0])
    solves = read_history_csv(tmp_path / "atc_solves.csv")
    assert len(solves) == res.solves == 3 * res.iterations
    prob.cleanup()
    cases = om.CaseReader(str(tmp_path / "cases.sql")).get_cases("driver")
    assert len(cases) == res.iterations + 1
    assert cases[-1].get_val("level1.top.design.z11")[0, 0] == pytest.approx(
        res.design["top"]["z11"][0])
    png = plot_atc_convergence(res.history, tmp_path / "figures" / "atc.png")
    assert png.stat().st_size > 1000


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_quadratic_ga_matches_all_in_one(quadratic_optimum, seed):
    x_star, f_star = quadratic_optimum
    # tolerances "auto": the GA's defaults (1e-2 consistency), above its noise floor
    _, res = run_atc(quadratic_hierarchy(), subsolver=GASubSolver(pop_size=30, max_gen=40),
                     seed=seed, max_iter=15)
    assert res.converged
    assert quadratic_design(res) == pytest.approx(x_star, abs=3e-2)
    assert res.objective == pytest.approx(f_star, abs=2e-2)
    assert len({r.seed for r in res.solve_log}) == res.solves  # one seed per solve, logged


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1])
def test_geometric_ga_with_polish_matches_all_in_one(geometric_optimum, seed):
    z_star, f_star = geometric_optimum
    solver = GASubSolver(pop_size=20, max_gen=20, polish_method="SLSQP")
    _, res = run_atc(geometric_hierarchy(), subsolver=solver, seed=seed, initial_weight=2.0,
                     max_iter=40)  # "auto" tolerances with polish: 5e-4 consistency
    assert res.converged
    assert geometric_design(res) == pytest.approx(z_star[2:], abs=2e-3)
    assert res.objective == pytest.approx(f_star, rel=1e-3)


def test_ga_sub_solver_is_reproducible():
    opts = dict(subsolver=GASubSolver(pop_size=12, max_gen=6), seed=5, max_iter=2)
    _, first = run_atc(quadratic_hierarchy(), **opts)
    _, second = run_atc(quadratic_hierarchy(), **opts)
    assert quadratic_design(first) == pytest.approx(quadratic_design(second), abs=0.0)
    assert [r.seed for r in first.solve_log] == [r.seed for r in second.solve_log]
    _, other = run_atc(quadratic_hierarchy(), **{**opts, "seed": 6})
    assert not np.allclose(quadratic_design(first), quadratic_design(other))


def test_badly_tuned_weight_update_is_not_reported_converged(quadratic_optimum):
    """beta=2.2/gamma=0.4 in single-pass ATC freezes the elements at a consistent, wrong point.

    Judged by the consistency alone the run would pass; the dual residual keeps it from being
    reported as converged.
    """
    x_star, f_star = quadratic_optimum
    prob, res = run_atc(quadratic_hierarchy(), subsolver=GradientSubSolver(), beta=2.2,
                        gamma=0.4, w_max=1e6, max_iter=30)
    final = res.history[-1]
    assert final["consistency_norm"] <= 1e-6 and final["consistency_change"] <= 1e-6
    assert np.max(np.abs(quadratic_design(res) - x_star)) > 0.1
    assert res.objective > f_star + 0.1
    assert not res.converged and res.reason == "iteration_limit"
    assert not prob.driver.result.success


def test_objective_change_is_recorded_and_gates_convergence(quadratic_optimum):
    """``objective_change`` = |f_k - f_(k-1)| / max |f| of the run (start included)."""
    _, res = run_atc(quadratic_hierarchy(), subsolver=GradientSubSolver())
    assert res.converged
    f = [row["objective"] for row in res.history]
    assert res.history[-1]["objective_change"] <= 1e-3
    for k in range(1, len(f)):
        scale = max(abs(x) for x in f[:k + 1])
        assert res.history[k]["objective_change"] <= abs(f[k] - f[k - 1]) / scale + 1e-15
    # (the start's objective is in the scale too, hence <=); an objective tolerance that
    # cannot be met keeps the run from converging
    _, strict = run_atc(quadratic_hierarchy(), subsolver=GradientSubSolver(),
                        tol_objective=1e-300, max_iter=len(f) + 3)
    assert not strict.converged and strict.reason == "iteration_limit"
    assert strict.history[len(f) - 1]["consistency_norm"] <= 1e-4


def test_an_objective_at_its_floor_needs_only_the_consistency_criteria(quadratic_optimum):
    """With unmeetable multiplier/dual/objective tolerances the run cannot converge, unless
    the objective reaches ``objective_floor``: then consistency alone decides, and the
    design is within the floor's loss of the all-in-one optimum."""
    _, f_star = quadratic_optimum
    strict = {"tol_objective": 1e-300, "tol_dual": 1e-300, "tol_multiplier": 1e-300}
    _, never = run_atc(quadratic_hierarchy(), subsolver=GradientSubSolver(), max_iter=30,
                       **strict)
    assert not never.converged and never.reason == "iteration_limit"
    floor = f_star + 1e-3 * abs(f_star)
    _, floored = run_atc(quadratic_hierarchy(), subsolver=GradientSubSolver(), max_iter=30,
                         objective_floor=float(floor), **strict)
    assert floored.converged and floored.iterations < never.iterations
    last = floored.history[-1]
    assert last["at_objective_floor"] and last["objective"] <= floor
    assert last["consistency_norm"] <= GradientSubSolver().default_tolerances["consistency"]
    assert not any(row["at_objective_floor"] for row in never.history)


def test_patience_asks_for_consecutive_iterations_meeting_the_criteria():
    _, once = run_atc(quadratic_hierarchy(), subsolver=GradientSubSolver())
    _, thrice = run_atc(quadratic_hierarchy(), subsolver=GradientSubSolver(), patience=3)
    assert once.converged and thrice.converged
    assert [r["criteria_met"] for r in once.history][-1] == 1
    streaks = [r["criteria_met"] for r in thrice.history]
    assert streaks[-3:] == [1, 2, 3]
    assert thrice.iterations == once.iterations + 2  # the criteria keep holding after


def test_iteration_limit_is_reported():
    prob, res = run_atc(quadratic_hierarchy(), subsolver=GradientSubSolver(), max_iter=2)
    assert res.iterations == 2 and not res.converged and res.reason == "iteration_limit"
    assert prob.driver.result.exit_status == "iteration_limit"


@pytest.mark.parametrize(("solver", "tol"), [(GradientSubSolver(), 2e-3),
                                           (GASubSolver(pop_size=30, max_gen=40), 3e-2)])
def test_three_level_chain_matches_all_in_one(solver, tol):
    x_star, f_star = chain_all_in_one()
    _, res = run_atc(chain_hierarchy(), subsolver=solver, max_iter=40)
    assert res.converged
    d = res.design
    design = np.array([d["top"]["x"][0], d["mid"]["y"][0], *d["bottom"]["z"]])
    assert design == pytest.approx(x_star, abs=tol)
    assert res.objective == pytest.approx(f_star, abs=tol)


def test_recorder_keeps_coordination_state_and_n2_zooms_on_a_level(tmp_path, capsys):
    recorder = om.SqliteRecorder(str(tmp_path / "cases.sql"))
    prob, res = run_atc(quadratic_hierarchy(), recorder=recorder,
                        subsolver=GradientSubSolver(), max_iter=3, progress=True)
    prob.cleanup()
    cases = om.CaseReader(str(tmp_path / "cases.sql")).get_cases("driver")
    last = cases[-1]
    cost = json.loads(last.msg)
    assert cost["iteration"] == 3 and cost["solves"] == res.solves == 9
    assert cost["evaluations"] == res.evaluations > 0
    assert json.loads(cases[0].msg)["iteration"] == 0
    assert last.get_val("atc_consistency.c__b__s")[0] == pytest.approx(
        res.history[-1]["c:b__s"])
    assert last.get_val("atc_coordination.v__b__s") == pytest.approx(res.history[-1]["v:b__s"])
    assert last.get_val("atc_coordination.w__a__ra") == pytest.approx(
        res.history[-1]["w:a__ra"])
    err = capsys.readouterr().err
    assert "ATC iteration 3: objective" in err and "element b: objective" in err
    assert "ATC iteration_limit after 3 iterations" in err
    out = write_n2(prob, str(tmp_path / "n2.html"), level=2)
    assert "level2" in (tmp_path / "n2.html").read_text(encoding="utf-8")
    assert out.endswith("n2.html")
    with pytest.raises(ValueError, match="level must be between 1 and 2"):
        write_n2(prob, str(tmp_path / "n2.html"), level=3)


def test_non_finite_response_is_named():
    h = quadratic_hierarchy()
    # an analysis that returns NaN (0/0) for its response: the driver stops and names it
    h = Hierarchy([h["top"], replace(h["a"], factory=nan_child), h["b"]], h.links)
    with pytest.raises(FloatingPointError, match=r"a__ra = \[nan\] is not finite"):
        run_atc(h, subsolver=GradientSubSolver(), max_iter=1)


def nan_child(n):
    """Child ``a`` of the quadratic problem whose response ``ra`` is 0/0."""
    g = om.Group()
    g.add_subsystem("f", om.ExecComp(
        ["fa = u[:, 0]**2 + u[:, 1]**2 + s**2", "ra = u[:, 0] / (s - s)", "s_out = s"],
        fa={"shape": (n,)}, ra={"shape": (n,)}, u={"shape": (n, 2)}, s={"shape": (n,)},
        s_out={"shape": (n,)}), promotes=["*"])
    return g


def test_tolerances_auto_follow_the_sub_solver_and_bad_values_are_named():
    driver = ATCDriver(subsolver=GradientSubSolver())
    assert driver.tolerance("consistency") == 1e-4
    driver = ATCDriver()  # the GA sub-solver is the default
    assert isinstance(driver.subsolver, GASubSolver)
    assert driver.tolerance("consistency") == 1e-2
    assert ATCDriver(subsolver=GASubSolver(polish_method="SLSQP")).tolerance("change") == 5e-4
    assert ATCDriver(tol_dual=None).tolerance("dual") is None
    assert ATCDriver().tolerance("objective") == 1e-2
    assert ATCDriver(subsolver=GradientSubSolver()).tolerance("objective") == 1e-3
    # a stochastic solver's multiplier and dual tolerances scale with the initial weight^2
    assert ATCDriver(initial_weight=3.0).tolerance("multiplier") == pytest.approx(2e-2 * 9)
    assert ATCDriver(initial_weight=3.0).tolerance("dual") == pytest.approx(2e-2 * 9)
    assert ATCDriver(initial_weight=0.5).tolerance("dual") == pytest.approx(2e-2)
    assert ATCDriver(subsolver=GradientSubSolver(), initial_weight=3.0).tolerance(
        "multiplier") == 1e-2
    # the criteria must hold twice in a row for the GA, once for the gradient solver
    assert ATCDriver().patience == 2
    assert ATCDriver(subsolver=GradientSubSolver()).patience == 1
    assert ATCDriver(patience=3).patience == 3
    with pytest.raises(ValueError, match="patience: expected an integer >= 1"):
        ATCDriver(patience=0).patience  # noqa: B018
    with pytest.raises(ValueError, match="tol_consistency: None is not allowed"):
        ATCDriver(tol_consistency=None).tolerance("consistency")
    with pytest.raises(ValueError, match=r"tol_change: expected a number >= 0.*'tight'"):
        ATCDriver(tol_change="tight").tolerance("change")


def test_ga_vectorized_and_per_individual_sub_problems_agree():
    """One generation per model run, or one individual per run: same seed, same ATC design."""
    runs = [run_atc(quadratic_hierarchy(), seed=3, max_iter=2,
                    subsolver=GASubSolver(pop_size=8, max_gen=4, vectorized=flag))[1]
            for flag in (True, False)]
    assert quadratic_design(runs[0]) == pytest.approx(quadratic_design(runs[1]), abs=1e-12)
    # the vectorized sub-problem evaluates whole generations: every count is a multiple of 8
    assert all(r.evaluations % 8 == 0 for r in runs[0].solve_log)


def test_driver_needs_an_atc_model():
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("x", om.IndepVarComp("x", 1.0))
    prob.driver = ATCDriver()
    prob.setup()
    with pytest.raises(TypeError, match="model is an ATCModel, got Group"):
        prob.run_driver()


def test_ga_generations_inside_the_atc_are_in_its_recorder(tmp_path):
    """``om.CaseReader`` of an ATC run shows every GA generation of every sub-solve."""
    recorder = om.SqliteRecorder(str(tmp_path / "cases.sql"))
    prob, res = run_atc(quadratic_hierarchy(), recorder=recorder, seed=3, max_iter=2,
                        subsolver=GASubSolver(pop_size=8, max_gen=3, stall_generations=3))
    prob.cleanup()
    reader = om.CaseReader(str(tmp_path / "cases.sql"))
    ids = reader.list_cases("driver", recurse=False, out_stream=None)
    cases = [reader.get_case(c) for c in ids]
    ga = [(c, json.loads(c.msg)) for c in cases if "|GA." in c.name]
    whole = [c for c in cases if "|GA." not in c.name]
    assert len(whole) == res.iterations + 1  # the whole-model cases, as before
    solves = res.solve_log
    assert len(solves) == 3 * res.iterations
    for rec in solves:  # each solve: its generations 1..3, then its outcome
        mine = [m for _, m in ga if m["element"] == rec.element
                and m["atc_iteration"] == rec.iteration and m["seed"] == rec.seed]
        assert [m["generation"] for m in mine if not m.get("final")] == [1, 2, 3]
        assert mine[-1]["final"] and mine[-1]["stop_reason"] in ("max_gen", "stall")
        assert all(m["pop_size"] == 8 and "best" in m and "mean" in m for m in mine[:-1])
    assert len(ga) == 4 * len(solves)
    # in the order they ran: a solve's generations before the next whole-model case
    order = [("GA" if "|GA." in c.name else "ATC") for c in cases]
    assert order[0] == "ATC" and order[1] == "GA"
    name = ga[0][0].name
    assert name.startswith("rank0:ATCDriver|") and "|GA." in name


def test_extrapolation_shortens_a_creep_to_the_same_optimum(quadratic_optimum):
    """A large constant weight makes the target creep to the child's bound; over-relaxing
    the outer iteration (``extrapolation``) gets to the same optimum (a = u = 1, f* = 4.01,
    closed form) in fewer iterations, and leaves the quadratic benchmark's optimum alone."""
    runs = {omega: run_atc(creep_hierarchy(), subsolver=GradientSubSolver(),
                           initial_weight=10.0, max_iter=300, extrapolation=omega)[1]
            for omega in (0.0, 1.0, 3.0)}
    for res in runs.values():
        assert res.converged
        assert res.design["top"]["a"] == pytest.approx(1.0, abs=1e-5)
        assert res.design["c"]["u"] == pytest.approx(1.0, abs=1e-9)
        assert res.objective == pytest.approx(4.01, abs=1e-5)
    assert not any(row["extrapolated"] for row in runs[0.0].history)
    assert sum(row["extrapolated"] for row in runs[1.0].history) >= 5
    assert runs[1.0].iterations <= 0.6 * runs[0.0].iterations  # measured 25 vs 45
    assert runs[3.0].iterations < runs[1.0].iterations          # measured 17
    assert any(r.inner == -1 for r in runs[1.0].solve_log)  # the child re-evaluated
    _, f_star = quadratic_optimum
    _, res = run_atc(quadratic_hierarchy(), subsolver=GradientSubSolver(), extrapolation=1.0)
    assert res.converged and res.objective == pytest.approx(f_star, rel=1e-4)
    # elements solved by blocks: the child is re-evaluated through its local block
    from mdo_handling.atc.solvers import BlockSubSolver

    blocks = BlockSubSolver(local=GradientSubSolver(), targets=GradientSubSolver())
    _, by_blocks = run_atc(creep_hierarchy(), subsolver=blocks, initial_weight=10.0,
                           max_iter=300, extrapolation=1.0)
    assert by_blocks.converged and by_blocks.iterations == runs[1.0].iterations
    assert by_blocks.objective == pytest.approx(4.01, abs=1e-5)


def test_weight_balance_lets_a_drifting_target_reach_the_optimum():
    """A large constant weight makes a target drift toward the optimum by about 1 % of the
    distance per iteration while every gap stays small (``drift_hierarchy``): 400
    iterations do not converge. Residual balancing (``weight_balance``) lowers the weight
    of the consistent entry that outruns its gap, and the run converges to the all-in-one
    optimum u = a = 3 / 1.1, f* = 0.9 / 1.1."""
    common = {"subsolver": GradientSubSolver(), "initial_weight": 10.0, "max_iter": 400}
    _, plain = run_atc(drift_hierarchy(), **common)
    _, balanced = run_atc(drift_hierarchy(), weight_balance=3.0, **common)
    assert not plain.converged and plain.reason == "iteration_limit"
    assert balanced.converged and balanced.iterations <= 100  # measured 64
    assert balanced.design["c"]["u"][0] == pytest.approx(3.0 / 1.1, abs=1e-3)
    assert balanced.design["top"]["a"][0] == pytest.approx(3.0 / 1.1, abs=1e-3)
    assert balanced.objective == pytest.approx(0.9 / 1.1, rel=1e-4)
    weights = [float(row["w:c__r"][0]) for row in balanced.history]
    assert weights[0] == 10.0 and min(weights) < 10.0  # measured: down to 0.625
    assert np.all(np.diff(weights) <= 0.0)  # beta = 1: only lowered
    # the rule leaves alone an entry whose gap is outside the tolerance
    from mdo_handling.atc.penalty import balance_weights
    w = balance_weights(np.array([4.0, 4.0, 4.0, 1e-4]), np.array([1e-5, 1e-2, 1e-5, 0.0]),
                        np.array([1e-3, 1.0, 1e-5, 1.0]), 3.0, 2.0, 1e-4, 1e-3)
    np.testing.assert_array_equal(w, [2.0, 4.0, 4.0, 1e-4])


def test_an_objective_window_does_not_declare_a_creeping_design_converged():
    """``drift_hierarchy`` with a large constant weight: the target drifts toward the optimum
    (f* = 0.9 / 1.1) by about 1 % of the distance per iteration, so the objective changes by
    less than 1e-3 per iteration long before it gets there. Judged on the objective alone
    (the multiplier and dual criteria skipped), comparing with the previous iteration
    declares the run converged 49 % above f* (measured 1.218); comparing with the objective
    ten iterations back lets it run on to within 5 % (measured 0.855)."""
    common = {"subsolver": GradientSubSolver(), "initial_weight": 10.0, "max_iter": 400,
              "tol_dual": None, "tol_multiplier": None, "tol_objective": 1e-3}
    _, previous = run_atc(drift_hierarchy(), **common)
    _, window = run_atc(drift_hierarchy(), objective_window=10, **common)
    f_star = 0.9 / 1.1
    assert previous.converged and window.converged
    assert previous.objective > 1.4 * f_star
    assert window.objective < 1.06 * f_star
    assert window.iterations > previous.iterations
    # the criterion as logged is the change over the window (the scale, the largest
    # objective of the run, is the same for the last two iterations)
    f = [row["objective"] for row in window.history]
    logged = [row["objective_change"] for row in window.history]
    assert logged[-1] <= 1e-3
    assert logged[-1] / logged[-2] == pytest.approx(
        abs(f[-1] - f[-11]) / abs(f[-2] - f[-12]), rel=1e-9)
