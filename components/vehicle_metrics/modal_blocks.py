"""The block solution of the modal first-order-hold recursion (issue 16).

Each mode of ``x' = A x + B u`` obeys ``q[k+1] = d q[k] + f[k]`` (``d = e^(lam h)``;
:mod:`~components.vehicle_metrics.time_response` for the discretization). Here it is
solved in closed form on blocks of samples for the whole population
(:func:`simulate_modal_blocks`): one mode per conjugate pair, constant-input blocks as free
responses about their fixed point, and, for the extremes of an output, each design
stopped once a bound proves that its later samples cannot pass them.
"""

from __future__ import annotations

import numpy as np


def phi_functions(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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


BLOCK_EXPONENT = 300.0
"""Largest ``|Re(lambda)| dt L`` of a block of ``L`` samples: the block's growth factors
``e^(-lambda dt j)`` stay below ``e^300 ~ 1e130``, far from overflow."""

BLOCK_SAMPLES = 128
"""Samples per block (fewer where :data:`BLOCK_EXPONENT` requires)."""

BLOCK_ELEMENTS = 1 << 15
"""Modal states (designs x modes x samples) per block: 512 kB of complex values, so that
a block's arithmetic stays in the processor cache."""


def conjugate_modes(lam: np.ndarray, Bm: np.ndarray, out: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the modes of a real system with one mode of each complex-conjugate pair.

    For real ``A``, ``B`` and ``C`` the eigenvalues, modal inputs ``Bm`` ``(N, modes, m)``
    and output weights ``out`` ``(N, p, modes)`` of a conjugate pair are conjugate, so the
    pair's contribution to ``Re(out q)`` is twice that of the mode with ``Im(lam) > 0``
    (LAPACK's ``xGEEV`` returns exact conjugate pairs for a real matrix). The modes kept
    are those with ``Im(lam) >= 0``, with their output weights doubled for ``Im > 0``;
    designs with fewer such modes than the population's most are padded with
    ``lam = 0``, zero input and zero weight (a constant zero state).
    """
    keep = lam.imag >= 0.0
    counts = keep.sum(axis=1)
    width = int(counts.max()) if counts.size else 0
    idx = np.argsort(~keep, axis=1, kind="stable")[:, :width]
    valid = np.arange(width)[None, :] < counts[:, None]
    lam_k = np.where(valid, np.take_along_axis(lam, idx, axis=1), 0.0)
    bm_k = np.where(valid[:, :, None], np.take_along_axis(Bm, idx[:, :, None], axis=1), 0.0)
    factor = np.where(valid, np.where(lam_k.imag > 0.0, 2.0, 1.0), 0.0)
    out_k = np.take_along_axis(out, idx[:, None, :], axis=2) * factor[:, None, :]
    return lam_k, bm_k, out_k


def simulate_modal_blocks(lam: np.ndarray, V: np.ndarray, B: np.ndarray, u: np.ndarray,
                           dt: float, C: np.ndarray, extremes: bool = False,
                           beyond: np.ndarray | str | None = None) -> np.ndarray:
    """The modal recursion solved in closed form on blocks: the outputs ``C x``.

    Each mode obeys ``q[k+1] = d q[k] + f[k]`` with ``d = e^(lam h)`` and the forcing
    ``f[k] = h (phi1 - phi2) b u[k] + h phi2 b u[k+1]``, so from the state ``q[s]`` at the
    start of a block

    ``q[s + j] = d^j (q[s] + sum_{i=1..j} d^(-i) f[s + i - 1])``,  ``j = 1..L``,

    a cumulative sum along the block for every design and mode at once (``d^j`` as a
    cumulative product, relative error below ``j`` ulps). The block length keeps
    ``|d|^(-L)`` below ``e^300`` (:data:`BLOCK_EXPONENT`; the terms grow geometrically, so
    the sum is as accurate as the step-by-step recursion); designs are processed in
    chunks of equal block length (:func:`block_lengths`, a function of each design alone)
    and equal mode count so that a block (:data:`BLOCK_SAMPLES`, :data:`BLOCK_ELEMENTS`)
    stays in the processor cache. A design with a very fast mode gets short blocks, down to the
    step-by-step recursion in the limit. Only one mode of each conjugate pair is carried
    (:func:`conjugate_modes`).

    ``extremes``: return the largest and the smallest value of every output over the
    samples, ``(N, 2, p)``, instead of the histories; a design's simulation stops once
    :func:`_tail_bound` proves that no later sample can pass them. ``beyond``: the
    history goes on after the last sample, with the last input held (``"held"``) or with
    inputs ``|u_a| <= beyond_a`` (``(N, m)``); the extremes are then those of the whole
    continued history, and ``nan`` for a design whose extremes the bound does not settle
    within the samples given.
    """
    used = (u != 0.0).any(axis=0).any(axis=0)
    if isinstance(beyond, np.ndarray):
        used |= (beyond > 0.0).any(axis=0)
    active = np.flatnonzero(used)
    n, K = u.shape[0], u.shape[1]
    p = C.shape[1]
    if active.size == 0 or K < 2:
        return np.zeros((n, 2, p)) if extremes else np.zeros((n, K, p))
    Bm = np.linalg.solve(V, B[:, :, active].astype(complex))
    kept = np.sum(lam.imag >= 0.0, axis=1)  # each design's modes after conjugate_modes
    lam, Bm, out = conjugate_modes(lam, Bm, np.matmul(C.astype(complex), V))
    phi1, phi2 = phi_functions(lam * dt)
    g0 = ((dt * (phi1 - phi2))[:, :, None] * Bm).transpose(0, 2, 1)  # (N, m, modes)
    g1 = ((dt * phi2)[:, :, None] * Bm).transpose(0, 2, 1)
    ua = u[:, :, active]  # (N, K, m)
    decay = np.exp(lam * dt)
    complement = -np.expm1(lam * dt)  # 1 - d, to full relative precision
    lengths = block_lengths(np.max(np.abs(np.real(lam)), axis=1) * dt, K)
    y = np.zeros((n, 2, p)) if extremes else np.zeros((n, K, p))
    # chunks of designs with equal block length and equal mode count, carrying only their
    # own modes: no padded modes in a design's matrix products (whose sums a product
    # kernel may split differently for another count)
    classes = sorted(set(zip(lengths.tolist(), kept.tolist(), strict=True)), reverse=True)
    for length, width in classes:
        same = np.flatnonzero((lengths == length) & (kept == width))
        per_chunk = max(1, BLOCK_ELEMENTS // (max(width, 1) * BLOCK_SAMPLES))
        for start in range(0, same.size, per_chunk):
            rows = same[start:start + per_chunk]
            chunk = _Chunk(decay[rows, :width], complement[rows, :width],
                           g0[rows, :, :width], g1[rows, :, :width], out[rows, :, :width],
                           ua[rows], int(length))
            if not extremes:
                y[rows] = _chunk_histories(chunk)
            else:
                y[rows] = _chunk_extremes(chunk, beyond[rows][:, active]
                                          if isinstance(beyond, np.ndarray) else beyond)
    return y


BLOCK_LENGTH_LADDER = (96, 64, 48, 32, 24, 16, 12, 8, 6, 4, 3, 2, 1)
"""Block lengths below :data:`BLOCK_SAMPLES` a design can get (steps of about sqrt(2))."""


def block_lengths(rate: np.ndarray, K: int) -> np.ndarray:
    """Return each design's block length from its fastest mode's ``|Re(lambda)| dt``.

    The longest of ``min(K - 1, BLOCK_SAMPLES)`` and :data:`BLOCK_LENGTH_LADDER` that keeps
    ``|Re(lambda)| dt L`` within :data:`BLOCK_EXPONENT`: a function of the design alone, so
    that its blocks, and the round-off of its sums, do not depend on the designs simulated
    beside it.
    """
    top = max(1, min(K - 1, BLOCK_SAMPLES))
    ladder = np.array([top, *(v for v in BLOCK_LENGTH_LADDER if v < top)])
    with np.errstate(divide="ignore"):
        allowed = np.where(rate > 0.0, BLOCK_EXPONENT / np.where(rate > 0.0, rate, 1.0),
                           np.inf)
    fits = ladder[None, :] <= allowed[:, None]
    return np.where(fits.any(axis=1), ladder[np.argmax(fits, axis=1)], 1)


class _Chunk:
    """The block solution of :func:`simulate_modal_blocks` for some designs.

    Complex arrays are handled as interleaved (re, im) real arrays where a product is a
    matrix product: numpy's stacked real matrix products are fast, its complex ones of
    these small sizes are not. The forcing ``f[k] = u[k] g0 + u[k+1] g1`` of a block is
    two such products.

    A block whose input is constant throughout (zero before a road's bump and after it,
    the held steering-wheel angle of a step steer) has the constant forcing ``f`` and is
    the free response about the mode's fixed point: ``q[s + j] = q* + d^j (q[s] - q*)``,
    ``q* = f / (1 - d)`` (the geometric sum of the recursion; ``1 - d`` from ``expm1``).
    For zero input ``q* = 0`` and the skipped terms are exactly zero.
    """

    def __init__(self, decay: np.ndarray, complement: np.ndarray, g0: np.ndarray,
                 g1: np.ndarray, out: np.ndarray, ua: np.ndarray, length: int) -> None:
        n, K, modes = ua.shape[0], ua.shape[1], decay.shape[1]
        self.K, self.length, self.offset = K, length, 0
        self.decay, self.complement, self.out, self.ua = decay, complement, out, ua
        self.g0, self.g1 = g0, g1
        # Re(out q) as one real product: q as (re, im) pairs against (Re out, -Im out)
        weights = np.stack([out.real, -out.imag], axis=-1).reshape(n, out.shape[1], 2 * modes)
        self.weights = np.ascontiguousarray(weights.transpose(0, 2, 1))  # (n, 2 modes, p)
        self.gains0, self.gains1 = (np.stack([g.real, g.imag], axis=-1).reshape(
            n, g.shape[1], 2 * modes) for g in (g0, g1))  # (n, m, 2 modes) real views
        self.grow = np.cumprod(np.broadcast_to(decay[:, None, :], (n, length, modes)),
                               axis=1)  # d^j
        self.shrink = 1.0 / self.grow
        # each design's own blocks of constant input (so that its values do not depend on
        # the designs beside it): a block starting at sample s of m samples is constant
        # when no input pair (u[k], u[k+1]) in it differs from the pair before it, and
        # takes the free response if its input pair is zero (finite gains) or its fixed
        # point exists (1 - d != 0 wherever the forcing is not zero)
        finite = (np.isfinite(self.gains0).all(axis=(1, 2))
                  & np.isfinite(self.gains1).all(axis=(1, 2)))
        forced = (g0 != 0.0).any(axis=1) | (g1 != 0.0).any(axis=1)  # (n, modes)
        fixed_ok = finite & np.all((complement != 0.0) | ~forced, axis=1)
        steps = (ua[:, 1:] != ua[:, :-1]).any(axis=2)  # (n, K - 1)
        changed = np.ones((n, K - 1), dtype=bool)  # pair 0 always "differs"
        changed[:, 1:] = steps[:, :-1] | steps[:, 1:] | ~finite[:, None]
        nonzero = (ua != 0.0).any(axis=2)  # (n, K)
        zero_pair = ~(nonzero[:, :-1] | nonzero[:, 1:])  # (n, K - 1)
        starts = np.arange(0, K - 1, length)
        padded = np.zeros((n, starts.size * length), dtype=bool)
        padded[:, :K - 1] = changed
        later = padded.reshape(n, starts.size, length)[:, :, 1:].any(axis=2)  # after s
        zero_start = zero_pair[:, starts] & finite[:, None]
        self.free = ~later & (zero_start | fixed_ok[:, None])  # (n, blocks)
        self.zero = self.free & zero_start  # free, and from a zero input pair

    def take(self, rows: np.ndarray, sample: int) -> None:
        """Keep only the designs ``rows`` (of the current ones) from ``sample`` on."""
        for name in ("decay", "complement", "out", "g0", "g1", "weights", "gains0",
                     "gains1", "grow", "shrink", "free", "zero"):
            setattr(self, name, getattr(self, name)[rows])
        self.ua = self.ua[rows, sample - self.offset:]
        self.offset = sample

    def inputs(self, start: int, stop: int) -> np.ndarray:
        """Return the inputs ``u[start:stop]`` of the current designs."""
        return self.ua[:, start - self.offset:stop - self.offset]

    def fixed_point(self, level: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """Return ``q* = f / (1 - d)`` ``(n, 1, modes)`` of a held input ``(n, 1, m)`` (of
        the designs ``rows``, default all)."""
        sel = slice(None) if rows is None else rows
        modes = self.decay.shape[1]
        force = np.empty((level.shape[0], 1, modes), dtype=complex)
        np.matmul(level, self.gains0[sel] + self.gains1[sel], out=force.view(float))
        den = self.complement[sel, None, :]
        return np.divide(force, den, out=np.zeros_like(force), where=den != 0.0)

    def advance(self, q: np.ndarray, s: int, m: int, fb: np.ndarray) -> np.ndarray:
        """Return the modal states at samples ``s + 1 .. s + m`` in ``fb`` from ``q[s]``."""
        fb = fb[:, :m]
        grow = self.grow[:, :m]
        block = s // self.length
        free, zero = self.free[:, block], self.zero[:, block]
        if zero.all():
            return np.multiply(q, grow, out=fb)
        if free.all():
            return self._free_response(q, s, grow, fb)
        view = fb.view(float)
        np.matmul(self.inputs(s, s + m), self.gains0, out=view)
        view += np.matmul(self.inputs(s + 1, s + m + 1), self.gains1)
        fb *= self.shrink[:, :m]
        np.cumsum(fb, axis=1, out=fb)
        fb += q
        fb *= grow
        if free.any():  # those designs' own free responses (the same values alone)
            rows = np.flatnonzero(free)
            fb[rows] = self._free_response(q[rows], s, grow[rows], np.empty_like(fb[rows]),
                                           rows)
        return fb

    def _free_response(self, q: np.ndarray, s: int, grow: np.ndarray, out: np.ndarray,
                       rows: np.ndarray | None = None) -> np.ndarray:
        """Return ``q* + d^j (q[s] - q*)`` in ``out``: the response to the input held from
        sample ``s`` (``q* = 0`` for a zero input, exactly), for the designs ``rows``."""
        level = self.inputs(s, s + 1)
        fixed = self.fixed_point(level if rows is None else level[rows], rows)
        np.multiply(q - fixed, grow, out=out)
        out += fixed
        return out


def _chunk_histories(c: _Chunk) -> np.ndarray:
    """Return the output histories ``(n, K, p)`` of a chunk's designs."""
    n, modes = c.decay.shape
    y = np.zeros((n, c.K, c.weights.shape[2]))
    q = np.zeros((n, 1, modes), dtype=complex)
    f = np.empty((n, c.length, modes), dtype=complex)  # (design, sample, mode)
    for s in range(0, c.K - 1, c.length):
        m = min(c.length, c.K - 1 - s)
        fb = c.advance(q, s, m, f)
        np.matmul(fb.view(float), c.weights, out=y[:, s + 1:s + 1 + m])
        q = fb[:, m - 1:m].copy()
    return y


TAIL_MARGIN = 1e-9
"""Relative margin of :func:`_tail_bound` against round-off in the extremes' test."""


def _tail_bound(c: _Chunk, q: np.ndarray, deviation: np.ndarray, fixed_end: np.ndarray
                ) -> np.ndarray:
    """Return ``b`` ``(n, p)`` with ``|y[k] - y*| <= b`` for every later sample ``k``.

    ``q`` is the modal state at a sample ``e``. ``y* = Re(out q*)`` at the fixed point
    ``q*`` (``fixed_end``) of the last input ``u[K-1]``. Each mode's distance to ``q*``
    obeys the recursion with the forcing of the input deviation ``u - u[K-1]``, so for a
    stable mode (``|d| < 1``) ``|q[k] - q*| <= |q[e] - q*| + F / (1 - |d|)`` with
    ``F = sum_a (|g0_a| + |g1_a|) max_(i >= e) |u_a[i] - u_a[K-1]|`` (``deviation``,
    ``(n, m)``); ``b = sum_j |out_j| (...)``. Infinite for a design with an unstable or
    undamped mode.
    """
    forcing = np.einsum("nam,na->nm", np.abs(c.g0) + np.abs(c.g1), deviation)
    radius = np.abs(c.decay)
    used = np.abs(c.out).max(axis=1) > 0.0  # padded modes have zero weight
    stable = radius < 1.0
    per_mode = np.abs(q[:, 0] - fixed_end[:, 0]) + np.divide(
        forcing, 1.0 - radius, out=np.zeros_like(forcing), where=stable)
    bound = np.einsum("npm,nm->np", np.abs(c.out), np.where(used, per_mode, 0.0))
    return np.where(np.all(stable | ~used, axis=1)[:, None], bound, np.inf)


def _deviation_after_blocks(du: np.ndarray, length: int) -> np.ndarray:
    """Return ``D`` ``(n, blocks, m)``: ``D[:, b] = max_(i >= (b + 1) L) |du[i]|``.

    The largest input deviation ``du`` ``(n, K, m)`` (from the input the bound is taken
    about) after the end of every block of ``length`` samples (block ``b`` ends at sample
    ``(b + 1) L``).
    """
    n, K, m = du.shape
    blocks = -(-(K - 1) // length)
    padded = np.zeros((n, (blocks + 1) * length))
    per_block = np.empty((n, blocks, m))
    for a in range(m):  # one input at a time: reductions along contiguous samples
        np.abs(du[:, :, a], out=padded[:, :K])
        per_block[:, :, a] = padded[:, length:].reshape(n, blocks, length).max(axis=2)
    return np.maximum.accumulate(per_block[:, ::-1], axis=1)[:, ::-1]


def _chunk_extremes(c: _Chunk, beyond: np.ndarray | str | None = None) -> np.ndarray:
    """Return ``(n, 2, p)``: each output's largest and smallest value over the samples.

    The histories of :func:`_chunk_histories` (from rest, so ``y[0] = 0`` counts), reduced
    block by block. After each block a design whose outputs are all settled, i.e.
    ``y* + b <= max`` and ``y* - b >= min`` with the bound ``b`` of :func:`_tail_bound`
    (times ``1 +`` :data:`TAIL_MARGIN`), is dropped: no later sample can change its
    extremes, which are those of the whole history.

    ``beyond``: the history continues after the last sample, either with the last input
    held (``"held"``; the bound as without ``beyond``) or with inputs
    ``|u_a| <= beyond_a`` (``(n, m)``; the bound is then taken about the zero input's
    fixed point, ``y* = 0``, and includes those inputs); a design not settled at the
    last sample gets ``nan``.
    """
    n, modes = c.decay.shape
    p = c.weights.shape[2]
    result = np.zeros((n, 2, p))
    high, low = np.zeros((n, p)), np.zeros((n, p))
    live = np.arange(n)
    bounded = isinstance(beyond, np.ndarray)
    last = np.zeros_like(c.ua[:, -1:]) if bounded else c.ua[:, -1:]  # (n, 1, m)
    fixed_end = c.fixed_point(last)
    star = np.einsum("npm,nm->np", c.out, fixed_end[:, 0]).real
    deviation = _deviation_after_blocks(c.ua - last, c.length)
    if bounded:
        deviation = np.maximum(deviation, beyond[:, None, :])
    q = np.zeros((n, 1, modes), dtype=complex)
    f = np.empty((n, c.length, modes), dtype=complex)
    for block, s in enumerate(range(0, c.K - 1, c.length)):
        m = min(c.length, c.K - 1 - s)
        fb = c.advance(q, s, m, f[:live.size])
        yb = np.matmul(fb.view(float), c.weights)  # (live, m, p)
        np.maximum(high, yb.max(axis=1), out=high)
        np.minimum(low, yb.min(axis=1), out=low)
        q = fb[:, m - 1:m].copy()
        final = s + m >= c.K - 1
        if final and beyond is None:
            break
        bound = _tail_bound(c, q, deviation[:, block], fixed_end) * (1.0 + TAIL_MARGIN)
        settled = np.all((star + bound <= high) & (star - bound >= low), axis=1)
        if settled.any():
            result[live[settled], 0], result[live[settled], 1] = high[settled], low[settled]
            keep = ~settled
            live = live[keep]
            if live.size == 0:
                return result
            if final:
                break
            c.take(keep, s + m)
            q, high, low = q[keep], high[keep], low[keep]
            fixed_end, star, deviation = fixed_end[keep], star[keep], deviation[keep]
        elif final:
            break
    if beyond is None:
        result[live, 0], result[live, 1] = high, low
    else:
        result[live] = np.nan
    return result
