"""Tire subsystem: Magic Formula lateral force and its small-slip properties (Eq. B.31-B.35).

The pure functions below are vectorized: every argument broadcasts with numpy rules over
any leading population axis, and every function is complex-step safe (no ``abs``, no
branches on the imaginary part), so OpenMDAO components and the vehicle model can call
them on a whole population.

Units convention of Eq. B.31 (the "Magic Formula 1989" form of Bakker, Nyborg & Pacejka)
-------------------------------------------------------------------------------------------
The coefficients are those of the published car-tire sets: **normal load Z in kN, slip
and camber angles in degrees, force in N**. Hence ``BCD = a3 sin(2 atan(Z / a4))`` is in
N/deg with ``a3`` in N/deg and ``a4`` in kN. Check with Table 10: the reference vehicle's
static wheel loads (Table 7: 1378 kg, b/L = 1.445/2.706) are 3.608 kN front and 3.149 kN
rear per tire; with a3 = 2203 N/deg and a4 = 11.21 kN they give 1285 and 1147 N/deg,
i.e. Table 10's 1,279 and 1,145 N/deg within 0.5 %. In SI the functions take loads in N
and convert internally; stiffness outputs stay in N/deg (per tire), as in Table 10.

Sign convention (ISO 8855): slip angle ``alpha`` positive when the tire's velocity points
to the right of the wheel plane, so that a positive slip angle gives a positive (leftward)
lateral force; camber (inclination) ``gamma`` positive when the top of the wheel leans to
+y (left), which gives a positive camber thrust.

Reference coefficient set (:data:`MF_REFERENCE`)
------------------------------------------------
* ``a3``, ``a4``: Table 10 (2203 N/deg, 11.21 kN) - the dissertation's reference tire.
* ``a0`` (C = 1.30), ``a1`` = -22.1 N/kN**2, ``a2`` = 1011 N/kN (peak factor
  D = (a1 Z + a2) Z, i.e. a friction coefficient 1.011 - 0.0221 Z), ``a6`` = -0.354 1/kN,
  ``a7`` = 0.707 (curvature E = a6 Z + a7) and ``a5`` = 0.022 1/deg (camber reduction of
  the stiffness): the passenger-car lateral-force set of Bakker, Nyborg & Pacejka (1987),
  SAE 870421, as tabulated in Wong, "Theory of Ground Vehicles", ch. 1, mapped onto B.31
  (their E = a6 Z**2 + a7 Z + a8 has a6 = 0, so B.31's linear E takes their a7, a8).
* Shifts: no ply-steer or conicity (a9 = a10 = a12 = a13 = 0: a symmetric reference tire).
* Camber: Table 10's camber stiffnesses are exactly 0.1500 of the cornering stiffnesses
  at both axles (191.9/1279 and 171.7/1145, and again for every concept of Tables 10, 13,
  18: the percentage changes are identical), which B.31 produces only through a pure
  horizontal shift ``SH = a8 gamma`` (camber stiffness ``BCD * a8``). The reference set
  therefore takes ``a8 = 0.150 deg/deg`` and no camber vertical shift (a111 = a112 = 0):
  the reference tire's camber property identified from Table 10 like a3 and a4. Bakker's
  1987 tire (a8 = 0.028 deg/deg with a vertical shift a111 = 14.8 N/(deg kN)) would give
  89 N/deg at 3.6 kN, 0.47 of Table 10; :data:`MF_BAKKER_1987` keeps that variant for
  comparison (see ``docs/tire_steering.md``).

Relaxation (B.32-B.34): the lateral force lags the steady-state force with the time
constant ``RL / Vx`` (:func:`relaxation_time_constant`).
Combined slip: the cornering stiffness under a longitudinal force of B.35 (Pacejka "Tire
and Vehicle Dynamics", ch. 3, brush model), :func:`combined_slip_cornering_stiffness`; the
lateral force under a prescribed longitudinal force, :func:`combined_lateral_force` (the
friction ellipse with B.35's exponent and the longitudinal peak of Bakker et al. 1987,
:data:`MF_LONGITUDINAL_REFERENCE`). Tangent characteristics at any operating point:
:func:`lateral_force_partials`.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import openmdao.api as om

from components.input_validation import (
    Bound,
    UnphysicalInputError,
    broadcast_rows_cols,
    elementwise_partials,
    screen,
)

ArrayLike = np.ndarray | float

MF_REFERENCE: dict[str, float] = {
    "a0": 1.30,  # C, shape factor (-)
    "a1": -22.1,  # D load curvature (N/kN**2)
    "a2": 1011.0,  # D linear (N/kN): friction coefficient 1.011 at zero load
    "a3": 2203.0,  # BCD peak (N/deg), Table 10
    "a4": 11.21,  # load at BCD peak (kN), Table 10
    "a5": 0.022,  # camber reduction of BCD (1/deg)
    "a6": -0.354,  # E load slope (1/kN)
    "a7": 0.707,  # E at zero load (-)
    "a8": 0.150,  # SH per camber (deg/deg), Table 10 camber/cornering ratio
    "a9": 0.0,  # SH per load (deg/kN)
    "a10": 0.0,  # SH offset (deg)
    "a111": 0.0,  # SV camber, load-linear (N/(deg kN))
    "a112": 0.0,  # SV camber, load-quadratic (N/(deg kN**2))
    "a12": 0.0,  # SV per load (N/kN)
    "a13": 0.0,  # SV offset (N)
}
"""Reference Magic Formula (B.31) set for the P205/50 R15 at 2.1 bar (see module notes)."""

MF_BAKKER_1987: dict[str, float] = {**MF_REFERENCE, "a8": 0.028, "a111": 14.8}
"""The same tire with Bakker et al. (1987)'s camber terms instead of Table 10's ratio."""

KN_PER_N = 1.0e-3
RAD_PER_DEG = np.pi / 180.0


def _cabs(x: ArrayLike) -> np.ndarray:
    """Absolute value that stays analytic under complex step.

    At exactly zero the derivative is taken as 0 (the symmetric subgradient), so that
    the camber kink of ``1 - a5 |gamma|`` has the central-difference slope there.
    """
    x = np.asarray(x)
    r = np.real(x)
    return np.where(r < 0.0, -x, np.where(r > 0.0, x, 0.0 * x))


def _coeff(coeffs: Mapping[str, float], name: str) -> float:
    try:
        return coeffs[name]
    except KeyError:
        raise KeyError(f"Magic Formula coefficient {name!r} missing from coeffs") from None


def cornering_stiffness(
    fz_n: ArrayLike,
    a3: ArrayLike,
    a4: ArrayLike,
    gamma_deg: ArrayLike = 0.0,
    a5: ArrayLike = MF_REFERENCE["a5"],
) -> np.ndarray:
    """Return the cornering stiffness BCD of Eq. B.31, N/deg per tire.

    ``BCD = a3 sin(2 atan(Z / a4)) (1 - a5 |gamma|)`` with ``Z = fz_n / 1000`` in kN. This
    is the slope of the lateral force at zero effective slip ``alpha + SH = 0`` (at zero
    camber: at zero slip angle). Evaluated as ``sin(2 atan u) = 2 u / (1 + u**2)``
    (double-angle formula with ``tan(theta) = u``), which needs no transcendental function
    on the (designs x time samples) load histories of the disturbance scenarios.

    Parameters
    ----------
    fz_n : array_like
        Normal load per tire, N (> 0).
    a3 : array_like
        Peak cornering stiffness over load, N/deg.
    a4 : array_like
        Load at which the cornering stiffness peaks, kN.
    gamma_deg : array_like, optional
        Camber (inclination) angle, deg.
    a5 : array_like, optional
        Camber reduction of the stiffness, 1/deg.
    """
    u = np.asarray(fz_n) * (KN_PER_N / np.asarray(a4))
    den = u * u
    den += 1.0
    stiffness = u / den * (2.0 * np.asarray(a3))
    if np.ndim(gamma_deg) == 0 and np.real(gamma_deg) == 0.0 and np.imag(gamma_deg) == 0.0:
        return stiffness
    return stiffness * (1.0 - a5 * _cabs(gamma_deg))


def cornering_stiffness_load_slope(fz_n: ArrayLike, a3: ArrayLike, a4: ArrayLike) -> np.ndarray:
    """Return dC/dFz of the zero-camber cornering stiffness, (N/deg)/N per tire.

    ``d/dZ [a3 sin(2 atan(Z/a4))] = a3 cos(2 atan(Z/a4)) * 2 / (a4 (1 + (Z/a4)**2))``
    per kN, divided by 1000 for per N. Negative beyond the peak load ``a4``. With
    ``cos(2 atan u) = (1 - u**2) / (1 + u**2)``.
    """
    u = np.asarray(fz_n) * KN_PER_N / a4
    w = 1.0 + u * u
    return a3 * ((1.0 - u * u) / w) * 2.0 / (a4 * w) * KN_PER_N


def cornering_stiffness_load_curvature(
    fz_n: ArrayLike, a3: ArrayLike, a4: ArrayLike
) -> np.ndarray:
    """Return ``C2 = -1/2 d2C/dFz2``, the load-transfer coefficient of Eq. B.15, (N/deg)/N**2.

    With ``C(Fz) ~ C(F0) + C' dF - C2 dF**2`` (Gillespie, "Fundamentals of Vehicle
    Dynamics", sec. 6, ``C = a Fz - b Fz**2`` so ``C2 = b``), a left/right load transfer
    ``+-dF`` leaves the axle with ``2 C(F0) - 2 C2 dF**2``: each tire loses ``C2 dF**2``,
    the term of B.15. For ``C = a3 sin(2 theta)``, ``theta = atan(u)``, ``u = Z/a4``:
    ``dC/du = 2 a3 cos(2 theta) / (1 + u**2)`` and
    ``d2C/du2 = -4 a3 [sin(2 theta) + u cos(2 theta)] / (1 + u**2)**2``, with the
    double-angle forms ``sin(2 theta) = 2 u / (1 + u**2)``, ``cos(2 theta) = (1 - u**2) /
    (1 + u**2)``.
    """
    u = np.asarray(fz_n) * KN_PER_N / a4
    w = 1.0 + u * u
    d2c_du2 = -4.0 * a3 * ((2.0 * u + u * (1.0 - u * u)) / w) / w**2
    return -0.5 * d2c_du2 * (KN_PER_N / a4) ** 2


def _mf_terms(fz_n, gamma_deg, coeffs):
    """Return the B.31 factors (C, D, BCD, E, SH, SV) at load ``fz_n`` and camber."""
    c = coeffs
    z = np.asarray(fz_n) * KN_PER_N
    gamma = np.asarray(gamma_deg)
    shape = _coeff(c, "a0")
    peak = (_coeff(c, "a1") * z + _coeff(c, "a2")) * z
    bcd = cornering_stiffness(fz_n, _coeff(c, "a3"), _coeff(c, "a4"), gamma, _coeff(c, "a5"))
    curv = _coeff(c, "a6") * z + _coeff(c, "a7")
    sh = _coeff(c, "a8") * gamma + _coeff(c, "a9") * z + _coeff(c, "a10")
    sv = (_coeff(c, "a112") * z + _coeff(c, "a111")) * z * gamma + _coeff(c, "a12") * z + (
        _coeff(c, "a13")
    )
    return shape, peak, bcd, curv, sh, sv


def lateral_force(
    alpha_deg: ArrayLike,
    fz_n: ArrayLike,
    gamma_deg: ArrayLike = 0.0,
    coeffs: Mapping[str, float] = MF_REFERENCE,
) -> np.ndarray:
    """Return the steady-state lateral force Fy of Eq. B.31, N.

    ``Fy = D sin(C atan(B phi)) + SV``, ``phi = (1 - E)(alpha + SH) + (E/B) atan(B (alpha
    + SH))``, ``B = BCD / (C D)`` (see the module notes for the factors and units).

    Parameters
    ----------
    alpha_deg : array_like
        Slip angle, deg (ISO 8855: positive gives a positive force).
    fz_n : array_like
        Normal load, N (> 0).
    gamma_deg : array_like, optional
        Camber (inclination) angle, deg.
    coeffs : mapping, optional
        Coefficients ``a0``..``a13``, ``a111``, ``a112`` (:data:`MF_REFERENCE`).
    """
    shape, peak, bcd, curv, sh, sv = _mf_terms(fz_n, gamma_deg, coeffs)
    stiff = bcd / (shape * peak)
    x = np.asarray(alpha_deg) + sh
    phi = (1.0 - curv) * x + curv / stiff * np.arctan(stiff * x)
    return peak * np.sin(shape * np.arctan(stiff * phi)) + sv


def load_terms(fz_n: ArrayLike, gamma_deg: ArrayLike, coeffs: Mapping[str, float]
               ) -> tuple[np.ndarray, ...]:
    """Return B.31's factors that do not depend on the slip angle.

    ``(C, D, BCD, E, SH, SV, B)`` at load ``fz_n`` (N) and camber ``gamma_deg`` (deg),
    ``B = BCD / (C D)``: what a slip-angle iteration at fixed loads computes once
    (``load=`` of :func:`lateral_force_and_slope`).
    """
    shape, peak, bcd, curv, sh, sv = _mf_terms(fz_n, gamma_deg, coeffs)
    return shape, peak, bcd, curv, sh, sv, bcd / (shape * peak)


def _slip_terms(alpha_deg, fz_n, gamma_deg, coeffs, load=None) -> dict[str, np.ndarray]:
    """The intermediate terms of B.31 and of its slip-angle slope (module notes);
    ``load``: :func:`load_terms` of the same loads and camber, computed before."""
    shape, peak, bcd, curv, sh, sv, b = (load_terms(fz_n, gamma_deg, coeffs) if load is None
                                         else load)
    x = np.asarray(alpha_deg) + sh
    bx = b * x
    phi = (1.0 - curv) * x + curv / b * np.arctan(bx)
    u = b * phi
    g = shape * np.arctan(u)
    common = peak * np.cos(g) * shape / (1.0 + u**2)
    return {"shape": shape, "peak": peak, "bcd": bcd, "curv": curv, "sv": sv, "b": b,
            "x": x, "bx": bx, "phi": phi, "g": g, "common": common, "dfy_dphi": common * b,
            "dphi_dx": (1.0 - curv) + curv / (1.0 + bx**2)}


def lateral_force_and_slope(
    alpha_deg: ArrayLike,
    fz_n: ArrayLike,
    gamma_deg: ArrayLike = 0.0,
    coeffs: Mapping[str, float] = MF_REFERENCE,
    load: tuple[np.ndarray, ...] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Return B.31's force ``Fy`` (N) and its slip-angle slope ``dFy/dalpha`` (N/deg).

    The two entries of :func:`lateral_force_partials` a slip-angle solve needs, by the
    same operations (equal to them bit for bit), without the camber and load partials.
    ``load`` (:func:`load_terms` of ``fz_n``, ``gamma_deg``, ``coeffs``) skips their
    recomputation in an iteration over the slip angle.
    """
    t = _slip_terms(alpha_deg, fz_n, gamma_deg, coeffs, load)
    return t["peak"] * np.sin(t["g"]) + t["sv"], t["dfy_dphi"] * t["dphi_dx"]


def lateral_force_partials(
    alpha_deg: ArrayLike,
    fz_n: ArrayLike,
    gamma_deg: ArrayLike = 0.0,
    coeffs: Mapping[str, float] = MF_REFERENCE,
) -> dict[str, np.ndarray]:
    """Return B.31's force and its exact partial derivatives at a slip, load and camber.

    The tangent (local) characteristics of the tire at an operating point: Pacejka, "Tire
    and Vehicle Dynamics" (3rd ed.), sec. 1.2-1.3, linearizes the tire about the steady
    state with the slopes of the force characteristics there (the "cornering stiffness" of
    the linearized motion is ``dFy/dalpha`` at the operating slip, not the origin's BCD).
    Analytic chain rule of ``Fy = D sin(C atan(B phi)) + SV`` (module notes), complex-step
    safe.

    Returns
    -------
    dict
        ``fy`` (N), ``d_alpha`` (N/deg), ``d_gamma`` (N/deg), ``d_fz`` (N/N).
    """
    c = coeffs
    z = np.asarray(fz_n) * KN_PER_N
    gamma = np.asarray(gamma_deg)
    t = _slip_terms(alpha_deg, fz_n, gamma_deg, coeffs)
    shape, peak, bcd, curv, sv = t["shape"], t["peak"], t["bcd"], t["curv"], t["sv"]
    b, x, bx, phi, g = t["b"], t["x"], t["bx"], t["phi"], t["g"]
    common, dfy_dphi = t["common"], t["dfy_dphi"]
    dfy_db = common * phi + dfy_dphi * curv * (x / (b * (1.0 + bx**2)) - np.arctan(bx) / b**2)
    d_alpha = dfy_dphi * t["dphi_dx"]
    a3, a4, a5 = _coeff(c, "a3"), _coeff(c, "a4"), _coeff(c, "a5")
    sign = np.sign(np.real(gamma))
    bcd0 = a3 * np.sin(2.0 * np.arctan(z / a4))
    camber_factor = 1.0 - a5 * _cabs(gamma)
    dsv_dgamma = (_coeff(c, "a112") * z + _coeff(c, "a111")) * z
    d_gamma = d_alpha * _coeff(c, "a8") + dfy_db * (-a5 * sign * bcd0) / (shape * peak) + (
        dsv_dgamma)
    dd_dz = 2.0 * _coeff(c, "a1") * z + _coeff(c, "a2")
    dbcd_dz = a3 * np.cos(2.0 * np.arctan(z / a4)) * 2.0 / (a4 * (1.0 + (z / a4) ** 2)) * (
        camber_factor)
    db_dz = (dbcd_dz * peak - bcd * dd_dz) / (shape * peak**2)
    dphi_de = -x + np.arctan(bx) / b
    dsv_dz = (2.0 * _coeff(c, "a112") * z + _coeff(c, "a111")) * gamma + _coeff(c, "a12")
    d_z = (d_alpha * _coeff(c, "a9") + dfy_db * db_dz + dfy_dphi * dphi_de * _coeff(c, "a6")
           + np.sin(g) * dd_dz + dsv_dz)
    return {"fy": peak * np.sin(g) + sv, "d_alpha": d_alpha, "d_gamma": d_gamma,
            "d_fz": d_z * KN_PER_N}


MF_LONGITUDINAL_REFERENCE: dict[str, float] = {
    "b1": -21.3,  # Dx load curvature (N/kN**2)
    "b2": 1144.0,  # Dx linear (N/kN): longitudinal friction 1.144 at zero load
}
"""Peak factor ``Dx = (b1 Z + b2) Z`` of the longitudinal Magic Formula (Z in kN): the
passenger-car braking-force set of Bakker, Nyborg & Pacejka (1987), SAE 870421, as
tabulated in Wong, "Theory of Ground Vehicles", ch. 1 (the companion of the lateral set
of :data:`MF_REFERENCE`). Only the peak enters the force-driven combined slip below."""


def peak_longitudinal_force(
    fz_n: ArrayLike, long_coeffs: Mapping[str, float] = MF_LONGITUDINAL_REFERENCE
) -> np.ndarray:
    """Return the longitudinal force limit ``Dx = (b1 Z + b2) Z`` of the tire, N."""
    z = np.asarray(fz_n) * KN_PER_N
    return (_coeff(long_coeffs, "b1") * z + _coeff(long_coeffs, "b2")) * z


def combined_slip_factor(
    fx_n: ArrayLike,
    fz_n: ArrayLike,
    n: ArrayLike = 2.0,
    long_coeffs: Mapping[str, float] = MF_LONGITUDINAL_REFERENCE,
) -> np.ndarray:
    """Return ``phi = (1 - |Fx / Dx|**n)**(1/n)``, the lateral-force share left under Fx.

    The friction-ellipse (``n = 2``) reduction of the lateral force by a prescribed
    longitudinal force (Wong, "Theory of Ground Vehicles", sec. 1.4.4, the elliptic
    approach ``(Fy/Fy0)**2 + (Fx/Dx)**2 = 1``; Pacejka, "Tire and Vehicle Dynamics",
    sec. 1.2 and 4.3, the friction ellipse as the envelope of combined-slip forces), with
    B.35's interaction exponent ``n`` (the same ``phi_xa`` as B.35, Pacejka [43] in the
    dissertation). ``Dx`` is the longitudinal peak of :func:`peak_longitudinal_force`;
    a longitudinal force at or beyond it leaves no lateral force (``phi = 0``).
    """
    ratio = _cabs(fx_n) / peak_longitudinal_force(fz_n, long_coeffs)
    saturated = np.real(ratio) >= 1.0
    free = np.real(ratio) <= 0.0  # no longitudinal force (and no 0**n derivative in n)
    safe = np.where(saturated | free, 0.5, ratio)
    return np.where(saturated, 0.0 * ratio,
                    np.where(free, 1.0 + 0.0 * ratio, (1.0 - safe**n) ** (1.0 / n)))


def combined_lateral_force(
    alpha_deg: ArrayLike,
    fz_n: ArrayLike,
    fx_n: ArrayLike,
    gamma_deg: ArrayLike = 0.0,
    n: ArrayLike = 2.0,
    coeffs: Mapping[str, float] = MF_REFERENCE,
    long_coeffs: Mapping[str, float] = MF_LONGITUDINAL_REFERENCE,
) -> np.ndarray:
    """Return the lateral force (N) at slip ``alpha_deg`` under a longitudinal force ``fx_n``.

    ``Fy = phi(Fx) Fy0(alpha, Fz, gamma)``: B.31's pure-slip force scaled by the
    friction-ellipse share :func:`combined_slip_factor`, so that at the lateral peak
    ``(Fy / Dy)**n + (Fx / Dx)**n = 1`` (the friction ellipse for ``n = 2``). This is the
    force-driven form for scenarios that prescribe the drive or brake force rather than
    the slip ratio (accelerating out of a turn, K16).
    """
    return combined_slip_factor(fx_n, fz_n, n, long_coeffs) * lateral_force(
        alpha_deg, fz_n, gamma_deg, coeffs)


def camber_stiffness(
    fz_n: ArrayLike, coeffs: Mapping[str, float] = MF_REFERENCE
) -> np.ndarray:
    """Return the camber stiffness dFy/dgamma at zero slip and camber, N/deg per tire.

    From B.31: ``dFy/dgamma = BCD * a8 + (a112 Z + a111) Z`` (the horizontal shift moves the
    curve by ``a8 gamma`` along the slip axis, the vertical shift adds camber thrust; the
    ``a5 |gamma|`` stiffness reduction is of second order at zero slip).
    """
    z = np.asarray(fz_n) * KN_PER_N
    bcd = cornering_stiffness(fz_n, _coeff(coeffs, "a3"), _coeff(coeffs, "a4"))
    return bcd * _coeff(coeffs, "a8") + (_coeff(coeffs, "a112") * z + _coeff(coeffs, "a111")) * z


def peak_lateral_force(
    fz_n: ArrayLike, coeffs: Mapping[str, float] = MF_REFERENCE, gamma_deg: ArrayLike = 0.0
) -> np.ndarray:
    """Return the maximum lateral force over slip angle, N.

    For a shape factor ``C >= 1`` the sine of B.31 reaches 1, so the peak is
    ``D + SV = (a1 Z + a2) Z + SV``.
    """
    _, peak, _, _, _, sv = _mf_terms(fz_n, gamma_deg, coeffs)
    return peak + sv


def peak_friction_coefficient(
    fz_n: ArrayLike, coeffs: Mapping[str, float] = MF_REFERENCE
) -> np.ndarray:
    """Return the lateral friction coefficient ``D / Fz = (a1 Z + a2) / 1000`` (-)."""
    z = np.asarray(fz_n) * KN_PER_N
    return (_coeff(coeffs, "a1") * z + _coeff(coeffs, "a2")) * KN_PER_N


def combined_slip_cornering_stiffness(
    c_alpha: ArrayLike,
    mu: ArrayLike,
    fz_n: ArrayLike,
    fx_n: ArrayLike,
    n: ArrayLike = 2.0,
    c_alpha_units: str = "N/deg",
) -> np.ndarray:
    """Return the cornering stiffness under a longitudinal force, Eq. B.35.

    ``C(mu, Fz, Fx) = phi (C(Fz) - mu Fz / 2) + (mu Fz - Fx) / 2`` with
    ``phi = (1 - (|Fx| / (mu Fz))**n)**(1/n)`` (Pacejka, "Tire and Vehicle Dynamics",
    brush-model approximation of the cornering stiffness versus Fx). The formula is
    dimensionally a cornering stiffness per radian (``mu Fz`` in N is the locked-wheel
    sliding stiffness ``mu Fz`` N/rad), so it is evaluated in N/rad and returned in the
    units of ``c_alpha``.

    Limits: ``Fx = 0`` returns ``c_alpha`` unchanged; at the driving limit ``Fx = +mu Fz``
    it is 0 (the wheel spins and has no lateral force left); at the braking limit
    ``Fx = -mu Fz`` it is ``mu Fz`` N/rad, the sliding stiffness of a locked wheel
    (``Fy = mu Fz sin(alpha)``). When ``|Fx| >= mu Fz`` the longitudinal force is
    saturated at ``+-mu Fz`` (the tire slides and cannot transmit more) and the limit value
    is returned; components flag such designs as infeasible.

    Parameters
    ----------
    c_alpha : array_like
        Free-rolling cornering stiffness (B.31's BCD), in ``c_alpha_units``.
    mu : array_like
        Friction coefficient, same in both directions (> 0).
    fz_n : array_like
        Normal load, N (> 0).
    fx_n : array_like
        Longitudinal force, N (ISO 8855: positive = driving).
    n : array_like, optional
        Interaction exponent, 2 (elliptic) to 8 (square-ish).
    c_alpha_units : {"N/deg", "N/rad"}, optional
        Units of ``c_alpha`` and of the result.
    """
    scale = {"N/deg": RAD_PER_DEG, "N/rad": 1.0}[c_alpha_units]
    c_rad = np.asarray(c_alpha) / scale
    limit = np.asarray(mu) * np.asarray(fz_n)
    ratio = _cabs(fx_n) / limit
    saturated = np.real(ratio) >= 1.0
    safe_ratio = np.where(saturated, 0.5, ratio)
    phi = np.where(saturated, 0.0, (1.0 - safe_ratio**n) ** (1.0 / n))
    fx_sat = np.where(saturated, np.where(np.real(fx_n) < 0.0, -limit, limit), fx_n)
    result = phi * (c_rad - 0.5 * limit) + 0.5 * (limit - fx_sat)
    return result * scale


def relaxation_time_constant(relaxation_length_m: ArrayLike, speed_mps: ArrayLike) -> np.ndarray:
    """Return ``R_v = RL / Vx`` (Eq. B.34), s: the first-order lag of B.32-B.33."""
    return np.asarray(relaxation_length_m) / np.asarray(speed_mps)


def relaxation_lag_rate(
    fy_n: ArrayLike,
    fy_steady_n: ArrayLike,
    relaxation_length_m: ArrayLike,
    speed_mps: ArrayLike,
) -> np.ndarray:
    """Return dFy/dt of the first-order relaxation lag (Eq. B.32-B.34), N/s.

    ``dFy/dt = (Fy_ss - Fy) / R_v`` with ``R_v = RL / Vx``: B.32 (front,
    ``Fy_ss = C_aF (delta_F - Vy/Vx - a r/Vx)``) and B.33 (rear,
    ``Fy_ss = C_aR (b r/Vx - Vy/Vx)``) are this equation with the axle's steady-state force.
    """
    tau = relaxation_time_constant(relaxation_length_m, speed_mps)
    return (np.asarray(fy_steady_n) - fy_n) / tau


def aligning_stiffness(c_alpha_n_per_deg: ArrayLike, pneumatic_trail_m: ArrayLike) -> np.ndarray:
    """Return the small-slip aligning-moment stiffness ``t_p C_alpha``, N*m/deg per tire.

    ISO 8855: the aligning moment ``Mz = -t_p Fy`` opposes the slip (Gillespie ch. 10).
    """
    return np.asarray(c_alpha_n_per_deg) * np.asarray(pneumatic_trail_m)


# ---------------------------------------------------------------------------------------
# OpenMDAO component
# ---------------------------------------------------------------------------------------

TIRE_DEFAULTS: dict[str, float] = {
    "tire_a3": 2203.0,  # N/deg, Table 10
    "tire_a4": 11.21,  # kN, Table 10
    "relaxation_length": 0.4225,  # m, Table 10
    "pneumatic_trail": 0.0277,  # m, Table 10
    "combined_slip_exponent": 2.0,  # B.35, elliptic
}
"""Reference-tire inputs of :class:`TireComp` (the catalogue's defaults, in SI)."""

TIRE_INPUT_BOUNDS: dict[str, Bound] = {
    "fz": Bound(0.0, 40.0e3, units="N", meaning="normal load per tire"),
    "camber": Bound(-15.0, 15.0, False, False, "deg", "camber (inclination) angle"),
    "tire_a3": Bound(0.0, units="N/deg", meaning="Magic Formula a3"),
    "tire_a4": Bound(0.0, units="kN", meaning="Magic Formula a4"),
    "relaxation_length": Bound(0.0, units="m", meaning="relaxation length"),
    "pneumatic_trail": Bound(0.0, open_lower=False, units="m", meaning="pneumatic trail"),
    "speed": Bound(0.0, units="m/s", meaning="forward speed"),
    "combined_slip_exponent": Bound(1.0, open_lower=False, meaning="B.35 exponent n"),
}
"""Physical ranges of :class:`TireComp`'s inputs (loads below 40 kN keep D > 0)."""


def tire_properties(
    fz: np.ndarray,
    camber: np.ndarray,
    fx: np.ndarray,
    tire_a3: np.ndarray,
    tire_a4: np.ndarray,
    relaxation_length: np.ndarray,
    pneumatic_trail: np.ndarray,
    speed: np.ndarray,
    combined_slip_exponent: np.ndarray,
    coeffs: Mapping[str, float] = MF_REFERENCE,
) -> dict[str, np.ndarray]:
    """Return every per-tire output of :class:`TireComp` for a population.

    ``fz``, ``camber``, ``fx`` have shape (N, k) (k load cases), the tire parameters (N,).
    The combined-slip friction coefficient is the Magic Formula's own ``D / Fz``.
    """
    col = (slice(None), None)
    a3, a4 = tire_a3[col], tire_a4[col]
    a5 = coeffs["a5"]
    c_alpha = cornering_stiffness(fz, a3, a4, camber, a5)
    c_free = cornering_stiffness(fz, a3, a4)
    z = fz * KN_PER_N
    peak = (coeffs["a1"] * z + coeffs["a2"]) * z
    gamma_thrust = c_free * coeffs["a8"] + (coeffs["a112"] * z + coeffs["a111"]) * z
    sv = (coeffs["a112"] * z + coeffs["a111"]) * z * camber + coeffs["a12"] * z + coeffs["a13"]
    mu = peak / fz
    return {
        "cornering_stiffness": c_alpha,
        "camber_stiffness": gamma_thrust,
        "cornering_stiffness_load_slope": cornering_stiffness_load_slope(fz, a3, a4),
        "cornering_stiffness_load_curvature": cornering_stiffness_load_curvature(fz, a3, a4),
        "peak_lateral_force": peak + sv,
        "combined_cornering_stiffness": combined_slip_cornering_stiffness(
            c_alpha, mu, fz, fx, combined_slip_exponent[col]
        ),
        "aligning_stiffness": aligning_stiffness(c_alpha, pneumatic_trail[col]),
        "relaxation_time_constant": relaxation_time_constant(relaxation_length, speed),
        "lateral_force_share": combined_slip_factor(fx, fz, combined_slip_exponent[col]),
        "peak_longitudinal_force": peak_longitudinal_force(fz),
    }


_TIRE_OUTPUTS: dict[str, tuple[str | None, str]] = {
    "cornering_stiffness": ("N/deg", "BCD of B.31 at the load and camber, per tire"),
    "camber_stiffness": ("N/deg", "dFy/dgamma at zero slip and camber, per tire"),
    "cornering_stiffness_load_slope": ("1/deg", "dC/dFz, (N/deg)/N"),
    "cornering_stiffness_load_curvature": ("1/(deg*N)", "C2 of B.15: -1/2 d2C/dFz2"),
    "peak_lateral_force": ("N", "maximum lateral force over slip, D + SV"),
    "combined_cornering_stiffness": ("N/deg", "cornering stiffness under fx (B.35)"),
    "aligning_stiffness": ("N*m/deg", "pneumatic trail times cornering stiffness"),
    "lateral_force_share": (None, "combined slip: Fy / Fy0 under fx (friction ellipse)"),
    "peak_longitudinal_force": ("N", "longitudinal force limit Dx (Bakker et al. 1987)"),
}

_LOAD = ("fz", "tire_a3", "tire_a4")
_TIRE_DEPENDS: dict[str, tuple[str, ...]] = {
    "cornering_stiffness": (*_LOAD, "camber"),
    "camber_stiffness": _LOAD,
    "cornering_stiffness_load_slope": _LOAD,
    "cornering_stiffness_load_curvature": _LOAD,
    "peak_lateral_force": ("fz", "camber"),
    "combined_cornering_stiffness": (*_LOAD, "camber", "fx", "combined_slip_exponent"),
    "aligning_stiffness": (*_LOAD, "camber", "pneumatic_trail"),
    "relaxation_time_constant": ("relaxation_length", "speed"),
    "lateral_force_share": ("fz", "fx", "combined_slip_exponent"),
    "peak_longitudinal_force": ("fz",),
}
"""Which inputs each output depends on (the declared sparsity)."""

_TIRE_PER_CASE = ("fz", "camber", "fx")
_TIRE_PER_DESIGN = (
    "tire_a3", "tire_a4", "relaxation_length", "pneumatic_trail", "speed",
    "combined_slip_exponent",
)


class TireComp(om.ExplicitComponent):
    """Tire properties of one axle at the wheel loads the vehicle model supplies.

    One instance per axle. Every output is per tire; the columns are the load cases (by
    default the static load and the inner/outer loads under lateral load transfer).

    Options
    -------
    vec_size : int
        Population size N.
    load_cases : tuple of str
        Names of the k load-case columns.
    coeffs : dict
        Magic Formula set (a3, a4 are overridden by the inputs).

    Inputs
    ------
    fz : (N, k), N
        Normal load per tire.
    camber : (N, k), deg
        Camber (inclination) angle to the road.
    fx : (N, k), N
        Longitudinal force per tire (driving > 0), for B.35.
    tire_a3 : (N,), N/deg;  tire_a4 : (N,), kN
        Table 22's tire design variables.
    relaxation_length, pneumatic_trail : (N,), m
    speed : (N,), m/s
        Forward speed for the relaxation time constant (default 80 km/h).
    combined_slip_exponent : (N,)
        ``n`` of B.35.

    Outputs
    -------
    cornering_stiffness, camber_stiffness, combined_cornering_stiffness : (N, k), N/deg
    cornering_stiffness_load_slope : (N, k), 1/deg (= (N/deg)/N)
    cornering_stiffness_load_curvature : (N, k), 1/(deg*N): C2 of B.15
    peak_lateral_force : (N, k), N
    aligning_stiffness : (N, k), N*m/deg
    lateral_force_share : (N, k)
        Combined slip: the share of the pure-slip lateral force left under ``fx``
        (:func:`combined_slip_factor`, friction ellipse with B.35's exponent).
    peak_longitudinal_force : (N, k), N
        ``Dx`` of :data:`MF_LONGITUDINAL_REFERENCE`.
    relaxation_time_constant : (N,), s (B.34)
    tire_infeasible : (N,)
        1.0 where an input is out of range (:data:`TIRE_INPUT_BOUNDS`) or the longitudinal
        force exceeds the friction limit; those rows are computed on the nearest valid
        inputs.
    n_tire_infeasible : (1,)
        Count of infeasible designs.
    """

    def initialize(self) -> None:
        self.options.declare("vec_size", default=1, types=int, lower=1, desc="population size")
        self.options.declare(
            "load_cases", default=("static", "inner", "outer"), types=(tuple, list),
            desc="names of the load-case columns",
        )
        self.options.declare("coeffs", default=MF_REFERENCE, types=dict, desc="MF coefficients")

    def setup(self) -> None:
        n = self.options["vec_size"]
        k = len(self.options["load_cases"])
        if k < 1:
            raise ValueError(f"{self.msginfo}: option 'load_cases' is empty")
        d = TIRE_DEFAULTS
        self.add_input("fz", np.full((n, k), 3608.0), units="N", desc="normal load per tire")
        self.add_input("camber", np.zeros((n, k)), units="deg", desc="camber angle")
        self.add_input("fx", np.zeros((n, k)), units="N", desc="longitudinal force per tire")
        self.add_input("tire_a3", np.full(n, d["tire_a3"]), units="N/deg", desc="MF a3")
        self.add_input("tire_a4", np.full(n, d["tire_a4"]), units="kN", desc="MF a4")
        self.add_input("relaxation_length", np.full(n, d["relaxation_length"]), units="m")
        self.add_input("pneumatic_trail", np.full(n, d["pneumatic_trail"]), units="m")
        self.add_input("speed", np.full(n, 80.0 / 3.6), units="m/s", desc="forward speed")
        self.add_input("combined_slip_exponent", np.full(n, d["combined_slip_exponent"]))
        for name, (units, desc) in _TIRE_OUTPUTS.items():
            self.add_output(name, np.zeros((n, k)), units=units, desc=desc)
        self.add_output("relaxation_time_constant", np.zeros(n), units="s", desc="B.34")
        self.add_output("tire_infeasible", np.zeros(n), desc="1.0 where out of range")
        self.add_output("n_tire_infeasible", 0.0, desc="number of infeasible designs")

        self._rank = {**{w: 2 for w in _TIRE_PER_CASE}, **{w: 1 for w in _TIRE_PER_DESIGN}}
        c = self.options["coeffs"]
        camber_sv = c["a111"] != 0.0 or c["a112"] != 0.0
        self._depends = {
            out: tuple(w for w in wrts if camber_sv or (out, w) != ("peak_lateral_force", "camber"))
            for out, wrts in _TIRE_DEPENDS.items()
        }
        for out, wrts in self._depends.items():
            if out == "relaxation_time_constant":
                self.declare_partials(out, list(wrts), rows=np.arange(n), cols=np.arange(n))
                continue
            for rank in sorted({self._rank[w] for w in wrts}):
                rows, cols = broadcast_rows_cols(n, k, rank)
                self.declare_partials(out, [w for w in wrts if self._rank[w] == rank],
                                      rows=rows, cols=cols)

    def _screened(self, inputs) -> tuple[dict[str, np.ndarray], np.ndarray]:
        values = {name: inputs[name] for name in self._rank}
        return screen(values, TIRE_INPUT_BOUNDS, self.options["vec_size"], self.msginfo)

    def _kernel(self, **raw):
        """Outputs of possibly out-of-range inputs, evaluated at the nearest valid ones."""
        safe = {
            k: TIRE_INPUT_BOUNDS[k].nearest(v) if k in TIRE_INPUT_BOUNDS else v
            for k, v in raw.items()
        }
        return tire_properties(**safe, coeffs=self.options["coeffs"])

    def compute(self, inputs, outputs) -> None:
        safe, bad = self._screened(inputs)
        c = self.options["coeffs"]
        z = safe["fz"] * KN_PER_N
        limit = np.real((c["a1"] * z + c["a2"]) * z)
        over = (np.real(_cabs(safe["fx"])) >= limit).any(axis=1)
        if self.options["vec_size"] == 1 and over.any():
            raise UnphysicalInputError(
                f"{self.msginfo}: input 'fx' (longitudinal force) = "
                f"{np.real(safe['fx']).ravel().tolist()} N exceeds the tire's friction limit; "
                f"allowed: |fx| < mu*Fz = {limit.ravel().tolist()} N"
            )
        for name, val in self._kernel(**safe).items():
            outputs[name] = val
        flags = bad | over
        outputs["tire_infeasible"] = flags.astype(float)
        outputs["n_tire_infeasible"] = float(np.count_nonzero(flags))

    def compute_partials(self, inputs, partials) -> None:
        raw = {name: inputs[name] for name in self._rank}
        derivs = elementwise_partials(self._kernel, raw, list(self._rank))
        for out, wrts in self._depends.items():
            for wrt in wrts:
                partials[out, wrt] = derivs[out, wrt].ravel()
