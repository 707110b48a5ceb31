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
  (:func:`~components.vehicle_metrics.modal_blocks.simulate_modal_blocks`), a few array
  operations per block of hundreds of samples for the whole population;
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

from components.vehicle_metrics.linear_model import IX, Descriptor, StateSpace, reduced
from components.vehicle_metrics.modal_blocks import phi_functions, simulate_modal_blocks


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


def on_reference_path() -> bool:
    """Return whether the caller runs inside :func:`reference_path`."""
    return _REFERENCE_PATH.get()


MODAL_CONDITION_LIMIT = 1e6
"""Largest condition number of the eigenvector matrix for which a design is simulated in
modal coordinates; designs with a (nearly) defective ``A`` use the matrix exponential."""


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
    phi1, phi2 = phi_functions(lam * dt)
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
    # a state with a zero column or row norm is left alone: its factor is 0, inf or nan,
    # and the test below (nan there) is False
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for _ in range(sweeps):
            changed = False
            for i in range(n_states):
                c = M[:, :, i].sum(axis=1)
                r = M[:, i, :].sum(axis=1)
                f = np.exp2(np.round(0.5 * np.log2(r / c)))
                apply = (c * f + r / f) < 0.95 * (c + r)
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


def _history_extremes(y: np.ndarray) -> np.ndarray:
    """Return ``(N, 2, p)``: the largest and smallest value of histories ``(N, K, p)``."""
    return np.stack([y.max(axis=1), y.min(axis=1)], axis=1)


@dataclass
class Modes:
    """The balanced eigen-decomposition of a population's ``A`` (:func:`balanced_modes`).

    ``A_b = diag(s)^-1 A diag(s)`` (``scale`` ``(N, n)``), ``A_b = V diag(lam) V^-1``;
    ``modal`` marks the designs whose ``V`` has a condition number ``cond`` below
    :data:`MODAL_CONDITION_LIMIT`. ``cond`` is the 2-norm condition number where it is
    at least that limit; below it, the Frobenius-norm one, an upper bound of it that
    decides the same tests (inside :func:`reference_path`, the 2-norm one everywhere).
    ``reference``: balanced as inside :func:`reference_path`
    (``scipy.linalg.matrix_balance``).
    """

    scale: np.ndarray
    balanced: np.ndarray
    lam: np.ndarray
    V: np.ndarray
    cond: np.ndarray
    reference: bool

    @property
    def modal(self) -> np.ndarray:
        """Designs solved in modal coordinates (the others by the matrix exponential)."""
        return np.isfinite(self.cond) & (self.cond < MODAL_CONDITION_LIMIT)

    def take(self, rows: np.ndarray | slice) -> Modes:
        """Return the modes of the designs ``rows`` only."""
        return Modes(self.scale[rows], self.balanced[rows], self.lam[rows], self.V[rows],
                     self.cond[rows], self.reference)


def balanced_modes(A: np.ndarray) -> Modes:
    """Return the :class:`Modes` of ``A`` ``(N, n, n)``.

    A diagonal similarity scaling ``x = diag(s) x_b`` (forces in N beside angles in rad)
    first, so that the eigenvector condition number measures the modes, not the units:
    :func:`balancing_scale`, or ``scipy.linalg.matrix_balance`` design by design inside
    :func:`reference_path`.
    """
    A = np.real(A)
    reference = _REFERENCE_PATH.get()
    if reference:
        s = np.stack([matrix_balance(a, permute=False, separate=True)[1][0] for a in A])
    else:
        s = balancing_scale(A)
    balanced = A / s[:, :, None] * s[:, None, :]
    lam, V = np.linalg.eig(balanced)
    with np.errstate(all="ignore"):
        if reference:
            cond = np.linalg.cond(V)
        else:
            # cond_2 <= cond_F = |V|_F |V^-1|_F: singular values only where the bound
            # cannot decide the tests against MODAL_CONDITION_LIMIT (and the frequency
            # metrics' larger limit)
            cond = np.linalg.cond(V, "fro")
            exact = ~(cond < MODAL_CONDITION_LIMIT)
            if exact.any():
                cond[exact] = np.linalg.cond(V[exact])
    return Modes(s, balanced, lam, V, cond, reference)


def state_space_modes(ss: StateSpace) -> Modes:
    """Return :func:`balanced_modes` of ``ss.A``, computed once per state space and path
    (cached on ``ss``: the step steer, the single bump, the frequency responses and the
    stability check of one evaluation share it)."""
    if ss.modes is None or ss.modes.reference != _REFERENCE_PATH.get():
        ss.modes = balanced_modes(ss.A)
    return ss.modes


def simulate_linear(A: np.ndarray, B: np.ndarray, u: np.ndarray, dt: float,
                    C: np.ndarray | None = None, extremes: bool = False,
                    beyond: np.ndarray | str | None = None,
                    modes: Modes | None = None) -> np.ndarray:
    """Return the output histories ``C x`` ``(N, K, p)`` of ``x' = A x + B u`` from rest.

    Inputs ``u`` ``(N, K, m)`` are linear between the samples (first-order hold, exact);
    ``C`` ``(N, p, n)`` selects the outputs (default: the whole state). After a diagonal
    balancing of ``A`` (:func:`balanced_modes`; ``modes`` when already computed),
    designs whose balanced matrix has a well-conditioned eigenvector matrix (condition
    number below :data:`MODAL_CONDITION_LIMIT`) are solved in modal coordinates, the
    others through the matrix exponential of :func:`discretize`; both are the same exact
    recursion. The modal solution is
    :func:`~components.vehicle_metrics.modal_blocks.simulate_modal_blocks`, or one step per
    sample inside :func:`reference_path`.

    ``extremes``: return ``(N, 2, p)``, each output's largest and smallest value over the
    samples (``y[0] = 0`` included), instead of the histories; the block solution then
    stops each design once the rest of its history provably cannot pass them.
    ``beyond`` (with ``extremes``): the history continues after the last sample, with
    the last input held (``"held"``) or with ``|u_a| <= beyond_a`` (``(N, m)``); a
    design whose extremes are not settled within the samples (or that is not solved in
    modal form) gets ``nan``.
    """
    B, u = np.real(B), np.real(u)
    if C is None:
        C = np.broadcast_to(np.eye(A.shape[1]), A.shape)
    C = np.real(C)
    y = np.zeros((u.shape[0], 2, C.shape[1]) if extremes else (*u.shape[:2], C.shape[1]))
    reference = _REFERENCE_PATH.get()
    if modes is None or modes.reference != reference:
        modes = balanced_modes(A)
    s, lam, V = modes.scale, modes.lam, modes.V
    A = modes.balanced
    B = B / s[:, :, None]
    C = C * s[:, None, :]
    modal = modes.modal

    def solve(rows: np.ndarray | slice) -> np.ndarray:
        if reference:
            out = _simulate_modal(lam[rows], V[rows], B[rows], u[rows], dt, C[rows])
            if extremes and beyond is not None:
                return np.full((out.shape[0], 2, out.shape[2]), np.nan)
            return _history_extremes(out) if extremes else out
        return simulate_modal_blocks(lam[rows], V[rows], B[rows], u[rows], dt, C[rows],
                                      extremes, beyond[rows] if isinstance(beyond, np.ndarray)
                                      else beyond)

    if modal.all():
        return solve(slice(None))
    if modal.any():
        y[modal] = solve(modal)
    if (~modal).any():
        if extremes and beyond is not None:
            y[~modal] = np.nan  # no tail bound without the modal form
        else:
            out = _simulate_stepping(A[~modal], B[~modal], u[~modal], dt, C[~modal])
            y[~modal] = _history_extremes(out) if extremes else out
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
    y = simulate_linear(ss.A, ss.B, u, dt, C, modes=state_space_modes(ss))
    return [y[:, :, i] + np.einsum("nkj,nj->nk", u, d) if np.any(d != 0.0) else y[:, :, i]
            for i, (_, d) in enumerate(rows)]


def variable_extremes(ss: StateSpace, u: np.ndarray, dt: float,
                      names: list[tuple[str, bool]], beyond: np.ndarray | str | None = None,
                      inputs: list[int] | None = None) -> list[tuple[np.ndarray, np.ndarray]]:
    """Return ``(largest, smallest)`` ``(N,)`` over the samples of model variables from rest.

    The values of :func:`simulate_variables`' histories, without forming them
    (``simulate_linear(..., extremes=True)``) where no variable depends on the input
    directly; otherwise from the histories. ``beyond``: as in :func:`simulate_linear`
    (``nan`` where not settled; with a direct input dependence, ``nan`` throughout).
    ``inputs``: the model inputs the columns of ``u`` are (default: all of them, in
    order); the others are zero.
    """
    if inputs is not None:
        ss = StateSpace(ss.A, ss.B[:, :, inputs], ss.P, ss.Q[:, :, inputs], ss.dynamic,
                        state_space_modes(ss))
    rows = [output_rows(ss, name, rate) for name, rate in names]
    if any(np.any(d != 0.0) for _, d in rows):
        if beyond is not None:
            nan = np.full(u.shape[0], np.nan)
            return [(nan, nan.copy()) for _ in rows]
        return [(h.max(axis=1), h.min(axis=1))
                for h in simulate_variables(ss, u, dt, names)]
    C = np.stack([c for c, _ in rows], axis=1)
    y = simulate_linear(ss.A, ss.B, u, dt, C, extremes=True, beyond=beyond,
                        modes=state_space_modes(ss))
    return [(y[:, 0, i], y[:, 1, i]) for i in range(len(rows))]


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


def step_steer_input(sys: Descriptor, lateral_accel_gain: np.ndarray,
                     target_accel: np.ndarray, ramp_time: float | np.ndarray = 0.15,
                     duration: float = 6.0, dt: float = 0.005, all_inputs: bool = True
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Return the time grid ``(K,)`` and the inputs ``u`` ``(N, K, m)`` of a step steer.

    The steering-wheel angle (input 0) ramps from zero to ``theta_0 = a_y0 / G_ay`` in
    ``ramp_time`` and is held; the other inputs are zero (left out, ``m = 1``, without
    ``all_inputs``). Parameters as :func:`step_steer`.
    """
    t = np.arange(0.0, duration + 0.5 * dt, dt)
    theta0 = np.real(np.asarray(target_accel) / lateral_accel_gain)
    n = sys.A.shape[0]
    ramp_n = np.broadcast_to(np.real(np.asarray(ramp_time, float)), (n,))
    ramp = np.clip(t[None, :] / ramp_n[:, None], 0.0, 1.0)
    u = np.zeros((n, t.size, sys.B.shape[2] if all_inputs else 1))
    u[:, :, 0] = theta0[:, None] * ramp
    return t, u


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
    ss = reduced(sys)
    t, u = step_steer_input(sys, lateral_accel_gain, target_accel, ramp_time, duration, dt)
    r, beta_rate, phi, beta = simulate_variables(
        ss, u, dt, [("r", False), ("beta", True), ("phi", False), ("beta", False)])
    V = np.real(sys.speed)[:, None]
    return StepSteer(
        time=t, steering_wheel_angle=u[:, :, 0], yaw_rate=r,
        lateral_accel=V * (beta_rate + r), roll_angle=phi, sideslip=beta,
    )


STEP_FIRST_HORIZON = 2.5
"""Seconds of a step steer that :func:`step_steer_roll_extremes` simulates first; designs
whose roll extremes are not settled by then are simulated for the whole duration."""


def step_steer_roll_extremes(sys: Descriptor, lateral_accel_gain: np.ndarray,
                             target_accel: np.ndarray, ramp_time: float | np.ndarray = 0.15,
                             duration: float = 6.0, dt: float = 0.005
                             ) -> tuple[np.ndarray, np.ndarray]:
    """Return the largest and smallest roll angle (rad, ``(N,)``) of the step steer.

    The values of :func:`step_steer`'s ``roll_angle`` history without forming it
    (:func:`variable_extremes`: one output, and each design's simulation stops once its
    roll has settled within a bound that cannot pass them). The first
    :data:`STEP_FIRST_HORIZON` seconds are simulated with the steering-wheel angle held
    beyond them (``beyond="held"``), then the whole duration for the designs not
    settled. Inside :func:`reference_path`, :func:`step_steer` itself (all four
    histories, as before issue 16). Parameters as :func:`step_steer`.
    """
    if _REFERENCE_PATH.get():
        phi = step_steer(sys, lateral_accel_gain, target_accel, ramp_time, duration,
                         dt).roll_angle
        return phi.max(axis=1), phi.min(axis=1)
    ss = reduced(sys)
    roll = [("phi", False)]
    ramp_end = float(np.max(np.real(np.asarray(ramp_time, float))))
    first = round(max(STEP_FIRST_HORIZON, ramp_end) / dt) + 2
    samples = np.arange(0.0, duration + 0.5 * dt, dt).size
    if first >= samples:
        _, u = step_steer_input(sys, lateral_accel_gain, target_accel, ramp_time, duration,
                                dt, all_inputs=False)
        ((high, low),) = variable_extremes(ss, u, dt, roll, inputs=[0])
        return high, low
    # the first samples' inputs only (the grid's first samples: the same values)
    _, u = step_steer_input(sys, lateral_accel_gain, target_accel, ramp_time,
                            (first - 1) * dt, dt, all_inputs=False)
    ((high, low),) = variable_extremes(ss, u[:, :first], dt, roll, beyond="held", inputs=[0])
    again = np.flatnonzero(np.isnan(high))
    if again.size:
        _, u = step_steer_input(sys, lateral_accel_gain, target_accel, ramp_time, duration,
                                dt, all_inputs=False)
        ((high[again], low[again]),) = variable_extremes(ss.take(again), u[again], dt, roll,
                                                         inputs=[0])
    return high, low


def overshoot_from_extremes(high: np.ndarray, low: np.ndarray, final: np.ndarray
                            ) -> np.ndarray:
    """Return ``100 (peak / final - 1)``, the peak the extreme on the final value's side."""
    peak = np.where(final >= 0.0, high, low)
    return 100.0 * (peak / final - 1.0)


def overshoot_percent(history: np.ndarray, final: np.ndarray) -> np.ndarray:
    """Return ``100 (peak / final - 1)`` of histories ``(N, K)`` with final values ``(N,)``."""
    return overshoot_from_extremes(history.max(axis=1), history.min(axis=1), final)
