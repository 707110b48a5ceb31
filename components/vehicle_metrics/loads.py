"""Wheel loads in steady cornering with lateral load transfer (Eq. B.1-B.11) and roll.

All quantities SI, arrays over the population axis. ``p`` holds the inputs of
:mod:`components.vehicle_metrics.parameters`.

Roll (B.1-B.2, B.23): the sprung mass rolls about the roll axis through the front and rear
roll centres; ``H`` is the height of the sprung CG above that axis at the sprung CG's
station (Gillespie, "Fundamentals of Vehicle Dynamics", sec. 7, Eq. 7-14). For small
angles ``(K_phi - W_s H) phi = W_s H a_y / g`` (B.2), so the roll gain is
``phi / a_y = m_s H / (K_phi - m_s g H)`` (B.23) with ``K_phi`` in N*m/rad.

Wheel loads (B.8-B.11): inside/outside wheel loads are the static axle share plus/minus
the transfer ``dFz = a_y / g [W_s (b_s/L) h_rc / T + W_s (H/T) K_i / (K - W_s H)
+ W_u h_u / T]`` per axle (front shown; the rear uses ``a_s``, ``K_R``, ``h_rcr``).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from components.units import STANDARD_GRAVITY as G


def roll_axis_arm(p: Mapping[str, np.ndarray]) -> np.ndarray:
    """Return ``H``: sprung CG height above the roll axis, m (Gillespie Eq. 7-14)."""
    L = p["wheelbase"]
    h_axis = p["roll_center_height_front"] + (
        p["roll_center_height_rear"] - p["roll_center_height_front"]
    ) * p["sprung_cg_to_front_axle"] / L
    return p["sprung_cg_height"] - h_axis


def roll_divergence_margin(p: Mapping[str, np.ndarray]) -> np.ndarray:
    """Return ``K_phi - W_s H``, N*m/rad: positive for a body that does not roll over."""
    return p["roll_stiffness_total"] - p["sprung_mass"] * G * roll_axis_arm(p)


def roll_gain(p: Mapping[str, np.ndarray]) -> np.ndarray:
    """Return the steady roll angle per lateral acceleration (B.23), rad/(m/s**2)."""
    return p["sprung_mass"] * roll_axis_arm(p) / roll_divergence_margin(p)


def roll_stiffness_split(p: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Return the front and rear roll stiffness, N*m/rad."""
    k = p["roll_stiffness_total"]
    return k * p["roll_stiffness_dist_front"], k * (1.0 - p["roll_stiffness_dist_front"])


def static_wheel_loads(p: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Return the static load of one front and one rear wheel, N (first terms of B.8-B.11).

    An optional ``p["longitudinal_load_transfer"]`` (N per wheel, positive when driving:
    ``m a_x h / 2L``) moves load from the front to the rear wheels.
    """
    L = p["wheelbase"]
    ws = p["sprung_mass"] * G
    shift = p.get("longitudinal_load_transfer", 0.0)
    front = 0.5 * (p["unsprung_mass_front"] * G + ws * p["sprung_cg_to_rear_axle"] / L) - shift
    rear = 0.5 * (p["unsprung_mass_rear"] * G + ws * p["sprung_cg_to_front_axle"] / L) + shift
    return front, rear


def direct_transfer_arms(p: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Return the front and rear lateral load transfer not through the springs, kg*m.

    ``m_s (b_s/L) h_rcF + m_uF h_uF`` and ``m_s (a_s/L) h_rcR + m_uR h_uR`` (roll-centre and
    unsprung terms of B.8-B.11): times ``a_y / T`` the load each wheel gains or loses.
    """
    L, ms = p["wheelbase"], p["sprung_mass"]
    return (ms * p["sprung_cg_to_rear_axle"] / L * p["roll_center_height_front"]
            + p["unsprung_mass_front"] * p["unsprung_cg_height_front"],
            ms * p["sprung_cg_to_front_axle"] / L * p["roll_center_height_rear"]
            + p["unsprung_mass_rear"] * p["unsprung_cg_height_rear"])


def load_transfer_per_accel(
    p: Mapping[str, np.ndarray], roll: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Return the lateral load transfer of the front and rear axle per lateral acceleration.

    ``dFz / a_y`` in N/(m/s**2) (the bracket of B.8-B.11 times ``g``): each wheel of the
    axle gains (outside) or loses (inside) this much per unit ``a_y``. ``roll=False``
    leaves out the springs' share (a body that does not roll).
    """
    T = p["track_width"]
    kf, kr = roll_stiffness_split(p)
    gain = roll_gain(p) if roll else 0.0 * T
    hf, hr = direct_transfer_arms(p)
    return (hf + kf * gain) / T, (hr + kr * gain) / T


def cornering_wheel_loads(
    p: Mapping[str, np.ndarray], lateral_accel: np.ndarray
) -> dict[str, np.ndarray]:
    """Return the four wheel loads at a steady lateral acceleration (B.8-B.11), N.

    Keys ``inner_front``, ``outer_front``, ``inner_rear``, ``outer_rear``.
    """
    sf, sr = static_wheel_loads(p)
    tf, tr = load_transfer_per_accel(p)
    return {
        "inner_front": sf - tf * lateral_accel,
        "outer_front": sf + tf * lateral_accel,
        "inner_rear": sr - tr * lateral_accel,
        "outer_rear": sr + tr * lateral_accel,
    }
