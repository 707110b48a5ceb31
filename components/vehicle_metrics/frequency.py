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
from components.vehicle_metrics.time_response import on_reference_path, state_space_modes

_MODAL_CONDITION_LIMIT = 1e8
"""Largest eigenvector-matrix condition number for which the modal form is used."""

NEWTON_STEP_TOLERANCE = 1e-12
"""Relative frequency step below which a safeguarded Newton refinement has converged (the
error after that step is quadratically smaller: the root or the peak to round-off)."""

NEWTON_MAX_STEPS = 60
"""Steps of a safeguarded Newton refinement at most (a bisection of the bracket wherever a
Newton step leaves it; 60 halvings reach round-off from any grid cell)."""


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


def _cached_modal_form(sys: Descriptor) -> tuple:
    """Return :func:`modal_form` of ``sys`` ``(lambda, R, D)``, computed once and kept on
    it; ``()`` where the descriptor system is solved directly."""
    if sys.modal is None:
        sys.modal = modal_form(sys) or ()
    return sys.modal


OUTPUT_VARIABLES = {"lateral_accel": ("beta", "r"),
                    "steering_torque": ("delta", "F_f", "F_r", "phi")}
"""The model variables a derived output is computed from (the others: the output itself)."""


def _variables(sys: Descriptor, w: np.ndarray, names: tuple[str, ...] | None = None
               ) -> np.ndarray:
    """Return the variables' responses to the steering-wheel angle, ``(N, K, 8)``.

    With ``names``, in modal form only those variables are computed (each one's sum over
    the modes is the same as in the whole product); the others are left zero.
    """
    if not _cached_modal_form(sys):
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
    if output in IX and _cached_modal_form(sys):
        # one variable's modal sum, without the (N, K, 8) array of them all
        lam, residues, direct = sys.modal
        poles = 1.0 / (1j * w[:, :, None] - lam[:, None, :])
        i = IX[output]
        return np.matmul(poles, residues[:, i, :, None])[..., 0] + direct[:, None, i]
    Z = _variables(sys, w, OUTPUT_VARIABLES.get(output, (output,)))
    s = 1j * w
    if output == "lateral_accel":
        return lateral_acceleration(sys, Z, s)
    if output == "steering_torque":
        return steering_torque(sys, Z, s)
    return Z[..., IX[output]]


def _modal_variable(sys: Descriptor, output: str
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Return ``(lambda, r, d)`` with ``H(j w) = sum_i r_i / (j w - lambda_i) + d`` when
    ``output`` is one variable of the modal form; ``None`` otherwise (a derived output, a
    system solved directly, or inside :func:`reference_path`)."""
    if output not in IX or on_reference_path() or not _cached_modal_form(sys):
        return None
    lam, residues, direct = sys.modal
    return lam, residues[:, IX[output], :], direct[:, IX[output]]


def _modal_derivatives(modal: tuple[np.ndarray, np.ndarray, np.ndarray], w: np.ndarray,
                       order: int) -> list[np.ndarray]:
    """Return ``H(j w)`` and its derivatives in ``w`` up to ``order`` at one frequency per
    design, ``(N,)`` each: ``d/dw (j w - l)^-1 = -j (j w - l)^-2`` and
    ``d2/dw2 (j w - l)^-1 = -2 (j w - l)^-3``."""
    lam, r, d = modal
    pole = 1.0 / (1j * w[:, None] - lam)
    rp = r * pole
    out = [np.sum(rp, axis=1) + d]
    if order >= 1:
        out.append(-1j * np.sum(rp * pole, axis=1))
    if order >= 2:
        out.append(-2.0 * np.sum(rp * pole * pole, axis=1))
    return out


def _newton_in_bracket(step_and_sign, lo: np.ndarray, hi: np.ndarray,
                       active: np.ndarray) -> np.ndarray:
    """Return the root in ``[lo, hi]`` (rad/s, per design) by safeguarded Newton steps.

    ``step_and_sign(w)`` returns the Newton step ``-g/g'`` at ``w`` (``nan`` where it
    does not apply) and whether the root lies above ``w``. The bracket shrinks on that
    sign at every step; a step that leaves it is replaced by the bracket's geometric
    midpoint (bisection), so the refinement converges wherever the bracket holds a single
    sign change. A design is done at a Newton step below :data:`NEWTON_STEP_TOLERANCE`
    of its frequency (taken: the error after it is quadratically smaller) or when its
    bracket is that narrow, and is left as it is from then on. Rows not ``active`` are
    not refined.
    """
    w = np.sqrt(lo * hi)
    done = ~active
    for _ in range(NEWTON_MAX_STEPS):
        step, up = step_and_sign(w)
        lo = np.where(up, w, lo)
        hi = np.where(up, hi, w)
        newton = w + step
        inside = np.isfinite(newton) & (newton >= lo) & (newton <= hi)
        w = np.where(done, w, np.where(inside, newton, np.sqrt(lo * hi)))
        done = done | (inside & (np.abs(step) <= NEWTON_STEP_TOLERANCE * w)) | (
            hi - lo <= NEWTON_STEP_TOLERANCE * w)
        if np.all(done):
            break
    return w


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
    modal = _modal_variable(sys, output)
    if modal is not None:
        # g(w) = phase(w) - phase: g' = Im(H'/H); the crossing is above w while g > 0
        def step_and_sign(w):
            h_w, dh_w = _modal_derivatives(modal, w, 1)
            g = ph_lo + np.angle(h_w / h_lo) - phase
            return -g / np.imag(dh_w / h_w), g > 0.0
        return np.where(found, _newton_in_bracket(step_and_sign, lo, hi, found), np.nan)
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
    modal = _modal_variable(sys, output)
    if modal is not None:
        # the peak of f = |H|^2: f' = 2 Re(conj(H) H'), f'' = 2 (|H'|^2 + Re(conj(H) H''));
        # a Newton step on f' = 0 applies where f'' < 0, and the peak is above w while f' > 0
        def step_and_sign(w):
            h_w, dh_w, d2h_w = _modal_derivatives(modal, w, 2)
            slope = np.real(np.conj(h_w) * dh_w)
            curvature = np.abs(dh_w) ** 2 + np.real(np.conj(h_w) * d2h_w)
            step = np.where(curvature < 0.0, -slope / np.where(curvature < 0.0, curvature, 1.0),
                            np.nan)
            return step, slope > 0.0
        w_peak = _newton_in_bracket(step_and_sign, np.exp(lo), np.exp(hi),
                                    np.ones(lo.shape, dtype=bool))
        refined = np.abs(_modal_derivatives(modal, w_peak, 0)[0])
        return dc / np.maximum.reduce([refined, mag.max(axis=1), dc])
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
