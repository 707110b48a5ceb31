"""Linear transient vehicle model: 3-DOF lateral/yaw/roll, 2-DOF steering, tire lag.

Descriptor form ``E z' = A z + B u`` over the population (arrays ``(N, 8, 8)``,
``(N, 8, 4)``), variables ``z = [beta, r, phi, p, delta, omega, F_f, F_r]`` (side slip at
the CG, yaw rate, roll angle and rate, mean front road-wheel angle and rate, front and
rear axle lateral forces) and inputs ``u = [theta_sw, M_z, dF_f, dF_r]`` (steering-wheel
angle, external yaw moment, additive disturbances of the axles' steady-state forces).

Equations (SI, ISO 8855, small angles)
--------------------------------------
* Lateral force, B.24: ``m V (beta' + r) - m_s H phi'' = F_f + F_r``.
* Yaw moment (missing from the text; angular-momentum balance about z of the rolling
  vehicle, Segel 1956 "Theoretical prediction and experimental substantiation of the
  response of the automobile to steering control", Eq. 2; Mitschke & Wallentowitz,
  "Dynamik der Kraftfahrzeuge", ch. 27): ``I_z r' - I_xz phi'' = (a - t_p) F_f
  - (b + t_p) F_r + M_z``, the tire aligning moments ``-t_p F`` included.
* Roll moment, B.26 (about the roll axis, gravity destabilizing):
  ``(I_x + m_s H**2) phi'' - I_xz r' + b_phi phi' + (K_phi - m_s g H) phi
  = m_s H V (beta' + r)``; B.26 writes ``+ I_xz r'`` with the opposite sign convention of
  ``I_xz``. Roll damping from the dampers: ``b_phi = (c_f + c_r) T**2 / 2``.
* Steering, B.27-B.29 with the hand-wheel angle prescribed (angle control):
  ``I_S delta'' + C_S delta' + K_S (delta - theta_sw / K_ST) = M_K``, ``K_S`` the inverse
  of the front aligning-torque compliance steer (B.19), and ``M_K`` issue 3's B.29
  (:func:`components.steering.steer_axis_moment`) linearized: kingpin-inclination
  lift ``-2 Fz d sin(kpi) delta``, caster moment of the lateral load transfer
  ``dFz_f = (h_f a_y + K_phiF phi) / T`` with ``a_y ~ (F_f + F_r) / m``, trail and
  aligning moments.
* Hand-wheel torque, B.30 as written (:func:`steering_torque`).
* Tire lag, B.32-B.34: ``(RL / V) F' = F* - F`` with the axle's steady-state force
  ``F*_f = C_f (delta - e_f phi + A_f F_f - beta - a r / V) + Cg_f (k_gf phi - G_f F_f)``
  and ``F*_r = C_r (-e_r phi + (A_r - K_scr t_p) F_r - beta + b r / V)
  + Cg_r (k_gr phi - G_r F_r)``: roll steer ``e`` (B.17), lateral-force compliance steer
  ``A`` (B.18), rear aligning-torque compliance ``K_scr`` (B.19), roll camber ``k_g``
  (B.16) and lateral-force camber compliance ``G`` (camber against the force), plus
  ``k_Fz dFz`` with the axle's load sensitivity ``k_Fz`` and the lateral load transfer
  ``dFz = (h (F_f + F_r) / m + K_phi,axle phi) / T``. ``C``, ``Cg`` and ``k_Fz`` are the
  tangents at each tire's operating point of the 0.4 g turn (:mod:`tire_axle`).

A switched-off effect (:class:`~components.vehicle_metrics.parameters.ModelConfig`)
turns its equation into an algebraic one (``E`` row zero), so frequency responses are
solved on the descriptor system directly and time responses on the reduced explicit
state space (:func:`reduce`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from components.steering import steer_axis_moment
from components.units import STANDARD_GRAVITY as G
from components.vehicle_metrics.loads import (
    direct_transfer_arms,
    roll_axis_arm,
    roll_stiffness_split,
    static_wheel_loads,
)
from components.vehicle_metrics.parameters import ModelConfig
from components.vehicle_metrics.steering_system import (
    hand_wheel_torque_share,
    steer_damping,
    steer_inertia,
    steer_stiffness,
)

VARIABLES = ("beta", "r", "phi", "p", "delta", "omega", "F_f", "F_r")
INPUTS = ("theta_sw", "yaw_moment", "force_front", "force_rear")
IX = {name: i for i, name in enumerate(VARIABLES)}


def steer_moment_coefficients(
    p: Mapping[str, np.ndarray], config: ModelConfig
) -> dict[str, np.ndarray]:
    """Return the linear coefficients of ``M_K`` (B.29) from issue 3's steer-axis moment.

    ``M_K = m_delta delta + m_dfz dFz_f + m_fy F_f`` with ``dFz_f`` the load moved from the
    inner (left, in a left turn) to the outer front wheel and ``F_f`` the front axle force
    shared equally by its tires (each with aligning moment ``-t_p F_f / 2``). The
    coefficients are exact: ``M_K`` is linear in the loads and forces, and in ``sin(delta)``.
    """
    sf, _ = static_wheel_loads(p)
    tp = p["pneumatic_trail"] if config.aligning_moments else 0.0 * p["pneumatic_trail"]
    geom = {
        "scrub_radius": p["scrub_radius"], "mechanical_trail": p["mechanical_trail"],
        "kingpin_inclination": p["kingpin_inclination"], "caster_angle": p["caster_angle"],
    }
    eps = 1e-3
    m_delta = (steer_axis_moment(eps, sf, sf, **geom) - steer_axis_moment(-eps, sf, sf, **geom)
               ) / (2.0 * np.sin(eps))
    base = steer_axis_moment(0.0, sf, sf, **geom)
    m_dfz = steer_axis_moment(0.0, sf - 1.0, sf + 1.0, **geom) - base
    m_fy = steer_axis_moment(0.0, sf, sf, 0.5, 0.5, mz_left=-0.5 * tp, mz_right=-0.5 * tp,
                             **geom) - base
    return {"m_delta": m_delta, "m_dfz": m_dfz, "m_fy": m_fy}


@dataclass
class Descriptor:
    """``E z' = A z + B u`` for a population, plus the quantities the outputs need."""

    E: np.ndarray
    A: np.ndarray
    B: np.ndarray
    config: ModelConfig
    speed: np.ndarray
    steering_ratio: np.ndarray
    steer_coeffs: dict[str, np.ndarray]
    front_transfer_arm: np.ndarray
    front_roll_stiffness: np.ndarray
    mass: np.ndarray
    track: np.ndarray
    steer_axis_inertia: np.ndarray
    steer_axis_damping: np.ndarray
    steering_wheel_inertia: np.ndarray
    steering_wheel_damping: np.ndarray
    torque_share: np.ndarray | float = 1.0
    """The driver's share of the steer-axis torque (1 without assist; see
    :mod:`~components.vehicle_metrics.steering_system`)."""
    modal: tuple | None = None
    """Cache of :func:`components.vehicle_metrics.frequency.modal_form` (set on first use)."""
    reduced: StateSpace | None = None
    """Cache of :func:`reduce` (set on first use by :func:`reduced`)."""

    @property
    def dynamic(self) -> np.ndarray:
        """Mask of the variables with a differential equation."""
        c = self.config
        return np.array([True, True, c.roll, c.roll, c.steering_compliance,
                         c.steering_compliance, c.tire_lag, c.tire_lag])


def descriptor(
    p: Mapping[str, np.ndarray], axle: Mapping[str, np.ndarray], config: ModelConfig
) -> Descriptor:
    """Assemble the descriptor matrices for every design.

    Parameters
    ----------
    p : mapping
        Model inputs (SI), arrays ``(N,)``.
    axle : mapping
        Axle characteristics (:func:`~components.vehicle_metrics.tire_axle.axle_characteristics`).
    config : ModelConfig
        Effects included.
    """
    V = np.asarray(p["speed"], dtype=float) * np.ones_like(p["wheelbase"])
    n = V.shape[0]
    dtype = np.result_type(*(np.asarray(v) for v in p.values()), axle["c_front"])
    E = np.zeros((n, 8, 8), dtype)
    A = np.zeros((n, 8, 8), dtype)
    B = np.zeros((n, 8, 4), dtype)
    m, ms = p["mass_total"], p["sprung_mass"]
    a, b = p["cg_to_front_axle"], p["cg_to_rear_axle"]
    H = roll_axis_arm(p)
    tp = p["pneumatic_trail"] if config.aligning_moments else 0.0 * V
    ratio = p["steering_ratio"]
    kf, _ = roll_stiffness_split(p)
    T = p["track_width"]
    h_f, h_r = direct_transfer_arms(p)
    ixz = p["roll_yaw_product_of_inertia"]
    iB, iR, iPhi, iP, iD, iW, iF, iRr = range(8)

    # Lateral force (B.24) and yaw moment.
    E[:, iB, iB] = m * V
    A[:, iB, iR] = -m * V
    A[:, iB, iF] = 1.0
    A[:, iB, iRr] = 1.0
    E[:, iR, iR] = p["yaw_inertia"]
    A[:, iR, iF] = a - tp
    A[:, iR, iRr] = -(b + tp)
    B[:, iR, 1] = 1.0

    # Roll (B.26).
    if config.roll:
        E[:, iB, iP] = -ms * H
        E[:, iR, iP] = -ixz
        E[:, iPhi, iPhi] = 1.0
        A[:, iPhi, iP] = 1.0
        E[:, iP, iP] = p["roll_inertia"] + ms * H**2
        E[:, iP, iR] = -ixz
        E[:, iP, iB] = -ms * H * V
        A[:, iP, iR] = ms * H * V
        A[:, iP, iP] = -(p["shock_damping_front"] + p["shock_damping_rear"]) * T**2 / 2.0
        A[:, iP, iPhi] = -(p["roll_stiffness_total"] - ms * G * H)
    else:
        A[:, iPhi, iPhi] = -1.0
        A[:, iP, iP] = -1.0

    # Steering system (B.27-B.29).
    sc = steer_moment_coefficients(p, config)
    if config.steering_compliance:
        ks = steer_stiffness(p)
        E[:, iD, iD] = 1.0
        A[:, iD, iW] = 1.0
        E[:, iW, iW] = steer_inertia(p)
        A[:, iW, iW] = -steer_damping(p)
        A[:, iW, iD] = -ks + sc["m_delta"]
        B[:, iW, 0] = ks / ratio
        load_per_force = sc["m_dfz"] * h_f / (m * T)
        A[:, iW, iF] = sc["m_fy"] + load_per_force
        A[:, iW, iRr] = load_per_force
        if config.roll:
            A[:, iW, iPhi] = sc["m_dfz"] * kf / T
    else:
        A[:, iD, iD] = -1.0
        B[:, iD, 0] = 1.0 / ratio
        A[:, iW, iW] = -1.0

    # Axle forces with first-order lag (B.32-B.34).
    cf, cr = axle["c_front"], axle["c_rear"]
    gf, gr = axle["camber_front"], axle["camber_rear"]
    comp = 1.0 if config.compliance else 0.0
    roll = 1.0 if config.roll else 0.0
    if config.tire_lag:
        E[:, iF, iF] = p["relaxation_length"] / V
        E[:, iRr, iRr] = p["relaxation_length"] / V
    A[:, iF, iD] = cf
    A[:, iF, iB] = -cf
    A[:, iF, iR] = -cf * a / V
    A[:, iF, iPhi] = roll * (-cf * p["roll_steer_front"] + gf * p["roll_camber_front"])
    A[:, iF, iF] = comp * (cf * p["lat_force_compliance_steer_front"]
                           - gf * p["lat_force_camber_compliance_front"]) - 1.0
    B[:, iF, 2] = 1.0
    A[:, iRr, iB] = -cr
    A[:, iRr, iR] = cr * b / V
    A[:, iRr, iPhi] = roll * (-cr * p["roll_steer_rear"] + gr * p["roll_camber_rear"])
    A[:, iRr, iRr] = comp * (
        cr * (p["lat_force_compliance_steer_rear"]
              - p["aligning_torque_compliance_steer_rear"] * tp)
        - gr * p["lat_force_camber_compliance_rear"]) - 1.0
    B[:, iRr, 3] = 1.0
    # Load sensitivity of the axle force under the lateral load transfer
    # dFz = (h (F_f + F_r) / m + K_phi,axle phi) / T (tangent tire, tire_axle).
    kr = p["roll_stiffness_total"] - kf
    for row, h, k_roll, name in ((iF, h_f, kf, "front"), (iRr, h_r, kr, "rear")):
        sens = axle[f"load_sensitivity_{name}"]
        A[:, row, iF] += sens * h / (m * T)
        A[:, row, iRr] += sens * h / (m * T)
        A[:, row, iPhi] += roll * sens * k_roll / T

    return Descriptor(
        E, A, B, config, V, ratio, sc, h_f, kf, m, T, steer_inertia(p),
        steer_damping(p), p["steering_wheel_inertia"], p["steering_column_damping"],
        torque_share=hand_wheel_torque_share(p),
    )


def steady_state(sys: Descriptor) -> np.ndarray:
    """Return ``z0 = -A^-1 B``: the steady variables per unit input, ``(N, 8, 4)``."""
    return -np.linalg.solve(sys.A, sys.B)


def frequency_response(sys: Descriptor, omega: np.ndarray,
                       inputs: slice = slice(None)) -> np.ndarray:
    """Return ``Z(j w) = (j w E - A)^-1 B`` for every design and frequency, ``(N, K, 8, m)``.

    Parameters
    ----------
    sys : Descriptor
        The population's system.
    omega : ndarray
        Angular frequencies, rad/s, shape ``(K,)`` or ``(N, K)``.
    inputs : slice, optional
        The input columns to solve for (default all four).
    """
    w = np.asarray(omega, dtype=float)
    if w.ndim == 1:
        w = np.broadcast_to(w, (sys.A.shape[0], w.shape[0]))
    M = 1j * w[:, :, None, None] * sys.E[:, None] - sys.A[:, None]
    B = sys.B[:, :, inputs]
    return np.linalg.solve(M, np.broadcast_to(B[:, None], (*M.shape[:2], *B.shape[1:])))


def steering_torque(sys: Descriptor, Z: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Return the hand-wheel torque per unit steering-wheel angle, N*m/rad, ``(N, K)``.

    B.30 as written: the shaft torque ``T_H = K_S (alpha - delta)``, ``alpha = theta /
    K_ST``, which B.28 gives as ``I_S delta'' + C_S delta' - M_K``, referred to the hand
    wheel through the ratio (``T_sw = T_H / K_ST``), times the driver's share of it
    (``sys.torque_share``, 1 without power assist). With
    ``config.hand_wheel_dynamics`` the hand wheel's own inertia and damping are added
    (B.27 under angle control: ``T_sw += I_sw theta'' + C_sw theta'``).

    Parameters
    ----------
    sys : Descriptor
    Z : ndarray
        Responses to the steering-wheel angle, ``(N, K, 8)``.
    s : ndarray
        Laplace variable at the same points, ``(N, K)`` (``j w``, or 0 for steady state).
    """
    sc = sys.steer_coeffs
    delta, F_f, F_r, phi = Z[..., IX["delta"]], Z[..., IX["F_f"]], Z[..., IX["F_r"]], Z[
        ..., IX["phi"]]
    dfz = (sys.front_transfer_arm[:, None] * (F_f + F_r) / sys.mass[:, None]
           + sys.front_roll_stiffness[:, None] * phi) / sys.track[:, None]
    mk = sc["m_delta"][:, None] * delta + sc["m_dfz"][:, None] * dfz + sc["m_fy"][:, None] * F_f
    col = (sys.steer_axis_inertia[:, None] * s**2 + sys.steer_axis_damping[:, None] * s) * delta
    shaft = (col - mk) / sys.steering_ratio[:, None]
    shaft = shaft * np.asarray(sys.torque_share)[..., None]
    if not sys.config.hand_wheel_dynamics:
        return shaft
    return shaft + (sys.steering_wheel_inertia[:, None] * s**2
                    + sys.steering_wheel_damping[:, None] * s)


def lateral_acceleration(sys: Descriptor, Z: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Return ``a_y = V (beta' + r)`` per unit input at the Laplace points ``s``, ``(N, K)``."""
    return sys.speed[:, None] * (s * Z[..., IX["beta"]] + Z[..., IX["r"]])


@dataclass
class StateSpace:
    """Explicit ``x' = Ax x + Bx u`` of the dynamic variables; ``z = P x + Q u``."""

    A: np.ndarray
    B: np.ndarray
    P: np.ndarray
    Q: np.ndarray
    dynamic: np.ndarray
    modes: tuple | None = None
    """Cache of :func:`components.vehicle_metrics.time_response.state_space_modes`."""

    def take(self, rows: np.ndarray) -> StateSpace:
        """Return the state space of the designs ``rows`` (without the cache)."""
        return StateSpace(self.A[rows], self.B[rows], self.P[rows], self.Q[rows],
                          self.dynamic)


def reduce(sys: Descriptor) -> StateSpace:
    """Eliminate the algebraic variables of the descriptor system."""
    dyn = sys.dynamic
    alg = ~dyn
    E11 = sys.E[:, dyn][:, :, dyn]
    A11, A12 = sys.A[:, dyn][:, :, dyn], sys.A[:, dyn][:, :, alg]
    A21, A22 = sys.A[:, alg][:, :, dyn], sys.A[:, alg][:, :, alg]
    B1, B2 = sys.B[:, dyn], sys.B[:, alg]
    if alg.any():
        Mx = -np.linalg.solve(A22, A21)
        Mu = -np.linalg.solve(A22, B2)
    else:
        Mx = np.zeros((sys.A.shape[0], 0, int(dyn.sum())))
        Mu = np.zeros((sys.A.shape[0], 0, sys.B.shape[2]))
    Ax = np.linalg.solve(E11, A11 + A12 @ Mx)
    Bx = np.linalg.solve(E11, B1 + A12 @ Mu)
    n, nd = sys.A.shape[0], int(dyn.sum())
    P = np.zeros((n, 8, nd), Ax.dtype)
    Q = np.zeros((n, 8, sys.B.shape[2]), Ax.dtype)
    P[:, dyn] = np.eye(nd)
    P[:, alg] = Mx
    Q[:, alg] = Mu
    return StateSpace(Ax, Bx, P, Q, dyn)


def reduced(sys: Descriptor) -> StateSpace:
    """Return :func:`reduce` of ``sys``, computed once per descriptor (cached on it)."""
    if sys.reduced is None:
        sys.reduced = reduce(sys)
    return sys.reduced
