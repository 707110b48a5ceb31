"""OpenMDAO components and the group of the vehicle-level analysis (ATC level 1).

* :class:`SteadyStateComp` - quasi-static metrics (:func:`model.steady_responses`);
  complex-step partials.
* :class:`TransientComp` - linear transient model metrics
  (:func:`model.transient_responses`); finite-difference partials.
* :class:`MetricsComp` - evaluates the metric plugin objects handed in as the option
  ``metrics`` on the responses, flags infeasible designs and counts them.
* :class:`VehicleMetricsGroup` - the three, with the model inputs promoted.

Every input and output has the population axis ``(vec_size,)``. Each design's outputs
depend only on its own inputs, so every partial is diagonal: the components declare the
diagonal sparsity and compute the derivatives of the whole population with one perturbed
evaluation per input (complex step where the model is real-valued algebra, central
differences where it uses complex frequency responses).
"""

from __future__ import annotations

import abc
import functools
from collections.abc import Mapping

import numpy as np
import openmdao.api as om

from components.units import declared_units
from components.vehicle_metrics import feasibility
from components.vehicle_metrics.metric_values import metric_values, require_finite
from components.vehicle_metrics.model import (
    FEASIBILITY_INPUTS,
    METRIC_IDS,
    feasibility_flags,
    input_table,
    steady_responses,
    transient_responses,
)
from components.vehicle_metrics.parameters import (
    ALL_INPUTS,
    FULL_MODEL,
    REFERENCE_SI,
    STEERING_SYSTEM_INPUTS,
    ModelConfig,
)
from components.vehicle_metrics.steady_state import UNDERSTEER_TERMS

STEADY_OUTPUTS: dict[str, str | None] = {
    **{f"understeer_{k}": "deg/G" for k in UNDERSTEER_TERMS},
    "understeer_gradient": "deg/G", "yaw_rate_gain": "1/s", "sideslip_gain": "deg/G",
    "roll_gain": "deg/G", "steering_torque_gain": "N*m/deg", "steering_torque_feel": "N*m/G",
    "lateral_accel_gain": "m/s**2", "road_wheel_gain": None, "effective_ratio": None,
    "stability_margin": None, "front_axle_cornering_stiffness": "N/rad",
    "rear_axle_cornering_stiffness": "N/rad", "yaw_rate_increment_accel": "percent",
    "straight_line_stability_index": "N*m/N", "pitch_gradient": "deg/G",
    "static_stability_factor": None, "nhtsa_stars": None, "roll_margin": "N*m/rad",
    "inner_wheel_load_front": "N", "inner_wheel_load_rear": "N",
    "sprung_weight_arm": "N*m/rad", "operating_lateral_accel": "m/s**2",
    "lock_to_lock_turns": None, "turning_circle_diameter": "m",
    "parking_torque": "N*m",
}
"""Outputs of :class:`SteadyStateComp` and their units (``lateral_accel_gain`` per rad)."""

TRANSIENT_OUTPUTS: dict[str, str | None] = {
    "yaw_phase_45_frequency": "rad/s", "yaw_rate_time_constant": "ms",
    "yaw_rate_damping_ratio": None, "lateral_accel_phase_lag": "deg",
    "on_center_torque_lag": "ms", "roll_overshoot": "percent",
    "yaw_moment_sensitivity": "deg/(kN*m*s)", "yaw_rate_increment_rough_road": "percent",
    "max_real_eigenvalue": "1/s",
}
"""Outputs of :class:`TransientComp` and their units."""

_NOT_DIFFERENTIATED = ("step_ramp_time", "step_duration")
"""Inputs that set the simulation (discrete); no derivatives."""

TRANSIENT_UNUSED = (
    "anti_dive_angle_front", "anti_squat_angle_rear", "brake_distribution_front",
    "long_force_compliance_steer_front", "long_force_compliance_steer_rear",
    "accel_out_of_turn", "accel_evaluation_time", "drive_rear", "combined_slip_exponent",
    "friction_coefficient", "rear_swing_arm_length",
    "cg_height", "lock_angle", "ackermann_fraction", "parking_friction",
    "tire_inflation_pressure",
)
"""Inputs :func:`model.transient_responses` does not use."""


def _depends(value: np.ndarray, h: float, scale: float) -> bool:
    """Whether a complex-step probe ``value`` (step ``h`` on an input of size ``scale``)
    shows a relative sensitivity above 1e-10."""
    slope = np.abs(np.imag(value) / h) * scale
    return bool(np.any(slope > 1e-10 * np.maximum(np.abs(np.real(value)), 1e-30)))


class _PopulationComp(om.ExplicitComponent, abc.ABC):
    """A component whose outputs for design ``i`` depend only on the inputs of design ``i``."""

    OUTPUTS: Mapping[str, str | None] = {}
    complex_step = True

    def initialize(self) -> None:
        self.options.declare("vec_size", default=1, types=int, lower=1, desc="population size")
        self.options.declare("config", default=FULL_MODEL, types=ModelConfig,
                             desc="effects included in the model")
        self.options.declare("steering", default=None, recordable=False,
                             desc="steering-system plugin object (None: the present model)")

    def _ignored_inputs(self) -> set[str]:
        """The steering-system variables the vehicle's steering type does not read."""
        reads = set(getattr(self.options["steering"], "reads", ()))
        return set(STEERING_SYSTEM_INPUTS) - reads

    def setup(self) -> None:
        n = self.options["vec_size"]
        for name, (units, desc) in ALL_INPUTS.items():
            self.add_input(name, np.full(n, REFERENCE_SI[name]), units=units, desc=desc)
        for name, units in self.OUTPUTS.items():
            self.add_output(name, np.ones(n), units=units)
        rows = np.arange(n)
        self._wrt = [k for k in ALL_INPUTS if k not in _NOT_DIFFERENTIATED]
        self._pattern = self._dependencies()
        for name in self.OUTPUTS:
            # one declaration per output (each OpenMDAO call checks its rows and cols)
            wrts = [wrt for wrt in self._wrt if (name, wrt) in self._pattern]
            if wrts:
                self.declare_partials(name, wrts, rows=rows, cols=rows)

    def _dependencies(self) -> set[tuple[str, str]]:
        """Return the (output, input) pairs with a nonzero derivative at the reference."""
        return {(name, wrt) for name in self.OUTPUTS for wrt in self._wrt}

    @abc.abstractmethod
    def _evaluate(self, p: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Return the outputs of the population; each concrete component defines it."""

    def compute(self, inputs, outputs) -> None:
        """Evaluate the population; a trailing run of copies of one design (the padding of
        a short GA chunk, a one-row polish step, a design broadcast to every row) is
        evaluated once and copied (:func:`distinct_rows`): the designs are independent, so
        the outputs are those of the whole population."""
        p = {k: inputs[k] for k in ALL_INPUTS}
        n = self.options["vec_size"]
        m = distinct_rows(p)
        with np.errstate(all="ignore"):
            out = self._evaluate(p if m == n else {k: v[:m] for k, v in p.items()})
        for name in self.OUTPUTS:
            value = out[name] if self.under_complex_step else np.real(out[name])
            if m < n:
                value = np.concatenate([value, np.repeat(value[-1:], n - m)])
            outputs[name] = value

    def compute_partials(self, inputs, partials) -> None:
        """Complex-step (or central-difference) derivatives of every declared pair.

        The designs are independent, so the probes of all inputs are stacked into one
        population (design ``i`` with a step on input ``j`` is row ``j N + i``) and the
        model runs once per :data:`PROBE_ROWS` rows instead of once per input.
        """
        n = self.options["vec_size"]
        wrts = [w for w in self._wrt if any((name, w) in self._pattern for name in self.OUTPUTS)]
        per_call = max(1, PROBE_ROWS // (n if self.complex_step else 2 * n))
        for first in range(0, len(wrts), per_call):
            chunk = wrts[first:first + per_call]
            derivs = self._probe(inputs, chunk, n)
            for j, wrt in enumerate(chunk):
                for name in self.OUTPUTS:
                    if (name, wrt) in self._pattern:
                        partials[name, wrt] = derivs[name][j]

    def _probe(self, inputs, wrts: list[str], n: int) -> dict[str, np.ndarray]:
        """Return ``{output: (len(wrts), n)}`` derivatives from one stacked model run."""
        m = len(wrts)
        copies = m if self.complex_step else 2 * m
        p = {k: np.tile(np.asarray(inputs[k], dtype=complex if self.complex_step else float),
                        copies) for k in ALL_INPUTS}
        steps = []
        for j, wrt in enumerate(wrts):
            x = np.asarray(inputs[wrt], dtype=float)
            if self.complex_step:
                h = np.full(n, 1e-40)
                p[wrt][j * n:(j + 1) * n] = x + 1j * h
            else:
                h = 1e-6 * np.maximum(np.abs(x), 1e-8)
                p[wrt][j * n:(j + 1) * n] = x + h
                p[wrt][(m + j) * n:(m + j + 1) * n] = x - h
            steps.append(h)
        h = np.stack(steps)
        with np.errstate(all="ignore"):
            out = self._evaluate(p)
        derivs = {}
        for name in self.OUTPUTS:
            v = np.asarray(out[name])
            if self.complex_step:
                derivs[name] = np.imag(v.reshape(m, n)) / h
            else:
                v = np.real(v).reshape(2, m, n)
                derivs[name] = (v[0] - v[1]) / (2.0 * h)
        return derivs


def distinct_rows(p: Mapping[str, np.ndarray]) -> int:
    """Return the rows up to and including the first of the trailing copies of the last row.

    ``m`` such that rows ``m - 1, ..., N - 1`` of every input are equal (``N`` when the
    last two rows differ anywhere); a row with a ``nan`` input never counts as a copy.
    """
    values = [np.asarray(v) for v in p.values()]
    n = values[0].shape[0]
    table = input_table(values, n)  # one comparison instead of one per input
    same = np.all(table == table[-1:], axis=1)
    differs = np.flatnonzero(~same)  # rows unlike the last one
    return int(differs[-1]) + 2 if differs.size else 1


PROBE_ROWS = 4096
"""Rows of one stacked derivative probe (:meth:`_PopulationComp.compute_partials`)."""


class SteadyStateComp(_PopulationComp):
    """Quasi-static vehicle metrics of a population (B.1-B.23, A.1, A.5, B.35, Table 26).

    Options: ``vec_size`` (population size N), ``config`` (:class:`ModelConfig`).
    Inputs: every name of :data:`~components.vehicle_metrics.parameters.ALL_INPUTS`, SI.
    Outputs: :data:`STEADY_OUTPUTS`.
    """

    OUTPUTS = STEADY_OUTPUTS

    def _evaluate(self, p: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        return steady_responses(p, self.options["config"], self.options["steering"])

    def _dependencies(self) -> set[tuple[str, str]]:
        """The sparsity of the steady-state responses (:func:`steady_sparsity`)."""
        return steady_sparsity(self.options["config"], tuple(self._wrt),
                               self.options["steering"])


@functools.lru_cache(maxsize=8)
def steady_sparsity(config: ModelConfig, wrt: tuple[str, ...], steering: object | None = None
                    ) -> frozenset[tuple[str, str]]:
    """Probe the sparsity of :func:`steady_responses` at the reference by complex step.

    One model run on a population of ``len(wrt)`` reference vehicles, design ``j`` with a
    complex step on input ``wrt[j]`` (the designs are independent, so each row holds one
    input's derivatives). A pair counts as dependent when the relative sensitivity
    ``|dy/dx| x / |y|`` is above 1e-10 (round-off of the complex step leaves ~1e-20 on
    independent pairs). The pattern is structural (the same for every population), so it
    is computed once per model configuration, steering-system object and process.
    """
    n = len(wrt)
    p = {k: np.full(n, REFERENCE_SI[k], dtype=complex) for k in ALL_INPUTS}
    scale = np.array([max(abs(REFERENCE_SI[w]), 1.0) for w in wrt])
    h = 1e-30 * scale
    for j, w in enumerate(wrt):
        p[w][j] += 1j * h[j]
    with np.errstate(all="ignore"):
        out = steady_responses(p, config, steering)
    return frozenset((name, w) for name in STEADY_OUTPUTS for j, w in enumerate(wrt)
                     if _depends(np.asarray(out[name])[j:j + 1], h[j], scale[j]))


class TransientComp(_PopulationComp):
    """Linear transient model metrics of a population (B.24-B.34, Table 4).

    Options: ``vec_size``, ``config``, ``step_dt`` and ``bump_dt`` (sample times of the
    step steer and of the single-bump simulation, s).
    Inputs: as :class:`SteadyStateComp`. Outputs: :data:`TRANSIENT_OUTPUTS`.
    """

    OUTPUTS = TRANSIENT_OUTPUTS
    complex_step = False

    def initialize(self) -> None:
        super().initialize()
        self.options.declare("step_dt", default=0.005, types=float, lower=1e-5)
        self.options.declare("bump_dt", default=5e-4, types=float, lower=1e-5)

    def _dependencies(self) -> set[tuple[str, str]]:
        unused = set(TRANSIENT_UNUSED) | self._ignored_inputs()
        return {(name, wrt) for name in self.OUTPUTS for wrt in self._wrt
                if wrt not in unused}

    def _evaluate(self, p: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        return transient_responses(p, self.options["config"], self.options["step_dt"],
                                   self.options["bump_dt"], self.options["steering"])


class MetricsComp(om.ExplicitComponent):
    """Metric values of the plugin objects, feasibility flags and their count.

    Options
    -------
    metrics : list
        Metric plugin objects (``id``, ``units``, ``compute(responses)``).
    vec_size : int
        Population size N.
    raise_on_infeasible : bool
        With ``vec_size == 1``, raise
        :class:`~components.vehicle_metrics.feasibility.InfeasibleDesignError` with the
        reason instead of flagging (default True).

    Inputs: ``response:<name>`` for ``speed`` (m/s) and every output of
    :class:`SteadyStateComp` and :class:`TransientComp`. Each metric's derivatives are
    declared (diagonal, central differences) only with respect to the responses it reads
    (:meth:`~mdo_handling.plugin_api.Metric.responses_read`). Outputs: one per metric id (the
    plugin's units; ``nan`` for infeasible designs), ``infeasible`` (1.0 = infeasible),
    ``infeasible_<check>``, and ``infeasible_count`` (shape (1,)).
    """

    def initialize(self) -> None:
        self.options.declare("metrics", types=(list, tuple), desc="metric plugin objects")
        self.options.declare("vec_size", default=1, types=int, lower=1)
        self.options.declare("raise_on_infeasible", default=True, types=bool)

    def setup(self) -> None:
        n = self.options["vec_size"]
        self._response_units = {"speed": "m/s", **STEADY_OUTPUTS, **TRANSIENT_OUTPUTS}
        for name, units in self._response_units.items():
            default = REFERENCE_SI["speed"] if name == "speed" else 1.0
            self.add_input(f"response:{name}", np.full(n, default), units=units)
        rows = np.arange(n)
        self._reads = {}
        for m in self.options["metrics"]:
            self.add_output(m.id, np.ones(n), units=declared_units(m.units))
            self._reads[m.id] = m.responses_read(tuple(self._response_units))
            if self._reads[m.id]:
                self.declare_partials(m.id, [f"response:{name}" for name in self._reads[m.id]],
                                      rows=rows, cols=rows)
        # per response, the metrics that read it (the columns of the sparse Jacobian)
        self._readers = {name: [m for m in self.options["metrics"] if name in self._reads[m.id]]
                         for name in self._response_units}
        for check in (*feasibility.CHECKS, ""):
            self.add_output(f"infeasible_{check}".rstrip("_"), np.zeros(n))
        self.add_output("infeasible_count", 0.0)

    def _values(self, responses: Mapping[str, np.ndarray], metrics=None
                ) -> dict[str, np.ndarray]:
        metrics = self.options["metrics"] if metrics is None else metrics
        return metric_values(metrics, responses, self.options["vec_size"])

    def compute(self, inputs, outputs) -> None:
        responses = {k: np.asarray(inputs[f"response:{k}"]) for k in self._response_units}
        flag = feasibility_flags(responses)
        single = self.options["vec_size"] == 1 and self.options["raise_on_infeasible"]
        if single:
            feasibility.raise_if_infeasible(responses, flag)
        values = self._values(responses)
        if single:
            require_finite(self.options["metrics"], values)
        bad = flag["any"] | ~np.logical_and.reduce(
            [np.isfinite(v) for v in values.values()] or [np.ones_like(flag["any"])])
        for name, v in values.items():
            outputs[name] = np.where(bad, np.nan, v)
        for check in feasibility.CHECKS:
            outputs[f"infeasible_{check}"] = flag[check].astype(float)
        outputs["infeasible"] = bad.astype(float)
        outputs["infeasible_count"] = float(bad.sum())

    def compute_partials(self, inputs, partials) -> None:
        responses = {k: np.array(inputs[f"response:{k}"], dtype=float)
                     for k in self._response_units}
        for name, readers in self._readers.items():
            if not readers:
                continue
            x = responses[name].copy()
            h = 1e-6 * np.maximum(np.abs(x), 1e-8)
            with np.errstate(all="ignore"):
                responses[name] = x + h
                up = self._values(responses, readers)
                responses[name] = x - h
                down = self._values(responses, readers)
            responses[name] = x
            for m in readers:
                partials[m.id, f"response:{name}"] = (up[m.id] - down[m.id]) / (2.0 * h)


class VehicleMetricsGroup(om.Group):
    """Vehicle-level analysis: steady state, transient model, metric plugins.

    Options: ``metrics`` (plugin objects), ``vec_size``, ``config``, ``step_dt``,
    ``bump_dt``, ``raise_on_infeasible``, ``steering`` (the vehicle's steering-system
    plugin object, :class:`mdo_handling.plugin_api.SteeringSystem`; None: the present
    model). The model inputs (SI names of
    :data:`~components.vehicle_metrics.parameters.ALL_INPUTS`) and the metric outputs are
    promoted to the group; connect across groups explicitly.
    """

    def initialize(self) -> None:
        self.options.declare("metrics", types=(list, tuple))
        self.options.declare("vec_size", default=1, types=int, lower=1)
        self.options.declare("config", default=FULL_MODEL, types=ModelConfig)
        self.options.declare("step_dt", default=0.005, types=float)
        self.options.declare("bump_dt", default=5e-4, types=float)
        self.options.declare("raise_on_infeasible", default=True, types=bool)
        self.options.declare("steering", default=None, recordable=False)

    def setup(self) -> None:
        o = self.options
        n, config = o["vec_size"], o["config"]
        inputs = list(ALL_INPUTS)
        self.add_subsystem("steady", SteadyStateComp(vec_size=n, config=config,
                                                     steering=o["steering"]),
                           promotes_inputs=inputs)
        self.add_subsystem("transient", TransientComp(vec_size=n, config=config,
                                                      step_dt=o["step_dt"], bump_dt=o["bump_dt"],
                                                      steering=o["steering"]),
                           promotes_inputs=inputs)
        metric_outputs = [m.id for m in o["metrics"]]
        self.add_subsystem("metrics", MetricsComp(
            metrics=list(o["metrics"]), vec_size=n,
            raise_on_infeasible=o["raise_on_infeasible"]),
            promotes_inputs=[("response:speed", "speed")],
            promotes_outputs=[*metric_outputs, "infeasible", "infeasible_count"])
        for name in STEADY_OUTPUTS:
            self.connect(f"steady.{name}", f"metrics.response:{name}")
        for name in TRANSIENT_OUTPUTS:
            self.connect(f"transient.{name}", f"metrics.response:{name}")


def metric_units(metric_id: str) -> str | None:
    """Return the units the model reports a built-in metric in (Table 4)."""
    return {**STEADY_OUTPUTS, **TRANSIENT_OUTPUTS}.get(metric_id)


__all__ = [
    "FEASIBILITY_INPUTS",
    "METRIC_IDS",
    "STEADY_OUTPUTS",
    "TRANSIENT_OUTPUTS",
    "MetricsComp",
    "SteadyStateComp",
    "TransientComp",
    "VehicleMetricsGroup",
    "metric_units",
]
