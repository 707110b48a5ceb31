"""Axle-level suspensions: both wheels on one body (solid axle) or coupled (twist beam).

Pure, vectorized, complex-step-safe functions over a population axis (SI units). The
conventions are those of the per-wheel model (:mod:`components.suspension_kinematics`,
:mod:`components.suspension_compliance`): ISO 8855 axle axes (x forward from the wheel
centres, y left from the centreline, z up from the ground); the left wheel is the
reference wheel, the right wheel its mirror image in y for a symmetric axle.

Kinematic coefficients from two twists of the left wheel carrier
----------------------------------------------------------------
An axle-level type gives the motion of its left wheel in two modes, each as a twist
``(v, ω)`` about the left wheel centre: **heave** (both wheel centres rise together) and
**roll** (the K&C roll test: the left wheel centre falls and the right one rises by
``y_p`` per unit body roll). The per-wheel formulas of
:func:`components.suspension_kinematics.first_order_coefficients` then apply to the mode
that defines each coefficient: roll camber, roll steer and the roll-centre height to the
roll twist (for an independent wheel both modes are the one wheel-travel twist, so these
are the same formulas), the side-view swing-arm (anti-pitch) angle to the heave twist.
For a rigid axle in roll, ``ω_x = -1`` and so the roll camber is 0 (the wheels stay upright
to the ground) and the roll centre is where the axle's lateral velocity vanishes on the
centreline (Milliken & Milliken, *Race Car Vehicle Dynamics*, §17.3, "solid axle").

Compliance of a rigid axle body (the J K Jᵀ model of Eq. B.36-B.47 for the whole axle)
-------------------------------------------------------------------------------------
The axle body (a solid axle, or a twist beam taken as rigid under lateral loads) is held
by its elastic elements along lines (links, bushing axes), both springs and both tires.
``K = J K_e Jᵀ`` (6 x 6, about the axle centre, the midpoint of the wheel centres). The
cascaded coefficients are axle coefficients by construction: a unit axle lateral force
(half at each contact patch, equal cornering stiffness left and right as in the vehicle
model) and a unit axle aligning moment (half per wheel); steer = the axle's yaw ``ε_z``,
camber compliance = its roll ``ε_x`` (the left carrier's rotation, as in the per-wheel
model). The lateral wheel-centre displacement is per wheel force (the axle's force over 2)
and the wheel rate is the vertical rate at one contact patch in heave without the tires.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from components.geometry import plucker_lines, rotation_matrix
from components.suspension_compliance import (
    COMPLIANCE_STATUS,
    SINGULAR_STIFFNESS_CONDITION,
    screen_compliance_inputs,
    wheel_stiffness,
)
from components.suspension_kinematics import (
    DEFAULT_ROLL_DEG,
    STATUS_MESSAGES,
    KinematicsResult,
    first_order_coefficients,
)
from components.suspension_linkage import NEWTON_TOLERANCE, camber_and_steer, condition_numbers

E_Y = np.array([0.0, 1.0, 0.0])
E_Z = np.array([0.0, 0.0, 1.0])


@dataclass
class AxleScreen:
    """One kinematics call of an axle-level type: its arguments and feasibility bookkeeping.

    Attributes
    ----------
    hardpoints : numpy.ndarray, shape (N, P, 3)
        The population, non-finite designs replaced by the reference (flagged).
    travel, roll : numpy.ndarray
        Bump travel (m) and body-roll angles (rad) of the curves.
    status : numpy.ndarray of int, shape (N,)
        :data:`~components.suspension_kinematics.STATUS_MESSAGES` code per design.
    reasons : list of str
        One message per design ("" where feasible).
    reference : numpy.ndarray, shape (P, 3)
        The type's reference hardpoints (the stand-in of rejected designs).
    """

    hardpoints: np.ndarray
    travel: np.ndarray
    roll: np.ndarray
    status: np.ndarray
    reasons: list[str]
    reference: np.ndarray

    def flag(self, mask: np.ndarray, code: int, message: Callable[[int], str]) -> None:
        """Give the designs of ``mask`` not flagged yet ``code`` and ``message(k)``."""
        for k in np.flatnonzero(mask & (self.status == 0)):
            self.status[k] = code
            self.reasons[k] = f"{STATUS_MESSAGES[code]}: {message(k)}"

    def working(self) -> np.ndarray:
        """The hardpoints with every rejected design replaced by the first good one (or the
        reference), so that no singular case enters the vectorized algebra."""
        good = self.status == 0
        filler = self.hardpoints[np.argmax(good)] if good.any() else self.reference
        return np.where(good[:, None, None], self.hardpoints, filler)

    def result(self, values: dict[str, np.ndarray]) -> KinematicsResult:
        """The :class:`KinematicsResult`, rejected designs' values zeroed."""
        ok = self.status == 0
        n = ok.size
        out = {key: np.where(ok.reshape((n,) + (1,) * (val.ndim - 1)), val, 0.0)
               for key, val in values.items()}
        return KinematicsResult(out, self.status, self.reasons)


def screen_axle_inputs(hardpoints: np.ndarray, travel: np.ndarray, roll: np.ndarray | None,
                       reference: np.ndarray) -> AxleScreen:
    """Start an axle-level kinematics call: arrays, default roll, non-finite designs flagged."""
    P = np.asarray(hardpoints)
    n = P.shape[0]
    screen = AxleScreen(
        P, np.asarray(travel, dtype=float),
        np.deg2rad(DEFAULT_ROLL_DEG) if roll is None else np.asarray(roll, dtype=float),
        np.zeros(n, dtype=int), [""] * n, reference)
    finite = np.isfinite(np.real(P)).all(axis=(1, 2))
    screen.flag(~finite, 1, lambda k: "every hardpoint coordinate must be a finite number (m)")
    screen.hardpoints = np.where(finite[:, None, None], P, reference)
    return screen


def mirror(points: np.ndarray) -> np.ndarray:
    """Return the mirror image of points (..., 3) in the vehicle's centre plane (y -> -y)."""
    return points * np.array([1.0, -1.0, 1.0])


def ground_point(center: np.ndarray) -> np.ndarray:
    """Return the contact-patch centre below a wheel centre (..., 3) (zero static camber)."""
    return center * np.array([1.0, 1.0, 0.0])


def axle_kinematic_coefficients(
    heave: np.ndarray, roll: np.ndarray, center: np.ndarray, anti_point: str, sign: float,
) -> dict[str, np.ndarray]:
    """Return roll camber, roll steer, roll-centre height (roll twist), anti-pitch (heave).

    Parameters
    ----------
    heave, roll : numpy.ndarray, shape (N, 6)
        The left wheel carrier's twists ``(v of the wheel centre, ω)`` in heave and in
        roll (any scale: the formulas are ratios).
    center : numpy.ndarray, shape (N, 3)
        Left wheel centre (m).
    anti_point, sign
        As :func:`components.suspension_kinematics.first_order_coefficients`.
    """
    contact = ground_point(center)
    in_roll = first_order_coefficients(roll, center, contact, anti_point, sign)
    in_heave = first_order_coefficients(heave, center, contact, anti_point, sign)
    return {"roll_camber": in_roll["roll_camber"], "roll_steer": in_roll["roll_steer"],
            "roll_center_height": in_roll["roll_center_height"],
            "anti_pitch_angle": in_heave["anti_pitch_angle"]}


# -- rigid axle located by two-force links ------------------------------------------------
def link_rows(body: np.ndarray, axle: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """Return the constraint rows (N, L, 6) of links on a rigid body about ``origin``.

    A link's length changes at the rate ``s · (v + ω × (a - o)) = [s, (a - o) × s] · (v, ω)``
    for the unit direction ``s`` from body to axle joint ``a`` (the Plücker line of the
    link, Eq. B.36).
    """
    return plucker_lines(body, axle, origin)


def rigid_axle_twists(
    rows: np.ndarray, left: np.ndarray, right: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the heave and roll twists (N, 6) about the left wheel centre, and validity.

    A rigid axle with four links has two degrees of freedom; the twist is fixed by the four
    link rows (no length change) and the two wheel centres' vertical velocities: 1 and 1
    (heave), ``-y_p`` and ``+y_p`` (roll, per unit body roll, ``y_p`` the left contact
    patch's lateral position).

    Parameters
    ----------
    rows : numpy.ndarray, shape (N, 4, 6)
        Link constraint rows about the left wheel centre.
    left, right : numpy.ndarray, shape (N, 3)
        Wheel centres (m).
    """
    n = rows.shape[0]
    d = right - left
    zl = np.zeros((n, 6), dtype=rows.dtype)
    zl[:, 2] = 1.0
    zr = zl.copy()
    zr[:, 3], zr[:, 4] = d[:, 1], -d[:, 0]
    A = np.concatenate([rows, zl[:, None], zr[:, None]], axis=1)
    scale = np.array([1.0, 1.0, 1.0, 10.0, 10.0, 10.0])
    valid = condition_numbers(A / scale) < 1e8
    A = np.where(valid[:, None, None], A, np.eye(6))
    yp = left[:, 1]
    rhs = np.zeros((n, 6, 2), dtype=np.result_type(rows, left))
    rhs[:, 4, 0] = rhs[:, 5, 0] = 1.0
    rhs[:, 4, 1], rhs[:, 5, 1] = -yp, yp
    sol = np.linalg.solve(A, rhs)
    return sol[..., 0], sol[..., 1], valid


def rigid_axle_poses(
    body: np.ndarray, axle: np.ndarray, left: np.ndarray, right: np.ndarray,
    travel: np.ndarray, max_iter: int = 40,
) -> tuple[np.ndarray, np.ndarray]:
    """Solve the rigid axle's rotation at given wheel-centre travels (Newton, batched).

    Parameters
    ----------
    body, axle : numpy.ndarray, shape (N, 4, 3)
        The links' body-side and axle-side joints at design (m); lengths are kept.
    left, right : numpy.ndarray, shape (N, 3)
        Wheel centres at design (m).
    travel : numpy.ndarray, shape (N, T, 2)
        Vertical travel of the left and right wheel centres (m), from design.
    max_iter : int
        Newton iterations (from the design pose; each travel solved independently).

    Returns
    -------
    rotation : numpy.ndarray, shape (N, T, 3, 3)
        Axle rotation relative to design (the left wheel's camber and steer follow from it
        with :func:`components.suspension_linkage.camber_and_steer`).
    assembled : numpy.ndarray of bool, shape (N,)
        Whether every travel was reached with all links at their lengths.
    """
    n, t = travel.shape[:2]
    dtype = np.result_type(body, axle, left, travel)
    o = 0.5 * (left + right)  # reference point of the pose: the axle centre
    rel = np.concatenate([axle, left[:, None], right[:, None]], axis=1) - o[:, None]
    L2 = np.sum((axle - body) ** 2, axis=-1)
    shape = (n, t)
    R = np.broadcast_to(np.eye(3, dtype=dtype), (*shape, 3, 3)).copy()
    d = np.zeros((*shape, 3), dtype=dtype)
    z_goal = np.stack([left[:, None, 2] + travel[..., 0], right[:, None, 2] + travel[..., 1]], -1)
    done = np.zeros(shape, dtype=bool)
    settled = np.zeros(shape, dtype=int)
    for _ in range(max_iter):
        w = np.einsum("ntij,nkj->ntki", R, rel)  # rotated points about the axle centre
        x = o[:, None, None] + d[:, :, None] + w
        e = x[:, :, :4] - body[:, None]
        res = np.concatenate([(np.sum(e * e, -1) - L2[:, None]) / 2.0,
                              x[:, :, 4:, 2] - z_goal], axis=-1)
        done = np.max(np.abs(np.real(res)), axis=-1) < NEWTON_TOLERANCE
        # Two more steps after convergence settle the complex-step (imaginary) part too;
        # then the pose stops stepping, so that it does not depend on how long the other
        # poses of the batch iterate (the same for any batch)
        settled = np.where(done, settled + 1, 0)
        if np.all(settled > 2):
            break
        J_links = np.concatenate([e, np.cross(w[:, :, :4], e)], axis=-1)
        J_z = np.concatenate([np.broadcast_to(E_Z, w[:, :, 4:].shape),
                              np.cross(w[:, :, 4:], E_Z)], axis=-1)
        J = np.concatenate([J_links, J_z], axis=2)
        J = np.where(np.isfinite(np.real(J)).all(axis=(-1, -2))[..., None, None], J, np.eye(6))
        step = -np.linalg.solve(J, res[..., None])[..., 0]
        step = np.where(np.isfinite(np.real(step)) & (settled <= 2)[..., None], step, 0.0)
        d = d + step[..., :3]
        R = np.einsum("ntij,ntjk->ntik", rotation_matrix(step[..., 3:]), R)
    return R, done.all(axis=1)


# -- arms rotating about fixed axes (twist beam) -----------------------------------------
def rotate_about_axis(
    pivot: np.ndarray, axis: np.ndarray, point: np.ndarray, travel: np.ndarray,
    max_iter: int = 30,
) -> tuple[np.ndarray, np.ndarray]:
    """Rotate an arm about a fixed axis until ``point`` has risen by ``travel``.

    Parameters
    ----------
    pivot, axis : numpy.ndarray, shape (N, 3)
        A point of the rotation axis and its direction.
    point : numpy.ndarray, shape (N, 3)
        The arm point whose height is prescribed (the wheel centre).
    travel : numpy.ndarray, shape (N, T)
        Rise of ``point`` (m).

    Returns
    -------
    rotation : numpy.ndarray, shape (N, T, 3, 3)
        The arm's rotation (Rodrigues, ``R = exp(θ [u]x)``).
    reached : numpy.ndarray of bool, shape (N,)
        Whether every travel was reached (the point's arc spans the height).
    """
    u = axis / np.sqrt(np.sum(axis * axis, -1))[:, None]
    r = point - pivot
    theta = np.zeros(travel.shape, dtype=np.result_type(u, r, travel))
    for _ in range(max_iter):
        R = rotation_matrix(theta[..., None] * u[:, None])
        q = np.einsum("ntij,nj->nti", R, r)
        res = q[..., 2] - r[:, None, 2] - travel
        slope = np.cross(u[:, None], q)[..., 2]
        ok = np.abs(np.real(slope)) > 1e-9
        theta = theta - np.where(ok, res / np.where(ok, slope, 1.0), 0.0)
    R = rotation_matrix(theta[..., None] * u[:, None])
    q = np.einsum("ntij,nj->nti", R, r)
    reached = (np.abs(np.real(q[..., 2] - r[:, None, 2] - travel)) < 1e-9).all(axis=1)
    return R, reached


def axis_twist(pivot: np.ndarray, axis: np.ndarray, center: np.ndarray) -> np.ndarray:
    """Return the twist (N, 6) about ``center`` of a unit-rate rotation about an axis."""
    u = axis / np.sqrt(np.sum(axis * axis, -1))[:, None]
    return np.concatenate([np.cross(u, center - pivot), u], axis=-1)


def curves_from_rotations(
    bump: np.ndarray, roll_left: np.ndarray, roll: np.ndarray,
    roll_right_mirror: np.ndarray | None = None,
) -> dict[str, np.ndarray]:
    """Return the bump and roll curves (rad) of the left wheel from carrier rotations.

    Parameters
    ----------
    bump : numpy.ndarray, shape (N, T, 3, 3)
        Left carrier rotations over the bump travel.
    roll_left : numpy.ndarray, shape (N, R, 3, 3)
        Left carrier rotations in body roll ``φ`` (left wheel in rebound for ``φ > 0``).
    roll : numpy.ndarray, shape (R,)
        Body-roll angles (rad).
    roll_right_mirror : numpy.ndarray, shape (N, R, 3, 3), optional
        For coupled arms: the rotations the *left* arm would have at the right wheel's
        travel (its mirror image), so that the right wheel's steer is minus the left
        wheel's steer there. None for a rigid axle: both wheels steer with the axle.

    Returns
    -------
    dict
        ``bump_camber``, ``bump_steer`` (toe-in positive), ``roll_camber_curve`` (the left
        wheel's camber to the ground) and ``roll_steer_curve`` (``-(δ_L + δ_R)/2``), the
        definitions of :mod:`components.suspension_kinematics`.
    """
    camber, steer = camber_and_steer(bump)
    camber_l, steer_l = camber_and_steer(roll_left)
    if roll_right_mirror is None:
        steer_mirror = -steer_l
    else:
        _, steer_mirror = camber_and_steer(roll_right_mirror)
    return {"bump_camber": camber, "bump_steer": -steer,
            "roll_camber_curve": camber_l - roll,
            "roll_steer_curve": -0.5 * (steer_l - steer_mirror)}


def analyze_axle_compliance(
    suspension: Any,
    hardpoints: np.ndarray,
    element_stiffness: np.ndarray,
    spring_stiffness: np.ndarray,
    tire_stiffness: np.ndarray,
) -> tuple[dict[str, np.ndarray], np.ndarray, list[str]]:
    """Return the axle coefficients of a rigid axle body (module docstring), status, reasons.

    Parameters
    ----------
    suspension : AxleSuspensionType
        Provides ``element_lines(hardpoints)``, ``link_names()``, ``spring`` and
        ``wheel_center``.
    hardpoints : numpy.ndarray, shape (N, P, 3)
        Hardpoints (m).
    element_stiffness : numpy.ndarray, shape (N, L)
        Stiffness of each entry of ``suspension.link_names()`` (N/m).
    spring_stiffness, tire_stiffness : numpy.ndarray, shape (N,)
        One main spring and one tire (N/m); both sides have the same.
    """
    P = np.asarray(hardpoints)
    k = np.concatenate([element_stiffness, spring_stiffness[:, None], tire_stiffness[:, None]],
                       axis=1)
    status, reasons = screen_compliance_inputs(
        suspension, P, k, [*suspension.link_names(), "spring", "tire"])
    good = status == 0
    fill_P = P[np.argmax(good)] if good.any() else suspension.reference_hardpoints()
    fill_k = k[np.argmax(good)] if good.any() else np.ones(k.shape[1])
    Pw = np.where(good[:, None, None], P, fill_P)
    kw = np.where(good[:, None], k, fill_k)
    idx = suspension.point_index
    left = Pw[:, idx(suspension.wheel_center)]
    right = mirror(left)
    origin = 0.5 * (left + right)
    start, end, which = suspension.element_lines(Pw)
    sb, sc = Pw[:, idx(suspension.spring[0])], Pw[:, idx(suspension.spring[1])]
    pl, pr = ground_point(left), ground_point(right)
    start = np.concatenate([start, sb[:, None], mirror(sb)[:, None], pl[:, None], pr[:, None]], 1)
    end = np.concatenate([end, sc[:, None], mirror(sc)[:, None], (pl + E_Z)[:, None],
                          (pr + E_Z)[:, None]], 1)
    n_el = len(which)
    stiff = np.concatenate([kw[:, list(which)], kw[:, [-2, -2, -1, -1]]], axis=1)
    lines = plucker_lines(start, end, origin)
    K = wheel_stiffness(lines, stiff)
    K_susp = wheel_stiffness(lines[:, :n_el + 2], stiff[:, :n_el + 2])
    scale = np.array([1.0, 1.0, 1.0, 10.0, 10.0, 10.0])
    cond = condition_numbers(K / np.outer(scale, scale))
    cond_susp = condition_numbers(K_susp / np.outer(scale, scale))
    for i in np.flatnonzero((np.maximum(cond, cond_susp) > SINGULAR_STIFFNESS_CONDITION) & good):
        status[i] = 3
        reasons[i] = (f"{COMPLIANCE_STATUS[3]}: condition number {cond[i]:.3g} "
                      f"({cond_susp[i]:.3g} without the tires)")
    ok = status == 0
    K = np.where(ok[:, None, None], K, np.eye(6))
    K_susp = np.where(ok[:, None, None], K_susp, np.eye(6))
    n = P.shape[0]
    W = np.zeros((n, 6, 2), dtype=K.dtype)
    W[:, 1, 0] = 1.0  # unit axle lateral force, half at each contact patch
    W[:, 3:, 0] = 0.5 * (np.cross(pl - origin, E_Y) + np.cross(pr - origin, E_Y))
    W[:, 5, 1] = 1.0  # unit axle aligning moment
    x = np.linalg.solve(K, W)
    lat, mz = x[..., 0], x[..., 1]
    heave = np.zeros((n, 6), dtype=K.dtype)
    heave[:, 2] = 2.0  # a unit vertical force at each contact patch
    heave[:, 3:] = np.cross(pl - origin, E_Z) + np.cross(pr - origin, E_Z)
    xh = np.linalg.solve(K_susp, heave[..., None])[..., 0]
    dz_left = xh[:, 2] + np.cross(xh[:, 3:], pl - origin)[:, 2]
    dy_left = lat[:, 1] + np.cross(lat[:, 3:], left - origin)[:, 1]
    values = {
        "lat_force_compliance_steer": lat[:, 5],
        "lat_force_camber_compliance": lat[:, 3],
        "aligning_torque_compliance_steer": mz[:, 5],
        "lateral_force_displacement": 2.0 * dy_left,
        "wheel_rate": 1.0 / np.where(ok, dz_left, 1.0),
    }
    return {key: np.where(ok, val, 0.0) for key, val in values.items()}, status, reasons


__all__ = [
    "AxleScreen",
    "analyze_axle_compliance",
    "axis_twist",
    "axle_kinematic_coefficients",
    "curves_from_rotations",
    "ground_point",
    "link_rows",
    "mirror",
    "rigid_axle_poses",
    "rigid_axle_twists",
    "rotate_about_axis",
    "screen_axle_inputs",
]
