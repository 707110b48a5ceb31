"""Frequency-response metrics of the linear model (Table 4, transient and on-centre).

All responses are to the steering-wheel angle at constant speed (ISO 7401 continuous
sinusoidal steer; ISO 13741 weave test for the on-centre lag), evaluated exactly on the
descriptor system ``H(j w) = C (j w E - A)^-1 B`` for the whole population.

* Yaw-rate time constant (K5): ``1 / w45`` with ``w45`` the lowest frequency (rad/s)
  where the phase of ``r / theta_sw`` reaches -45 deg (Weir & DiMarco's equivalent
  time constant, Appendix A), in ms.
* Yaw-rate damping ratio (K6): steady-state gain over the peak gain of ``|r / theta_sw|``
  (Table 4's definition; 1 when the gain never exceeds its steady value).
* Lateral-acceleration phase lag (K7): phase of ``a_y / theta_sw`` at 1 Hz, deg
  (negative = lag), continuous (unwrapped) from zero frequency.
* On-centre steering-torque time lag (K11): ``-phase(T_sw / theta_sw) / w`` at 0.2 Hz, ms
  (positive = the torque lags the angle).
"""

from __future__ import annotations

import numpy as np

from components.vehicle_metrics.linear_model import (
    IX,
    Descriptor,
    frequency_response,
    lateral_acceleration,
    reduced,
    steering_torque,
)
from components.vehicle_metrics.time_response import state_space_modes

_MODAL_CONDITION_LIMIT = 1e8
"""Largest eigenvector-matrix condition number for which the modal form is used."""


def modal_form(sys: Descriptor) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Return ``(lambda, R, D)``: ``Z(s) = sum_i R[:, :, i] / (s - lambda_i) + D``.

    The partial-fraction form of the reduced state space's response to the steering-wheel
    angle (eigen-decomposition ``A = V diag(lambda) V^-1``, ``R = (P V) * (V^-1 B)``,
    ``D = Q``; the balanced decomposition of
    :func:`~components.vehicle_metrics.time_response.state_space_modes`, shared with the
    time responses), for every design: evaluating it at K frequencies costs O(N K n) instead of
    N K linear solves. ``None`` when an eigenvector matrix is ill-conditioned (a nearly
    defective system), in which case the descriptor system is solved directly.
    """
    ss = reduced(sys)
    B, P, Q = (np.real(v) for v in (ss.B, ss.P, ss.Q))
    modes = state_space_modes(ss)  # balanced: A = S A_b S^-1, so V = S V_b
    if not np.all(modes.cond < _MODAL_CONDITION_LIMIT):
        return None
    lam, Vb, s = modes.lam, modes.V, modes.scale
    b = np.linalg.solve(Vb, (B[:, :, :1] / s[:, :, None]).astype(complex))[..., 0]
    residues = np.matmul(P.astype(complex), s[:, :, None] * Vb) * b[:, None, :]
    return lam, residues, Q[:, :, 0].astype(complex)


OUTPUT_VARIABLES = {"lateral_accel": ("beta", "r"),
                    "steering_torque": ("delta", "F_f", "F_r", "phi")}
"""The model variables a derived output is computed from (the others: the output itself)."""


def _variables(sys: Descriptor, w: np.ndarray, names: tuple[str, ...] | None = None
               ) -> np.ndarray:
    """Return the variables' responses to the steering-wheel angle, ``(N, K, 8)``.

    With ``names``, in modal form only those variables are computed (each one's sum over
    the modes is the same as in the whole product); the others are left zero.
    """
    if sys.modal is None:
        sys.modal = modal_form(sys) or ()
    if not sys.modal:
        return frequency_response(sys, w, slice(0, 1))[..., 0]
    lam, residues, direct = sys.modal
    poles = 1.0 / (1j * w[:, :, None] - lam[:, None, :])
    # the modal sums as stacked matrix products (N, K, modes) @ (N, modes, variables)
    if names is None:
        return np.matmul(poles, residues.transpose(0, 2, 1)) + direct[:, None, :]
    rows = [IX[n] for n in names]
    Z = np.zeros((*poles.shape[:2], residues.shape[1]), dtype=complex)
    Z[..., rows] = (np.matmul(poles, residues[:, rows].transpose(0, 2, 1))
                    + direct[:, None, rows])
    return Z


def _response(sys: Descriptor, omega: np.ndarray, output: str) -> np.ndarray:
    """Return the complex response of ``output`` to the steering-wheel angle, ``(N, K)``."""
    w = np.broadcast_to(np.asarray(omega, float), (sys.A.shape[0], np.shape(omega)[-1]))
    Z = _variables(sys, w, OUTPUT_VARIABLES.get(output, (output,)))
    s = 1j * w
    if output == "lateral_accel":
        return lateral_acceleration(sys, Z, s)
    if output == "steering_torque":
        return steering_torque(sys, Z, s)
    return Z[..., IX[output]]


def unwrapped_phase(sys: Descriptor, output: str, omega_end: np.ndarray | float,
                    points: int = 100) -> np.ndarray:
    """Return the continuous phase (rad) of ``output`` at ``omega_end``, ``(N,)``.

    The phase is followed on a logarithmic grid from 1e-3 rad/s (where it equals the
    steady-state sign) so that lags beyond 180 deg are reported as such.
    """
    n = sys.A.shape[0]
    end = np.broadcast_to(np.asarray(omega_end, float), (n,))
    grid = np.exp(np.linspace(np.log(1e-3), 0.0, points))[None, :] * end[:, None]
    h = _response(sys, grid, output)
    return np.unwrap(np.angle(h), axis=1)[:, -1]


def phase_crossing_frequency(sys: Descriptor, output: str, phase: float,
                             w_min: float = 1e-2, w_max: float = 500.0,
                             points: int = 150, iterations: int = 34) -> np.ndarray:
    """Return the lowest frequency (rad/s) where the continuous phase reaches ``phase``.

    A grid brackets the first crossing, bisection refines it (the phase inside a bracket
    is continued from the bracket's lower end). ``nan`` where it is never reached.
    """
    n = sys.A.shape[0]
    grid = np.exp(np.linspace(np.log(w_min), np.log(w_max), points))
    h = _response(sys, grid, output)
    ph = np.unwrap(np.angle(h), axis=1)
    ph -= 2.0 * np.pi * np.round(ph[:, :1] / (2.0 * np.pi))
    below = ph <= phase
    found = below.any(axis=1)
    k = np.where(found, np.argmax(below, axis=1), 1)
    k = np.maximum(k, 1)
    rows = np.arange(n)
    lo, hi = grid[k - 1], grid[k]
    ph_lo, h_lo = ph[rows, k - 1], h[rows, k - 1]
    for _ in range(iterations):
        mid = np.sqrt(lo * hi)
        h_mid = _response(sys, mid[:, None], output)[:, 0]
        ph_mid = ph_lo + np.angle(h_mid / h_lo)
        go_up = ph_mid > phase
        lo = np.where(go_up, mid, lo)
        hi = np.where(go_up, hi, mid)
    return np.where(found, np.sqrt(lo * hi), np.nan)


def peak_gain_ratio(sys: Descriptor, output: str, w_min: float = 1e-2,
                    w_max: float = 200.0, points: int = 150,
                    iterations: int = 36) -> np.ndarray:
    """Return ``|H(0)| / max_w |H(j w)|`` of ``output`` (Table 4's yaw damping ratio)."""
    grid = np.exp(np.linspace(np.log(w_min), np.log(w_max), points))
    mag = np.abs(_response(sys, grid, output))
    dc = np.abs(_response(sys, np.zeros(1), output)[:, 0])
    k = np.clip(np.argmax(mag, axis=1), 1, points - 2)
    lo, hi = np.log(grid[k - 1]), np.log(grid[k + 1])
    golden = (np.sqrt(5.0) - 1.0) / 2.0
    for _ in range(iterations):
        x1 = hi - golden * (hi - lo)
        x2 = lo + golden * (hi - lo)
        m = np.abs(_response(sys, np.exp(np.stack([x1, x2], axis=1)), output))
        left_better = m[:, 0] > m[:, 1]
        hi = np.where(left_better, x2, hi)
        lo = np.where(left_better, lo, x1)
    refined = np.abs(_response(sys, np.exp(0.5 * (lo + hi))[:, None], output)[:, 0])
    peak = np.maximum.reduce([refined, mag.max(axis=1), dc])
    return dc / peak


def transient_metrics(sys: Descriptor) -> dict[str, np.ndarray]:
    """Return the frequency-domain metrics of every design (SI and Table 4 units).

    Keys: ``yaw_rate_time_constant`` (ms), ``yaw_phase_45_frequency`` (rad/s),
    ``yaw_rate_damping_ratio`` (-), ``lateral_accel_phase_lag`` (deg at 1 Hz),
    ``on_center_torque_lag`` (ms at 0.2 Hz).
    """
    w45 = phase_crossing_frequency(sys, "r", -np.pi / 4.0)
    w1 = 2.0 * np.pi * 1.0
    w02 = 2.0 * np.pi * 0.2
    ay_phase = unwrapped_phase(sys, "lateral_accel", w1)
    torque_phase = unwrapped_phase(sys, "steering_torque", w02)
    return {
        "yaw_phase_45_frequency": w45,
        "yaw_rate_time_constant": 1000.0 / w45,
        "yaw_rate_damping_ratio": peak_gain_ratio(sys, "r"),
        "lateral_accel_phase_lag": np.degrees(ay_phase),
        "on_center_torque_lag": -1000.0 * torque_phase / w02,
    }
