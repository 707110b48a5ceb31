"""Steady-state cornering: the understeer budget (B.12-B.20) and the steady gains.

Closed-form algebra, separate from the matrix model of :mod:`linear_model` (the tests
check that the transient model's zero-frequency gains equal these).

Understeer gradient at the road wheel, ``theta_sw / K_eff = L / R + K_us a_y``
-----------------------------------------------------------------------------
``K_us`` is the sum of the contributions below (rad/(m/s**2) here, deg/G in the metric),
every stiffness the tangent at each tire's operating point of the 0.4 g turn
(:mod:`tire_axle`: the gradients are local slopes, Pacejka "Tire and Vehicle Dynamics"
sec. 1.3, ISO 4138), with per-wheel lateral-force shares ``W_F = m b / 2L`` and
``W_R = m a / 2L`` per unit lateral acceleration, axle forces ``F_f = m (b + t_p) a_y / L`` and
``F_r = m (a - t_p) a_y / L`` (yaw balance with the aligning moments):

* ``tires`` (B.14): ``W_F / C_f0 - W_R / C_r0`` with static-load tire stiffnesses.
* ``load_transfer`` (B.15, exact form): ``W_F (2/C_f,z - 1/C_f0) - W_R (2/C_r,z - 1/C_r0)``
  with ``C_z = BCD(Fz_in) + BCD(Fz_out)``, the zero-slip axle stiffness at the loads.
* ``tire_nonlinearity``: ``2 W_F (1/C_F - 1/C_f,z) - 2 W_R (1/C_R - 1/C_r,z)``, the
  tangent axle stiffness ``C`` at the operating slip and camber (:mod:`tire_axle`) against
  the zero-slip one.
* ``load_sensitivity``: ``-(k_F dFz_F / C_F - k_R dFz_R / C_R)`` with the axle load
  sensitivity ``k = dFy_out/dFz - dFy_in/dFz`` at the operating slip and the lateral load
  transfer per ``a_y`` (B.8-B.11): the tangent form of B.15's load-transfer effect.
* ``pneumatic_trail`` (B.20): ``(m t_p / L) (1/C_F + 1/C_R)`` (axle stiffnesses).
* ``roll_steer`` (B.17): ``(e_F - e_R) K_phi``, ``K_phi`` the roll gain.
* ``roll_camber`` (B.16): ``-(Cg_F k_gF / C_F - Cg_R k_gR / C_R) K_phi``.
* ``lat_force_compliance_steer`` (B.18): ``-(A_F F_f - A_R F_r) / a_y``.
* ``lat_force_camber_compliance``: ``(Cg_F G_F F_f / C_F - Cg_R G_R F_r / C_R) / a_y``;
  B.12 omits it although Table 22 makes it a design variable: the camber change of the
  wheel leaning away from the lateral force (assumed sign) acts like B.16's roll camber.
* ``aligning_torque_compliance`` (B.19): front ``-m_fy F_f / (K_S - m_delta) / a_y``
  (``-m_fy = t_m + t_p cos(...)``, B.29 through issue 3's function), rear
  ``-K_SCR t_p F_r / a_y``.
* ``caster_load_transfer``: the caster term of B.29 with the front load transfer,
  ``-m_dfz dFz_f / (K_S - m_delta) / a_y`` (not in B.12; from the steering model).

The kingpin-inclination lift (B.29's first term, ``m_delta`` < 0) stiffens the steering:
the effective ratio is ``K_eff = K_ST (K_S - m_delta) / K_S``. Yaw-rate gain (B.21):
``r / theta_sw = (V / L) / (1 + K_us V**2 / L) / K_eff``.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from components.vehicle_metrics.linear_model import steer_moment_coefficients
from components.vehicle_metrics.loads import load_transfer_per_accel, roll_axis_arm, roll_gain
from components.vehicle_metrics.parameters import FULL_MODEL, ModelConfig
from components.vehicle_metrics.steering_system import hand_wheel_torque_share, steer_stiffness
from components.vehicle_metrics.tire_axle import axle_characteristics, operating_point

UNDERSTEER_TERMS = (
    "tires", "load_transfer", "tire_nonlinearity", "load_sensitivity", "pneumatic_trail",
    "roll_steer", "roll_camber",
    "lat_force_compliance_steer", "lat_force_camber_compliance",
    "aligning_torque_compliance", "caster_load_transfer",
)
"""Names of the understeer-gradient contributions (outputs ``understeer_<name>``)."""


def steady_state_gains(
    p: Mapping[str, np.ndarray], axle: Mapping[str, np.ndarray],
    config: ModelConfig = FULL_MODEL,
) -> dict[str, np.ndarray]:
    """Return the understeer budget and the steady-state gains (SI units).

    Returns
    -------
    dict
        ``understeer_<term>`` and ``understeer_gradient`` (rad/(m/s**2)),
        ``effective_ratio``, ``yaw_rate_gain`` (1/s per rad of SWA),
        ``lateral_accel_gain`` ((m/s**2)/rad), ``sideslip_gain`` (rad/(m/s**2)),
        ``roll_gain`` (rad/(m/s**2)), ``road_wheel_gain`` (rad/rad),
        ``steering_torque_gain`` (N*m/rad), ``steering_torque_feel`` (N*m/(m/s**2)),
        ``stability_margin`` (``1 + K_us V**2 / L``; <= 0 beyond the critical speed).
    """
    m, L = p["mass_total"], p["wheelbase"]
    a, b = p["cg_to_front_axle"], p["cg_to_rear_axle"]
    V = p["speed"]
    zero = 0.0 * m
    tp = p["pneumatic_trail"] if config.aligning_moments else zero
    comp = 1.0 if config.compliance else 0.0
    cf, cr = axle["c_front"], axle["c_rear"]
    gf, gr = axle["camber_front"], axle["camber_rear"]
    wf, wr = m * b / (2.0 * L), m * a / (2.0 * L)
    ff, fr = m * (b + tp) / L, m * (a - tp) / L
    kphi = roll_gain(p) if config.roll else zero
    c0f, c0r = axle["c_front_static"], axle["c_rear_static"]
    zf, zr = axle["c_front_zero_slip"], axle["c_rear_zero_slip"]
    dfz, dfz_r = load_transfer_per_accel(p, config.roll)
    sens_f = axle["load_sensitivity_front"] * dfz / cf
    sens_r = axle["load_sensitivity_rear"] * dfz_r / cr

    terms = {
        "tires": wf / c0f - wr / c0r,
        "load_transfer": wf * (2.0 / zf - 1.0 / c0f) - wr * (2.0 / zr - 1.0 / c0r),
        "tire_nonlinearity": 2.0 * wf * (1.0 / cf - 1.0 / zf) - 2.0 * wr * (1.0 / cr - 1.0 / zr),
        "load_sensitivity": -sens_f + sens_r,
        "pneumatic_trail": m * tp / L * (1.0 / cf + 1.0 / cr),
        "roll_steer": (p["roll_steer_front"] - p["roll_steer_rear"]) * kphi,
        "roll_camber": -(gf * p["roll_camber_front"] / cf
                         - gr * p["roll_camber_rear"] / cr) * kphi,
        "lat_force_compliance_steer": -comp * (p["lat_force_compliance_steer_front"] * ff
                                               - p["lat_force_compliance_steer_rear"] * fr),
        "lat_force_camber_compliance": comp * (
            gf * p["lat_force_camber_compliance_front"] * ff / cf
            - gr * p["lat_force_camber_compliance_rear"] * fr / cr),
    }
    rear_atc = -comp * p["aligning_torque_compliance_steer_rear"] * tp * fr
    ratio = p["steering_ratio"]
    sc = steer_moment_coefficients(p, config)
    if config.steering_compliance:
        ks = steer_stiffness(p)
        k_total = ks - sc["m_delta"]
        terms["aligning_torque_compliance"] = -sc["m_fy"] * ff / k_total + rear_atc
        terms["caster_load_transfer"] = -sc["m_dfz"] * dfz / k_total
        eff_ratio = ratio * k_total / ks
    else:
        terms["aligning_torque_compliance"] = rear_atc
        terms["caster_load_transfer"] = zero
        eff_ratio = ratio
        ks = k_total = None

    kus = sum(terms.values())
    margin = 1.0 + kus * V**2 / L
    yrg = (V / L) / margin / eff_ratio
    ay_gain = V * yrg

    rear_force_terms = fr * (1.0 / cr - comp * (p["lat_force_compliance_steer_rear"]
                                                 - p["aligning_torque_compliance_steer_rear"] * tp)
                             + comp * gr * p["lat_force_camber_compliance_rear"] / cr)
    rear_roll_terms = (p["roll_steer_rear"] - gr * p["roll_camber_rear"] / cr) * kphi
    sideslip = b / V**2 - rear_force_terms - rear_roll_terms + sens_r

    moment_per_ay = sc["m_dfz"] * dfz + sc["m_fy"] * ff
    if config.steering_compliance:
        road_wheel = (ks / ratio + moment_per_ay * ay_gain) / k_total
    else:
        road_wheel = 1.0 / ratio + zero
    # B.30 in the steady state, T_sw = -M_K / K_ST, times the driver's share s_T of it
    # (1 without assist; a steering system's, components.vehicle_metrics.steering_system)
    torque = (-(sc["m_delta"] * road_wheel + moment_per_ay * ay_gain) / ratio
              * hand_wheel_torque_share(p))

    out = {f"understeer_{k}": v for k, v in terms.items()}
    out.update(
        understeer_gradient=kus, effective_ratio=eff_ratio, yaw_rate_gain=yrg,
        lateral_accel_gain=ay_gain, sideslip_gain=sideslip, roll_gain=kphi,
        road_wheel_gain=road_wheel, steering_torque_gain=torque,
        steering_torque_feel=torque / ay_gain, stability_margin=margin,
        roll_arm=roll_axis_arm(p),
    )
    return out


LINEAR_STEER_TERMS = ("roll_steer", "lat_force_compliance_steer", "aligning_torque_compliance",
                      "caster_load_transfer")
"""The budget terms that are linear in the lateral acceleration (kinematic and compliance
steer); the tire terms follow B.31 at each operating point."""


def steady_turn(
    p: Mapping[str, np.ndarray], lateral_accel: np.ndarray, speed: np.ndarray,
    config: ModelConfig = FULL_MODEL, gains: Mapping[str, np.ndarray] | None = None,
    op: Mapping | None = None,
) -> dict[str, np.ndarray]:
    """Return the nonlinear quasi-static turn at ``lateral_accel`` and ``speed`` (rad).

    ``gains`` (:func:`steady_state_gains` of ``p``, computed when not given) supply the
    linear steer terms and the roll gain.

    ``steer = theta_sw / K_eff = L a_y / V**2 + alpha_f - alpha_r + K_lin a_y`` and
    ``sideslip = b a_y / V**2 + delta_r - alpha_r``: each axle's slip angle from B.31 at its
    own loads and camber (:func:`~components.vehicle_metrics.tire_axle.operating_point`,
    with any drive force and longitudinal load transfer of ``p``), the kinematic and
    compliance steer (``K_lin``: :data:`LINEAR_STEER_TERMS`; rear steer
    ``delta_r = -e_R phi + (A_R - K_SCR t_p) F_r``) linear as in the budget. Its slope in
    ``a_y`` is the tangent budget of :func:`steady_state_gains` (tested). ``op``: the
    operating point at ``lateral_accel`` when already solved (``axle_characteristics(p)
    ["op"]`` at ``p["lateral_accel"]``).
    """
    if gains is None:
        gains = steady_state_gains(p, axle_characteristics(p, config), config)
    if op is None:
        op = operating_point(p, config, lateral_accel)
    k_lin = sum(gains[f"understeer_{t}"] for t in LINEAR_STEER_TERMS)
    rad = np.pi / 180.0
    alpha_f, alpha_r = op["front"]["alpha"] * rad, op["rear"]["alpha"] * rad
    L, b = p["wheelbase"], p["cg_to_rear_axle"]
    comp = 1.0 if config.compliance else 0.0
    tp = p["pneumatic_trail"] if config.aligning_moments else 0.0 * L
    phi = gains["roll_gain"] * lateral_accel
    delta_r = -p["roll_steer_rear"] * phi + comp * (
        p["lat_force_compliance_steer_rear"]
        - p["aligning_torque_compliance_steer_rear"] * tp) * op["rear"]["force"]
    return {
        "ok": op["front"]["ok"] & op["rear"]["ok"],
        "steer": L * lateral_accel / speed**2 + alpha_f - alpha_r + k_lin * lateral_accel,
        "sideslip": b * lateral_accel / speed**2 + delta_r - alpha_r,
        "yaw_rate": lateral_accel / speed,
    }
