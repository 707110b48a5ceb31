"""Analysis groups of the vehicle ATC hierarchy (dissertation §4.5, Figures 6 and 13).

The study builder (:mod:`mdo_handling.vehicle.design`) declares the hierarchy; this module
builds the OpenMDAO group of each element for a population of ``vec_size`` designs:

* :class:`VehicleElementGroup` (level 1): the subsystem-level variables (``subsystem``),
  the tire and steering components (their range checks), the vehicle-metrics group and the
  brand-scoring component, and the penalized objective.
* :class:`KinematicsElementGroup` (level 2, per axle): knuckle points -> hardpoints ->
  kinematic coefficients.
* :class:`ComplianceElementGroup` (level 2, per axle): knuckle points and bushing
  stiffnesses -> compliance coefficients.
* :class:`SuspensionElementGroup` (level 2, per axle, the ``axle`` partition): both
  components of an axle on one set of knuckle points.

Scaling of the links
--------------------
ATC compares targets and responses entry by entry (``c = t - r``), so every linked value is
dimensionless: a subsystem coefficient as ``value / scale`` with ``scale = |Table 10
value|`` (so ``c`` is the relative gap), and a knuckle point as its offset from the
reference divided by the packaging half-width (``u`` in [-1, 1]). :class:`AffineComp` maps
between the scaled and the physical values.

Infeasible designs
------------------
:class:`InfeasibilityPenaltyComp` replaces the objective of a design flagged infeasible by
any component (vehicle model, tire, steering, kinematics, compliance) or with a non-finite
objective by a fixed penalty, and counts such designs (per evaluation and in total).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import openmdao.api as om

from components.brand_scoring import BrandScoringComp
from components.steering import SteeringComp
from components.suspension_compliance import SuspensionComplianceComp
from components.suspension_hardpoints import HardpointAssemblyComp
from components.suspension_kinematics import SuspensionKinematicsComp
from components.tire import TireComp
from components.vehicle_metrics.components import VehicleMetricsGroup
from components.vehicle_metrics.parameters import DESIGN_INPUTS, SCENARIO_INPUTS, VEHICLE_INPUTS

INFEASIBLE_PENALTY = 1e3
"""Objective given to an infeasible design (far above any feasible objective, finite)."""

STEERING_INPUTS = ("steering_ratio", "mechanical_trail", "kingpin_inclination", "caster_angle",
                   "scrub_radius", "aligning_torque_compliance_steer_front", "pneumatic_trail",
                   "steering_wheel_inertia", "steering_column_damping", "steer_axis_inertia",
                   "steer_axis_damping", "lock_angle", "ackermann_fraction",
                   "tire_inflation_pressure", "parking_friction")
"""Subsystem variables that :class:`~components.steering.SteeringComp` reads."""

TIRE_INPUTS = ("tire_a3", "tire_a4", "relaxation_length", "pneumatic_trail",
               "combined_slip_exponent")
"""Subsystem variables that :class:`~components.tire.TireComp` reads."""

KINEMATIC_IDS = {
    "front": ("roll_camber_front", "roll_steer_front", "roll_center_height_front",
              "anti_dive_angle_front", "kingpin_inclination", "caster_angle", "scrub_radius",
              "mechanical_trail"),
    "rear": ("roll_camber_rear", "roll_steer_rear", "roll_center_height_rear",
             "anti_squat_angle_rear"),
}
"""Catalogue ids the kinematics element returns per axle (the eight kinematic variables of
§4.5; the rear axle's steer-axis geometry has no subsystem-level variable)."""

COMPLIANCE_IDS = {
    axle: (f"lat_force_compliance_steer_{axle}", f"lat_force_camber_compliance_{axle}",
           f"aligning_torque_compliance_steer_{axle}")
    for axle in ("front", "rear")
}
"""Catalogue ids the compliance element returns per axle (the three compliance variables
of §4.5)."""

RIGID_LINK = 1e8
"""Link stiffness (N/mm) at or above which a link is rigid and not a design variable."""


class AffineComp(om.ExplicitComponent):
    """``y = offset + scale * x`` for named arrays of a population (diagonal partials).

    Options
    -------
    vec_size : int
        Population size N.
    entries : sequence of tuple
        ``(input name, output name, shape, input units, output units, scale, offset,
        default input)``; ``scale`` and ``offset`` broadcast to ``shape``.
    """

    def initialize(self) -> None:
        self.options.declare("vec_size", default=1, types=int, lower=1)
        self.options.declare("entries", types=(list, tuple))

    def setup(self) -> None:
        n = self.options["vec_size"]
        self._maps = []
        for name_in, name_out, shape, u_in, u_out, scale, offset, default in \
                self.options["entries"]:
            shape = tuple(np.atleast_1d(shape)) if shape != () else ()
            full = (n, *shape)
            self.add_input(name_in, np.broadcast_to(np.asarray(default, float), full).copy(),
                           units=u_in)
            self.add_output(name_out, np.zeros(full), units=u_out)
            scale = np.broadcast_to(np.asarray(scale, float), shape)
            offset = np.broadcast_to(np.asarray(offset, float), shape)
            self._maps.append((name_in, name_out, scale, offset))
            idx = np.arange(int(np.prod(full)))
            self.declare_partials(name_out, name_in, rows=idx, cols=idx,
                                  val=np.broadcast_to(scale, full).ravel())

    def compute(self, inputs, outputs) -> None:
        for name_in, name_out, scale, offset in self._maps:
            outputs[name_out] = offset + scale * inputs[name_in]


class InfeasibilityPenaltyComp(om.ExplicitComponent):
    """The element objective with infeasible designs penalized, and their count.

    Options
    -------
    vec_size : int
        Population size N.
    flags : sequence of str
        Names of the (N,) inputs that are 1.0 where a component flags the design infeasible.
    penalty : float
        Objective of an infeasible design.

    Inputs: ``f`` (N,) (default 0: an element with no objective of its own) and the flags.
    Outputs: ``objective`` (N,), ``infeasible`` (N,), ``n_infeasible`` (1,). The attributes
    ``evaluated`` and ``infeasible_total`` count designs over every evaluation.
    """

    def initialize(self) -> None:
        self.options.declare("vec_size", default=1, types=int, lower=1)
        self.options.declare("flags", types=(list, tuple), default=())
        self.options.declare("penalty", default=INFEASIBLE_PENALTY, types=float)
        self.evaluated = 0
        self.infeasible_total = 0

    def setup(self) -> None:
        n = self.options["vec_size"]
        self.add_input("f", np.zeros(n))
        for name in self.options["flags"]:
            self.add_input(name, np.zeros(n))
        self.add_output("objective", np.zeros(n))
        self.add_output("infeasible", np.zeros(n))
        self.add_output("n_infeasible", 0.0)
        rows = np.arange(n)
        self.declare_partials("objective", "f", rows=rows, cols=rows)

    def _bad(self, inputs) -> np.ndarray:
        f = inputs["f"]
        bad = ~np.isfinite(np.real(f))
        for name in self.options["flags"]:
            bad |= np.real(inputs[name]) > 0.5
        return bad

    def compute(self, inputs, outputs) -> None:
        bad = self._bad(inputs)
        f = inputs["f"]
        outputs["objective"] = np.where(bad, self.options["penalty"], f)
        outputs["infeasible"] = bad.astype(float)
        outputs["n_infeasible"] = float(bad.sum())
        if not self.under_complex_step:
            self.evaluated += bad.size
            self.infeasible_total += int(bad.sum())

    def compute_partials(self, inputs, partials) -> None:
        partials["objective", "f"] = np.where(self._bad(inputs), 0.0, 1.0)


@dataclass
class VehicleElementSpec:
    """Everything the level-1 group needs (built by the study builder).

    Attributes
    ----------
    metrics : list
        Metric plugin objects for the vehicle-metrics group.
    scored : list
        Metric plugin objects the brand-scoring component uses.
    fixed : dict
        SI value of every vehicle-model input (vehicle, scenario and subsystem values
        of the vehicle file).
    local : dict
        ``{id: units}`` of the subsystem variables that are level-1 local design variables.
    targets : dict
        ``{id: (units, scale)}`` of the subsystem variables cascaded to level 2 (the
        input is ``value / scale``).
    objective : dict
        ``{"kind": "goal", "targets": (4,), "weights": (4,)}`` or ``{"kind": "benchmark",
        "benchmark": {id: value}, "weights": {id: u}}``.
    reference_metrics : dict
        Normalization values ``m_ref`` by metric id.
    steering : SteeringSystem or None
        The vehicle's steering-system plugin object (None: the present, manual model).
    """

    metrics: list[Any]
    scored: list[Any]
    fixed: dict[str, float]
    local: dict[str, str | None]
    targets: dict[str, tuple[str | None, float]]
    objective: dict[str, Any]
    reference_metrics: dict[str, float]
    penalty_comps: list[InfeasibilityPenaltyComp] = field(default_factory=list)
    steering: Any = None


def _catalogue_units(name: str) -> str | None:
    from mdo_handling.variables import DESIGN_VARIABLES

    units = DESIGN_VARIABLES[name].units
    return None if units == "deg/deg" else units


class VehicleElementGroup(om.Group):
    """Level 1: subsystem variables -> tire, steering, vehicle metrics -> brand scoring.

    Inputs a driver sets: ``subsystem.<id>`` for every local variable (catalogue units)
    and every target (``value / scale``); ``subsystem.<id>:value`` is the physical
    value. Objective: ``objective.objective`` (Eq. 5 or the
    benchmark deviation, infeasible designs penalized).
    """

    def initialize(self) -> None:
        self.options.declare("spec", types=VehicleElementSpec, recordable=False)
        self.options.declare("vec_size", default=1, types=int, lower=1)

    def setup(self) -> None:
        spec: VehicleElementSpec = self.options["spec"]
        n = self.options["vec_size"]
        from openmdao.utils.units import convert_units

        entries = []
        for name in DESIGN_INPUTS:
            si = DESIGN_INPUTS[name][0]
            if name in spec.targets:
                units, scale = spec.targets[name]
                ref = convert_units(spec.fixed[name], si, units) if units else spec.fixed[name]
                entries.append((name, f"{name}:value", (), None, units, scale, 0.0, ref / scale))
            else:
                units = spec.local.get(name, si)
                ref = convert_units(spec.fixed[name], si, units) if units else spec.fixed[name]
                entries.append((name, f"{name}:value", (), units, units, 1.0, 0.0, ref))
        self.add_subsystem("subsystem", AffineComp(vec_size=n, entries=entries))

        params = om.IndepVarComp()
        for name in (*VEHICLE_INPUTS, *SCENARIO_INPUTS):
            params.add_output(name, np.full(n, spec.fixed[name]), units=VEHICLE_INPUTS.get(
                name, SCENARIO_INPUTS.get(name, (None,)))[0])
        g = 9.80665
        fz = spec.fixed["mass_total"] * g * spec.fixed["cg_to_rear_axle"] / (
            2.0 * spec.fixed["wheelbase"])
        params.add_output("fz_front_wheel", np.full(n, fz), units="N")
        self.add_subsystem("vehicle_params", params)

        self.add_subsystem("tire", TireComp(vec_size=n))
        for name in TIRE_INPUTS:
            self.connect(f"subsystem.{name}:value", f"tire.{name}")
        self.connect("vehicle_params.speed", "tire.speed")
        self.add_subsystem("steering", SteeringComp(vec_size=n))
        for name in STEERING_INPUTS:
            self.connect(f"subsystem.{name}:value", f"steering.{name}")
        self.connect("vehicle_params.wheelbase", "steering.wheelbase")
        self.connect("vehicle_params.track_width", "steering.track")
        self.connect("vehicle_params.fz_front_wheel", "steering.fz_front_wheel")

        self.add_subsystem("vehicle", VehicleMetricsGroup(metrics=spec.metrics, vec_size=n,
                                                          raise_on_infeasible=False,
                                                          steering=spec.steering))
        for name in DESIGN_INPUTS:
            self.connect(f"subsystem.{name}:value", f"vehicle.{name}")
        for name in (*VEHICLE_INPUTS, *SCENARIO_INPUTS):
            self.connect(f"vehicle_params.{name}", f"vehicle.{name}")

        self.add_subsystem("brand", BrandScoringComp(metrics=spec.scored, vec_size=n))
        data = om.IndepVarComp()
        obj = spec.objective
        for m in spec.scored:
            self.connect(f"vehicle.{m.id}", f"brand.{m.id}")
            data.add_output(f"{m.id}_ref", spec.reference_metrics[m.id], units=m.units
                            if m.units != "unitless" else None)
            self.connect(f"objective_data.{m.id}_ref", f"brand.{m.id}_ref")
        if obj["kind"] == "goal":
            data.add_output("attribute_targets", np.asarray(obj["targets"], float))
            data.add_output("attribute_weights", np.asarray(obj["weights"], float))
            self.connect("objective_data.attribute_targets", "brand.attribute_targets")
            self.connect("objective_data.attribute_weights", "brand.attribute_weights")
            deviation = "brand.goal_deviation"
        else:
            for m in spec.scored:
                data.add_output(f"{m.id}_benchmark", obj["benchmark"].get(
                    m.id, spec.reference_metrics[m.id]), units=m.units
                    if m.units != "unitless" else None)
                self.connect(f"objective_data.{m.id}_benchmark", f"brand.{m.id}_benchmark")
            data.add_output("benchmark_weights", np.array(
                [obj["weights"].get(m.id, 0.0) for m in spec.scored], float))
            self.connect("objective_data.benchmark_weights", "brand.benchmark_weights")
            deviation = "brand.benchmark_deviation"
        self.add_subsystem("objective_data", data)

        flags = ("vehicle_infeasible", "tire_infeasible", "steering_infeasible")
        pen = self.add_subsystem("objective", InfeasibilityPenaltyComp(vec_size=n, flags=flags))
        spec.penalty_comps.append(pen)
        self.connect(deviation, "objective.f")
        self.connect("vehicle.infeasible", "objective.vehicle_infeasible")
        self.connect("tire.tire_infeasible", "objective.tire_infeasible")
        self.connect("steering.steering_infeasible", "objective.steering_infeasible")


@dataclass
class AxleElementSpec:
    """What a level-2 element group needs: the axle, its suspension type and scalings.

    Attributes
    ----------
    axle : str
        ``"front"`` or ``"rear"``.
    suspension : SuspensionType
        The suspension plugin instance.
    ids : tuple of str
        Catalogue ids returned (kinematic or compliance coefficients).
    scales : dict
        ``{id: scale}``: responses are returned as ``value / scale``.
    free_links : tuple of int
        Indices of the links whose bushing stiffness is a design variable (compliance).
    tire_vertical_stiffness : float, optional
        Tire radial stiffness (N/mm) of the compliance model: the vehicle's, so that the
        vehicle model and the compliance model see one tire (default: the plugin's).
    """

    axle: str
    suspension: Any
    ids: tuple[str, ...]
    scales: dict[str, float]
    free_links: tuple[int, ...] = ()
    tire_vertical_stiffness: float | None = None
    penalty_comps: list[InfeasibilityPenaltyComp] = field(default_factory=list)

    @property
    def half_width(self) -> np.ndarray:
        """Half-width (m) of the box ``u`` in [-1, 1] maps to, per coordinate, (D, 3).

        The packaging half-width less 1e-4 of it, so that a finite-difference step at
        ``u = 1`` stays inside the packaging box (which raises for a single design).
        """
        susp = self.suspension
        lo, hi = susp.packaging_bounds()
        idx = [susp.point_index(p) for p in susp.design_points()]
        return 0.5 * (hi[idx] - lo[idx]) * (1.0 - 1e-4)

    @property
    def reference_points(self) -> np.ndarray:
        """Reference design points (m), (D, 3)."""
        susp = self.suspension
        idx = [susp.point_index(p) for p in susp.design_points()]
        return susp.reference_hardpoints()[idx]


def _points_and_assembly(group: om.Group, spec: AxleElementSpec, n: int,
                         linked: bool = True) -> None:
    ref, half = spec.reference_points, spec.half_width
    d = ref.shape[0]
    group.add_subsystem("points", AffineComp(vec_size=n, entries=[
        ("u", "design_points", (d, 3), None, "m", half, ref, 0.0)]), promotes_inputs=["u"])
    if linked:
        # The element's copy of the linking variable, returned to the parent as a response.
        group.add_subsystem("link", AffineComp(vec_size=n, entries=[
            ("u", "u_copy", (d, 3), None, None, 1.0, 0.0, 0.0)]), promotes_inputs=["u"])
    group.add_subsystem("assembly", HardpointAssemblyComp(suspension=spec.suspension,
                                                          vec_size=n))
    group.connect("points.design_points", "assembly.design_points")


def _responses(group: om.Group, spec: AxleElementSpec, n: int, sources: Mapping[str, str],
               units: Mapping[str, str | None]) -> None:
    """Scaled responses ``responses.<id>`` of ``sources`` (``{id: analysis subsystem}``)."""
    entries = [(f"{id_}:value", id_, (), units[id_], None, 1.0 / spec.scales[id_], 0.0, 0.0)
               for id_ in spec.ids]
    group.add_subsystem("responses", AffineComp(vec_size=n, entries=entries))
    for id_ in spec.ids:
        group.connect(f"{sources[id_]}.{id_}", f"responses.{id_}:value")


def _finite_difference_if_single(group: om.Group, n: int) -> None:
    """Let a one-design level-2 group's derivatives be taken by finite differences.

    A gradient sub-solver needs the derivatives of the coefficients with respect to the
    12-18 scaled knuckle coordinates. The components' own partials are exact (complex step
    of every output, bump and roll curves included: about 3 s per design on the shared
    machine), while forward differences of the whole group cost one evaluation per design
    variable (about 0.07 s each) and are accurate to about 1e-6 relative here (the
    coefficients are closed-form functions of the hardpoints, steps of 1e-6 packaging
    half-widths). Populations (the GA) take no derivatives, so nothing changes for them.
    """
    if n == 1:
        group.approx_totals(method="fd", step=1e-6, form="forward")


class _AxleElementGroup(om.Group):
    """A level-2 element of one axle: options ``spec`` (:class:`AxleElementSpec`) and
    ``vec_size`` (population size)."""

    def initialize(self) -> None:
        self.options.declare("spec", types=AxleElementSpec, recordable=False)
        self.options.declare("vec_size", default=1, types=int, lower=1)


class KinematicsElementGroup(_AxleElementGroup):
    """Level 2, kinematics: knuckle points ``u`` -> hardpoints -> kinematic coefficients.

    Inputs a driver sets: ``u`` (D, 3), the scaled offsets of the design points (promoted
    to ``points`` and ``link``); the element's copy of this linking variable is returned at
    ``link.u_copy``. Responses:
    ``responses.<id>`` (value / scale). Objective: ``objective.objective`` (0, or the
    penalty of an infeasible geometry).
    """

    def setup(self) -> None:
        spec: AxleElementSpec = self.options["spec"]
        n, axle = self.options["vec_size"], spec.axle
        _points_and_assembly(self, spec, n)
        self.add_subsystem("kinematics", SuspensionKinematicsComp(
            suspension=spec.suspension, vec_size=n, axle=axle))
        self.connect("assembly.hardpoints", "kinematics.hardpoints")
        _responses_and_penalty(self, spec, n, "kinematics")


def _responses_and_penalty(group: om.Group, spec: AxleElementSpec, n: int,
                           sources: str | Mapping[str, str]) -> None:
    """Add the scaled responses and the infeasibility penalty objective of the analyses.

    ``sources`` names the analysis subsystem every id of ``spec.ids`` is read from: one name
    for all, or ``{id: name}``. The penalty reads the infeasibility flag of each analysis
    named.
    """
    units = {id_: _catalogue_units(id_) for id_ in spec.ids}
    if isinstance(sources, str):
        sources = dict.fromkeys(spec.ids, sources)
    _responses(group, spec, n, sources, units)
    analyses = tuple(dict.fromkeys(sources[id_] for id_ in spec.ids))
    flags = tuple(f"{analysis}_infeasible" for analysis in analyses)
    pen = group.add_subsystem("objective", InfeasibilityPenaltyComp(vec_size=n, flags=flags))
    _finite_difference_if_single(group, n)
    spec.penalty_comps.append(pen)
    for analysis, flag in zip(analyses, flags, strict=True):
        group.connect(f"{analysis}.{flag}_{spec.axle}", f"objective.{flag}")


def _add_compliance(group: om.Group, spec: AxleElementSpec, n: int) -> None:
    """Bushings (``bushings.ratio``) and the compliance component on ``assembly``."""
    links = spec.suspension.reference_stiffness()[0]
    group.add_subsystem("bushings", BushingComp(vec_size=n, reference=links,
                                                free=spec.free_links))
    group.add_subsystem("compliance", SuspensionComplianceComp(
        suspension=spec.suspension, vec_size=n, axle=spec.axle))
    if spec.tire_vertical_stiffness is not None:
        group.set_input_defaults("compliance.tire_vertical_stiffness",
                                 np.full(n, spec.tire_vertical_stiffness), units="N/mm")
    group.connect("assembly.hardpoints", "compliance.hardpoints")
    group.connect("bushings.link_stiffness", "compliance.link_stiffness")


class ComplianceElementGroup(_AxleElementGroup):
    """Level 2, compliance: knuckle points and bushings -> compliance coefficients.

    Inputs a driver sets: ``u`` (as :class:`KinematicsElementGroup`) and
    ``bushings.ratio`` (F,), the free links' bushing stiffness over the reference.
    Responses: ``responses.<id>`` (value / scale). Objective: ``objective.objective``.
    """

    def setup(self) -> None:
        spec: AxleElementSpec = self.options["spec"]
        n = self.options["vec_size"]
        _points_and_assembly(self, spec, n)
        _add_compliance(self, spec, n)
        _responses_and_penalty(self, spec, n, "compliance")


class SuspensionElementGroup(_AxleElementGroup):
    """Level 2, one axle's whole suspension: knuckle points and bushings -> kinematic and
    compliance coefficients.

    The ``axle`` partition of level 2 (``design.level2.partition``): the kinematics and
    compliance components of an axle read the knuckle points of one element, so the points
    are local variables, not a linking variable coordinated through level 1. Inputs a
    driver sets: ``u`` (D, 3) and ``bushings.ratio`` (F,). Responses ``responses.<id>``
    (value / scale) for the ids of ``spec`` (kinematic and compliance). Objective:
    ``objective.objective`` (0, or the penalty of a design either component flags).
    """

    def setup(self) -> None:
        spec: AxleElementSpec = self.options["spec"]
        n, axle = self.options["vec_size"], spec.axle
        _points_and_assembly(self, spec, n, linked=False)
        self.add_subsystem("kinematics", SuspensionKinematicsComp(
            suspension=spec.suspension, vec_size=n, axle=axle))
        self.connect("assembly.hardpoints", "kinematics.hardpoints")
        _add_compliance(self, spec, n)
        kinematic = set(KINEMATIC_IDS[axle])  # the rest (compliances, wheel rate): compliance
        _responses_and_penalty(self, spec, n, {
            id_: "kinematics" if id_ in kinematic else "compliance" for id_ in spec.ids})


class BushingComp(om.ExplicitComponent):
    """Link stiffness (N, 5) from the free links' ratios to the reference (N, F).

    ``k_i = ratio_i * k_ref,i`` for the free links, ``k_ref,i`` for the others (rigid
    links, e.g. a 1.0E+09 N/mm tie rod, Table 11).
    """

    def initialize(self) -> None:
        self.options.declare("vec_size", default=1, types=int, lower=1)
        self.options.declare("reference", types=np.ndarray, desc="reference stiffness (5,)")
        self.options.declare("free", types=(tuple, list), desc="indices of the free links")

    def setup(self) -> None:
        n = self.options["vec_size"]
        ref = np.asarray(self.options["reference"], float)
        free = np.asarray(self.options["free"], int)
        self.add_input("ratio", np.ones((n, free.size)))
        self.add_output("link_stiffness", np.broadcast_to(ref, (n, ref.size)).copy(),
                        units="N/mm")
        rows = (np.arange(n)[:, None] * ref.size + free[None, :]).ravel()
        cols = np.arange(n * free.size)
        self.declare_partials("link_stiffness", "ratio", rows=rows, cols=cols,
                              val=np.tile(ref[free], n))
        self._ref, self._free = ref, free

    def compute(self, inputs, outputs) -> None:
        n = self.options["vec_size"]
        k = np.broadcast_to(self._ref, (n, self._ref.size)).astype(inputs["ratio"].dtype)
        k[:, self._free] = inputs["ratio"] * self._ref[self._free]
        outputs["link_stiffness"] = k


def free_links(suspension: Any) -> tuple[int, ...]:
    """Indices of the links of ``suspension`` whose bushings are design variables."""
    links, _, _ = suspension.reference_stiffness()
    return tuple(int(i) for i in np.flatnonzero(links < RIGID_LINK))


def point_names(suspension: Any) -> Sequence[str]:
    """The design (knuckle) points of ``suspension``, in design-variable order."""
    return tuple(suspension.design_points())
