"""Disturbance, coupled-dynamics, road-adaptability, straight-line and roll-over metrics.

Scenarios (Appendix A; speed ``p["speed"]``, 80 km/h):

* Yaw-moment sensitivity (K15): steering wheel held straight, a step external yaw moment
  at the CG (side-wind moment, Appendix A "Disturbance Sensitivity", Eq. A.13-A.14 with
  the lateral force left out); metric = steady yaw rate per moment, deg/s per kN*m.
* Yaw-rate increment accelerating out of a turn (K16): steady turn at ``lateral_accel``
  with the steering wheel held; the driven axle then transmits ``m a_x`` and the speed
  rises (:func:`accel_out_of_turn_state`); quasi-static sequence evaluated 1 s later
  (:func:`yaw_rate_increment_accel`). Metric ``100 (r_n / r_0 - 1)``.
* Yaw-rate increment cornering over a single bump (K17): steady turn at
  ``lateral_accel``; both wheels of the front, then (``L / V`` later) the rear axle roll
  over a half-sine strip (:func:`single_bump_profile`); each wheel's load follows a
  one-mass wheel-hop model (:func:`wheel_hop_loads`), each tire's steady force at its
  operating slip follows the load through B.31 (:func:`bump_force_inputs`) and enters the
  linear model through its tire-lag equations (B.32-B.34). Metric: Eq. A.2
  (:func:`rough_road_cornering_index`).
* Straight-line stability index (K18): Eq. A.5 with static per-tire cornering
  stiffness and the longitudinal-force compliance steer of the vehicle file.
* Pitch gradient (K19): braking at ``a_x`` with front share ``brake_distribution_front``;
  the suspensions carry the load transfer ``m a_x h / L`` less the anti-dive (front) and
  anti-lift (rear) reactions ``F_x tan(theta)`` of the side-view swing-arm angles at the
  contact patches (outboard brakes; Gillespie, "Fundamentals of Vehicle Dynamics", ch. 7
  "anti-dive suspension"; Milliken & Milliken sec. 17.6), so the pitch is
  ``(dF_sf / 2 k_f + dF_sr / 2 k_r) / L`` per unit ``a_x``.
* Static stability factor (K20): ``T / 2h``; NHTSA stars from Table 26.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from components.tire import lateral_force
from components.vehicle_metrics import time_response
from components.vehicle_metrics.linear_model import (
    IX,
    Descriptor,
    StateSpace,
    reduced,
    steady_state,
)
from components.vehicle_metrics.modal_blocks import conjugate_modes
from components.vehicle_metrics.parameters import FULL_MODEL, ModelConfig
from components.vehicle_metrics.steady_state import steady_state_gains, steady_turn
from components.vehicle_metrics.time_response import simulate_linear, variable_extremes
from components.vehicle_metrics.tire_axle import axle_characteristics, tire_coefficients

NHTSA_THRESHOLDS = (1.04, 1.13, 1.25, 1.45)
"""Lower SSF limits of 2, 3, 4 and 5 stars (Table 26)."""


def yaw_moment_sensitivity(sys: Descriptor) -> np.ndarray:
    """Return the steady yaw rate per external yaw moment, deg/(kN*m*s)."""
    return np.degrees(np.real(steady_state(sys)[:, IX["r"], 1])) * 1000.0


def accel_out_of_turn_state(p: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Return the scenario of K16 at its evaluation time: speed, drive force, load shift.

    Steady turn at ``lateral_accel`` and ``speed`` with the steering wheel held; at
    ``t = 0`` the driven axle starts to transmit ``m a_x`` (``a_x`` = ``accel_out_of_turn``,
    equal torque to both driven wheels: ``m a_x / 2`` per tire, aerodynamic drag and
    rolling resistance neglected), so the speed rises as ``V(t) = V0 + a_x t``; the state
    is taken at ``t_n`` = ``accel_evaluation_time`` (ISO 7975 and ISO 9816 take their
    characteristic values 1 s after the initiation). The longitudinal load transfer is
    ``m a_x h / L`` (per wheel half of it), front to rear.
    """
    m, L = p["mass_total"], p["wheelbase"]
    ax = p["accel_out_of_turn"]
    drive = m * ax / 2.0
    rear = p["drive_rear"]
    return {
        "speed": p["speed"] + ax * p["accel_evaluation_time"],
        "longitudinal_load_transfer": m * ax * p["cg_height"] / (2.0 * L),
        "drive_force_rear": rear * drive,
        "drive_force_front": (1.0 - rear) * drive,
    }


SETTLED_STEER = 1e-14
"""Relative steer residual of K16's solve at which every design has converged (round-off)."""

SOLVE_ITERATIONS = 6
"""Secant steps of the K16 lateral-acceleration solve after a first step on the tangent
slope (superlinear: the steer residual is below 1e-10 of the steer after 4 at the
reference, after 6 at 0.35 g); a design whose last residual exceeds 1e-10 of the steer gets
``nan`` (flagged infeasible)."""


def yaw_rate_increment_accel(
    p: Mapping[str, np.ndarray], config: ModelConfig = FULL_MODEL,
    steady: tuple[Mapping, Mapping] | None = None,
) -> np.ndarray:
    """Return the yaw-rate change (%) accelerating out of the steady turn (K16).

    Quasi-static sequence (:func:`accel_out_of_turn_state`): the yaw rate at ``t_n`` is
    the steady turn (:func:`~components.vehicle_metrics.steady_state.steady_turn`: B.31 at
    every tire's load and camber, the driven tires' lateral force reduced by the combined
    slip of :func:`components.tire.combined_lateral_force`) at the speed ``V(t_n)`` with the
    same steering-wheel angle as before. ``a_y`` is solved from
    ``steer(a_y, V_n, drive) = steer(a_y0, V0)``; metric ``100 (r_n / r_0 - 1)``,
    ``r = a_y / V`` (Bergman's understeer-angle increment, Eq. A.3, as a yaw-rate change).
    For a linear bicycle this is ``(V_n/V0) (1 + K V0**2/L) / (1 + K V_n**2/L) - 1``.
    ``steady``: :func:`~components.vehicle_metrics.tire_axle.axle_characteristics` of ``p``
    and its :func:`~components.vehicle_metrics.steady_state.steady_state_gains` (computed
    when not given); the turns at ``lateral_accel`` reuse their operating points.
    """
    V0, ay0 = p["speed"], p["lateral_accel"]
    if steady is None:
        axle = axle_characteristics(p, config)
        steady = (axle, steady_state_gains(p, axle, config))
    target = steady_turn(p, ay0, V0, config, steady[1], op=steady[0]["op"])["steer"]
    state = accel_out_of_turn_state(p)
    q = {**p, **{k: v for k, v in state.items() if k != "speed"}}
    Vn = state["speed"]
    after_axle = axle_characteristics(q, config)
    after = steady_state_gains(q, after_axle, config)
    slope = p["wheelbase"] / Vn**2 + after["understeer_gradient"]
    ay_prev = ay0 + 0.0 * Vn
    res_prev = steady_turn(q, ay_prev, Vn, config, after, op=after_axle["op"])["steer"] - target
    ay = ay_prev - res_prev / slope
    # a real design stops once its residual is at round-off (the remaining steps would
    # move its a_y by less than 1e-14 of it): its a_y, residual and tire check are then
    # kept, so that its value does not depend on the designs beside it; the loop ends when
    # every design has stopped. Complex-step probes and the reference path take every step.
    early = not np.iscomplexobj(ay) and not time_response.on_reference_path()
    running = np.ones(np.shape(ay), dtype=bool)
    residual, ok = res_prev, np.ones(np.shape(ay), dtype=bool)
    for _ in range(SOLVE_ITERATIONS):  # secant steps from the tangent's first step
        turn = steady_turn(q, ay, Vn, config, after)
        new_residual = turn["steer"] - target
        step = ay - ay_prev
        moved = (np.real(step) != 0.0) & (np.real(new_residual - res_prev) != 0.0)
        secant = np.where(moved, (new_residual - res_prev) / np.where(moved, step, 1.0),
                          slope)
        ay_prev, res_prev = ay, new_residual
        if not early:
            residual, ok = new_residual, turn["ok"]
            ay = ay - new_residual / secant
            continue
        residual = np.where(running, new_residual, residual)
        ok = np.where(running, turn["ok"], ok)
        ay = np.where(running, ay - new_residual / secant, ay)
        running &= ~(np.abs(new_residual) <= SETTLED_STEER * np.abs(target))
        if not running.any():
            break
    converged = (np.abs(np.real(residual)) <= 1e-10 * np.abs(np.real(target))) & ok
    return np.where(converged, 100.0 * ((ay / Vn) / (ay0 / V0) - 1.0), np.nan)


def single_bump_profile(p: Mapping[str, np.ndarray], t: np.ndarray) -> dict[str, np.ndarray]:
    """Return the road height (m) under the front and rear wheels over time, ``(N, K)``.

    The scenario of K17 (Appendix A, "Road Adaptability"): a single strip across the lane
    (Bergman's single-bump test, Fig. 56) that both wheels of an axle cross at once, the
    front axle at ``t = 0`` and the rear ``L / V`` later, at constant speed with steering
    and throttle held. Cross-section: a half sine of ``bump_height`` over ``bump_length``
    (Fig. 56 is a trapezoidal strip whose dimensions the text does not give).
    """
    V = np.real(p["speed"])[:, None]
    length = np.real(p["bump_length"])[:, None]
    height = np.real(p["bump_height"])[:, None]
    out = {}
    for axle, delay in (("front", 0.0 * V), ("rear", np.real(p["wheelbase"])[:, None] / V)):
        # the samples some wheel of the population is on the strip (t ascending), with two
        # samples' margin for rounding; the others are zero
        on = slice(max(0, int(np.searchsorted(t, float(np.min(delay)))) - 2),
                   int(np.searchsorted(t, float(np.max(delay + length / V)))) + 2)
        x = V * (t[None, on] - delay)
        road = np.zeros((V.shape[0], t.size))
        road[:, on] = np.where((x >= 0.0) & (x <= length),
                               height * np.sin(np.pi * x / length), 0.0)
        out[axle] = road
    return out


def _wheel_hop_system(p: Mapping[str, np.ndarray]
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return ``A`` ``(2N, 2, 2)``, ``B`` ``(2N, 2, 1)`` and ``k_t`` ``(2N,)`` of the
    wheel-hop model of :func:`wheel_hop_loads` (front wheels, then rear; state ``z, z'``)."""
    def both(key: str) -> np.ndarray:
        return np.real(np.concatenate([p[f"{key}_front"], p[f"{key}_rear"]]))

    mu = both("unsprung_mass") / 2.0
    kw, cw = both("wheel_rate"), both("shock_damping")
    kt = np.real(np.concatenate([p["tire_vertical_stiffness"]] * 2))
    n = mu.shape[0]
    A = np.zeros((n, 2, 2))
    A[:, 0, 1] = 1.0
    A[:, 1, 0] = -(kw + kt) / mu
    A[:, 1, 1] = -cw / mu
    B = np.zeros((n, 2, 1))
    B[:, 1, 0] = kt / mu
    return A, B, kt


DECAY_BLOCK = 64
"""Samples per block of :func:`_free_decay`'s powers ``d^j = d^(B b) d^i``."""


def _free_decay(modes: time_response.Modes, q: np.ndarray, dt: float, z: np.ndarray
                ) -> None:
    """Write into ``z`` ``(n, blocks, B)`` the displacements of wheel-hop models released
    from the modal states ``q`` ``(n, 2)`` on a flat road: ``z[:, b, i - 1] = s_0 sum_m
    V_0m q_m d_m^(B b + i)``, ``i = 1 .. B`` (``B`` = :data:`DECAY_BLOCK`), ``d =
    e^(lam dt)`` (``A_b = V diag(lam) V^-1`` of the balanced ``modes``), each conjugate
    pair as twice the real part of one mode (:func:`conjugate_modes`).

    The recursion with zero input, in closed form: ``c d^(B b + i) = (c d^(B b)) d^i``,
    the block factors and the in-block powers as cumulative products (relative error of
    a few ulps per factor), ``Re`` of each product from real parts.
    """
    weights = (modes.scale[:, :1] * modes.V[:, 0, :])[:, None, :]
    lam, start, out = conjugate_modes(modes.lam, q[:, :, None], weights)
    n, width = lam.shape
    blocks = z.shape[1]
    inner = np.cumprod(np.broadcast_to(np.exp(lam * dt)[:, :, None], (n, width, DECAY_BLOCK)),
                       axis=2)
    outer = np.ones((n, width, blocks), dtype=complex)
    if blocks > 1:
        outer[:, :, 1:] = np.cumprod(np.broadcast_to(inner[:, :, -1:], (n, width, blocks - 1)),
                                     axis=2)
    outer *= (out[:, 0, :] * start[:, :, 0])[:, :, None]
    product = np.empty_like(z)
    for k in range(width):
        np.multiply(outer[:, k, :, None].real, inner[:, k, None, :].real, out=product)
        if k == 0:
            z[...] = product
        else:
            z += product
        np.multiply(outer[:, k, :, None].imag, inner[:, k, None, :].imag, out=product)
        z -= product


def _modal_state(modes: time_response.Modes, x: np.ndarray) -> np.ndarray:
    """Return ``q = V^-1 (x / s)`` ``(n, 2)``: the modal state of the state ``x`` ``(n, 2)``
    in the balanced decomposition ``modes``."""
    with np.errstate(all="ignore"):
        q = np.linalg.solve(modes.V, (x / modes.scale)[:, :, None].astype(complex))
    return q[:, :, 0]


def _wheel_hop_by_windows(A: np.ndarray, B: np.ndarray, kt: np.ndarray,
                          road: Mapping[str, np.ndarray], dt: float,
                          modes: time_response.Modes
                          ) -> tuple[dict[str, np.ndarray], np.ndarray] | None:
    """Return the load changes of :func:`wheel_hop_loads` and the models' modal states
    ``(2N, 2)`` (``V^-1`` of the balanced state) at the last sample; ``None`` where the
    windows below do not fit in the samples.

    An axle's road is zero outside the samples its strip covers, so its wheels are
    simulated only on the window from the sample before the first nonzero road height
    of any of them (the state there is zero: from rest with zero input) to the sample
    after the last, both axles in one batch on windows of the longer one's length (the
    shorter padded with flat road); from the window's end on, the road is flat and the
    recursion is the free response (:func:`_free_decay`). The same recursion as the whole
    history's simulation, to round-off.
    """
    names = ("front", "rear")
    K = road["front"].shape[1]
    half = A.shape[0] // 2
    spans = {}
    for name in names:
        cols = np.flatnonzero((road[name] != 0.0).any(axis=0))
        spans[name] = (max(int(cols[0]) - 1, 0), min(int(cols[-1]) + 2, K)) if cols.size \
            else (0, 1)
    width = max(stop - first for first, stop in spans.values())
    if any(first + width > K for first, _ in spans.values()):
        return None
    w = np.zeros((A.shape[0], width))
    for i, name in enumerate(names):
        first, stop = spans[name]
        w[i * half:(i + 1) * half, :stop - first] = road[name][:, first:stop]
    x = simulate_linear(A, B, w[:, :, None], dt, modes=modes)
    q = _modal_state(modes, x[:, -1])
    loads = {}
    for i, name in enumerate(names):
        rows = slice(i * half, (i + 1) * half)
        first = spans[name][0]
        end = first + width  # the first sample of the free response
        blocks = -(-(K - end) // DECAY_BLOCK)
        z = np.zeros((half, end + blocks * DECAY_BLOCK))
        z[:, first:end] = x[rows, :, 0]
        if blocks:
            part = modes.take(rows)
            tail = z[:, end:].reshape(half, blocks, DECAY_BLOCK, copy=False)
            _free_decay(part, q[rows], dt, tail)
            q[rows] *= np.exp(part.lam * dt) ** (K - end)
        load = z[:, :K]
        np.subtract(road[name], load, out=load)
        load *= kt[rows, None]
        loads[name] = load
    return loads, q


def _wheel_hop(p: Mapping[str, np.ndarray], road: Mapping[str, np.ndarray], dt: float,
               final_state: bool = True
               ) -> tuple[dict[str, np.ndarray], np.ndarray | None, np.ndarray,
                          time_response.Modes, np.ndarray]:
    """Return the load changes of :func:`wheel_hop_loads`, the models' modal states at
    the last sample ``(2N, 2)``, ``k_t``, the
    :class:`~components.vehicle_metrics.time_response.Modes` and the last road height
    ``(2N,)`` (front wheels, then rear).

    Through windows and free responses (:func:`_wheel_hop_by_windows`) where every
    model is in modal form; inside
    :func:`~components.vehicle_metrics.time_response.reference_path` (or with a nearly
    defective model) the whole history is simulated, with only the displacement as its
    output (as before issue 16) unless ``final_state`` is asked for (the modal states are
    then ``None`` without it).
    """
    A, B, kt = _wheel_hop_system(p)
    modes = time_response.balanced_modes(A)  # A = S V diag(lam) V^-1 S^-1
    last = np.concatenate([road["front"][:, -1], road["rear"][:, -1]])
    windows = None
    if modes.modal.all() and not time_response.on_reference_path():
        windows = _wheel_hop_by_windows(A, B, kt, road, dt, modes)
    if windows is not None:
        return (*windows, kt, modes, last)
    w = np.concatenate([road["front"], road["rear"]])
    C = np.eye(2) if final_state else np.array([[1.0, 0.0]])
    x = simulate_linear(A, B, w[:, :, None], dt, np.broadcast_to(C, (A.shape[0], *C.shape)),
                        modes=modes)
    q = _modal_state(modes, x[:, -1]) if final_state else None
    load = kt[:, None] * (w - x[:, :, 0])
    half = A.shape[0] // 2
    return {"front": load[:half], "rear": load[half:]}, q, kt, modes, last


def wheel_hop_loads(p: Mapping[str, np.ndarray], road: Mapping[str, np.ndarray],
                    dt: float) -> dict[str, np.ndarray]:
    """Return the tire load change (N) of a front and a rear wheel, ``(N, K)``.

    One-mass wheel-hop model per wheel (Gillespie, "Fundamentals of Vehicle Dynamics",
    ch. 5; body fixed): ``m_u z'' + c z' + (k_w + k_t) z = k_t w`` with the unsprung mass
    of one wheel, the wheel rate and damper at the wheel and the tire's radial stiffness;
    load change ``k_t (w - z)``. Front and rear are one batch of ``2N`` models, the exact
    recursion of :func:`~components.vehicle_metrics.time_response.simulate_linear` for the
    sampled road (:func:`_wheel_hop`).
    """
    return _wheel_hop(p, road, dt, final_state=False)[0]


def wheel_hop_loads_and_tail(p: Mapping[str, np.ndarray], road: Mapping[str, np.ndarray],
                             dt: float) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Return :func:`wheel_hop_loads` and a bound ``(N,)`` per axle on the load change
    at every time after the last sample, for a road that is flat from the last sample on.

    After the strip the wheel is a free response ``x' = A x`` from its last state ``x``;
    with ``A = V diag(lam) V^-1`` and ``q = V^-1 x``, ``|z(t)| <= sum_j |V_0j| |q_j|``
    while no mode grows (``Re lam <= 0``), and the load change is ``-k_t z`` (``V`` of
    the balanced decomposition the simulation uses). Infinite for a wheel with a growing
    mode or a nearly defective ``A``.
    """
    loads, q, kt, modes, last = _wheel_hop(p, road, dt)
    with np.errstate(all="ignore"):
        bound = kt * modes.scale[:, 0] * np.sum(np.abs(modes.V[:, 0, :] * q), axis=1)
    ok = modes.modal & np.all(modes.lam.real <= 0.0, axis=1) & (last == 0.0)
    bound = np.where(ok & np.isfinite(bound), bound, np.inf)
    half = bound.shape[0] // 2
    return loads, {"front": bound[:half], "rear": bound[half:]}


FORCE_BLOCK_ELEMENTS = 1 << 16
"""Load-history values per block of :func:`bump_force_inputs` (512 kB per float array)."""

FORCE_BLOCK_SAMPLES = 128
"""Most samples per block of :func:`bump_force_inputs` (so that a small population's
blocks after the bump can take the polynomial)."""

SMALL_LOAD_FRACTION = 0.1
"""Load changes up to this fraction of the smaller static tire load of an axle take the
interpolating polynomial of :func:`small_load_polynomial` in :func:`bump_force_inputs`."""

SMALL_LOAD_DEGREE = 10
"""Degree of that polynomial (even: its Chebyshev nodes exclude zero)."""


def _axle_force_change(alpha: np.ndarray, gamma: np.ndarray, coeffs: Mapping,
                       sides: list[tuple[np.ndarray, np.ndarray]], dfz: np.ndarray
                       ) -> np.ndarray:
    """Return ``sum_tires Fy(alpha, max(Fz0 + dFz, 1 N)) - Fy(alpha, Fz0)`` (N), B.31."""
    total = 0.0
    for fz0, static in sides:
        fz = np.maximum(fz0 + dfz, 1.0)
        total = total + (lateral_force(alpha, fz, gamma, coeffs) - static)
    return total


def small_load_polynomial(alpha: np.ndarray, gamma: np.ndarray, coeffs: Mapping,
                          sides: list[tuple[np.ndarray, np.ndarray]], half_width: np.ndarray,
                          degree: int = SMALL_LOAD_DEGREE) -> np.ndarray:
    """Return ``c`` ``(N, degree)`` with ``dF(dFz) ~ sum_k c[:, k - 1] s^k``, ``s = dFz / h``.

    The axle's force change of :func:`_axle_force_change` on ``|dFz| <= h`` (``h`` =
    ``half_width`` ``(N, 1)``) is ``s P(s)`` with ``P`` the polynomial of degree
    ``degree - 1`` interpolating ``dF / s`` at the ``degree`` Chebyshev points of the
    first kind ``s_j = cos(pi (j + 1/2) / degree)`` (``degree`` even, so none is zero and
    ``dF(0) = 0`` exactly). B.31 is analytic in the load near a static load ``Fz0 >= 1 N``
    (its nearest singularities are a distance of order ``Fz0`` and ``a4`` away), so on an
    interval of ``h = 0.1 Fz0`` the interpolation error falls geometrically with the
    degree (Trefethen, "Approximation Theory and Approximation Practice", ch. 8: like
    ``rho^-degree`` with ``rho`` of order ``2 Fz0 / h``); it is measured against the
    Magic Formula in ``tests/test_time_response_modal.py``.
    """
    if degree % 2:
        raise ValueError(f"degree must be even (a Chebyshev node at zero), got {degree}")
    nodes, inverse = _chebyshev_interpolation(degree)
    values = _axle_force_change(alpha, gamma, coeffs, sides, half_width * nodes[None, :])
    values = values / nodes[None, :]
    # c = V^-1 (dF / s) design by design, as products summed along a contiguous axis: a
    # design's coefficients do not depend on the designs beside it (a batched solve or
    # matrix product may order its sums by the batch's size)
    return (values[:, None, :] * inverse[None, :, :]).sum(axis=2)


@functools.cache
def _chebyshev_interpolation(degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Return the ``degree`` Chebyshev points of the first kind and the inverse of their
    Vandermonde matrix ``V[j, k] = s_j^k`` (condition number below 1e4 for degree 10)."""
    nodes = np.cos(np.pi * (np.arange(degree) + 0.5) / degree)
    return nodes, np.linalg.inv(nodes[:, None] ** np.arange(degree)[None, :])


def _polynomial_force_change(c: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Return ``s P(s)`` (Horner) with the coefficients of :func:`small_load_polynomial`."""
    value = c[:, -1:] * s
    for k in range(c.shape[1] - 2, -1, -1):
        value += c[:, k:k + 1]
        value *= s
    return value


@dataclass
class AxleForceModel:
    """B.31's force change of one axle's two tires as a function of the load change.

    ``alpha``, ``gamma`` (deg) and the static loads of ``sides`` (``(Fz0, Fy(Fz0))`` per
    tire) are the steady turn's (``axle["op"]``), columns ``(N, 1)``; ``half_width`` and
    ``poly`` the interval and coefficients of :func:`small_load_polynomial` (None inside
    :func:`~components.vehicle_metrics.time_response.reference_path`).
    """

    alpha: np.ndarray
    gamma: np.ndarray
    coeffs: Mapping
    sides: list[tuple[np.ndarray, np.ndarray]]
    half_width: np.ndarray
    poly: np.ndarray | None


def axle_force_models(p: Mapping[str, np.ndarray], axle: Mapping) -> dict[str, AxleForceModel]:
    """Return the :class:`AxleForceModel` of the front and the rear axle."""
    coeffs = {k: np.real(v)[:, None] if np.ndim(v) else v
              for k, v in tire_coefficients(p).items()}
    exact_everywhere = time_response.on_reference_path()
    models = {}
    for name in ("front", "rear"):
        op = axle["op"][name]
        alpha, gamma = (np.real(op[k])[:, None] for k in ("alpha", "gamma"))
        static_loads = [np.real(op[side])[:, None] for side in ("fz_in", "fz_out")]
        sides = [(fz0, lateral_force(alpha, fz0, gamma, coeffs)) for fz0 in static_loads]
        half = SMALL_LOAD_FRACTION * np.minimum(*static_loads)
        poly = None if exact_everywhere else small_load_polynomial(alpha, gamma, coeffs,
                                                                   sides, half)
        models[name] = AxleForceModel(alpha, gamma, coeffs, sides, half, poly)
    return models


BUMP_INPUTS = [2, 3]
"""The linear model's inputs the axle-force disturbances of the single bump enter (front,
rear: the additive inputs of the axles' steady-state forces)."""


def bump_force_inputs(p: Mapping[str, np.ndarray], axle: Mapping, loads: Mapping[str, np.ndarray],
                      models: Mapping[str, AxleForceModel] | None = None) -> np.ndarray:
    """Return the axle-force disturbances ``u`` (N, K, 2) of the wheel-load changes.

    Each tire's steady force at its operating slip angle and camber (``axle["op"]``)
    follows its load through B.31: ``dF = sum_tires Fy(alpha, Fz0 + dFz) - Fy(alpha, Fz0)``
    (static loss of cornering power, Appendix A; a wheel that leaves the ground has
    ``Fz`` = 1 N). The linear model's tire-lag equations (B.32-B.34) take it as the
    additive input of the axle's steady-state force (front, rear: the model's inputs
    :data:`BUMP_INPUTS`).

    Samples whose load change is within :data:`SMALL_LOAD_FRACTION` of the axle's
    smaller static load (most of the wheel-hop decay after the bump) take the
    interpolating polynomial of :func:`small_load_polynomial` instead of B.31 itself, each
    sample by its own load change, so that a design's forces are the same whatever designs
    are evaluated beside it; inside
    :func:`~components.vehicle_metrics.time_response.reference_path` B.31 is evaluated on
    every sample, as before issue 16. ``models``: :func:`axle_force_models` (computed
    when not given).
    """
    models = axle_force_models(p, axle) if models is None else models
    first = next(iter(loads.values()))
    u = np.zeros((*first.shape, 2))
    # the Magic Formula's dozens of elementwise passes on column blocks of about
    # FORCE_BLOCK_ELEMENTS values, which stay in the processor cache (elementwise, so the
    # same values as on the whole history)
    width = max(1, min(FORCE_BLOCK_SAMPLES, FORCE_BLOCK_ELEMENTS // max(1, first.shape[0])))
    for col, name in enumerate(("front", "rear")):
        mdl = models[name]
        for s in range(0, first.shape[1], width):
            block = loads[name][:, s:s + width]
            if mdl.poly is not None and not block.any():
                continue  # the polynomial's value at zero load change: exactly zero
            large = None if mdl.poly is None else np.abs(block) > mdl.half_width
            if large is None or large.all():
                u[:, s:s + width, col] = _axle_force_change(mdl.alpha, mdl.gamma, mdl.coeffs,
                                                            mdl.sides, block)
                continue
            value = _polynomial_force_change(mdl.poly, block / mdl.half_width)
            if large.any():
                # each sample's own choice, so that a design's forces do not depend on
                # the designs beside it: B.31 on the samples beyond the polynomial's interval
                rows, cols = np.nonzero(large)
                value[rows, cols] = _axle_force_change(*_rows_of(mdl, rows), block[rows, cols])
            u[:, s:s + width, col] = value
    return u


def _rows_of(mdl: AxleForceModel, rows: np.ndarray) -> tuple:
    """Return ``alpha, gamma, coeffs, sides`` of :class:`AxleForceModel` ``mdl`` at the
    designs ``rows`` (one value per row index, 1-D)."""
    coeffs = {k: v[rows, 0] if np.ndim(v) else v for k, v in mdl.coeffs.items()}
    sides = [(fz0[rows, 0], static[rows, 0]) for fz0, static in mdl.sides]
    return mdl.alpha[rows, 0], mdl.gamma[rows, 0], coeffs, sides


FORCE_BOUND_MARGIN = 1e-6
"""Relative margin of :func:`bump_force_bound` (the interpolating polynomial and B.31
differ by about 1e-15 of the force change on Table 22's box, see
``tests/test_time_response_modal.py``)."""


def bump_force_bound(models: Mapping[str, AxleForceModel], load_bounds: Mapping[str, np.ndarray]
                     ) -> np.ndarray:
    """Return ``(N, 2)``: bounds on ``|u|`` of :func:`bump_force_inputs` for load changes
    ``|dFz| <= load_bounds[axle]`` (front, rear).

    Within the polynomial's interval, ``|s P(s)| <= sum_k |c_k| r^k`` with ``r = |dFz| / h
    <= 1``, widened by :data:`FORCE_BOUND_MARGIN` of ``sum_k |c_k|`` for B.31 itself;
    infinite beyond the interval (or without the polynomial).
    """
    n = next(iter(load_bounds.values())).shape[0]
    out = np.zeros((n, 2))
    for col, name in enumerate(("front", "rear")):
        mdl = models[name]
        if mdl.poly is None:
            out[:, col] = np.inf
            continue
        r = load_bounds[name] / mdl.half_width[:, 0]
        size = np.abs(mdl.poly)
        value = np.sum(size * r[:, None] ** np.arange(1, size.shape[1] + 1), axis=1)
        bound = value + FORCE_BOUND_MARGIN * size.sum(axis=1)
        out[:, col] = np.where(r <= 1.0, bound, np.inf)
    return out


def rough_road_cornering_index(yaw_rate_change: np.ndarray, r0: np.ndarray) -> np.ndarray:
    """Return Bergman's index (Eq. A.2) in %, signed by the larger excursion.

    ``RRC = (r_max - r_min) / r0`` over the passage (``r`` the yaw rate, ``r0`` its
    steady value before the bump); A.2 is non-negative, Table 4 calls K17 the "increase in
    yaw rate" and Table 8's reference is negative, so the index carries the sign of the
    yaw-rate excursion of larger magnitude (negative: the car loses yaw rate).
    """
    return rough_road_index_from_extremes(yaw_rate_change.max(axis=1),
                                          yaw_rate_change.min(axis=1), r0)


def rough_road_index_from_extremes(high: np.ndarray, low: np.ndarray, r0: np.ndarray
                                   ) -> np.ndarray:
    """Return :func:`rough_road_cornering_index` from the yaw-rate change's extremes."""
    sign = np.where(np.abs(low) > np.abs(high), -1.0, 1.0)
    return 100.0 * sign * (high - low) / r0


BUMP_FIRST_HORIZON = 0.4
"""Seconds after the last rear wheel leaves the strip that :func:`yaw_rate_increment_rough_road`
simulates first; a design whose yaw-rate extremes are not settled by then is simulated
over the whole passage."""


def _bump_yaw_extremes(p: Mapping[str, np.ndarray], ss: StateSpace, axle: Mapping,
                       t: np.ndarray, dt: float, continued: bool
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Return the largest and smallest yaw-rate change over the single bump on ``t``.

    ``continued``: the passage goes on after ``t`` on a flat road; the extremes are then
    those of the whole passage, proven by the tail bounds (wheel loads, forces, yaw
    rate), and ``nan`` for a design they do not settle.
    """
    road = single_bump_profile(p, t)
    models = axle_force_models(p, axle)
    if continued:
        loads, load_bounds = wheel_hop_loads_and_tail(p, road, dt)
        beyond = bump_force_bound(models, load_bounds)
    else:
        loads, beyond = wheel_hop_loads(p, road, dt), None
    u = bump_force_inputs(p, axle, loads, models)
    ((high, low),) = variable_extremes(ss, u, dt, [("r", False)], beyond=beyond,
                                       inputs=BUMP_INPUTS)
    return high, low


def _take_rows(p: Mapping[str, np.ndarray], ss: StateSpace, axle: Mapping, rows: np.ndarray
               ) -> tuple[dict, StateSpace, dict]:
    """Return the inputs of :func:`_bump_yaw_extremes` for the designs ``rows`` only."""
    n = ss.A.shape[0]
    sub_p = {k: v[rows] if np.ndim(v) and np.shape(v)[0] == n else v for k, v in p.items()}
    sub_ss = ss.take(rows)
    sub_axle = {"op": {name: {k: np.asarray(axle["op"][name][k])[rows]
                              for k in ("alpha", "gamma", "fz_in", "fz_out")}
                       for name in ("front", "rear")}}
    return sub_p, sub_ss, sub_axle


def yaw_rate_increment_rough_road(
    p: Mapping[str, np.ndarray], sys: Descriptor, axle: Mapping,
    duration: float = 1.5, dt: float = 5e-4,
) -> np.ndarray:
    """Return K17 (%): Eq. A.2 cornering at ``lateral_accel`` over the single bump.

    Scenario (:func:`single_bump_profile`) -> wheel loads (:func:`wheel_hop_loads`) ->
    axle-force inputs (:func:`bump_force_inputs`) -> the linear model's yaw-rate response
    -> :func:`rough_road_cornering_index`; each step can be replaced independently.

    The passage is ``duration + max(L / V)`` long. It is first simulated up to
    :data:`BUMP_FIRST_HORIZON` after the rear wheels leave the strip, with bounds on
    the rest (:func:`wheel_hop_loads_and_tail`, :func:`bump_force_bound`, and the yaw
    rate's of ``simulate_linear(..., beyond=...)``); only designs whose extremes these do
    not settle are simulated over the whole passage. The extremes are those of the whole
    passage either way (inside ``reference_path``: always the whole passage).
    """
    V = np.real(p["speed"])
    L = np.real(p["wheelbase"])
    t = np.arange(0.0, duration + float(np.max(L / V)) + 0.5 * dt, dt)
    ss = reduced(sys)
    leave = float(np.max((L + np.real(p["bump_length"])) / V))
    first = int(np.searchsorted(t, leave + BUMP_FIRST_HORIZON)) + 1
    if time_response.on_reference_path() or first >= t.size:
        high, low = _bump_yaw_extremes(p, ss, axle, t, dt, continued=False)
    else:
        high, low = _bump_yaw_extremes(p, ss, axle, t[:first], dt, continued=True)
        again = np.flatnonzero(np.isnan(high))
        if again.size:
            high[again], low[again] = _bump_yaw_extremes(
                *_take_rows(p, ss, axle, again), t, dt, continued=False)
    return rough_road_index_from_extremes(high, low, np.real(p["lateral_accel"]) / V)


def straight_line_stability_index(
    p: Mapping[str, np.ndarray], axle: Mapping[str, np.ndarray]
) -> np.ndarray:
    """Return Eq. A.5, N*m/N: ``T/2 / P_wf + L/2 (C_F LFCS_F + C_R LFCS_R (1-P_wf)/P_wf)``.

    ``P_wf = b / L`` is the front weight fraction, ``C`` the per-tire cornering stiffness at
    the static loads and ``LFCS`` the toe-out per braking force (A.5's nomenclature).
    """
    pwf = p["cg_to_rear_axle"] / p["wheelbase"]
    lf = axle["c_front_static"] * p["long_force_compliance_steer_front"]
    lr = axle["c_rear_static"] * p["long_force_compliance_steer_rear"]
    return p["track_width"] / 2.0 / pwf + p["wheelbase"] / 2.0 * (lf + lr * (1.0 - pwf) / pwf)


def rear_anti_lift_tangent(p: Mapping[str, np.ndarray]) -> np.ndarray:
    """Return ``tan`` of the rear anti-lift angle at the contact patch (outboard brakes).

    The brake torque of an outboard brake is reacted by the wheel carrier, so the
    braking force acts on the side-view swing arm at the contact patch (Milliken &
    Milliken, "Race Car Vehicle Dynamics", sec. 17.6), while ``anti_squat_angle_rear`` is
    the wheel-centre angle of the drive reaction (body-mounted final drive). The carrier's
    pitch rotation per unit bump, ``1 / rear_swing_arm_length``, moves the contact patch,
    a wheel-centre height below the centre, by ``-R / l`` per unit bump:
    ``tan theta_cp = tan theta_wc - R / l`` (``R`` = rear wheel-centre height).
    """
    return np.tan(p["anti_squat_angle_rear"]) - (
        p["unsprung_cg_height_rear"] / p["rear_swing_arm_length"])


def pitch_gradient(p: Mapping[str, np.ndarray]) -> np.ndarray:
    """Return the body pitch angle per braking deceleration, rad/(m/s**2).

    Front anti-dive (contact-patch angle, outboard brakes) and rear anti-lift at the
    contact patch (:func:`rear_anti_lift_tangent`).
    """
    m, L = p["mass_total"], p["wheelbase"]
    transfer = m * p["cg_height"] / L
    share = p["brake_distribution_front"]
    front = transfer - share * m * np.tan(p["anti_dive_angle_front"])
    rear = transfer - (1.0 - share) * m * rear_anti_lift_tangent(p)
    return (front / (2.0 * p["wheel_rate_front"]) + rear / (2.0 * p["wheel_rate_rear"])) / L


def static_stability_factor(p: Mapping[str, np.ndarray]) -> np.ndarray:
    """Return the static stability factor ``T / 2h`` (Appendix A, Table 26)."""
    return p["track_width"] / (2.0 * p["cg_height"])


def nhtsa_stars(ssf: np.ndarray) -> np.ndarray:
    """Return the NHTSA rollover stars (1-5) of Table 26 for static stability factors."""
    return 1.0 + sum((np.real(ssf) >= lim).astype(float) for lim in NHTSA_THRESHOLDS)
