"""Steering subsystem: moment about the steer axes, hand-wheel torque, compliance, parking.

Pure, vectorized, complex-step-safe functions (numpy broadcasting over any leading
population axis; SI units: m, rad, N, N*m, Pa unless a name says ``_deg``).

Sign convention: ISO 8855 (x forward, y left, z up); road-wheel steer ``delta`` and
hand-wheel angle positive to the left; a moment about the steer axes is positive when it
turns the wheels to the left, i.e. it is the right-hand side ``M_K`` of Eq. B.28
(``I_S delta'' + C_S delta' + K_S (delta - alpha) = M_K``). The 2-DOF model of
Eq. B.27-B.30 (Abe, "Vehicle Handling Dynamics", ch. 5) refers every quantity to the steer
axis: ``alpha = theta_sw / K_ST`` is the hand-wheel angle seen at the road wheels and
``K_S`` the shaft + gear stiffness seen there (``K_S = K_ST**2 k_hand_wheel``).

Parking (Appendix A, Fig. 53-55): Ackermann geometry with the turn centre on the rear
axle line (Gillespie, "Fundamentals of Vehicle Dynamics", sec. 6, Fig. 6.1 and Eq. 6-3),
steered wheels pivoting about their steer-axis ground points, which lie inboard of the
contact centres by the scrub radius ``d``; the static parking torque is Eq. A.1.
"""

from __future__ import annotations

import numpy as np
import openmdao.api as om

from components.input_validation import (
    Bound,
    UnphysicalInputError,
    elementwise_partials,
    screen,
)

ArrayLike = np.ndarray | float

DEG_PER_RAD = 180.0 / np.pi

ACKERMANN_MODES: dict[str, float] = {"perfect": 1.0, "parallel": 0.0, "reverse": -1.0}
"""Ackermann fraction of the named geometries of Fig. 55."""

PARKING_FRICTION_DEFAULT = 1.0
"""Limiting tire-road friction coefficient for Eq. A.1 (dry asphalt, Dixon)."""

INFLATION_PRESSURE_DEFAULT_PA = 2.1e5
"""Front tire inflation pressure of the reference tire (P205/50 R15 at 2.1 bar), Pa."""


def steer_axis_moment(
    road_wheel_angle: ArrayLike,
    fz_left: ArrayLike,
    fz_right: ArrayLike,
    fy_left: ArrayLike = 0.0,
    fy_right: ArrayLike = 0.0,
    fx_left: ArrayLike = 0.0,
    fx_right: ArrayLike = 0.0,
    mz_left: ArrayLike = 0.0,
    mz_right: ArrayLike = 0.0,
    *,
    scrub_radius: ArrayLike,
    mechanical_trail: ArrayLike,
    kingpin_inclination: ArrayLike,
    caster_angle: ArrayLike,
) -> np.ndarray:
    """Return the moment about both front steer axes ``M_K`` (Eq. B.29), N*m.

    ``M_K = -(FzL + FzR) d sin(kpi) sin(delta) - (FzL - FzR) d sin(caster) cos(delta)
    - (FyL + FyR) t_m - (FxL - FxR) d + (MzL + MzR) cos(sqrt(kpi**2 + caster**2))``

    This is B.29 (Gillespie's steering-system moments, sec. 8) written in ISO 8855: the
    dissertation prints it in SAE axes (y to the right, steer positive to the right), which
    flips the sign of the left/right *difference* terms. The terms, from the rigid-body
    moment ``e . (r x F)`` about each steer axis ``e`` (small angles):

    * kingpin inclination lifts the car whichever way the wheels steer (restoring);
    * caster turns a left/right load difference into a moment (load transfer in a turn);
    * a lateral force acting the mechanical trail ``t_m`` behind the axis is self-centring
      (B.29 writes ``t_m = r tan(caster)``, zero caster offset; here ``t_m`` is the design
      variable of Table 10);
    * a longitudinal force acting ``d`` outboard of the axis: more drive on the left steers
      right;
    * the tire aligning moments projected on the axes.

    Parameters
    ----------
    road_wheel_angle : array_like
        Mean road-wheel steer angle ``delta``, rad.
    fz_left, fz_right : array_like
        Front tire normal loads, N.
    fy_left, fy_right, fx_left, fx_right : array_like
        Front tire lateral and longitudinal forces at the contact centre, N (ISO 8855).
    mz_left, mz_right : array_like
        Front tire aligning moments about z, N*m (ISO 8855: ``Mz = -t_p Fy``).
    scrub_radius : array_like
        Kingpin offset at the ground, m (positive = axis inboard of the contact centre).
    mechanical_trail : array_like
        Caster trail at the ground, m (positive = axis meets the ground ahead).
    kingpin_inclination, caster_angle : array_like
        Steer-axis inclinations in front and side view, rad.
    """
    d = np.asarray(scrub_radius)
    kpi = np.asarray(kingpin_inclination)
    cas = np.asarray(caster_angle)
    delta = np.asarray(road_wheel_angle)
    return (
        -(fz_left + np.asarray(fz_right)) * d * np.sin(kpi) * np.sin(delta)
        - (fz_left - np.asarray(fz_right)) * d * np.sin(cas) * np.cos(delta)
        - (fy_left + np.asarray(fy_right)) * mechanical_trail
        - (fx_left - np.asarray(fx_right)) * d
        + (mz_left + np.asarray(mz_right)) * np.cos(np.sqrt(kpi**2 + cas**2))
    )


def hand_wheel_torque(
    hand_wheel_angle: ArrayLike,
    road_wheel_angle: ArrayLike,
    shaft_stiffness: ArrayLike,
    steering_ratio: ArrayLike,
) -> np.ndarray:
    """Return the torque the driver applies at the hand wheel (Eq. B.30), N*m.

    B.30, ``T_H = K_S (alpha - delta)``, is the shaft torque at the steer axis with
    ``alpha = theta_sw / K_ST``; through an ideal gear without power assist the hand-wheel
    torque is ``T_H / K_ST``, which is what this returns (multiply by ``steering_ratio``
    for B.30's ``T_H``).

    Parameters
    ----------
    hand_wheel_angle : array_like
        Steering-wheel angle ``theta_sw``, rad.
    road_wheel_angle : array_like
        Mean road-wheel angle ``delta``, rad.
    shaft_stiffness : array_like
        ``K_S`` referred to the steer axis, N*m/rad.
    steering_ratio : array_like
        Overall steering ratio ``K_ST`` (> 0).
    """
    n = np.asarray(steering_ratio)
    return shaft_stiffness * (np.asarray(hand_wheel_angle) / n - road_wheel_angle) / n


def static_road_wheel_angle(
    hand_wheel_angle: ArrayLike,
    steer_moment: ArrayLike,
    shaft_stiffness: ArrayLike,
    steering_ratio: ArrayLike,
) -> np.ndarray:
    """Return the quasi-static road-wheel angle of Eq. B.28, rad.

    With the accelerations and rates zero: ``delta = theta_sw / K_ST + M_K / K_S``.
    """
    return np.asarray(hand_wheel_angle) / steering_ratio + np.asarray(steer_moment) / (
        shaft_stiffness
    )


def steering_compliance(shaft_stiffness: ArrayLike) -> np.ndarray:
    """Return the road-wheel angle lost per unit moment about the steer axes, rad/(N*m).

    Quasi-static B.28 with the hand wheel held: ``d delta / d M_K = 1 / K_S``. ``M_K`` is
    the total moment about both steer axes (``I_S``, ``C_S`` and ``M_K`` of B.28 represent
    both front wheels), so a per-tire aligning moment ``Mz`` on each tire loses
    ``2 Mz / K_S``.
    """
    return 1.0 / np.asarray(shaft_stiffness)


def shaft_stiffness_from_compliance(compliance_per_wheel: ArrayLike) -> np.ndarray:
    """Return ``K_S`` (N*m/rad at the steer axis) from a per-wheel compliance, rad/(N*m).

    Table 10's aligning-torque compliance steer is the steer angle per aligning moment of
    one tire with the hand wheel held (a K&C-rig measurement); with both tires loaded
    alike ``delta = 2 Mz / K_S``, hence ``K_S = 2 / compliance``.
    """
    return 2.0 / np.asarray(compliance_per_wheel)


def ackermann_fraction(mode: str | ArrayLike) -> ArrayLike:
    """Return the Ackermann fraction of a named geometry (Fig. 55) or pass a number through.

    1 is perfect Ackermann, 0 parallel steer, -1 reverse Ackermann (the mirror image:
    the outer wheel steers more by the same cotangent difference).
    """
    if isinstance(mode, str):
        try:
            return ACKERMANN_MODES[mode]
        except KeyError:
            raise ValueError(
                f"ackermann mode {mode!r} unknown; allowed: {', '.join(ACKERMANN_MODES)} "
                "or a fraction (1 perfect, 0 parallel, -1 reverse)"
            ) from None
    return mode


def ackermann_lock_angles(
    lock_angle: ArrayLike,
    wheelbase: ArrayLike,
    track: ArrayLike,
    scrub_radius: ArrayLike = 0.0,
    ackermann: str | ArrayLike = "perfect",
) -> tuple[np.ndarray, np.ndarray]:
    """Return the (inner, outer) road-wheel angles at full lock, rad.

    Perfect Ackermann (Fig. 54, Gillespie Eq. 6-3): the normals to both front wheels meet
    on the rear-axle line, ``cot(delta_o) - cot(delta_i) = k / L`` with ``k`` the lateral
    spacing of the steer axes' ground points, ``k = track - 2 d``, because each wheel
    pivots about that point and its spin axis passes through it. With Ackermann fraction
    ``p``: ``cot(delta_o) = cot(delta_i) + p k / L`` (``p`` = 0 parallel, -1 reverse).

    ``lock_angle`` is the largest road-wheel angle, the wheel-envelope limit: the inner
    wheel's for ``p >= 0``, the outer wheel's for reverse geometries (``p < 0``), so that
    no wheel passes the lock. ``pi/2 - atan(cot)`` inverts the cotangent. The angles are
    continuous in ``p`` but have a kink at ``p = 0``, where the limiting wheel changes
    (complex step there gives the ``p >= 0`` side).

    Parameters
    ----------
    lock_angle : array_like
        Largest road-wheel angle at full lock, rad (0 < lock_angle < pi/2).
    wheelbase, track : array_like
        m; ``track`` at the contact centres.
    scrub_radius : array_like, optional
        m (positive inboard).
    ackermann : str or array_like, optional
        ``"perfect"``, ``"parallel"``, ``"reverse"`` or the fraction ``p``.
    """
    p = np.asarray(ackermann_fraction(ackermann))
    k = np.asarray(track) - 2.0 * np.asarray(scrub_radius)
    lock = np.asarray(lock_angle)
    cot_lock = 1.0 / np.tan(lock)
    shift = p * k / wheelbase
    other = 0.5 * np.pi - np.arctan(cot_lock + np.where(np.real(p) < 0.0, -shift, shift))
    reverse = np.real(p) < 0.0
    inner = np.where(reverse, other, lock)
    outer = np.where(reverse, lock, other)
    return inner, outer


def lock_to_lock_turns(
    inner_lock: ArrayLike, outer_lock: ArrayLike, steering_ratio: ArrayLike
) -> np.ndarray:
    """Return the hand-wheel revolutions from full left to full right lock (-).

    The overall steering ratio is the hand-wheel angle over the mean road-wheel angle
    (SAE J1060), constant over the travel: ``turns = 2 K_ST (delta_i + delta_o) / 2 / 2 pi``.
    """
    return np.asarray(steering_ratio) * (np.asarray(inner_lock) + outer_lock) / (2.0 * np.pi)


def turning_circle_diameter(
    outer_lock: ArrayLike, wheelbase: ArrayLike, scrub_radius: ArrayLike = 0.0
) -> np.ndarray:
    """Return the wheel-to-wheel turning-circle diameter, m.

    Diameter of the circle traced by the outer front tire's contact centre at full lock,
    with the turn centre where the outer wheel's spin axis meets the rear-axle line (SAE
    J695 "curb-to-curb"; Gillespie Fig. 6.1): the steer-axis ground point turns on
    ``L / sin(delta_o)`` and the contact centre lies ``d`` further out along the spin axis,
    so ``D = 2 (L / sin(delta_o) + d)``.
    """
    return 2.0 * (np.asarray(wheelbase) / np.sin(outer_lock) + scrub_radius)


def lock_angle_from_targets(
    turns: float,
    diameter: float,
    steering_ratio: float,
    wheelbase: float,
    track: float,
    scrub_radius: float = 0.0,
    ackermann: str | float = "perfect",
) -> float:
    """Return the lock angle (rad) that best reproduces a lock-to-lock and a turning circle.

    One parameter, two observations: the least-squares fit of the relative errors of
    :func:`lock_to_lock_turns` and :func:`turning_circle_diameter` (scipy
    ``least_squares``). Used once, to derive the reference vehicle's lock angle from
    Table 8 (the dissertation does not give it); the residuals measure how consistent the
    two table values are with the geometry.
    """
    from scipy.optimize import least_squares

    def residuals(x: np.ndarray) -> np.ndarray:
        inner, outer = ackermann_lock_angles(x[0], wheelbase, track, scrub_radius, ackermann)
        return np.array([
            lock_to_lock_turns(inner, outer, steering_ratio) / turns - 1.0,
            turning_circle_diameter(outer, wheelbase, scrub_radius) / diameter - 1.0,
        ])

    fit = least_squares(residuals, x0=[np.radians(35.0)], bounds=([1e-3], [0.5 * np.pi - 1e-3]))
    # the lock is the larger wheel angle (inner unless reverse), see ackermann_lock_angles
    return float(fit.x[0])


def parking_torque(
    fz_wheel: ArrayLike,
    inflation_pressure: ArrayLike,
    steering_ratio: ArrayLike,
    mu: ArrayLike = PARKING_FRICTION_DEFAULT,
) -> np.ndarray:
    """Return the static parking torque at the hand wheel (Eq. A.1), N*m.

    ``SST = mu Fv**1.5 / (3 sqrt(P_i) K_ST)`` (Sharp; Dixon, "Tires, Suspension and
    Handling"). ``Fv`` is the vertical force of **one** front wheel, as A.1's nomenclature
    says: ``mu Fv**1.5 / (3 sqrt(P_i))`` is Dixon's pivoting moment of a single tire's
    contact patch (uniform pressure ``P_i`` over an area ``Fv / P_i``; a uniform circular
    patch gives ``2 / (3 sqrt(pi)) = 0.376`` instead of 1/3). A.1 as the dissertation uses
    it thus counts one tire; both tires through a manual rack would need twice that, the
    difference being power assistance that A.1 does not model.

    Parameters
    ----------
    fz_wheel : array_like
        Static vertical force on one front wheel, N (> 0).
    inflation_pressure : array_like
        Tire inflation pressure (gauge), Pa (> 0).
    steering_ratio : array_like
        Overall (kinematic) steering ratio (> 0).
    mu : array_like, optional
        Limiting tire-road friction coefficient.
    """
    fz = np.asarray(fz_wheel)
    return mu * fz * np.sqrt(fz) / (3.0 * np.sqrt(inflation_pressure) * steering_ratio)


# ---------------------------------------------------------------------------------------
# OpenMDAO component
# ---------------------------------------------------------------------------------------

STEERING_DEFAULTS: dict[str, float] = {
    "steering_ratio": 16.4,  # Table 10
    "mechanical_trail": 0.030,  # m, Table 10
    "kingpin_inclination": np.radians(12.39),  # Table 10
    "caster_angle": np.radians(7.5),  # Table 10
    "scrub_radius": 0.034,  # m, Table 10
    "aligning_torque_compliance_steer_front": np.radians(2.83e-4),  # rad/(N*m), Table 10
    "pneumatic_trail": 0.0277,  # m, Table 10
    "steering_wheel_inertia": 0.04,  # kg*m**2, assumed (catalogue)
    "steering_column_damping": 0.5,  # N*m*s/rad, assumed (catalogue)
    "steer_axis_inertia": 1.5,  # kg*m**2, assumed (catalogue)
    "steer_axis_damping": 300.0,  # N*m*s/rad, assumed (catalogue)
    "lock_angle": np.radians(40.8),  # derived (docs/tire_steering.md)
    "ackermann_fraction": 1.0,  # perfect Ackermann
    "wheelbase": 2.706,  # m, Table 7
    "track": 1.499,  # m, Table 7
    "fz_front_wheel": 1378.0 * 9.80665 * 1.445 / (2.0 * 2.706),  # N, Table 7 static
    "tire_inflation_pressure": INFLATION_PRESSURE_DEFAULT_PA,
    "parking_friction": PARKING_FRICTION_DEFAULT,
}
"""Reference-vehicle inputs of :class:`SteeringComp` in SI (Tables 7, 10; catalogue)."""

_STEERING_UNITS: dict[str, str | None] = {
    "steering_ratio": None,
    "mechanical_trail": "m",
    "kingpin_inclination": "rad",
    "caster_angle": "rad",
    "scrub_radius": "m",
    "aligning_torque_compliance_steer_front": "rad/(N*m)",
    "pneumatic_trail": "m",
    "steering_wheel_inertia": "kg*m**2",
    "steering_column_damping": "N*m*s/rad",
    "steer_axis_inertia": "kg*m**2",
    "steer_axis_damping": "N*m*s/rad",
    "lock_angle": "rad",
    "ackermann_fraction": None,
    "wheelbase": "m",
    "track": "m",
    "fz_front_wheel": "N",
    "tire_inflation_pressure": "Pa",
    "parking_friction": None,
}

_HALF_PI = 0.5 * np.pi

STEERING_INPUT_BOUNDS: dict[str, Bound] = {
    "steering_ratio": Bound(0.0, meaning="overall steering ratio"),
    "kingpin_inclination": Bound(-_HALF_PI, _HALF_PI, units="rad", meaning="kingpin incl."),
    "caster_angle": Bound(-_HALF_PI, _HALF_PI, units="rad", meaning="caster angle"),
    "aligning_torque_compliance_steer_front": Bound(
        0.0, units="rad/(N*m)", meaning="aligning-torque compliance steer"
    ),
    "steering_wheel_inertia": Bound(0.0, units="kg*m**2", meaning="hand-wheel inertia"),
    "steering_column_damping": Bound(0.0, open_lower=False, units="N*m*s/rad"),
    "steer_axis_inertia": Bound(0.0, units="kg*m**2", meaning="steer-axis inertia"),
    "steer_axis_damping": Bound(0.0, open_lower=False, units="N*m*s/rad"),
    "lock_angle": Bound(0.0, _HALF_PI, units="rad", meaning="road-wheel lock, below 90 deg"),
    "wheelbase": Bound(0.0, units="m", meaning="wheelbase"),
    "track": Bound(0.0, units="m", meaning="front track"),
    "fz_front_wheel": Bound(0.0, units="N", meaning="static front wheel load"),
    "tire_inflation_pressure": Bound(0.0, units="Pa", meaning="inflation pressure"),
    "parking_friction": Bound(0.0, meaning="parking friction coefficient"),
}
"""Physical ranges of :class:`SteeringComp`'s inputs."""

_STEERING_OUTPUTS: dict[str, tuple[str | None, str]] = {
    "inner_lock_angle": ("rad", "inner-wheel angle at full lock (Ackermann)"),
    "outer_lock_angle": ("rad", "outer-wheel angle at full lock (Ackermann)"),
    "lock_to_lock_turns": (None, "hand-wheel revolutions lock to lock"),
    "turning_circle_diameter": ("m", "wheel-to-wheel turning-circle diameter"),
    "parking_torque": ("N*m", "static parking torque at the hand wheel (A.1)"),
    "steering_shaft_stiffness": ("N*m/rad", "K_S of B.27-B.30 at the steer axis"),
    "steering_compliance": ("rad/(N*m)", "road-wheel angle lost per steer-axis moment"),
    "hand_wheel_inertia_at_steer_axis": ("kg*m**2", "I_H of B.27"),
    "hand_wheel_damping_at_steer_axis": ("N*m*s/rad", "C_H of B.27"),
    "steer_moment_lateral_force_gain": ("m", "dM_K / d(FyL + FyR), B.29"),
    "steer_moment_angle_stiffness": ("N*m/rad", "dM_K / d delta at centre, static loads"),
    "steer_moment_load_difference_gain": ("m", "dM_K / d(FzL - FzR) at centre"),
    "road_wheel_mode_frequency": ("Hz", "sqrt(K_S / I_S) / 2 pi, hand wheel held"),
    "road_wheel_mode_damping_ratio": (None, "C_S / (2 sqrt(K_S I_S)), hand wheel held"),
    "hand_wheel_mode_frequency": ("Hz", "sqrt(K_S / I_H) / 2 pi, road wheels held"),
}


def steering_properties(
    steering_ratio, mechanical_trail, kingpin_inclination, caster_angle, scrub_radius,
    aligning_torque_compliance_steer_front, pneumatic_trail, steering_wheel_inertia,
    steering_column_damping, steer_axis_inertia, steer_axis_damping, lock_angle,
    ackermann_fraction, wheelbase, track, fz_front_wheel, tire_inflation_pressure,
    parking_friction,
) -> dict[str, np.ndarray]:
    """Return every output of :class:`SteeringComp` (all arguments (N,), SI units).

    The linear coefficients are the derivatives of :func:`steer_axis_moment` at the
    centre: tire aligning moments ``Mz = -t_p Fy`` give
    ``dM_K/dFy = -(t_m + t_p cos(sqrt(kpi**2 + caster**2)))``; the kingpin lift gives
    ``dM_K/d delta = -2 Fz d sin(kpi)``; caster gives ``dM_K/d(FzL - FzR) = -d sin(caster)``.
    The mode frequencies are the uncoupled 1-DOF modes of B.27/B.28 (the other body held).
    """
    n2 = steering_ratio**2
    inner, outer = ackermann_lock_angles(
        lock_angle, wheelbase, track, scrub_radius, ackermann_fraction
    )
    k_s = shaft_stiffness_from_compliance(aligning_torque_compliance_steer_front)
    incl = np.cos(np.sqrt(kingpin_inclination**2 + caster_angle**2))
    return {
        "inner_lock_angle": inner,
        "outer_lock_angle": outer,
        "lock_to_lock_turns": lock_to_lock_turns(inner, outer, steering_ratio),
        "turning_circle_diameter": turning_circle_diameter(outer, wheelbase, scrub_radius),
        "parking_torque": parking_torque(
            fz_front_wheel, tire_inflation_pressure, steering_ratio, parking_friction
        ),
        "steering_shaft_stiffness": k_s,
        "steering_compliance": steering_compliance(k_s),
        "hand_wheel_inertia_at_steer_axis": n2 * steering_wheel_inertia,
        "hand_wheel_damping_at_steer_axis": n2 * steering_column_damping,
        "steer_moment_lateral_force_gain": -(mechanical_trail + pneumatic_trail * incl),
        "steer_moment_angle_stiffness": -2.0 * fz_front_wheel * scrub_radius
        * np.sin(kingpin_inclination),
        "steer_moment_load_difference_gain": -scrub_radius * np.sin(caster_angle),
        "road_wheel_mode_frequency": np.sqrt(k_s / steer_axis_inertia) / (2.0 * np.pi),
        "road_wheel_mode_damping_ratio": steer_axis_damping
        / (2.0 * np.sqrt(k_s * steer_axis_inertia)),
        "hand_wheel_mode_frequency": np.sqrt(k_s / (n2 * steering_wheel_inertia))
        / (2.0 * np.pi),
    }


class SteeringComp(om.ExplicitComponent):
    """Steering subsystem of the front axle: parking metrics, 2-DOF parameters, B.29 gains.

    Options
    -------
    vec_size : int
        Population size N.

    Inputs (all (N,))
    -----------------
    steering_ratio, mechanical_trail [m], kingpin_inclination [rad], caster_angle [rad],
    scrub_radius [m], aligning_torque_compliance_steer_front [rad/(N*m)],
    pneumatic_trail [m] : Table 10 / 22 variables.
    steering_wheel_inertia [kg*m**2], steering_column_damping [N*m*s/rad] : hand-wheel
    side of B.27, at the hand wheel.
    steer_axis_inertia [kg*m**2], steer_axis_damping [N*m*s/rad] : I_S, C_S of B.28
    (used for the mode outputs; the vehicle model connects them directly).
    lock_angle [rad], ackermann_fraction : lock geometry (Fig. 54, 55); the lock is the
    larger road-wheel angle.
    wheelbase, track [m]; fz_front_wheel [N] : static load on one front wheel.
    tire_inflation_pressure [Pa], parking_friction : Eq. A.1 parameters.

    Outputs (all (N,))
    ------------------
    See ``_STEERING_OUTPUTS``: lock angles, ``lock_to_lock_turns``,
    ``turning_circle_diameter``, ``parking_torque`` (the metric ids), ``K_S = 2 /
    compliance`` (Table 10's compliance is per wheel with the hand wheel held), the
    steering compliance ``1/K_S``, ``I_H = K_ST**2 I_sw``, ``C_H = K_ST**2 c_sw``, and the
    centre-point gains of B.29, the uncoupled mode frequencies and damping ratio of
    B.27/B.28. ``steering_infeasible`` (1.0 where an input is out of range, a wheel angle
    leaves (0, 90) deg or the steer axes cross) and ``n_steering_infeasible``.
    """

    def initialize(self) -> None:
        self.options.declare("vec_size", default=1, types=int, lower=1, desc="population size")

    def setup(self) -> None:
        n = self.options["vec_size"]
        for name, units in _STEERING_UNITS.items():
            self.add_input(name, np.full(n, STEERING_DEFAULTS[name]), units=units)
        for name, (units, desc) in _STEERING_OUTPUTS.items():
            self.add_output(name, np.ones(n), units=units, desc=desc)
        self.add_output("steering_infeasible", np.zeros(n), desc="1.0 where out of range")
        self.add_output("n_steering_infeasible", 0.0, desc="number of infeasible designs")
        # structural sparsity: what each output depends on, probed at the reference design
        # and at a perturbed reverse-Ackermann design (the other branch of the lock)
        ref = {k: np.full(1, v, dtype=complex) for k, v in STEERING_DEFAULTS.items()}
        rng = np.random.default_rng(3)
        other = {k: v * (1.0 + 0.1 * rng.random()) for k, v in ref.items()}
        other["ackermann_fraction"] = np.full(1, -0.5, dtype=complex)
        found: set[tuple[str, str]] = set()
        for probe in (ref, other):
            derivs = elementwise_partials(self._kernel, probe, list(_STEERING_UNITS))
            found |= {key for key, val in derivs.items() if np.any(val != 0.0)}
        self._depends = sorted(found)
        diag = np.arange(n)
        for out in dict.fromkeys(out for out, _ in self._depends):
            self.declare_partials(out, [w for o, w in self._depends if o == out],
                                  rows=diag, cols=diag)

    @staticmethod
    def _kernel(**raw):
        safe = {
            k: STEERING_INPUT_BOUNDS[k].nearest(v) if k in STEERING_INPUT_BOUNDS else v
            for k, v in raw.items()
        }
        return steering_properties(**safe)

    def compute(self, inputs, outputs) -> None:
        n = self.options["vec_size"]
        values = {name: inputs[name] for name in _STEERING_UNITS}
        safe, bad = screen(values, STEERING_INPUT_BOUNDS, n, self.msginfo)
        kingpin_track = np.real(safe["track"] - 2.0 * safe["scrub_radius"])
        out = self._kernel(**safe)
        angles = np.stack([np.real(out["inner_lock_angle"]), np.real(out["outer_lock_angle"])])
        geometry_bad = (kingpin_track <= 0.0) | ((angles <= 0.0) | (angles >= _HALF_PI)).any(0)
        if n == 1 and geometry_bad[0]:
            raise UnphysicalInputError(
                f"{self.msginfo}: lock geometry impossible: road-wheel angles "
                f"{np.degrees(angles[:, 0]).round(4).tolist()} deg (inner, outer) from lock "
                f"{np.degrees(np.real(safe['lock_angle'][0])):.4g} deg, Ackermann fraction "
                f"{np.real(safe['ackermann_fraction'][0]):g} and steer-axis track "
                f"{kingpin_track[0]:.4g} m; allowed: both angles in (0, 90) deg and "
                "track - 2 scrub_radius > 0"
            )
        for name, val in out.items():
            outputs[name] = val
        flags = bad | geometry_bad
        outputs["steering_infeasible"] = flags.astype(float)
        outputs["n_steering_infeasible"] = float(np.count_nonzero(flags))

    def compute_partials(self, inputs, partials) -> None:
        raw = {name: inputs[name] for name in _STEERING_UNITS}
        derivs = elementwise_partials(self._kernel, raw, list(_STEERING_UNITS))
        for key in self._depends:
            partials[key] = derivs[key]
