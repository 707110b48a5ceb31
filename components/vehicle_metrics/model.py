"""The whole vehicle-level analysis of a population: responses keyed by metric id.

:func:`evaluate` runs the steady-state budget, the linear transient model (frequency
and step responses), the disturbance, parking and roll-over metrics, and the
feasibility checks, and returns one mapping of arrays ``(N,)``: every built-in metric
under its id in Table 4's units, plus the physical quantities a third-party metric may
need (``speed`` in m/s, gains, the understeer contributions, margins, flags).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from components.steering import (
    ackermann_lock_angles,
    lock_to_lock_turns,
    parking_torque,
    turning_circle_diameter,
)
from components.units import STANDARD_GRAVITY as G
from components.vehicle_metrics import disturbance, feasibility
from components.vehicle_metrics.frequency import transient_metrics
from components.vehicle_metrics.linear_model import descriptor, reduced
from components.vehicle_metrics.loads import (
    cornering_wheel_loads,
    roll_axis_arm,
    roll_divergence_margin,
    static_wheel_loads,
)
from components.vehicle_metrics.parameters import FULL_MODEL, ModelConfig
from components.vehicle_metrics.steady_state import UNDERSTEER_TERMS, steady_state_gains
from components.vehicle_metrics.steering_system import parking_torque_share, with_steering
from components.vehicle_metrics.time_response import (
    on_reference_path,
    overshoot_from_extremes,
    state_space_modes,
    step_steer_roll_extremes,
)
from components.vehicle_metrics.tire_axle import axle_characteristics

DEG = 180.0 / np.pi
PER_G = DEG * G
"""Converts rad/(m/s**2) to deg/G."""

METRIC_IDS = (
    "understeer_gradient", "yaw_rate_gain", "sideslip_gain", "roll_gain",
    "yaw_rate_time_constant", "yaw_rate_damping_ratio", "lateral_accel_phase_lag",
    "roll_overshoot", "steering_torque_gain", "steering_torque_feel", "on_center_torque_lag",
    "lock_to_lock_turns", "turning_circle_diameter", "parking_torque",
    "yaw_moment_sensitivity", "yaw_rate_increment_accel", "yaw_rate_increment_rough_road",
    "straight_line_stability_index", "pitch_gradient", "static_stability_factor",
    "nhtsa_stars",
)
"""The built-in metric ids the model provides (DESIGN.md), in Table 4's units."""


def parking_metrics(p: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Return lock-to-lock turns, turning-circle diameter (m) and parking torque (N*m).

    Issue 3's steering functions: Ackermann lock angles from the inner lock angle, SAE
    J1060 turns, wheel-to-wheel turning circle, and the static parking torque of Eq. A.1
    at the static front wheel load, times the driver's share of it (1 without assist; a
    steering system's at standstill, :mod:`~components.vehicle_metrics.steering_system`).
    """
    inner, outer = ackermann_lock_angles(
        p["lock_angle"], p["wheelbase"], p["track_width"], p["scrub_radius"],
        p["ackermann_fraction"])
    front_load, _ = static_wheel_loads(p)
    return {
        "lock_to_lock_turns": lock_to_lock_turns(inner, outer, p["steering_ratio"]),
        "turning_circle_diameter": turning_circle_diameter(outer, p["wheelbase"],
                                                           p["scrub_radius"]),
        "parking_torque": parking_torque(front_load, p["tire_inflation_pressure"],
                                         p["steering_ratio"], p["parking_friction"])
        * parking_torque_share(p),
    }


def input_table(values: list[np.ndarray], n: int) -> np.ndarray:
    """Return the inputs ``values`` (each ``(n, ...)``) side by side as one ``(n, k)`` array."""
    return np.concatenate([v.reshape(n, -1) for v in values], axis=1)


_STEADY_CACHE: list = []
"""The last :func:`steady_characteristics` call: ``[(key, table, (axle, gains))]``."""


def steady_characteristics(p: Mapping[str, np.ndarray], config: ModelConfig = FULL_MODEL
                           ) -> tuple[dict, dict]:
    """Return :func:`~components.vehicle_metrics.tire_axle.axle_characteristics` of ``p``
    and its :func:`~components.vehicle_metrics.steady_state.steady_state_gains`.

    The steady-state and the transient components of one model run receive the same
    inputs and both need these (the operating point's slip-angle solve and the linearized
    axles), so the last result is kept and returned again for inputs equal to the last
    ones, value for value (a ``nan`` input never matches: computed again). The values are
    shared: callers only read them. Inside
    :func:`~components.vehicle_metrics.time_response.reference_path` (the model as before
    issue 16) and for inputs that are not all ``(N, ...)`` arrays, nothing is kept.
    """
    values = [np.asarray(v) for v in p.values()]
    n = values[0].shape[0] if values and values[0].ndim else 0
    if on_reference_path() or not n or any(v.ndim == 0 or v.shape[0] != n for v in values):
        axle = axle_characteristics(p, config)
        return axle, steady_state_gains(p, axle, config)
    key = (config, tuple(p))
    table = input_table(values, n)
    if _STEADY_CACHE:
        last_key, last_table, result = _STEADY_CACHE[0]
        if (last_key == key and last_table.dtype == table.dtype
                and last_table.shape == table.shape and np.array_equal(last_table, table)):
            return result
    axle = axle_characteristics(p, config)
    result = (axle, steady_state_gains(p, axle, config))
    _STEADY_CACHE[:] = [(key, table, result)]
    return result


def steady_responses(p: Mapping[str, np.ndarray], config: ModelConfig = FULL_MODEL,
                     steering: object | None = None) -> dict[str, np.ndarray]:
    """Return the quasi-static metrics (Table 4 units) and the quantities behind them.

    Steady cornering (B.1-B.23), steering feedback, coupled dynamics (K16), straight-line
    stability (A.5), pitch, roll-over and parking: real-valued algebra that is
    complex-step safe. ``steering``: the vehicle's steering-system plugin object
    (:class:`mdo_handling.plugin_api.SteeringSystem`); None is the present model.
    """
    p = with_steering(p, steering)
    axle, ss = steady_characteristics(p, config)
    out = {f"understeer_{k}": ss[f"understeer_{k}"] * PER_G for k in UNDERSTEER_TERMS}
    wheels = cornering_wheel_loads(p, p["lateral_accel"])
    ssf = disturbance.static_stability_factor(p)
    solved = axle["operating_point_ok"]  # else not finite: flagged infeasible
    out.update(
        understeer_gradient=np.where(solved, ss["understeer_gradient"] * PER_G, np.nan),
        yaw_rate_gain=ss["yaw_rate_gain"],
        sideslip_gain=ss["sideslip_gain"] * PER_G,
        roll_gain=ss["roll_gain"] * PER_G,
        steering_torque_gain=ss["steering_torque_gain"] / DEG,
        steering_torque_feel=ss["steering_torque_feel"] * G,
        lateral_accel_gain=ss["lateral_accel_gain"],
        road_wheel_gain=ss["road_wheel_gain"],
        effective_ratio=ss["effective_ratio"],
        stability_margin=ss["stability_margin"],
        front_axle_cornering_stiffness=axle["c_front"],
        rear_axle_cornering_stiffness=axle["c_rear"],
        yaw_rate_increment_accel=disturbance.yaw_rate_increment_accel(p, config, (axle, ss)),
        straight_line_stability_index=disturbance.straight_line_stability_index(p, axle),
        pitch_gradient=disturbance.pitch_gradient(p) * PER_G,
        static_stability_factor=ssf,
        nhtsa_stars=disturbance.nhtsa_stars(ssf),
        roll_margin=roll_divergence_margin(p),
        sprung_weight_arm=p["sprung_mass"] * G * roll_axis_arm(p),
        operating_lateral_accel=p["lateral_accel"] + 0.0 * p["wheelbase"],
        inner_wheel_load_front=wheels["inner_front"],
        inner_wheel_load_rear=wheels["inner_rear"],
    )
    out.update(parking_metrics(p))
    return out


def transient_responses(
    p: Mapping[str, np.ndarray], config: ModelConfig = FULL_MODEL,
    step_dt: float = 0.005, bump_dt: float = 5e-4, steering: object | None = None,
) -> dict[str, np.ndarray]:
    """Return the metrics of the linear transient model (Table 4 units).

    Frequency responses (K5-K7, K11), the step steer's roll overshoot (K8), the yaw-moment
    sensitivity (K15), the single-bump yaw-rate increment (K17) and the largest eigenvalue
    real part of the model (stability). ``steering`` as in :func:`steady_responses`.
    """
    p = with_steering(p, steering)
    axle, ss = steady_characteristics(p, config)
    sys = descriptor(p, axle, config)
    out = transient_metrics(sys)
    duration = float(np.max(np.real(p.get("step_duration", 6.0))))
    ramp = np.real(p.get("step_ramp_time", 0.15))
    high, low = step_steer_roll_extremes(sys, ss["lateral_accel_gain"], p["lateral_accel"],
                                         ramp_time=ramp, duration=duration, dt=step_dt)
    roll_final = np.real(ss["roll_gain"] * p["lateral_accel"])
    out["roll_overshoot"] = overshoot_from_extremes(high, low, roll_final)
    out["yaw_moment_sensitivity"] = disturbance.yaw_moment_sensitivity(sys)
    out["yaw_rate_increment_rough_road"] = disturbance.yaw_rate_increment_rough_road(
        p, sys, axle, dt=bump_dt)
    out["max_real_eigenvalue"] = state_space_modes(reduced(sys)).lam.real.max(axis=-1)
    return out


FEASIBILITY_INPUTS = ("roll_margin", "stability_margin", "max_real_eigenvalue",
                      "inner_wheel_load_front", "inner_wheel_load_rear", "sprung_weight_arm",
                      "operating_lateral_accel")


def feasibility_flags(responses: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Return the infeasibility flags of the responses (see :mod:`feasibility`)."""
    quantities = {k: responses[k] for k in FEASIBILITY_INPUTS}
    return feasibility.flags(quantities, {k: responses[k] for k in METRIC_IDS if k in responses})


def _population(p: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    p = {k: np.asarray(v, dtype=float) for k, v in p.items()}
    n = max(np.shape(v)[0] if np.ndim(v) else 1 for v in p.values())
    return {k: np.broadcast_to(v, (n,)).copy() if v.ndim == 0 or v.shape[0] != n else v
            for k, v in p.items()}


def evaluate(
    p: Mapping[str, np.ndarray], config: ModelConfig = FULL_MODEL,
    step_dt: float = 0.005, bump_dt: float = 5e-4, steering: object | None = None,
) -> dict[str, np.ndarray]:
    """Return every response of the vehicle-level model for the population ``p`` (SI).

    ``steering``: the vehicle's steering-system plugin object (None: the present model).

    Infeasible designs (``infeasible`` = 1, reasons in ``infeasible_<check>``) have their
    metrics set to ``nan``; ``infeasible_count`` counts them.
    """
    p = _population(p)
    with np.errstate(all="ignore"):
        out = steady_responses(p, config, steering)
        out.update(transient_responses(p, config, step_dt, bump_dt, steering))
        flag = feasibility_flags(out)
    out["speed"] = p["speed"]
    for check in feasibility.CHECKS:
        out[f"infeasible_{check}"] = flag[check].astype(float)
    out["infeasible"] = flag["any"].astype(float)
    out["infeasible_count"] = np.array([float(flag["any"].sum())])
    for k in METRIC_IDS:
        out[k] = np.where(flag["any"], np.nan, np.real(out[k]))
    return out


def check_single(responses: Mapping[str, np.ndarray]) -> None:
    """Raise :class:`~components.vehicle_metrics.feasibility.InfeasibleDesignError` for an
    infeasible first design of ``responses`` (of :func:`evaluate`), with the reason(s)."""
    flag = {c: np.asarray(responses[f"infeasible_{c}"]) > 0.5 for c in feasibility.CHECKS}
    feasibility.raise_if_infeasible(responses, flag)
