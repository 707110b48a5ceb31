"""Time responses of the linear model: exact discretization and the step steer (App. C).

The explicit state space of :func:`~components.vehicle_metrics.linear_model.reduce` is
discretized exactly for piecewise-linear inputs (first-order hold, through the matrix
exponential of the augmented system ``[[A, B, 0], [0, 0, I], [0, 0, 0]]``; Franklin,
Powell & Workman, "Digital Control of Dynamic Systems", sec. 6.3), for the whole
population at once (``scipy.linalg.expm`` on stacked matrices).

Step steer (ISO 7401, Appendix C): at constant speed the steering-wheel angle ramps from
zero to ``theta_0`` in ``ramp_time`` (ISO 7401: 10-90 % rise within 0.15 s) and is held;
``theta_0`` gives the steady lateral acceleration ``a_y0`` (0.4 g, Appendix C).

Two implementations of the same exact recursion (:func:`simulate_linear`):

* the default: the closed-form solution of the modal recursion on blocks of samples
  (:func:`_simulate_modal_blocks`), a few array operations per block of hundreds of
  samples for the whole population;
* the reference (inside :func:`reference_path`): one modal step per sample
  (:func:`_simulate_modal`), the implementation before issue 16, kept to check the default
  against (tests, ``benchmarks/bench_vehicle_metrics.py``).

Designs whose eigenvector matrix is ill-conditioned take the matrix-exponential recursion
(:func:`_simulate_stepping`) in both.
"""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm, matrix_balance

from components.vehicle_metrics.linear_model import IX, Descriptor, StateSpace, reduce


def discretize(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, ...]:
    """Return ``(Phi, Gamma0, Gamma1)`` of the first-order-hold discretization.

    ``x[k+1] = Phi x[k] + Gamma0 u[k] + Gamma1 (u[k+1] - u[k])`` is exact when ``u`` is
    linear between samples.
    """
    n, ns, nu = A.shape[0], A.shape[1], B.shape[2]
    M = np.zeros((n, ns + 2 * nu, ns + 2 * nu))
    M[:, :ns, :ns] = A * dt
    M[:, :ns, ns:ns + nu] = B * dt
    M[:, ns:ns + nu, ns + nu:] = np.eye(nu)
    F = expm(M)
    return F[:, :ns, :ns], F[:, :ns, ns:ns + nu], F[:, :ns, ns + nu:]


_REFERENCE_PATH = contextvars.ContextVar("reference_time_stepping", default=False)


@contextlib.contextmanager
def reference_path() -> Iterator[None]:
    """Within this context every time response is stepped sample by sample (the reference).

    Every caller of :func:`simulate_linear` (step steer, single-bump and wheel-hop
    simulations) then runs the pre-issue-16 implementation, so the whole model can be
    compared against it in one process.
    """
    token = _REFERENCE_PATH.set(True)
    try:
        yield
    finally:
        _REFERENCE_PATH.reset(token)


MODAL_CONDITION_LIMIT = 1e6
"""Largest condition number of the eigenvector matrix for which a design is simulated in
modal coordinates; designs with a (nearly) defective ``A`` use the matrix exponential."""


def _phi_functions(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return ``phi1(z) = (e^z - 1) / z`` and ``phi2(z) = (e^z - 1 - z) / z^2``.

    Taylor series below ``|z| = 1e-2`` (truncation below 1e-15, no cancellation).
    """
    small = np.abs(z) < 1e-2
    zs = np.where(small, 1.0, z)
    ez = np.exp(z)
    series1 = 1.0 + z * (1 / 2 + z * (1 / 6 + z * (1 / 24 + z * (1 / 120 + z / 720))))
    series2 = 1 / 2 + z * (1 / 6 + z * (1 / 24 + z * (1 / 120 + z * (1 / 720 + z / 5040))))
    return (np.where(small, series1, (ez - 1.0) / zs),
            np.where(small, series2, (ez - 1.0 - z) / zs**2))


def _simulate_stepping(A: np.ndarray, B: np.ndarray, u: np.ndarray, dt: float,
                       C: np.ndarray) -> np.ndarray:
    """First-order-hold recursion with the matrix exponential (any ``A``): ``C x``, (N, K, p)."""
    Phi, G0, G1 = discretize(A, B, dt)
    n, K = u.shape[0], u.shape[1]
    G = np.concatenate([G0 - G1, G1], axis=2)  # acts on [u_k, u_{k+1}]
    forced = np.matmul(np.concatenate([u[:, :-1], u[:, 1:]], axis=2), G.transpose(0, 2, 1))
    y = np.zeros((n, K, C.shape[1]))
    state = np.zeros((n, A.shape[1], 1))
    for k in range(K - 1):
        state = np.matmul(Phi, state)
        state[..., 0] += forced[:, k]
        y[:, k + 1] = np.matmul(C, state)[..., 0]
    return y


def _simulate_modal(lam: np.ndarray, V: np.ndarray, B: np.ndarray, u: np.ndarray,
                    dt: float, C: np.ndarray) -> np.ndarray:
    """The same first-order-hold recursion in modal coordinates: ``C x``, (N, K, p).

    With ``A = V diag(lam) V^-1`` and ``q = V^-1 x``, each mode obeys
    ``q[k+1] = e^(lam h) q[k] + h (phi1 - phi2) b u[k] + h phi2 b u[k+1]`` with
    ``b = V^-1 B``, which is the exact discretization of :func:`discretize`
    (``Gamma0 = h phi1(A h) B``, ``Gamma1 = h phi2(A h) B``), so one step is a few
    element-wise products over the population instead of a matrix product per design.
    Only the input columns that are non-zero somewhere and only the requested outputs
    ``C`` are carried, so no history of the modal state is stored.
    """
    active = np.flatnonzero(np.any(u != 0.0, axis=(0, 1)))
    n, K = u.shape[0], u.shape[1]
    y = np.zeros((n, K, C.shape[1]))
    if active.size == 0:
        return y
    ut = np.ascontiguousarray(u[:, :, active].transpose(1, 0, 2))  # time-major (K, N, m)
    phi1, phi2 = _phi_functions(lam * dt)
    Bm = np.linalg.solve(V, B[:, :, active].astype(complex))
    g0 = ((dt * (phi1 - phi2))[:, :, None] * Bm).transpose(2, 0, 1).copy()  # (m, N, modes)
    g1 = ((dt * phi2)[:, :, None] * Bm).transpose(2, 0, 1).copy()
    out = np.matmul(C.astype(complex), V)  # (N, p, modes)
    decay = np.exp(lam * dt)
    q = np.zeros(lam.shape, dtype=complex)
    tmp = np.empty_like(q)
    history = np.empty((K - 1, n, C.shape[1]))
    columns = [ut[:, :, a, None] for a in range(ut.shape[2])]
    for k in range(K - 1):
        q *= decay
        for a, col in enumerate(columns):
            np.multiply(col[k], g0[a], out=tmp)
            q += tmp
            np.multiply(col[k + 1], g1[a], out=tmp)
            q += tmp
        history[k] = np.einsum("npj,nj->np", out, q).real
    y[:, 1:] = history.transpose(1, 0, 2)
    return y


BLOCK_EXPONENT = 300.0
"""Largest ``|Re(lambda)| dt L`` of a block of ``L`` samples: the block's growth factors
``e^(-lambda dt j)`` stay below ``e^300 ~ 1e130``, far from overflow."""

BLOCK_SAMPLES = 128
"""Samples per block (fewer where :data:`BLOCK_EXPONENT` requires)."""

BLOCK_ELEMENTS = 1 << 15
"""Modal states (designs x modes x samples) per block: 512 kB of complex values, so that
a block's arithmetic stays in the processor cache."""


def _simulate_modal_blocks(lam: np.ndarray, V: np.ndarray, B: np.ndarray, u: np.ndarray,
                           dt: float, C: np.ndarray) -> np.ndarray:
    """The recursion of :func:`_simulate_modal` solved in closed form on blocks: ``C x``.

    Each mode obeys ``q[k+1] = d q[k] + f[k]`` with ``d = e^(lam h)`` and the forcing
    ``f[k] = h (phi1 - phi2) b u[k] + h phi2 b u[k+1]``, so from the state ``q[s]`` at the
    start of a block

    ``q[s + j] = d^j (q[s] + sum_{i=1..j} d^(-i) f[s + i - 1])``,  ``j = 1..L``,

    a cumulative sum along the block for every design and mode at once (``d^j`` as a
    cumulative product, relative error below ``j`` ulps). The block length keeps ``|d|^(-L)`` below
    ``e^300`` (:data:`BLOCK_EXPONENT`; the terms grow geometrically, so the sum is as
    accurate as the step-by-step recursion); designs are processed in chunks of similar
    fastest mode so that a block (:data:`BLOCK_SAMPLES`, :data:`BLOCK_ELEMENTS`) stays in
    the processor cache. A design with a very fast mode gets short blocks, down to the
    step-by-step recursion in the limit.
    """
    active = np.flatnonzero(np.any(u != 0.0, axis=(0, 1)))
    n, K = u.shape[0], u.shape[1]
    y = np.zeros((n, K, C.shape[1]))
    if active.size == 0 or K < 2:
        return y
    modes = lam.shape[1]
    phi1, phi2 = _phi_functions(lam * dt)
    Bm = np.linalg.solve(V, B[:, :, active].astype(complex))
    g0 = ((dt * (phi1 - phi2))[:, :, None] * Bm).transpose(0, 2, 1)  # (N, m, modes)
    g1 = ((dt * phi2)[:, :, None] * Bm).transpose(0, 2, 1)
    # Re(out q) as one real product: q viewed as (re, im) pairs against (Re out, -Im out)
    out = np.matmul(C.astype(complex), V)  # (N, p, modes)
    weights = np.stack([out.real, -out.imag], axis=-1).reshape(n, C.shape[1], 2 * modes)
    weights = np.ascontiguousarray(weights.transpose(0, 2, 1))  # (N, 2 modes, p)
    ua = u[:, :, active]  # (N, K, m)
    decay = np.exp(lam * dt)
    rate = np.max(np.abs(np.real(lam)), axis=1) * dt
    order = np.argsort(rate)  # designs of similar block length together
    per_chunk = max(1, BLOCK_ELEMENTS // (modes * BLOCK_SAMPLES))
    for start in range(0, n, per_chunk):
        rows = order[start:start + per_chunk]
        fastest = float(rate[rows].max())
        length = int(BLOCK_EXPONENT / fastest) if fastest > 0.0 else K
        length = max(1, min(K - 1, BLOCK_SAMPLES, length))
        y[rows] = _blocks(decay[rows], g0[rows], g1[rows], weights[rows], ua[rows], length)
    return y


def _blocks(decay: np.ndarray, g0: np.ndarray, g1: np.ndarray, weights: np.ndarray,
            ua: np.ndarray, length: int) -> np.ndarray:
    """Blocks of ``length`` samples of :func:`_simulate_modal_blocks` for some designs.

    Complex arrays are handled as interleaved (re, im) real arrays where a product is a
    matrix product: numpy's stacked real matrix products are fast, its complex ones of
    these small sizes are not.
    """
    n, K, modes = ua.shape[0], ua.shape[1], decay.shape[1]
    y = np.zeros((n, K, weights.shape[2]))
    # forcing f[k] = [u[k], u[k+1]] @ [g0; g1] as one real product into the (re, im) view
    gains = np.concatenate([g0, g1], axis=1)  # (n, 2m, modes) complex
    gains = np.stack([gains.real, gains.imag], axis=-1).reshape(n, gains.shape[1], 2 * modes)
    pairs = np.concatenate([ua[:, :-1], ua[:, 1:]], axis=2)  # (n, K - 1, 2m)
    grow = np.cumprod(np.broadcast_to(decay[:, None, :], (n, length, modes)), axis=1)  # d^j
    shrink = 1.0 / grow
    q = np.zeros((n, 1, modes), dtype=complex)
    f = np.empty((n, length, modes), dtype=complex)  # (design, sample, mode)
    # a block whose input is zero throughout (a road before and after its bump) is the
    # free response q[s + j] = d^j q[s]: the forcing, its sum and their product are zero
    # exactly, so skipping them gives the same bits (finite gains only)
    sampled = np.any(ua != 0.0, axis=(0, 2)) | ~bool(np.isfinite(gains).all())
    for s in range(0, K - 1, length):
        m = min(length, K - 1 - s)
        fb = f[:, :m]
        if not sampled[s:s + m + 1].any():
            np.multiply(q, grow[:, :m], out=fb)
            np.matmul(fb.view(float), weights, out=y[:, s + 1:s + 1 + m])
            q = fb[:, m - 1:m].copy()
            continue
        np.matmul(pairs[:, s:s + m], gains, out=fb.view(float))
        fb *= shrink[:, :m]
        np.cumsum(fb, axis=1, out=fb)
        fb += q
        fb *= grow[:, :m]
        np.matmul(fb.view(float), weights, out=y[:, s + 1:s + 1 + m])
        q = fb[:, m - 1:m].copy()
    return y


def balancing_scale(A: np.ndarray, sweeps: int = 40) -> np.ndarray:
    """Return diagonal scalings ``s`` ``(N, n)`` that balance every ``A[i]`` ``(N, n, n)``.

    The row/column norm balancing of Parlett & Reinsch (Numer. Math. 13, 1969; LAPACK
    ``xGEBAL`` without permutation, as ``scipy.linalg.matrix_balance``) for the whole
    population at once: sweeps over the states scale state ``i`` by the power of two that
    brings its off-diagonal column and row 1-norms closest, until no scaling reduces
    their sum by 5 %. ``diag(s)^-1 A diag(s)`` is the balanced matrix.
    """
    n_states = A.shape[1]
    M = np.abs(np.real(A)).copy()
    idx = np.arange(n_states)
    M[:, idx, idx] = 0.0
    s = np.ones(A.shape[:2])
    for _ in range(sweeps):
        changed = False
        for i in range(n_states):
            c = M[:, :, i].sum(axis=1)
            r = M[:, i, :].sum(axis=1)
            ok = (c > 0.0) & (r > 0.0)
            with np.errstate(divide="ignore", invalid="ignore"):
                f = np.where(ok, np.exp2(np.round(0.5 * np.log2(np.where(ok, r / c, 1.0)))),
                             1.0)
            apply = ok & ((c * f + r / f) < 0.95 * (c + r))
            if not apply.any():
                continue
            changed = True
            f = np.where(apply, f, 1.0)
            s[:, i] *= f
            M[:, :, i] *= f[:, None]
            M[:, i, :] /= f[:, None]
        if not changed:
            break
    return s


def simulate_linear(A: np.ndarray, B: np.ndarray, u: np.ndarray, dt: float,
                    C: np.ndarray | None = None) -> np.ndarray:
    """Return the output histories ``C x`` ``(N, K, p)`` of ``x' = A x + B u`` from rest.

    Inputs ``u`` ``(N, K, m)`` are linear between the samples (first-order hold, exact);
    ``C`` ``(N, p, n)`` selects the outputs (default: the whole state). After a diagonal
    balancing of ``A`` (``scipy.linalg.matrix_balance``), designs whose balanced matrix
    has a well-conditioned eigenvector matrix (condition number below
    :data:`MODAL_CONDITION_LIMIT`) are solved in modal coordinates, the others through
    the matrix exponential of :func:`discretize`; both are the same exact recursion.
    The modal solution is :func:`_simulate_modal_blocks` (balancing by
    :func:`balancing_scale`), or one step per sample inside :func:`reference_path`.
    """
    A, B, u = np.real(A), np.real(B), np.real(u)
    if C is None:
        C = np.broadcast_to(np.eye(A.shape[1]), A.shape)
    C = np.real(C)
    y = np.zeros((*u.shape[:2], C.shape[1]))
    reference = _REFERENCE_PATH.get()
    # diagonal similarity scaling x = D x_b (forces in N beside angles in rad), so that the
    # eigenvector condition number measures the modes, not the units
    if reference:
        s = np.stack([matrix_balance(a, permute=False, separate=True)[1][0] for a in A])
    else:
        s = balancing_scale(A)
    A = A / s[:, :, None] * s[:, None, :]
    B = B / s[:, :, None]
    C = C * s[:, None, :]
    lam, V = np.linalg.eig(A)
    with np.errstate(all="ignore"):
        cond = np.linalg.cond(V)
    modal = np.isfinite(cond) & (cond < MODAL_CONDITION_LIMIT)
    solve = _simulate_modal if reference else _simulate_modal_blocks
    if modal.all():
        return solve(lam, V, B, u, dt, C)
    if modal.any():
        y[modal] = solve(lam[modal], V[modal], B[modal], u[modal], dt, C[modal])
    if (~modal).any():
        y[~modal] = _simulate_stepping(A[~modal], B[~modal], u[~modal], dt, C[~modal])
    return y


def simulate(ss: StateSpace, u: np.ndarray, dt: float) -> np.ndarray:
    """Return the state histories ``(N, K, n)`` for inputs ``u`` ``(N, K, m)`` from rest."""
    return simulate_linear(ss.A, ss.B, u, dt)


def output_rows(ss: StateSpace, name: str, rate: bool = False
                ) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(c, d)``, ``(N, n)`` and ``(N, m)``, with ``variable = c x + d u``.

    The rate of an algebraic variable that depends on the input (a rigid steering's
    road-wheel angle) is not needed by the outputs and is its state part only.
    """
    A, B, P, Q = (np.real(v) for v in (ss.A, ss.B, ss.P, ss.Q))
    row = P[:, IX[name], :]
    if rate:
        return np.einsum("nj,nji->ni", row, A), np.einsum("nj,nji->ni", row, B)
    return row, Q[:, IX[name], :]


def simulate_variables(ss: StateSpace, u: np.ndarray, dt: float,
                       names: list[tuple[str, bool]]) -> list[np.ndarray]:
    """Return the histories ``(N, K)`` of model variables ``(name, rate)`` from rest."""
    rows = [output_rows(ss, name, rate) for name, rate in names]
    C = np.stack([c for c, _ in rows], axis=1)
    y = simulate_linear(ss.A, ss.B, u, dt, C)
    return [y[:, :, i] + np.einsum("nkj,nj->nk", u, d) for i, (_, d) in enumerate(rows)]


def variable(ss: StateSpace, x: np.ndarray, u: np.ndarray, name: str,
             rate: bool = False) -> np.ndarray:
    """Return one model variable (or its rate) along a history, ``(N, K)``.

    The rate of an algebraic variable that depends on the input (a rigid steering's
    road-wheel angle) is not needed by the outputs and is its state part only.
    """
    A, B, P, Q = (np.real(v) for v in (ss.A, ss.B, ss.P, ss.Q))
    i = IX[name]
    if rate:
        row = P[:, i, :]
        return (np.einsum("nkj,nj->nk", x, np.einsum("nj,nji->ni", row, A))
                + np.einsum("nkj,nj->nk", u, np.einsum("nj,nji->ni", row, B)))
    return np.einsum("nkj,nj->nk", x, P[:, i, :]) + np.einsum("nkj,nj->nk", u, Q[:, i, :])


@dataclass
class StepSteer:
    """Histories of a step steer for a population (arrays ``(N, K)``, SI units)."""

    time: np.ndarray
    steering_wheel_angle: np.ndarray
    yaw_rate: np.ndarray
    lateral_accel: np.ndarray
    roll_angle: np.ndarray
    sideslip: np.ndarray


def step_steer(
    sys: Descriptor,
    lateral_accel_gain: np.ndarray,
    target_accel: np.ndarray,
    ramp_time: float | np.ndarray = 0.15,
    duration: float = 6.0,
    dt: float = 0.005,
) -> StepSteer:
    """Simulate the step steer of every design.

    Parameters
    ----------
    sys : Descriptor
        The population's linear model.
    lateral_accel_gain : ndarray
        Steady lateral acceleration per steering-wheel angle, (m/s**2)/rad.
    target_accel : ndarray
        Steady lateral acceleration to reach, m/s**2.
    ramp_time : float or ndarray
        Ramp of the steering-wheel angle, s (per design).
    duration, dt : float
        Simulated time and sample time, s (one time grid for the population).
    """
    ss = reduce(sys)
    t = np.arange(0.0, duration + 0.5 * dt, dt)
    theta0 = np.real(np.asarray(target_accel) / lateral_accel_gain)
    n = sys.A.shape[0]
    ramp_n = np.broadcast_to(np.real(np.asarray(ramp_time, float)), (n,))
    ramp = np.clip(t[None, :] / ramp_n[:, None], 0.0, 1.0)
    u = np.zeros((n, t.size, sys.B.shape[2]))
    u[:, :, 0] = theta0[:, None] * ramp
    r, beta_rate, phi, beta = simulate_variables(
        ss, u, dt, [("r", False), ("beta", True), ("phi", False), ("beta", False)])
    V = np.real(sys.speed)[:, None]
    return StepSteer(
        time=t, steering_wheel_angle=u[:, :, 0], yaw_rate=r,
        lateral_accel=V * (beta_rate + r), roll_angle=phi, sideslip=beta,
    )


def overshoot_percent(history: np.ndarray, final: np.ndarray) -> np.ndarray:
    """Return ``100 (peak / final - 1)`` of histories ``(N, K)`` with final values ``(N,)``."""
    peak = np.where(final >= 0.0, history.max(axis=1), history.min(axis=1))
    return 100.0 * (peak / final - 1.0)
