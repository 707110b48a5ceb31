"""Effective axle characteristics: each tire linearized at its own operating point (B.31).

The operating point is the steady turn at ``p["lateral_accel"]`` (0.4 g): every tire
carries its wheel load of B.8-B.11, the camber ``gamma = k_g phi - G F_axle`` of its
suspension (roll camber B.16 at the roll angle B.23, camber compliance under the axle
force), and the slip angle ``alpha`` at which the axle's two tires (same slip, same
camber) give the axle force of the yaw and lateral balance,
``F_f = m (b + t_p) a_y / L``, ``F_r = m (a - t_p) a_y / L``; ``alpha`` solves
``Fy(alpha, Fz_in, gamma) + Fy(alpha, Fz_out, gamma) = F`` by Newton's method with B.31's
exact slope.

Tangent linearization (``ModelConfig.tangent_tire``). The linear model and every
steady-state gain are the derivatives at this operating point: the axle cornering
stiffness is ``sum dFy/dalpha`` at the operating slip, load and camber, the camber
stiffness ``sum dFy/dgamma`` there, and the load sensitivity ``dFy/dFz`` of the outer
minus the inner tire multiplies the lateral load transfer. Pacejka, "Tire and Vehicle
Dynamics" (3rd ed.), sec. 1.3: the understeer gradient of the nonlinear vehicle is the
slope of the handling curve at the operating point, and the motion about a steady turn is
governed by the slopes of the effective axle characteristics there; ISO 4138 defines the
steady-state "gradients" likewise as local slopes at the given lateral acceleration. So
the steady-state gains (K1-K4, K9, K10) are the tangent gains and equal the linear
model's zero-frequency gains, and the frequency-domain metrics (K5-K7, K11, K15) are
those of the same linearization.

With ``tangent_tire`` off the tire is linear in slip: B.31's slope at zero slip and
camber, ``BCD(Fz)`` at each load (the secant reading of B.15; Gillespie, "Fundamentals of
Vehicle Dynamics", sec. 6), no load-sensitivity term. With ``load_transfer`` off every
tire has its static load (the bicycle limit). Stiffnesses here are N/rad per axle.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from components.tire import (
    MF_REFERENCE,
    camber_stiffness,
    combined_slip_factor,
    cornering_stiffness,
    lateral_force_and_slope,
    lateral_force_partials,
    load_terms,
)
from components.vehicle_metrics.loads import (
    cornering_wheel_loads,
    roll_gain,
    static_wheel_loads,
)
from components.vehicle_metrics.parameters import FULL_MODEL, ModelConfig

PER_DEG = 180.0 / np.pi
"""Converts N/deg to N/rad."""

NEWTON_ITERATIONS = 6
"""Newton steps of the slip-angle solve (quadratic convergence from the linear guess:
below 1e-12 of the force after 5 steps at 0.4 g)."""

SLIP_TOLERANCE = 1e-8
"""Largest relative force residual of the previous step accepted as converged."""

AXLES = ("front", "rear")


def tire_coefficients(p: Mapping[str, np.ndarray], column: bool = False) -> dict:
    """Return the Magic Formula set of the population: the reference with its a3, a4."""
    a3, a4 = p["tire_a3"], p["tire_a4"]
    if column:
        a3, a4 = np.asarray(a3)[:, None], np.asarray(a4)[:, None]
    return {**MF_REFERENCE, "a3": a3, "a4": a4}


def tire_cornering_stiffness(p: Mapping[str, np.ndarray], fz: np.ndarray) -> np.ndarray:
    """Return one tire's zero-slip cornering stiffness BCD at load ``fz`` (N), N/rad."""
    return cornering_stiffness(fz, p["tire_a3"], p["tire_a4"]) * PER_DEG


def tire_camber_stiffness(p: Mapping[str, np.ndarray], fz: np.ndarray) -> np.ndarray:
    """Return one tire's camber stiffness at zero slip and camber, load ``fz`` (N), N/rad."""
    return camber_stiffness(fz, tire_coefficients(p)) * PER_DEG


def axle_slip_angle(
    force: np.ndarray, loads: tuple[np.ndarray, np.ndarray], gamma_deg: np.ndarray,
    coeffs: Mapping[str, np.ndarray], share: tuple = (1.0, 1.0),
) -> np.ndarray:
    """Return the slip angle (deg) at which an axle's two tires give ``force`` (N).

    ``share`` holds each tire's combined-slip factor (:func:`components.tire.
    combined_slip_factor`, 1 without a longitudinal force). Newton's method from the
    linear guess; complex-step safe (a fixed number of steps). ``nan`` where the axle
    cannot carry the force below its peak (no converged solution with a positive slope):
    the feasibility checks then flag the design as not finite.
    """
    alpha = linear_tire_slip_angle(force, loads, gamma_deg, coeffs, share)
    both = np.stack(np.broadcast_arrays(*loads))  # the two tires in one evaluation
    load = load_terms(both, gamma_deg, coeffs)  # the loads and camber are fixed
    for _ in range(NEWTON_ITERATIONS):
        fy, d_alpha = lateral_force_and_slope(alpha, both, gamma_deg, coeffs, load)
        total = share[0] * fy[0] + share[1] * fy[1]
        slope = share[0] * d_alpha[0] + share[1] * d_alpha[1]
        alpha = alpha - (total - force) / slope
    converged = (np.abs(np.real(total - force)) <= SLIP_TOLERANCE * np.abs(np.real(force))
                 + 1e-9) & (np.real(slope) > 0.0)
    return np.where(converged, alpha, np.nan)


def linear_tire_slip_angle(
    force: np.ndarray, loads: tuple[np.ndarray, np.ndarray], gamma_deg: np.ndarray,
    coeffs: Mapping[str, np.ndarray], share: tuple = (1.0, 1.0),
) -> np.ndarray:
    """Return the slip angle (deg) of the linear tire ``Fy = share BCD(Fz) (alpha + a8 gamma)``."""
    bcd = sum(s * cornering_stiffness(fz, coeffs["a3"], coeffs["a4"])
              for s, fz in zip(share, loads, strict=True))
    return force / bcd - coeffs["a8"] * gamma_deg


def axle_forces(p: Mapping[str, np.ndarray], lateral_accel: np.ndarray,
                config: ModelConfig) -> tuple[np.ndarray, np.ndarray]:
    """Return the steady front and rear axle lateral forces (N) at ``lateral_accel``."""
    m, L = p["mass_total"], p["wheelbase"]
    tp = p["pneumatic_trail"] if config.aligning_moments else 0.0 * m
    return (m * (p["cg_to_rear_axle"] + tp) / L * lateral_accel,
            m * (p["cg_to_front_axle"] - tp) / L * lateral_accel)


def operating_point(
    p: Mapping[str, np.ndarray], config: ModelConfig = FULL_MODEL,
    lateral_accel: np.ndarray | None = None,
) -> dict[str, dict[str, np.ndarray]]:
    """Return each axle's tire operating point of the steady turn.

    Keys ``front``, ``rear``, each with ``fz_in``, ``fz_out`` (N), ``gamma`` (deg, both
    tires), ``force`` (axle lateral force, N) and ``alpha`` (deg, the slip angle solving
    B.31 for the force; with ``tangent_tire`` off the linear tire's ``F / sum BCD``) and
    ``ok`` (False where no slip angle below the tire's peak gives the force: such a design
    gets the linear tire's slip angle, finite, and is flagged through
    ``operating_point_ok``).
    ``p["longitudinal_load_transfer"]`` and ``p["drive_force_<axle>"]`` (N per tire), if
    present, shift the loads and reduce the force through the combined slip.
    """
    ay = p["lateral_accel"] if lateral_accel is None else lateral_accel
    if config.load_transfer:
        w = cornering_wheel_loads(p, ay)
        loads = {"front": (w["inner_front"], w["outer_front"]),
                 "rear": (w["inner_rear"], w["outer_rear"])}
    else:
        sf, sr = static_wheel_loads(p)
        loads = {"front": (sf, sf), "rear": (sr, sr)}
    phi = roll_gain(p) * ay if config.roll else 0.0 * ay
    comp = 1.0 if config.compliance else 0.0
    forces = dict(zip(("front", "rear"), axle_forces(p, ay, config), strict=True))
    coeffs = tire_coefficients(p)
    gammas, shares = [], []
    for axle in AXLES:
        gamma_rad = phi * p[f"roll_camber_{axle}"] - comp * forces[axle] * p[
            f"lat_force_camber_compliance_{axle}"]
        gammas.append(gamma_rad * PER_DEG if config.roll or config.compliance else 0.0 * ay)
        fx = p.get(f"drive_force_{axle}")
        shares.append((1.0, 1.0) if fx is None else tuple(
            combined_slip_factor(fx, fz, p["combined_slip_exponent"]) for fz in loads[axle]))
    # both axles in one solve (a leading axis front, rear): elementwise the same operations
    shape = np.broadcast_shapes(*(np.shape(x) for a in AXLES for x in (forces[a], *loads[a])))

    def stacked(items) -> np.ndarray:
        return np.stack([np.broadcast_to(x, shape) for x in items])

    force = stacked(forces[a] for a in AXLES)
    tire_loads = tuple(stacked(loads[a][i] for a in AXLES) for i in (0, 1))
    gamma, share = stacked(gammas), tuple(stacked(s[i] for s in shares) for i in (0, 1))
    alpha = linear_tire_slip_angle(force, tire_loads, gamma, coeffs, share)
    ok = np.isfinite(np.real(alpha))
    if config.tangent_tire:
        solved = axle_slip_angle(force, tire_loads, gamma, coeffs, share)
        ok = np.isfinite(np.real(solved))
        alpha = np.where(ok, solved, np.where(np.isfinite(np.real(alpha)), alpha, 0.0))
    return {axle: {"fz_in": loads[axle][0], "fz_out": loads[axle][1], "gamma": gammas[i],
                   "force": forces[axle], "alpha": alpha[i], "ok": ok[i]}
            for i, axle in enumerate(AXLES)}


def axle_characteristics(
    p: Mapping[str, np.ndarray], config: ModelConfig = FULL_MODEL
) -> dict[str, np.ndarray]:
    """Return the axles' linearized characteristics at the operating point, N/rad per axle.

    Keys: ``c_front``, ``c_rear`` (axle cornering stiffness), ``camber_front``,
    ``camber_rear`` (axle camber stiffness), ``load_sensitivity_front``/``_rear``
    (``dFy_out/dFz - dFy_in/dFz``, N of axle force per N of lateral load transfer),
    ``c_front_zero_slip``/``c_rear_zero_slip`` (``BCD(Fz_in) + BCD(Fz_out)``, the B.15
    stiffness), ``c_front_static``/``c_rear_static`` (one tire's BCD at the static load),
    ``fz_min`` (the lower inner wheel load), ``operating_point_ok`` (both axles' slip
    angles solved) and ``op`` (:func:`operating_point`).
    """
    sf, sr = static_wheel_loads(p)
    op = operating_point(p, config)
    coeffs = tire_coefficients(p)
    out: dict = {
        "c_front_static": tire_cornering_stiffness(p, sf),
        "c_rear_static": tire_cornering_stiffness(p, sr),
        "op": op,
    }
    for axle, pt in op.items():
        loads = (pt["fz_in"], pt["fz_out"])
        zero_slip = sum(tire_cornering_stiffness(p, fz) for fz in loads)
        out[f"c_{axle}_zero_slip"] = zero_slip
        if config.tangent_tire:
            inner, outer = (lateral_force_partials(pt["alpha"], fz, pt["gamma"], coeffs)
                            for fz in loads)
            ok = pt["ok"]  # an unsolved axle keeps finite (zero-slip) values; it is flagged
            out[f"c_{axle}"] = np.where(ok, (inner["d_alpha"] + outer["d_alpha"]) * PER_DEG,
                                        zero_slip)
            out[f"camber_{axle}"] = np.where(
                ok, (inner["d_gamma"] + outer["d_gamma"]) * PER_DEG,
                sum(tire_camber_stiffness(p, fz) for fz in loads))
            sens = np.where(ok, outer["d_fz"] - inner["d_fz"], 0.0)
            out[f"load_sensitivity_{axle}"] = sens if config.load_transfer else 0.0 * sens
        else:
            out[f"c_{axle}"] = zero_slip
            out[f"camber_{axle}"] = sum(tire_camber_stiffness(p, fz) for fz in loads)
            out[f"load_sensitivity_{axle}"] = 0.0 * zero_slip
    out["fz_min"] = np.minimum(op["front"]["fz_in"], op["rear"]["fz_in"])
    out["operating_point_ok"] = op["front"]["ok"] & op["rear"]["ok"]
    return out
