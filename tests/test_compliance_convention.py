"""One convention for the cascaded compliance coefficients, end to end (issue 13).

The vehicle model reads the compliances per **axle** load (B.18, B.19); the compliance
component analyses **one** wheel. Here the axle's lateral force of the 0.4 g operating point
(``F_f = m (b + t_p) a_y / L``, the steady-state module's axle force) is shared by the
left wheel's component model and the mirrored right wheel's, each under ``F_f / 2``; the mean
steer and camber of the two wheels must equal what the vehicle model's understeer budget uses
(``A_F F_f`` and ``G_F F_f`` with the axle coefficients of ``SuspensionComplianceComp``). The
same for the axle's aligning moment.
"""

from pathlib import Path

import numpy as np
import openmdao.api as om
import pytest

from components.suspension_compliance import (
    AXLE_LOAD_SHARE,
    SuspensionComplianceComp,
    analyze_compliance,
)
from components.vehicle_metrics.steady_state import steady_state_gains
from components.vehicle_metrics.tire_axle import axle_characteristics
from mdo_handling.vehicle import load_vehicle
from plugins.suspensions.double_wishbone import DoubleWishbone
from plugins.suspensions.five_link import FiveLink

VEHICLE = Path(__file__).resolve().parents[1] / "studies" / "vehicles" / "rwd_coupe_reference.yaml"
G = 9.80665


def axle_coefficients_of(susp, tire_n_per_mm):
    """The compliance component's axle coefficients (rad/N, rad/(N m)) of the reference."""
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("c", SuspensionComplianceComp(suspension=susp), promotes=["*"])
    prob.setup()
    prob.set_val("tire_vertical_stiffness", tire_n_per_mm, units="N/mm")
    prob.run_model()
    a = susp.axle
    return {k: float(prob.get_val(f"{k}_{a}", units=u)[0]) for k, u in (
        ("lat_force_compliance_steer", "rad/N"), ("lat_force_camber_compliance", "rad/N"),
        ("aligning_torque_compliance_steer", "rad/(N*m)"))}


def wheel_response(susp, mirrored, load, tire_n_per_m, kind):
    """Steer and camber (rad) of one wheel's component model under ``load`` on that wheel.

    ``mirrored`` builds the right wheel (y -> -y); the load is in ISO vehicle axes (+y to the
    left for the lateral force, +z for the aligning moment), on either wheel.
    """
    P = susp.reference_hardpoints()[None].copy()
    if mirrored:
        P[..., 1] *= -1.0
    links, spring, _ = susp.reference_stiffness()
    vals, status, _ = analyze_compliance(susp, P, links[None] * 1e3, np.array([spring * 1e3]),
                                         np.array([tire_n_per_m]))
    assert status[0] == 0
    if kind == "lateral":
        # rotations about ISO z (steer) and x (camber), in vehicle axes on either side
        return (vals["lat_force_compliance_steer"][0] * load,
                vals["lat_force_camber_compliance"][0] * load)
    return vals["aligning_torque_compliance_steer"][0] * load, 0.0


@pytest.mark.parametrize("susp", [DoubleWishbone(), FiveLink()], ids=lambda s: s.axle)
def test_axle_coefficients_from_both_wheels_match_the_vehicle_model(susp):
    vehicle = load_vehicle(VEHICLE)
    p = vehicle.model_inputs()
    tire = float(p["tire_vertical_stiffness"][0])
    coef = axle_coefficients_of(susp, tire * 1e-3)
    m, L = p["mass_total"][0], p["wheelbase"][0]
    a, b, tp = p["cg_to_front_axle"][0], p["cg_to_rear_axle"][0], p["pneumatic_trail"][0]
    ay = float(p["lateral_accel"][0]) * G
    F = m * ((b + tp) if susp.axle == "front" else (a - tp)) / L * ay  # axle lateral force
    left = wheel_response(susp, False, F / 2.0, tire, "lateral")
    right = wheel_response(susp, True, F / 2.0, tire, "lateral")
    # the mirrored wheel steers and cambers the same way under the same (ISO) force
    assert right == pytest.approx(left, rel=1e-9)
    steer = 0.5 * (left[0] + right[0])
    camber = 0.5 * (left[1] + right[1])
    assert coef["lat_force_compliance_steer"] * F == pytest.approx(steer, rel=1e-9)
    assert coef["lat_force_camber_compliance"] * F == pytest.approx(camber, rel=1e-9)

    # what the vehicle model's understeer budget uses: with only this axle's coefficient
    # from the component (the other compliances zero), the term is -/+ steer / a_y
    q = {k: np.array(v, dtype=float) for k, v in p.items()}
    for k in ("lat_force_compliance_steer", "lat_force_camber_compliance",
              "aligning_torque_compliance_steer"):
        for axle in ("front", "rear"):
            q[f"{k}_{axle}"] = np.array([1e-30])  # "zero" (the front one is inverted)
    for k in ("lat_force_compliance_steer", "lat_force_camber_compliance"):
        q[f"{k}_{susp.axle}"] = np.array([coef[k]])
    axle = axle_characteristics(q)
    terms = steady_state_gains(q, axle)
    sign = 1.0 if susp.axle == "front" else -1.0
    assert terms["understeer_lat_force_compliance_steer"][0] * ay == pytest.approx(
        -sign * steer, rel=1e-6)
    gc = axle[f"camber_{susp.axle}"][0] / axle[f"c_{susp.axle}"][0]
    assert terms["understeer_lat_force_camber_compliance"][0] * ay == pytest.approx(
        sign * gc * camber, rel=1e-6)

    # the axle's aligning moment: the sum of both wheels' moments, shared equally
    M = 2.0 * 25.0
    left_m = wheel_response(susp, False, M / 2.0, tire, "moment")[0]
    right_m = wheel_response(susp, True, M / 2.0, tire, "moment")[0]
    assert right_m == pytest.approx(left_m, rel=1e-9)
    assert coef["aligning_torque_compliance_steer"] * M == pytest.approx(
        0.5 * (left_m + right_m), rel=1e-9)
    assert AXLE_LOAD_SHARE == 0.5
