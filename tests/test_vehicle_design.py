"""The vehicle ATC hierarchy (issue 7, part 2): elements, scalings, end-to-end consistency.

The end-to-end checks compare with an independent evaluation: the final component-level
design (hardpoints, bushings) is analysed directly with the suspension plugin's kinematics
and the compliance function, substituted into the vehicle file's inputs, and run through
``components.vehicle_metrics.model.evaluate`` — without any of the OpenMDAO groups of the
hierarchy.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import openmdao.api as om
import pytest
from openmdao.utils.assert_utils import assert_check_partials
from openmdao.utils.units import convert_units

from components.suspension_compliance import (
    AXLE_LOAD_SHARE,
    analyze_compliance,
    axle_coefficients,
)
from components.vehicle_metrics.model import evaluate
from components.vehicle_metrics.parameters import DESIGN_INPUTS
from mdo_handling import registry
from mdo_handling.runfolder import RunFolder
from mdo_handling.study import StudyError
from mdo_handling.variables import DESIGN_VARIABLES
from mdo_handling.vehicle import load_vehicle
from mdo_handling.vehicle.design import (
    VehicleDesignSetup,
    expand_section,
    recentred_bounds,
    run_vehicle_design,
)
from mdo_handling.vehicle.elements import (
    COMPLIANCE_IDS,
    KINEMATIC_IDS,
    AffineComp,
    AxleElementSpec,
    BushingComp,
    ComplianceElementGroup,
    InfeasibilityPenaltyComp,
    KinematicsElementGroup,
    SuspensionElementGroup,
    free_links,
)

ROOT = Path(__file__).resolve().parents[1]
VEHICLE = ROOT / "studies" / "vehicles" / "rwd_coupe_reference.yaml"
BMW = {  # AutoPacific 2013, BMW: desired targets and DNA weights (mdo-handling market)
    "kind": "goal",
    "targets": {"sporty": -0.207, "fun_to_drive": -0.4555, "comfort": -0.4965,
                "safety": -0.30266666666666664},
    "weights": {"sporty": 0.2533803644914756, "fun_to_drive": 0.2721928277483833,
                "comfort": 0.21457965902410348, "safety": 0.25984714873603765},
}
CONSISTENCY_TOL = 2e-2
"""Relative target/response gap the end-to-end run must end within: the scatter of the
small-budget GA + polish at level 1 is about 1e-2 (docs/vehicle_design.md)."""


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*with units of 'unitless'")
        yield


def _check(prob, includes=None):
    data = prob.check_partials(method="cs", out_stream=None, compact_print=True,
                               includes=includes)
    assert data
    assert_check_partials(data, atol=1e-9, rtol=1e-9)


# -- small components -------------------------------------------------------------------------
def test_affine_comp_maps_and_partials():
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("a", AffineComp(vec_size=3, entries=[
        ("x", "y", (2, 3), None, "m", np.arange(1.0, 7.0).reshape(2, 3), 5.0, 0.0),
        ("s", "t", (), "deg", "deg", 2.0, -1.0, 0.0)]))
    prob.setup(force_alloc_complex=True)
    x = np.random.default_rng(0).normal(size=(3, 2, 3))
    prob.set_val("a.x", x)
    prob.set_val("a.s", [1.0, 2.0, 3.0])
    prob.run_model()
    assert np.allclose(prob.get_val("a.y"), 5.0 + np.arange(1.0, 7.0).reshape(2, 3) * x)
    assert np.allclose(prob.get_val("a.t"), [1.0, 3.0, 5.0])
    _check(prob)


def test_bushing_comp_keeps_rigid_links_and_scales_the_others():
    ref = np.array([3305.0, 1885.0, 7831.0, 3531.0, 1e9])
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("b", BushingComp(vec_size=2, reference=ref, free=(0, 1, 2, 3)))
    prob.setup(force_alloc_complex=True)
    prob.set_val("b.ratio", [[1.0, 2.0, 0.5, 1.0], [0.25, 1.0, 1.0, 4.0]])
    prob.run_model()
    k = prob.get_val("b.link_stiffness")
    assert k[0] == pytest.approx([3305.0, 3770.0, 3915.5, 3531.0, 1e9])
    assert k[1] == pytest.approx([826.25, 1885.0, 7831.0, 14124.0, 1e9])
    _check(prob)


def test_infeasibility_penalty_replaces_flagged_and_nan_designs_and_counts_them():
    prob = om.Problem(reports=False)
    pen = prob.model.add_subsystem("p", InfeasibilityPenaltyComp(vec_size=4, flags=("a", "b"),
                                                                 penalty=50.0))
    prob.setup(force_alloc_complex=True)
    prob.set_val("p.f", [1.0, np.nan, 3.0, 4.0])
    prob.set_val("p.a", [0.0, 0.0, 1.0, 0.0])
    prob.set_val("p.b", [0.0, 0.0, 0.0, 0.0])
    prob.run_model()
    assert prob.get_val("p.objective") == pytest.approx([1.0, 50.0, 50.0, 4.0])
    assert prob.get_val("p.infeasible") == pytest.approx([0, 1, 1, 0])
    assert prob.get_val("p.n_infeasible")[0] == 2
    prob.run_model()
    assert (pen.evaluated, pen.infeasible_total) == (8, 4)
    prob.set_val("p.f", [1.0, 2.0, 3.0, 4.0])
    _check(prob)


# -- the hierarchy ------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def both_axles():
    sec = expand_section({"vehicle": str(VEHICLE), "redesigned_axles": ["front", "rear"]})
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*with units of 'unitless'")
        return VehicleDesignSetup(sec, BMW)


def test_every_atc_setting_reaches_the_vehicle_driver():
    """The ``atc`` section's options all reach the vehicle design's ATC driver."""
    from mdo_handling.atc.settings import DRIVER_KEYS, driver_from_settings

    atc = {"max_iter": 7, "beta": 1.7, "gamma": 0.4, "weight_step": 0.2,
           "hold_consistent": True, "tol_dual": 0.5, "tol_objective": 3e-3,
           "weight_balance": 3.0, "balance_factor": 1.5, "w_min": 0.01}
    sec = expand_section({"vehicle": str(VEHICLE), "atc": atc})
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*with units of 'unitless'")
        prob = VehicleDesignSetup(sec, BMW).problem(seed=5)
    expected = driver_from_settings(sec["atc"], seed=5)
    for key in (*DRIVER_KEYS, "patience", "seed"):
        assert prob.driver.options[key] == expected.options[key], key
    assert prob.driver.options["hold_consistent"] is True
    assert prob.driver.options["beta"] == 1.7 and prob.driver.options["max_iter"] == 7
    assert prob.driver.options["weight_balance"] == 3.0
    assert prob.driver.options["balance_factor"] == 1.5 and prob.driver.options["w_min"] == 0.01


@pytest.mark.parametrize("scaling", ["none", "bounds"])
def test_the_ga_polish_scaling_reaches_both_level_1_polishes(scaling):
    """``design.ga.polish_scaling`` sets the free variables' polish and the targets' step."""
    sec = expand_section({"vehicle": str(VEHICLE), "ga": {"polish": "SLSQP",
                                                          "polish_scaling": scaling}})
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*with units of 'unitless'")
        prob = VehicleDesignSetup(sec, BMW).problem(seed=5)
    top = prob.driver.options["subsolver"]
    assert top.local.ga_options["polish_scaling"] == scaling
    assert top.targets.ga_options["polish_scaling"] == scaling
    assert top.local.make_driver().options["polish_scaling"] == scaling


@pytest.mark.parametrize("scaling", ["none", "bounds"])
def test_the_level_2_polish_scaling_reaches_every_element_polish(scaling):
    """``design.level2.polish_scaling`` sets the kinematics and compliance elements' GA
    polish, independently of the level-1 key."""
    sec = expand_section({"vehicle": str(VEHICLE), "level2": {"polish_scaling": scaling}})
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*with units of 'unitless'")
        prob = VehicleDesignSetup(sec, BMW).problem(seed=5)
    subs = prob.driver.options["element_subsolvers"]
    assert sorted(subs) == ["compliance_front", "kinematics_front"]
    for sub in subs.values():
        assert sub.ga_options["polish_scaling"] == scaling
        assert sub.make_driver().options["polish_scaling"] == scaling
    assert prob.driver.options["subsolver"].local.ga_options["polish_scaling"] == "none"


def test_the_all_in_one_polish_scaling_reaches_its_ga_driver(monkeypatch):
    """``design.all_in_one.polish_scaling`` is the all-in-one GADriver's option."""
    from mdo_handling.vehicle import all_in_one

    built = []

    class BuiltBeforeTheGA(BaseException):
        """Stops the run once the first all-in-one problem is built."""

    def first_problem(*args, **kwargs):
        built.append(all_in_one.all_in_one_problem.__wrapped__(*args, **kwargs))
        raise BuiltBeforeTheGA

    first_problem.__wrapped__ = all_in_one.all_in_one_problem
    monkeypatch.setattr(all_in_one, "all_in_one_problem", first_problem)
    sec = {"vehicle": str(VEHICLE), "method": "all_in_one",
           "all_in_one": {"polish_scaling": "bounds", "pop_size": 4}}
    with warnings.catch_warnings(), pytest.raises(BuiltBeforeTheGA):
        warnings.filterwarnings("ignore", message=".*with units of 'unitless'")
        all_in_one.run_all_in_one(sec, BMW, seed=1, base_dir=VEHICLE.parent)
    assert built[0].driver.options["polish_scaling"] == "bounds"
    assert built[0].driver.options["polish_method"] == "SLSQP"


def test_the_study_keys_offer_the_polish_scalings_the_ga_knows():
    from mdo_handling.ga.polish import SCALINGS
    from mdo_handling.study.design_section import POLISH_SCALINGS

    assert tuple(POLISH_SCALINGS) == SCALINGS


@pytest.mark.parametrize("section", ["ga", "level2", "all_in_one"])
def test_an_unknown_polish_scaling_names_the_key_and_the_choices(section):
    with pytest.raises(StudyError, match=rf"design\.{section}\.polish_scaling: "
                       r"value 'log' is not allowed; allowed: none, bounds"):
        expand_section({"vehicle": str(VEHICLE), section: {"polish_scaling": "log"}})


def test_hierarchy_has_one_vehicle_and_two_elements_per_axle(both_axles):
    h = both_axles.hierarchy
    assert [[e.name for e in lv] for lv in h.levels] == [
        ["vehicle"], ["kinematics_front", "compliance_front", "kinematics_rear",
                      "compliance_rear"]]
    top = h["vehicle"]
    # 21 case-study-1 variables + 4 rear kinematic + 3 rear compliance coefficients
    assert len(both_axles.free) == 28
    assert {t.name for t in top.targets} == {*both_axles.cascaded, "hp_front", "hp_rear"}
    assert set(both_axles.local).isdisjoint(both_axles.cascaded)
    # the knuckle points: a linking variable, one copy per child, each tied to the target
    for axle, points in (("front", 4), ("rear", 6)):
        links = [lk for lk in h.links if lk.target == f"hp_{axle}"]
        assert sorted(lk.child for lk in links) == [f"compliance_{axle}", f"kinematics_{axle}"]
        assert top.variable(f"hp_{axle}").dims == (points, 3)
    assert h["compliance_front"].variable("bushings").dims == (4,)  # tie rod is rigid
    assert h["compliance_rear"].variable("bushings").dims == (5,)
    # targets are scaled by the larger of |Table 10 value| and |reference components' value|
    # and start at the reference components' value (the five-link's roll steer is Table
    # 10's -0.044 within 1e-3; its rear compliance steer is Table 10's within 1 %, the
    # joint-fit reference of docs/suspension.md)
    table10 = DESIGN_VARIABLES["roll_steer_rear"].default
    realized = both_axles.reference_components["rear"]["values"]["roll_steer_rear"]
    scale = both_axles.scale["roll_steer_rear"]
    assert scale == max(abs(table10), abs(realized))
    assert realized == pytest.approx(table10, rel=1e-3)
    rs = top.variable("roll_steer_rear")
    assert rs.initial == pytest.approx(realized / scale, rel=1e-12)
    assert (rs.lower, rs.upper) == pytest.approx((-1.5 * abs(table10) / scale,
                                                  -0.5 * abs(table10) / scale), rel=1e-12)
    compliance = both_axles.reference_components["rear"]["values"][
        "lat_force_compliance_steer_rear"]
    table10 = DESIGN_VARIABLES["lat_force_compliance_steer_rear"].default
    assert both_axles.scale["lat_force_compliance_steer_rear"] == max(abs(compliance), table10)
    assert compliance == pytest.approx(table10, rel=0.011)


def test_the_axle_partition_puts_both_components_of_an_axle_on_one_set_of_points(both_axles):
    """``level2.partition: axle``: one element per axle, no knuckle-point coordination, and
    the element's responses are those of the two split elements at the same design."""
    sec = expand_section({"vehicle": str(VEHICLE), "redesigned_axles": ["front", "rear"],
                          "level2": {"partition": "axle"}})
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*with units of 'unitless'")
        joint = VehicleDesignSetup(sec, BMW)
    h = joint.hierarchy
    assert [[e.name for e in lv] for lv in h.levels] == [
        ["vehicle"], ["suspension_front", "suspension_rear"]]
    assert {t.name for t in h["vehicle"].targets} == set(joint.cascaded)  # no hp_<axle>
    for axle, points, nf in (("front", 4, 4), ("rear", 6, 5)):
        el = h[f"suspension_{axle}"]
        assert el.variable("u").dims == (points, 3) and el.variable("bushings").dims == (nf,)
        assert sorted(lk.target for lk in h.links if lk.child == el.name) == sorted(
            (*KINEMATIC_IDS[axle], *COMPLIANCE_IDS[axle]))
    # three designs of the rear axle through the joint group and the two split groups
    rng = np.random.default_rng(4)
    u = rng.uniform(-0.3, 0.3, (3, 6, 3))
    ratio = rng.uniform(0.5, 2.0, (3, 5))
    specs = joint.axle_specs["rear"]
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("both", SuspensionElementGroup(spec=specs["suspension"],
                                                            vec_size=3))
    prob.model.add_subsystem("kin", KinematicsElementGroup(spec=specs["kinematics"],
                                                           vec_size=3))
    prob.model.add_subsystem("comp", ComplianceElementGroup(spec=specs["compliance"],
                                                            vec_size=3))
    prob.setup()
    for name in ("both.u", "kin.u", "comp.u"):
        prob.set_val(name, u)
    prob.set_val("both.bushings.ratio", ratio)
    prob.set_val("comp.bushings.ratio", ratio)
    prob.run_model()
    assert np.all(prob.get_val("both.objective.infeasible") == 0.0)
    for group, ids in (("kin", KINEMATIC_IDS["rear"]), ("comp", COMPLIANCE_IDS["rear"])):
        for i in ids:
            got = prob.get_val(f"both.responses.{i}")
            assert np.array_equal(got, prob.get_val(f"{group}.responses.{i}")), i
            assert np.ptp(got) > 0.0, i  # the designs differ
    # a design either component rejects is penalized by the joint element: a non-finite
    # knuckle point (both components), a non-finite bushing (the compliance only)
    u[1, 0, 0] = np.nan
    ratio[2, 0] = np.nan
    prob.set_val("both.u", u)
    prob.set_val("kin.u", u)
    prob.set_val("both.bushings.ratio", ratio)
    prob.run_model()
    assert prob.get_val("kin.objective.infeasible").tolist() == [0.0, 1.0, 0.0]
    assert prob.get_val("both.objective.infeasible").tolist() == [0.0, 1.0, 1.0]
    assert prob.get_val("both.objective.objective").tolist() == [0.0, 1e3, 1e3]


def test_reference_components_match_an_independent_analysis(both_axles):
    """Zero knuckle offsets and unit bushing ratios reproduce the plugin reference."""
    for axle, name in (("front", "double_wishbone"), ("rear", "five_link")):
        susp = registry.suspensions().get(name)()
        d = len(susp.design_points())
        nf = 4 if axle == "front" else 5
        got = both_axles.evaluate_axle(axle, np.zeros((d, 3)), np.ones(nf))["values"]
        P = susp.reference_hardpoints()[None]
        kin = susp.kinematics(P, np.array([0.0]), axle, np.array([0.0])).values
        links, spring, tire = susp.reference_stiffness()
        comp, status, _ = analyze_compliance(susp, P, links[None] * 1e3,
                                             np.array([spring * 1e3]), np.array([tire * 1e3]))
        assert status[0] == 0
        deg = 180.0 / np.pi
        assert got[f"roll_camber_{axle}"] == pytest.approx(kin["roll_camber"][0], rel=1e-9)
        assert got[f"roll_center_height_{axle}"] == pytest.approx(
            kin["roll_center_height"][0] * 1e3, rel=1e-9)
        # the cascaded compliances are axle coefficients: one wheel's x AXLE_LOAD_SHARE
        assert got[f"lat_force_compliance_steer_{axle}"] == pytest.approx(
            comp["lat_force_compliance_steer"][0] * deg * AXLE_LOAD_SHARE, rel=1e-9)
        assert got[f"aligning_torque_compliance_steer_{axle}"] == pytest.approx(
            comp["aligning_torque_compliance_steer"][0] * deg * AXLE_LOAD_SHARE, rel=1e-9)


def test_compliance_element_uses_the_vehicles_tire_stiffness(both_axles):
    """One tire: the vehicle file's radial stiffness reaches the compliance model."""
    vehicle_tire = load_vehicle(VEHICLE).model_inputs()["tire_vertical_stiffness"][0]  # N/m
    assert both_axles.tire_stiffness == pytest.approx(vehicle_tire * 1e-3)
    susp = registry.suspensions().get("double_wishbone")()
    P = susp.reference_hardpoints()[None]
    links, spring, _ = susp.reference_stiffness()
    deg = 180.0 / np.pi
    for tire in (120.0, 200.0):  # N/mm; a soft tire changes the compliance coefficients
        spec = AxleElementSpec("front", susp, COMPLIANCE_IDS["front"],
                               {i: 1.0 for i in COMPLIANCE_IDS["front"]},
                               free_links=free_links(susp), tire_vertical_stiffness=tire)
        prob = om.Problem(reports=False)
        prob.model.add_subsystem("comp", ComplianceElementGroup(spec=spec))
        prob.setup()
        prob.run_model()
        got = prob.get_val("comp.compliance.lat_force_camber_compliance_front", units="deg/N")
        comp, status, _ = analyze_compliance(susp, P, links[None] * 1e3,
                                             np.array([spring * 1e3]), np.array([tire * 1e3]))
        assert status[0] == 0
        assert got[0] == pytest.approx(
            comp["lat_force_camber_compliance"][0] * deg * AXLE_LOAD_SHARE, rel=1e-9)
    soft = analyze_compliance(susp, P, links[None] * 1e3, np.array([spring * 1e3]),
                              np.array([120e3]))[0]["lat_force_camber_compliance"][0]
    stiff = analyze_compliance(susp, P, links[None] * 1e3, np.array([spring * 1e3]),
                               np.array([200e3]))[0]["lat_force_camber_compliance"][0]
    assert soft != pytest.approx(stiff, rel=1e-6)


def test_reference_vehicle_metrics_match_the_model_directly(both_axles):
    got = both_axles.evaluate_vehicle(both_axles.reference_values)
    direct = evaluate(load_vehicle(VEHICLE).model_inputs())
    for k in ("understeer_gradient", "roll_gain", "yaw_rate_time_constant", "parking_torque"):
        assert got["metrics"][k] == pytest.approx(float(direct[k][0]), rel=1e-9)
    assert not got["infeasible"]


def test_recentred_bounds_move_table22s_band_onto_the_realized_value():
    # -50 %/+50 % about -1.01e-4 (Table 22, front lateral-force compliance steer) laid about
    # the reference components' -1.67e-4: [-2.505e-4, -0.835e-4], united with Table 22's
    assert recentred_bounds(-1.51e-4, -5.03e-5, -1.01e-4, -1.67e-4) == pytest.approx(
        (-1.67e-4 - 0.5e-4 * 1.67 / 1.01, -5.03e-5), rel=1e-12)
    # opposite signs: the band is scaled by |realized / table10| and shifted
    assert recentred_bounds(-1.2, -0.8, -1.0, 3.0) == pytest.approx((-1.2, 3.6))
    # zero Table 10 value: the band is shifted only
    assert recentred_bounds(-1.0, 1.0, 0.0, 4.0) == pytest.approx((-1.0, 5.0))
    # a value inside Table 22's bounds leaves them as they are
    assert recentred_bounds(1.0, 3.0, 2.0, 2.9) == (1.0, 3.0)


def test_recentred_coefficient_bounds_contain_the_reference_components(both_axles):
    """The default bounds hold every reference-component coefficient; targets start there."""
    top = both_axles.hierarchy["vehicle"]
    widened = both_axles.widened_bounds
    # the joint-fit reference (docs/suspension.md) lies inside Table 22's bounds: nothing
    # is widened (the kinematic reference's four compliance steers were)
    assert widened == {}
    for ref in both_axles.reference_components.values():
        for name, value in ref["values"].items():
            lo, hi = both_axles.bounds[name]
            assert lo < value < hi, name
            target = top.variable(name)
            assert target.initial == pytest.approx(value / both_axles.scale[name], rel=1e-12)
    for name, (lo, hi) in both_axles.bounds.items():
        if name in DESIGN_VARIABLES and DESIGN_VARIABLES[name].lower is not None:
            assert (lo, hi) == pytest.approx(
                (DESIGN_VARIABLES[name].lower, DESIGN_VARIABLES[name].upper)), name
    sec = expand_section({"vehicle": str(VEHICLE), "coefficient_bounds": "table22",
                          "initial_targets": "vehicle"})
    plain = VehicleDesignSetup(sec, BMW)
    assert plain.widened_bounds == {}
    var = DESIGN_VARIABLES["aligning_torque_compliance_steer_front"]
    assert plain.bounds[var.id] == (var.lower, var.upper)
    # the start is the vehicle file's value (its components bottom-up, within 1 % of Table
    # 10), on the scale of the larger of |Table 10| and the realized value
    assert plain.hierarchy["vehicle"].variable(var.id).initial == pytest.approx(
        float(load_vehicle(VEHICLE).values[var.id]) / plain.scale[var.id], rel=1e-12)
    assert plain.scale[var.id] == pytest.approx(2.858e-4, rel=1e-3)  # the axle value


def test_bad_design_sections_name_the_problem():
    with pytest.raises(StudyError, match="free_variables"):
        expand_section({"vehicle": str(VEHICLE), "free_variables": ["steering_raito"]})
    with pytest.raises(StudyError, match="redesigned_axles"):
        expand_section({"vehicle": str(VEHICLE), "redesigned_axles": ["middle"]})
    # the section's own checks (issue 18) refuse these when it is read, before any model
    with pytest.raises(StudyError, match=r"design\.bounds\.steering_ratio.*lower < upper"):
        expand_section({"vehicle": str(VEHICLE), "bounds": {"steering_ratio": [20.0, 14.0]}})
    with pytest.raises(StudyError, match="bushing_ratio_bounds"):
        expand_section({"vehicle": str(VEHICLE), "bushing_ratio_bounds": [1.5, 3.0]})
    sec = expand_section({"vehicle": str(VEHICLE)})
    with pytest.raises(KeyError, match="speed"):
        VehicleDesignSetup(sec, {"kind": "goal", "targets": {"speed": 1.0}, "weights": {}})
    with pytest.raises(ValueError, match="cannot normalize"):
        VehicleDesignSetup(sec, {"kind": "benchmark", "metrics": {"roll_gain": 0.0}})


# -- end to end ---------------------------------------------------------------------------------
def _si(name: str, value: float) -> float:
    units, si = DESIGN_VARIABLES[name].units, DESIGN_INPUTS[name][0]
    if units in (None, "deg/deg") or si is None:
        return value
    return float(convert_units(value, units, si))


def direct_final_metrics(result: dict) -> dict[str, float]:
    """Metrics of the component-level design, without the hierarchy's groups."""
    p = load_vehicle(result["reference"]["vehicle"]).model_inputs()
    for name, value in result["final"]["variables"].items():
        p[name] = np.array([_si(name, value)])
    deg = 180.0 / np.pi
    for axle, lv in result["level2"].items():
        susp = registry.suspensions().get(lv["suspension"])()
        P = np.array([[lv["hardpoints"][n] for n in susp.point_names]]) * 1e-3
        kin = susp.kinematics(P, np.array([0.0]), axle, np.array([0.0])).values
        links = np.array([[lv["bushings"][n] for n in susp.link_names()]]) * 1e3
        _, spring, tire = susp.reference_stiffness()
        wheel, status, _ = analyze_compliance(susp, P, links, np.array([spring * 1e3]),
                                              np.array([tire * 1e3]))
        assert status[0] == 0
        comp = axle_coefficients(wheel)  # per axle load: half the one-wheel values
        values = {f"roll_camber_{axle}": kin["roll_camber"][0],
                  f"roll_steer_{axle}": kin["roll_steer"][0],
                  f"roll_center_height_{axle}": kin["roll_center_height"][0],
                  f"lat_force_compliance_steer_{axle}": comp["lat_force_compliance_steer"][0],
                  f"lat_force_camber_compliance_{axle}": comp["lat_force_camber_compliance"][0],
                  f"aligning_torque_compliance_steer_{axle}":
                      comp["aligning_torque_compliance_steer"][0]}
        if axle == "front":
            values.update(anti_dive_angle_front=kin["anti_pitch_angle"][0],
                          kingpin_inclination=kin["kingpin_inclination"][0],
                          caster_angle=kin["caster_angle"][0],
                          scrub_radius=kin["scrub_radius"][0],
                          mechanical_trail=kin["mechanical_trail"][0])
        else:
            values["anti_squat_angle_rear"] = kin["anti_pitch_angle"][0]
        for name, value in values.items():  # SI already: rad, m, rad/N
            p[name] = np.array([float(value)])
        assert lv["responses"][f"lat_force_compliance_steer_{axle}"] == pytest.approx(
            comp["lat_force_compliance_steer"][0] * deg, rel=1e-9)
    out = evaluate(p)
    assert out["infeasible"][0] == 0
    return {k: float(out[k][0]) for k in result["final"]["metrics"]}


@pytest.mark.slow
def test_vehicle_hierarchy_end_to_end_bmw_targets(tmp_path):
    """Reference vehicle, BMW's targets, front axle redesigned, small GA budget.

    The reference hardpoints' compliances lie outside Table 22's bounds (docs/suspension.md),
    so the default bounds of those two coefficients are widened to contain them and the
    targets start at the reference components' coefficients: a consistent start that the GA
    then moves.
    """
    section = {
        "vehicle": str(VEHICLE),
        "ga": {"pop_size": 12, "max_generations": 2, "stall_generations": 2,
               "polish": "SLSQP", "polish_maxiter": 6},
        "level2": {"pop_size": 16, "max_generations": 1, "maxiter": 10},
        "atc": {"max_iter": 2, "initial_weight": 5.0},
    }
    folder = RunFolder(tmp_path / "run")
    lines: list[str] = []
    res = run_vehicle_design(section, BMW, seed=3, progress=lines.append, folder=folder)
    json.dumps(res)  # JSON-serializable as the contract says
    assert res["consistency"]["max_rel"] <= CONSISTENCY_TOL
    assert res["consistency"]["max_abs"] <= CONSISTENCY_TOL
    assert res["iterations"] == len(res["history"]) >= 1
    # the design moved: Eq. 5 at the (re-evaluated) final design is below the consistent
    # start (the reference components, since issue 13 the vehicle file itself: 0.0269)
    start = res["reference"]["component_design"]["objective"]
    assert start == res["reference"]["objective"]
    # the vehicle file and its components bottom-up are one car (the report's reference)
    assert start == pytest.approx(res["reference"]["vehicle_file"]["objective"], rel=1e-6)
    for name, value in res["reference"]["vehicle_file"]["variables"].items():
        assert res["reference"]["variables"][name] == pytest.approx(value, rel=1e-5), name
    assert res["final"]["objective"] < 0.9 * start
    assert res["model_evaluations"] > 0 and res["subproblem_solves"] == 3 * res["iterations"]
    # the final metrics are those of the component-level design
    direct = direct_final_metrics(res)
    for k, v in direct.items():
        assert res["final"]["metrics"][k] == pytest.approx(v, rel=1e-8, abs=1e-10), k
    # level-2 responses are the coefficients the final design carries
    for k, r in res["level2"]["front"]["responses"].items():
        assert res["final"]["variables"][k] == r
    assert set(res["level2"]["front"]["hardpoints"]) >= {"lower_outer", "upper_outer"}
    assert (tmp_path / "run" / "history.csv").read_text().startswith("iteration,")
    reader = om.CaseReader(str(tmp_path / "run" / "cases.sql"))
    cases = reader.list_cases("driver", out_stream=None)
    # the whole-model cases of the ATC, and between them every GA generation of its solves
    assert len([c for c in cases if "|GA." not in c]) == res["iterations"] + 1
    assert any("|GA.vehicle." in c for c in cases)
    assert any("|GA.kinematics_front." in c for c in cases)
    assert any("ATC iteration 1" in line for line in lines)


@pytest.mark.slow
def test_the_axle_partition_designs_the_car_it_reports(tmp_path):
    """``level2.partition: axle`` end to end (a comfort goal out of reach, which pulls the
    chassis): one element per axle returns one set of knuckle points, which move, and the
    final metrics are those of the component-level design analysed without the
    hierarchy."""
    section = {
        "vehicle": str(VEHICLE), "level2": {"partition": "axle", "pop_size": 16,
                                            "max_generations": 1, "maxiter": 10},
        "ga": {"pop_size": 12, "max_generations": 2, "stall_generations": 2,
               "polish": "SLSQP", "polish_maxiter": 6},
        "atc": {"max_iter": 2, "weight_step": 0.1},
    }
    comfort = {"kind": "goal", "targets": {"comfort": 5.0}, "weights": {"comfort": 1.0}}
    folder = RunFolder(tmp_path / "run")
    res = run_vehicle_design(section, comfort, seed=3, progress=lambda _: None, folder=folder)
    json.dumps(res)
    assert res["subproblem_solves"] == 2 * res["iterations"]  # vehicle, suspension_front
    lv = res["level2"]["front"]
    assert lv["hardpoint_copy_gap_mm"] == 0.0
    assert "hardpoints_front" not in res["consistency"]["per_variable"]
    assert set(res["consistency"]["per_variable"]) == {*KINEMATIC_IDS["front"],
                                                       *COMPLIANCE_IDS["front"]}
    for k, r in lv["responses"].items():  # the car reported is the components' car
        assert res["final"]["variables"][k] == r
    shift = max(np.linalg.norm(np.subtract(lv["hardpoints"][p], res["reference"]["hardpoints"][
        "front"][p])) for p in lv["hardpoints"])
    assert shift > 1.0  # mm: the knuckle points moved
    start = res["reference"]["component_design"]["objective"]
    assert res["final"]["objective"] < 0.9 * start
    direct = direct_final_metrics(res)
    for k, v in direct.items():
        assert res["final"]["metrics"][k] == pytest.approx(v, rel=1e-8, abs=1e-10), k
    reader = om.CaseReader(str(tmp_path / "run" / "cases.sql"))
    assert any("|GA.suspension_front." in c for c in reader.list_cases("driver",
                                                                       out_stream=None))
