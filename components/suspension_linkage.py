"""Rigid wheel carrier guided by five constraints: velocity analysis and positions.

The wheel carrier is a rigid body (6 degrees of freedom) connected to the body by five
links with spherical joints at both ends (Appendix B, "Suspension Model", Figure 67; a
double wishbone is the special case where two pairs of links share their outer joint).
Each link keeps its length, which leaves one degree of freedom, the wheel travel.

A MacPherson strut replaces two links by the strut's cylindrical guide
(:class:`StrutGuide`): the damper tube is fixed to the carrier and its rod slides and
turns in the body's top mount ``T``, so ``T`` stays on the carrier-fixed strut axis
(through the carrier point ``A`` along ``u``): ``(T - A) × u = 0``, two independent
equations ``h_k = (A - T)·e_k = 0`` with ``e_1, e_2`` carrier-fixed unit normals of the
axis (Matschinsky, *Road Vehicle Suspensions*, the strut as a sliding pair; Reimpell,
Stoll, Betzler, *The Automotive Chassis*, 2nd ed., on MacPherson struts). Three links and
the two strut equations are again five constraints.

Velocity analysis
-----------------
For a carrier twist ``(v, ω)`` (velocity ``v`` of the wheel centre ``c``, angular velocity
``ω``) the length rate of link ``i`` with unit direction ``u_i`` and outer joint ``b_i`` is
``u_i·v + ((b_i - c) × u_i)·ω`` - the row of the link's Plücker coordinates taken about
the wheel centre (Eq. B.36, B.40). Five zero length rates plus a unit vertical velocity of
the wheel centre give a 6x6 linear system whose solution is the twist per unit wheel
travel; every first-order kinematic coefficient follows from it.

For a strut equation the rate is exactly ``ḣ_k = e_k·v + ((T - c) × e_k)·ω`` (with
``ė_k = ω × e_k`` and ``Ȧ = v + ω × (A - c)``): the Plücker row of the line through the
top mount along ``e_k``, the line of the top mount's radial reaction. It is exact at any
pose, so it serves both the first-order twist and Newton's Jacobian.

Positions
---------
Large travel is solved with Newton's method on the five constraints (link lengths
``(|b_i' - a_i|² - L_i²) / (2 L_i) = 0``, strut offsets ``h_k = 0``) plus the prescribed
wheel-centre height, with the same Plücker rows as the Jacobian; rotations are updated
multiplicatively with the Rodrigues formula. The whole population (and complex-step
perturbations) is solved at once; travel is approached by continuation in steps of at
most ``max_step``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from components.geometry import cross, norm, plucker_lines, rotation_matrix

SINGULAR_CONDITION = 1e8
"""Condition number of the 6x6 motion matrix above which a configuration is singular."""

NEWTON_TOLERANCE = 1e-12
"""Largest link-length residual (m) accepted as assembled."""


@dataclass
class StrutGuide:
    """A strut's cylindrical guide: the carrier-fixed strut axis passes through the top mount.

    Attributes
    ----------
    top_mount : numpy.ndarray, shape (N, 3)
        Body-fixed top-mount centre ``T`` (m), on the strut axis.
    axis_point : numpy.ndarray, shape (N, 3)
        A carrier-fixed point ``A`` of the strut axis at the design position (m), e.g.
        the damper tube's lower end; the axis runs from ``A`` to ``T``.
    """

    top_mount: np.ndarray
    axis_point: np.ndarray

    @property
    def length(self) -> np.ndarray:
        """Return the distance ``|T - A|`` (N,) (m)."""
        return norm(self.top_mount - self.axis_point)

    @property
    def axis(self) -> np.ndarray:
        """Return the unit strut axis ``u = (T - A) / |T - A|`` (N, 3), upward."""
        d = self.top_mount - self.axis_point
        n = norm(d)
        return d / np.where(np.real(n) > 0.0, n, 1.0)[..., None]

    @property
    def normals(self) -> np.ndarray:
        """Return two unit normals of the axis, ``(e_1, e_2)`` (N, 2, 3).

        ``e_1 = u × e_x / |u × e_x|`` (lateral, +y for a vertical axis) and
        ``e_2 = e_1 × u`` (fore-aft, +x for a vertical axis); right-handed with ``u``
        as ``(e_2, e_1, u)``. Undefined for an axis along x (screened by the callers).
        """
        u = self.axis
        e1 = np.cross(u, np.array([1.0, 0.0, 0.0]))
        n1 = norm(e1)
        e1 = e1 / np.where(np.real(n1) > 1e-12, n1, 1.0)[..., None]
        return np.stack([e1, np.cross(e1, u)], axis=-2)

    def take(self, index: np.ndarray) -> StrutGuide:
        """Return the guides of the designs ``index`` (an integer array, repeats allowed)."""
        return StrutGuide(self.top_mount[index], self.axis_point[index])

    def rows(self, center: np.ndarray, normals: np.ndarray | None = None) -> np.ndarray:
        """Return the two constraint rows ``(e_k, (T - c) × e_k)`` (N, 2, 6) about ``c``."""
        e = self.normals if normals is None else normals
        return np.concatenate(
            [e, np.cross(self.top_mount[..., None, :] - center[..., None, :], e)], axis=-1)


@dataclass
class LinkagePoints:
    """Hardpoints of a wheel carrier on five constraints, stacked over the population.

    Attributes
    ----------
    inner : numpy.ndarray, shape (N, L, 3)
        Body-side joints of the links (m); ``L = 5``, or 3 with a strut.
    outer : numpy.ndarray, shape (N, L, 3)
        Carrier-side joints of the links (m).
    wheel_center : numpy.ndarray, shape (N, 3)
        Wheel centre (m), the reference point of twists and wrenches.
    strut : StrutGuide or None
        The strut's cylindrical guide (two constraints), if any.
    """

    inner: np.ndarray
    outer: np.ndarray
    wheel_center: np.ndarray
    strut: StrutGuide | None = None

    @property
    def contact(self) -> np.ndarray:
        """Return the contact-patch centre, on the ground below the wheel centre (N, 3).

        Assumes zero static camber and a flat ground at ``z = 0``.
        """
        return self.wheel_center * np.array([1.0, 1.0, 0.0])

    @property
    def lengths(self) -> np.ndarray:
        """Return the link lengths (N, L)."""
        return norm(self.outer - self.inner)

    def take(self, index: np.ndarray) -> LinkagePoints:
        """Return the points of the designs ``index`` (an integer array, repeats allowed)."""
        return LinkagePoints(self.inner[index], self.outer[index], self.wheel_center[index],
                             None if self.strut is None else self.strut.take(index))

    @property
    def dtype(self) -> np.dtype:
        """Return the common dtype of the points (complex under complex step)."""
        arrays = [self.inner, self.outer, self.wheel_center]
        if self.strut is not None:
            arrays += [self.strut.top_mount, self.strut.axis_point]
        return np.result_type(*arrays)


def motion_matrix(points: LinkagePoints) -> np.ndarray:
    """Return the 6x6 matrices: five constraint rows and the wheel-centre height row.

    The constraint rows are the links' Plücker rows, then (with a strut) the two rows of
    :meth:`StrutGuide.rows`.
    """
    rows = plucker_lines(points.inner, points.outer, points.wheel_center)
    if points.strut is not None:
        rows = np.concatenate([rows, points.strut.rows(points.wheel_center)], axis=1)
    height = np.zeros_like(rows[:, :1, :])
    height[:, 0, 2] = 1.0
    return np.concatenate([rows, height], axis=1)


def condition_numbers(matrices: np.ndarray) -> np.ndarray:
    """Return the 2-norm condition number of each real part (inf where singular)."""
    with np.errstate(all="ignore"):
        cond = np.linalg.cond(np.real(matrices))
    return np.where(np.isfinite(cond), cond, np.inf)


def ill_conditioned(matrices: np.ndarray, limit: float = SINGULAR_CONDITION) -> np.ndarray:
    """Return whether each real part's 2-norm condition number exceeds ``limit``.

    The same test as ``condition_numbers(matrices) > limit``, with the singular values
    computed only where they can decide it: ``cond_2 <= cond_F = |A|_F |A^-1|_F``, and
    the Frobenius bound needs an inverse, not a singular value decomposition.
    """
    real = np.real(matrices)
    with np.errstate(all="ignore"):
        bound = np.linalg.cond(real, "fro")
    bad = ~(bound <= limit)
    if bad.any():
        bad[bad] = condition_numbers(real[bad]) > limit
    return bad


def bump_twist(points: LinkagePoints) -> np.ndarray:
    """Return the carrier twist ``(v, ω)`` per unit wheel-centre travel (N, 6).

    ``v`` is the wheel-centre velocity (m/m), ``ω`` the angular velocity (rad/m).
    Singular matrices must be screened with :func:`condition_numbers` first; here they
    are replaced by the identity so that no NaN escapes.
    """
    A = motion_matrix(points)
    singular = ill_conditioned(A)
    A = np.where(singular[:, None, None], np.eye(6), A)
    rhs = np.zeros(A.shape[:2], dtype=A.dtype)
    rhs[:, 5] = 1.0
    return np.linalg.solve(A, rhs[..., None])[..., 0]


@dataclass
class Poses:
    """Carrier poses over wheel travel.

    Attributes
    ----------
    rotation : numpy.ndarray, shape (N, T, 3, 3)
        Carrier rotation relative to the design position.
    center : numpy.ndarray, shape (N, T, 3)
        Wheel-centre position (m).
    assembled : numpy.ndarray of bool, shape (N,)
        Whether every travel point was reached with all links at their lengths.
    failed_at : numpy.ndarray, shape (N,)
        Travel (m) of the first continuation step that failed (NaN where assembled).
    """

    rotation: np.ndarray
    center: np.ndarray
    assembled: np.ndarray
    failed_at: np.ndarray

    def carry(self, points: np.ndarray, design_center: np.ndarray) -> np.ndarray:
        """Return carrier-fixed points (N, 3) moved to every pose (N, T, 3)."""
        rel = points - design_center
        return self.center + np.einsum("ntij,nj->nti", self.rotation, rel)


def _newton(points, R, c, target_z, active, max_iter):
    """Newton iterations toward wheel-centre height ``target_z``; returns R, c, converged.

    A row stops at convergence, at a singular Jacobian or a non-finite step (not active
    from then on), and from then on is left out of the arithmetic: its result does not
    depend on how long the other rows of the batch iterate (the same for any batch).
    """
    R, c, active = np.array(R), np.array(c), np.array(active, dtype=bool)
    converged = np.zeros(c.shape[0], dtype=bool)
    # Converged: one Newton step after the first residual below the tolerance (the error
    # is then quadratically smaller, at round-off, so that finite differences of the
    # poses stay smooth); under complex step a second one settles the imaginary part
    # (the derivative) too.
    settle = 3 if np.iscomplexobj(c) else 2
    work = np.flatnonzero(active)  # the rows still iterating
    extra = np.zeros(work.size, dtype=int)
    pts, Rw, cw, zw = points.take(work), R[work], c[work], target_z[work]

    def keep_only(keep: np.ndarray) -> None:
        nonlocal work, extra, pts, Rw, cw, zw
        R[work[~keep]], c[work[~keep]] = Rw[~keep], cw[~keep]
        work, extra, Rw, cw, zw = work[keep], extra[keep], Rw[keep], cw[keep], zw[keep]
        pts = pts.take(np.flatnonzero(keep))

    for _ in range(max_iter):
        if work.size == 0:
            break
        rel_outer = pts.outer - pts.wheel_center[:, None, :]
        L = pts.lengths
        outer = cw[:, None, :] + np.einsum("nij,nkj->nki", Rw, rel_outer)
        d = outer - pts.inner
        parts = [(np.sum(d * d, axis=-1) - L**2) / (2.0 * L)]
        if pts.strut is not None:
            # Strut offsets h_k = (A' - T)·e_k' of the carried axis point and normals.
            axis_pt = cw + np.einsum("nij,nj->ni", Rw, pts.strut.axis_point - pts.wheel_center)
            e = np.einsum("nij,nkj->nki", Rw, pts.strut.normals)
            parts.append(np.sum((axis_pt - pts.strut.top_mount)[:, None, :] * e, axis=-1))
        res = np.concatenate([*parts, (cw[:, 2] - zw)[:, None]], axis=1)
        small = np.max(np.abs(np.real(res)), axis=1) < NEWTON_TOLERANCE
        extra = np.where(small, extra + 1, 0)
        done = small & (extra >= settle)
        converged[work[done]] = True
        rows = np.concatenate([d, cross(outer - cw[:, None, :], d)], axis=-1) / L[..., None]
        if pts.strut is not None:
            rows = np.concatenate([rows, pts.strut.rows(cw, e)], axis=1)
        height = np.zeros_like(rows[:, :1, :])
        height[:, 0, 2] = 1.0
        J = np.concatenate([rows, height], axis=1)
        bad = ill_conditioned(J) & ~done
        J = np.where((bad | done)[:, None, None], np.eye(6), J)
        step = -np.linalg.solve(J, res[..., None])[..., 0]
        stuck = bad | (~done & ~np.all(np.isfinite(np.real(step)), axis=1))
        active[work[stuck]] = False
        moving = ~(done | stuck)
        step = np.where(moving[:, None], step, 0.0)
        cw = cw + step[:, :3]
        Rw = np.einsum("nij,njk->nik", rotation_matrix(step[:, 3:]), Rw)
        if moving.sum() < 0.75 * moving.size:  # drop the rows that stopped, in bulk
            keep_only(moving)
    R[work], c[work] = Rw, cw  # the stopped rows among them did not step any more
    return R, c, converged & active


PREDICTION_ANGLE = 0.25
"""Largest rotation (rad) between a pose solved from the first-order prediction and the
prediction itself for the pose to count as on the design's assembly branch."""

PREDICTION_DISTANCE = 0.05
"""Largest wheel-centre distance (m) between such a pose and its prediction."""


def solve_poses(
    points: LinkagePoints, travel: np.ndarray, max_step: float = 0.01, max_iter: int = 30
) -> Poses:
    """Solve the carrier pose at each wheel-centre travel (m).

    Every travel point of every design is first solved in one batch of Newton iterations
    from the first-order prediction ``c = c0 + v s``, ``R = rot(omega s)`` (the bump twist
    ``(v, omega)`` of :func:`bump_twist`). A design keeps those poses when every point
    converged within :data:`PREDICTION_ANGLE` and :data:`PREDICTION_DISTANCE` of its
    prediction: the poses then lie on the branch the continuation follows (another
    assembly of the same links is a rotation of order one radian away), and they are the
    same roots to round-off (the same residual tolerance and settling step). The other
    designs (a travel beyond the workspace, a singular pose, a large excursion) are
    solved by :func:`continued_poses`, the continuation from the design position, whose
    ``assembled`` and ``failed_at`` are then reported.

    Parameters and returns as :func:`continued_poses`.
    """
    n = points.wheel_center.shape[0]
    travel = np.asarray(travel) * 1.0
    rows = np.broadcast_to(travel, (n, travel.shape[-1]))
    t = rows.shape[1]
    dtype = np.result_type(points.dtype, rows.dtype)
    with np.errstate(all="ignore"):
        twist = bump_twist(points)
        regular = ~ill_conditioned(motion_matrix(points))
        c_pred = points.wheel_center[:, None, :] + twist[:, None, :3] * rows[..., None]
        R_pred = rotation_matrix(twist[:, None, 3:] * rows[..., None])
        each = np.repeat(np.arange(n), t)
        R, c, conv = _newton(points.take(each), R_pred.reshape(-1, 3, 3).astype(dtype),
                             c_pred.reshape(-1, 3).astype(dtype),
                             (points.wheel_center[:, 2:] + rows).reshape(-1),
                             np.repeat(regular, t), max_iter)
        turn = np.einsum("nji,nji->n", np.real(R_pred.reshape(-1, 3, 3)), np.real(R))
        near = (np.arccos(np.clip((turn - 1.0) / 2.0, -1.0, 1.0)) <= PREDICTION_ANGLE) & (
            norm(np.real(c - c_pred.reshape(-1, 3))) <= PREDICTION_DISTANCE)
    ok = (conv & near).reshape(n, t).all(axis=1)
    R_out, c_out = R.reshape(n, t, 3, 3), c.reshape(n, t, 3)
    failed_at = np.full(n, np.nan)
    assembled = ok.copy()
    redo = np.flatnonzero(~ok)
    if redo.size:
        cont = continued_poses(points.take(redo), rows[redo], max_step, max_iter)
        R_out[redo], c_out[redo] = cont.rotation, cont.center
        assembled[redo], failed_at[redo] = cont.assembled, cont.failed_at
    return Poses(R_out, c_out, assembled, failed_at)


def continued_poses(
    points: LinkagePoints, travel: np.ndarray, max_step: float = 0.01, max_iter: int = 30
) -> Poses:
    """Solve the carrier pose at each wheel-centre travel (m) by continuation from zero.

    Parameters
    ----------
    points : LinkagePoints
        Design-position hardpoints (the links' lengths, and a strut's axis, are taken
        from them).
    travel : numpy.ndarray, shape (T,) or (N, T)
        Vertical wheel-centre displacements relative to the design position (m),
        positive = bump; per design if 2-D (every row ordered and signed like the
        mean row, e.g. the opposite-wheel travel of a roll angle). It may be complex
        (a travel that depends on complex-stepped hardpoints); the continuation is
        ordered and stepped on its real part.
    max_step : float
        Largest continuation step (m).
    max_iter : int
        Newton iterations per step.

    Returns
    -------
    Poses
        Where a design fails to assemble, its remaining poses stay at the last
        assembled one and ``assembled`` is False.
    """
    n = points.wheel_center.shape[0]
    # Complex where it depends on complex-stepped hardpoints (e.g. the roll travel).
    travel = np.asarray(travel) * 1.0
    rows = np.broadcast_to(travel, (n, travel.shape[-1]))
    key = np.real(rows).mean(axis=0)
    dtype = np.result_type(points.dtype, rows.dtype)
    R_out = np.zeros((n, key.size, 3, 3), dtype=dtype)
    c_out = np.zeros((n, key.size, 3), dtype=dtype)
    ok = np.ones(n, dtype=bool)
    failed_at = np.full(n, np.nan)
    z0 = points.wheel_center[:, 2]
    for sign in (1.0, -1.0):
        idx = [i for i in np.argsort(sign * key) if sign * key[i] >= 0.0]
        R = np.broadcast_to(np.eye(3, dtype=dtype), (n, 3, 3)).copy()
        c = points.wheel_center.astype(dtype).copy()
        active = ok.copy()
        reached = np.zeros(n, dtype=rows.dtype)
        for i in idx:
            goal = rows[:, i]
            # sub-steps per design, from its own gap (not the batch's largest), so that a
            # design's poses do not depend on the other designs it is evaluated with
            gap = np.abs(np.real(goal - reached))
            n_sub = np.maximum(1, np.ceil(gap / max_step - 1e-9).astype(int))
            for k in range(1, int(n_sub.max()) + 1):
                moving = active & (k <= n_sub)
                f = np.where(k >= n_sub, 1.0, k / n_sub)
                s = reached + f * (goal - reached)
                R, c, conv = _newton(points, R, c, z0 + s, moving, max_iter)
                newly = moving & ~conv
                failed_at = np.where(newly & np.isnan(failed_at), np.real(s), failed_at)
                active = active & (conv | ~moving)
            reached = goal
            R_out[:, i] = R
            c_out[:, i] = c
        ok &= active
    return Poses(R_out, c_out, ok, failed_at)


def camber_and_steer(rotation: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return camber and steer angles (rad) of a left wheel from carrier rotations.

    The spin axis at design is ``+y`` (zero static camber and toe). After rotation it is
    ``a = R e_y``; camber (positive = top of the wheel outward, i.e. toward +y for a left
    wheel) is ``asin(-a_z)`` and the steer angle (ISO 8855, positive = to the left, i.e.
    toe-out for a left wheel) is ``atan(-a_x / a_y)``.
    """
    a = rotation[..., :, 1]
    return np.arcsin(-a[..., 2]), np.arctan(-a[..., 0] / a[..., 1])
