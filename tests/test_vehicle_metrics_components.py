"""OpenMDAO components of the vehicle-level model: partials, group = pure model, plugins."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import openmdao.api as om
import pytest
from openmdao.utils.assert_utils import assert_check_partials

from components.vehicle_metrics.components import (
    STEADY_OUTPUTS,
    MetricsComp,
    SteadyStateComp,
    TransientComp,
    VehicleMetricsGroup,
)
from components.vehicle_metrics.model import METRIC_IDS, evaluate
from mdo_handling.api import metric_definitions
from mdo_handling.vehicle import load_vehicle
from plugins.metrics.handling import RollGain, YawRateGain

REFERENCE = Path(__file__).resolve().parents[1] / "studies/vehicles/rwd_coupe_reference.yaml"


@pytest.fixture(scope="module")
def ref() -> dict[str, np.ndarray]:
    return load_vehicle(REFERENCE).model_inputs()


def _problem(comp: om.ExplicitComponent, p: dict[str, np.ndarray], n: int,
             force_alloc_complex: bool = False) -> om.Problem:
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("c", comp, promotes=["*"])
    prob.setup(force_alloc_complex=force_alloc_complex)
    for k, v in p.items():
        prob.set_val(k, np.repeat(v, n) * np.linspace(1.0, 1.05, n))
    return prob


def test_steady_state_comp_partials_complex_step(ref):
    prob = _problem(SteadyStateComp(vec_size=2), ref, 2, force_alloc_complex=True)
    prob.run_model()
    data = prob.check_partials(method="cs", out_stream=None)
    assert_check_partials(data, atol=1e-8, rtol=1e-7)


@pytest.mark.slow
def test_transient_comp_population_partials_equal_per_design_differences(ref):
    """The population-vectorized derivatives equal one-design central differences."""
    from components.vehicle_metrics.model import transient_responses

    n = 2
    prob = om.Problem(reports=False)
    ivc = prob.model.add_subsystem("ivc", om.IndepVarComp(), promotes=["*"])
    wrt = ["speed", "relaxation_length", "tire_a3", "bump_height"]
    from components.vehicle_metrics.parameters import ALL_INPUTS

    for k in wrt:  # in the component's SI units, so no unit conversion and no warning
        ivc.add_output(k, np.ones(n), units=ALL_INPUTS[k][0])
    prob.model.add_subsystem("c", TransientComp(vec_size=n, step_dt=0.02, bump_dt=2e-3),
                             promotes=["*"])
    prob.setup()
    p = {k: np.repeat(v, n) * np.linspace(1.0, 1.05, n) for k, v in ref.items()}
    p["step_duration"] = np.repeat(ref["step_duration"], n)
    for k, v in p.items():
        prob.set_val(k, v)
    prob.run_model()
    outs = ["yaw_rate_time_constant", "roll_overshoot", "yaw_rate_increment_rough_road",
            "lateral_accel_phase_lag", "on_center_torque_lag"]
    J = prob.compute_totals(of=outs, wrt=wrt, return_format="dict")
    for i in range(n):
        one = {k: v[i:i + 1].copy() for k, v in p.items()}
        for w in wrt:
            h = 1e-5 * abs(one[w][0])
            up, down = dict(one), dict(one)
            up[w] = one[w] + h
            down[w] = one[w] - h
            fu = transient_responses(up, step_dt=0.02, bump_dt=2e-3)
            fd = transient_responses(down, step_dt=0.02, bump_dt=2e-3)
            for o in outs:
                expected = (fu[o][0] - fd[o][0]) / (2 * h)
                assert J[o][w][i, i] == pytest.approx(expected, rel=1e-4, abs=1e-9), (o, w)
                assert J[o][w][i, 1 - i] == 0.0


def test_group_equals_pure_model_and_flags_population(ref):
    metrics = metric_definitions(with_attributes_only=False)
    n = 3
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("v", VehicleMetricsGroup(metrics=metrics, vec_size=n),
                             promotes=["*"])
    prob.setup()
    p = {k: np.repeat(v, n) for k, v in ref.items()}
    p["roll_stiffness_total"] = np.array([94022.0, 80000.0, 3000.0])
    for k, v in p.items():
        prob.set_val(k, v)
    prob.run_model()
    direct = evaluate(p)
    for m in metrics:
        np.testing.assert_allclose(prob.get_val(m.id), direct[m.id], rtol=1e-12)
    np.testing.assert_array_equal(prob.get_val("infeasible"), [0.0, 0.0, 1.0])
    assert prob.get_val("infeasible_count")[0] == 1.0


class SteadyLateralAccelGain(YawRateGain):
    """A third-party style metric computed from two responses (V times yaw-rate gain)."""

    id = "steady_lateral_accel_gain"
    units = "m/s**2"
    reads = ("yaw_rate_gain", "speed")

    def compute(self, responses):
        return np.asarray(responses["yaw_rate_gain"]) * np.asarray(responses["speed"])


def test_metrics_comp_evaluates_plugin_objects(ref):
    metrics = [RollGain(), SteadyLateralAccelGain()]
    n = 2
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("v", VehicleMetricsGroup(metrics=metrics, vec_size=n),
                             promotes=["*"])
    prob.setup()
    for k, v in ref.items():
        prob.set_val(k, np.repeat(v, n))
    prob.set_val("speed", [22.0, 30.0])
    prob.run_model()
    direct = evaluate({**{k: np.repeat(v, n) for k, v in ref.items()},
                       "speed": np.array([22.0, 30.0])})
    np.testing.assert_allclose(prob.get_val("steady_lateral_accel_gain"),
                               direct["yaw_rate_gain"] * [22.0, 30.0], rtol=1e-12)
    np.testing.assert_allclose(prob.get_val("steady.lateral_accel_gain"),
                               prob.get_val("steady_lateral_accel_gain"), rtol=1e-12)


def test_metrics_comp_partials(ref):
    metrics = [RollGain(), SteadyLateralAccelGain()]
    comp = MetricsComp(metrics=metrics, vec_size=2)
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("m", comp)
    prob.setup()
    r = evaluate({k: np.repeat(v, 2) for k, v in ref.items()})
    for name in ("speed", *STEADY_OUTPUTS):
        prob.set_val(f"m.response:{name}", r[name])
    for name in ("yaw_phase_45_frequency", "yaw_rate_time_constant", "yaw_rate_damping_ratio",
                 "lateral_accel_phase_lag", "on_center_torque_lag", "roll_overshoot",
                 "yaw_moment_sensitivity", "yaw_rate_increment_rough_road",
                 "max_real_eigenvalue"):
        prob.set_val(f"m.response:{name}", r[name])
    prob.run_model()
    assert prob.get_val("m.infeasible_count")[0] == 0.0
    data = prob.check_partials(method="fd", out_stream=None)
    assert_check_partials(data, atol=1e-5, rtol=1e-5)


def test_single_vehicle_group_raises_clear_error(ref):
    from components.vehicle_metrics.feasibility import InfeasibleDesignError

    prob = om.Problem(reports=False)
    prob.model.add_subsystem("v", VehicleMetricsGroup(metrics=[RollGain()], vec_size=1),
                             promotes=["*"])
    prob.setup()
    for k, v in ref.items():
        prob.set_val(k, v)
    prob.set_val("roll_stiffness_total", 3000.0)
    with pytest.raises(Exception, match=r"roll_stiffness_total = .* allowed") as info:
        prob.run_model()
    assert isinstance(info.value, InfeasibleDesignError | RuntimeError | ValueError)
    assert set(METRIC_IDS) >= {"roll_gain"}


def test_catalogue_units_connect_to_the_group(ref):
    """Design variables in the catalogue's units (the vehicle file's) drive the SI inputs."""
    from mdo_handling.variables import DESIGN_VARIABLES

    vehicle = load_vehicle(REFERENCE)
    prob = om.Problem(reports=False)
    ivc = prob.model.add_subsystem("design", om.IndepVarComp())
    for name, var in DESIGN_VARIABLES.items():
        ivc.add_output(name, float(vehicle.values.get(name, var.default)), units=var.units)
    prob.model.add_subsystem("v", VehicleMetricsGroup(metrics=[RollGain(), YawRateGain()]))
    for name in DESIGN_VARIABLES:
        prob.model.connect(f"design.{name}", f"v.{name}")
    prob.setup()
    for k, v in ref.items():
        if k not in DESIGN_VARIABLES:
            prob.set_val(f"v.{k}", v)
    prob.run_model()
    direct = evaluate(ref)
    assert prob.get_val("v.roll_gain")[0] == pytest.approx(direct["roll_gain"][0], rel=1e-12)
    assert prob.get_val("v.yaw_rate_gain")[0] == pytest.approx(direct["yaw_rate_gain"][0],
                                                               rel=1e-12)


def _declared_inputs(comp: om.ExplicitComponent, output: str) -> set[str]:
    """Inputs of ``comp`` whose partials of ``output`` are declared (after setup)."""
    prefix = f"{comp.pathname}."
    return {wrt[len(prefix):] for of, wrt in comp._subjacs_info
            if of == prefix + output and wrt != prefix + output}


class UndeclaredSteadyLateralAccelGain(SteadyLateralAccelGain):
    """As a third-party plugin written before plugin API 1.2: no ``reads``."""

    id = "undeclared_lateral_accel_gain"
    reads = None


def test_metrics_comp_declares_only_the_responses_each_metric_reads(ref):
    metrics = [RollGain(), SteadyLateralAccelGain(), UndeclaredSteadyLateralAccelGain()]
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("m", MetricsComp(metrics=metrics, vec_size=3))
    prob.setup()
    prob.final_setup()
    comp = prob.model.m
    assert _declared_inputs(comp, "roll_gain") == {"response:roll_gain"}
    assert _declared_inputs(comp, "steady_lateral_accel_gain") == {
        "response:yaw_rate_gain", "response:speed"}
    # the default for an overridden compute without ``reads`` is every response (dense)
    undeclared = _declared_inputs(comp, "undeclared_lateral_accel_gain")
    assert len(undeclared) == len(comp._response_units) and "response:roll_gain" in undeclared
    gain, speed = np.array([0.3, 0.25, 0.2]), np.array([20.0, 22.2, 30.0])
    prob.set_val("m.response:yaw_rate_gain", gain)
    prob.set_val("m.response:speed", speed)
    prob.run_model()
    J = prob.compute_totals(["m.undeclared_lateral_accel_gain"],
                            ["m.response:yaw_rate_gain", "m.response:roll_gain"])
    np.testing.assert_allclose(
        J["m.undeclared_lateral_accel_gain", "m.response:yaw_rate_gain"], np.diag(speed),
        rtol=1e-8)
    np.testing.assert_array_equal(
        J["m.undeclared_lateral_accel_gain", "m.response:roll_gain"], np.zeros((3, 3)))


def test_metric_reading_an_unknown_response_is_a_clear_error():
    class Bad(SteadyLateralAccelGain):
        id = "bad"
        reads = ("yaw_rate_gain", "no_such_response")

    prob = om.Problem(reports=False)
    prob.model.add_subsystem("m", MetricsComp(metrics=[Bad()], vec_size=1))
    with pytest.raises(ValueError, match=r"reads.*\['no_such_response'\]"):
        prob.setup()


@pytest.mark.parametrize("comp_class", [SteadyStateComp, TransientComp])
def test_trailing_copies_of_a_design_are_evaluated_once_with_the_same_outputs(ref,
                                                                              comp_class):
    """A population whose last rows copy one design (a padded GA chunk) gives every row the
    outputs of a population of distinct designs holding the same designs, bit for bit."""
    from components.vehicle_metrics.components import distinct_rows

    n, m = 8, 3
    scale = np.linspace(1.0, 1.05, n)
    distinct = {k: np.repeat(v, n) * scale for k, v in ref.items()}
    padded = {k: np.concatenate([v[:m], np.repeat(v[m - 1:m], n - m)])
              for k, v in distinct.items()}
    assert distinct_rows(padded) == m and distinct_rows(distinct) == n
    runs = {}
    for label, p in (("distinct", distinct), ("padded", padded)):
        prob = om.Problem(reports=False)
        prob.model.add_subsystem("c", comp_class(vec_size=n), promotes=["*"])
        prob.setup()
        for k, v in p.items():
            prob.set_val(k, v)
        prob.run_model()
        runs[label] = {k: prob.get_val(k).copy() for k in comp_class.OUTPUTS}
    for k in comp_class.OUTPUTS:
        a, b = runs["distinct"][k], runs["padded"][k]
        assert a[:m].tobytes() == b[:m].tobytes(), k
        assert np.array_equal(b[m:], np.repeat(b[m - 1:m], n - m), equal_nan=True), k
