"""Spatial geometry helpers for suspension models: Plücker lines, rotations, line pairs.

Every function works on stacked arrays (leading population/batch axes) and stays analytic
under complex step (no ``abs``, no branch on imaginary parts), so that components can
differentiate through them.

Conventions: ISO 8855 vehicle axes (x forward, y left, z up), lengths in metres,
angles in radians.
"""

from __future__ import annotations

import numpy as np


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return the dot product over the last axis (no complex conjugation)."""
    return np.sum(a * b, axis=-1)


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return the cross product over the last axis (size 3), broadcasting the others.

    The same products and differences as :func:`numpy.cross`, without its axis handling
    (which costs more than the arithmetic on the small batches of a Newton iteration).
    """
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def norm(a: np.ndarray) -> np.ndarray:
    """Return the Euclidean length over the last axis, analytic under complex step."""
    return np.sqrt(dot(a, a))


def plucker_lines(start: np.ndarray, end: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """Return the normalized Plücker coordinates of lines through two points (Eq. B.36).

    Parameters
    ----------
    start, end : numpy.ndarray, shape (..., k, 3)
        Two points on each of ``k`` lines; the direction is ``end - start``.
    origin : numpy.ndarray, shape (..., 3)
        Point about which the moments are taken (the wheel centre).

    Returns
    -------
    numpy.ndarray, shape (..., k, 6)
        ``(l, m, n, p, q, r)``: the unit direction ``S`` and its moment
        ``S0 = (R_p - origin) x S`` (Figure 68 of the dissertation).
    """
    d = end - start
    s = d / norm(d)[..., None]
    moment = cross(end - origin[..., None, :], s)
    return np.concatenate([s, moment], axis=-1)


def rotation_matrix(theta: np.ndarray) -> np.ndarray:
    """Return the rotation matrices of rotation vectors ``theta`` (..., 3) (Rodrigues).

    ``R = I + a [θ]x + b [θ]x²`` with ``a = sin|θ|/|θ|`` and ``b = (1 - cos|θ|)/|θ|²``,
    formed entry by entry with ``[θ]x² = θθᵀ - |θ|² I``; below ``|θ|² = 1e-8`` the series
    to fourth order is used (error below 1e-20).
    """
    t2 = dot(theta, theta)
    small = np.real(t2) < 1e-8
    t2_safe = np.where(small, 1.0, t2)
    t = np.sqrt(t2_safe)
    a = np.where(small, 1.0 - t2 / 6.0 + t2**2 / 120.0, np.sin(t) / t)
    b = np.where(small, 0.5 - t2 / 24.0 + t2**2 / 720.0, (1.0 - np.cos(t)) / t2_safe)
    R = b[..., None, None] * (theta[..., :, None] * theta[..., None, :])
    diagonal = 1.0 - b * t2
    ax, ay, az = (a * theta[..., k] for k in range(3))
    R[..., 0, 0] += diagonal
    R[..., 1, 1] += diagonal
    R[..., 2, 2] += diagonal
    R[..., 0, 1] -= az
    R[..., 1, 0] += az
    R[..., 0, 2] += ay
    R[..., 2, 0] -= ay
    R[..., 1, 2] -= ax
    R[..., 2, 1] += ax
    return R


def closest_point_of_lines(
    p1: np.ndarray, d1: np.ndarray, p2: np.ndarray, d2: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Return the midpoint of the common perpendicular of two lines and its length.

    Used for virtual (instantaneous) ball joints of multi-link suspensions: the steer
    axis passes through the points where the upper and the lower link pairs cross
    (Reimpell, *The Automotive Chassis*, 2nd ed., §3.4 "virtual steering axis"). For two
    links that share an outer joint the midpoint is that joint.

    Parameters
    ----------
    p1, d1, p2, d2 : numpy.ndarray, shape (..., 3)
        A point and a direction of each line.

    Returns
    -------
    midpoint : numpy.ndarray, shape (..., 3)
    gap : numpy.ndarray, shape (...)
        Distance between the lines at their closest approach.
    denominator : numpy.ndarray, shape (...)
        ``|d1|²|d2|² - (d1·d2)²``; zero for parallel lines (no unique point).
    """
    w = p1 - p2
    a, b, c = dot(d1, d1), dot(d1, d2), dot(d2, d2)
    d, e = dot(d1, w), dot(d2, w)
    den = a * c - b * b
    den_safe = np.where(np.real(den) == 0.0, 1.0, den)
    s = (b * e - c * d) / den_safe
    t = (a * e - b * d) / den_safe
    q1 = p1 + s[..., None] * d1
    q2 = p2 + t[..., None] * d2
    return 0.5 * (q1 + q2), norm(q1 - q2), den
