"""The vehicle design run: two-level ATC over the vehicle and its suspension components.

The hierarchy of the dissertation (§3.1, §4.5, Figures 6 and 13), declared as data on the
generic ATC driver (:mod:`mdo_handling.atc`):

* **Level 1, ``vehicle``**: the free subsystem-level variables (tire, steering, suspension)
  are design variables; the tire and steering components (range checks), the
  vehicle-metrics group and the brand-scoring component give the objective: weighted goal
  programming on the attributes (Eq. 5) or benchmark matching on normalized metric
  differences (case study 4). The kinematic and compliance coefficients of every
  redesigned axle are *targets* for level 2, and so are its knuckle points (the linking
  variable of the two level-2 elements, a pure coordination variable at level 1).
* **Level 2, per redesigned axle**: ``kinematics_<axle>`` (knuckle points -> hardpoints ->
  the eight (front) or four (rear) kinematic coefficients) and ``compliance_<axle>``
  (knuckle points and bushing stiffnesses -> the three compliance coefficients). Each
  holds its own copy of the knuckle points and returns it; both copies are tied to the
  same level-1 target (DESIGN.md §5). With ``design.level2.partition: axle`` one element
  per axle, ``suspension_<axle>``, holds both components on one set of knuckle points
  (local variables, no ``hp_<axle>`` target).

The model is one OpenMDAO Problem (:class:`~mdo_handling.atc.ATCModel`): ``level1.vehicle``
and ``level2.kinematics_front``, ``level2.compliance_front``, ... with the six subsystem
components inside (tire, steering, vehicle metrics and brand scoring at level 1;
kinematics and compliance at level 2). The tire and steering components sit beside the
vehicle-metrics group and read the same subsystem variables: the vehicle-metrics group
evaluates the same tire (B.31) and steering (A.1, Ackermann) functions internally, so the
two components contribute their range checks (infeasibility flags) and the tire and
steering properties of the design, not inputs of the metrics group.

Links compare scaled values (``value / max(|Table 10 value|, |reference-component value|)``:
the rear compliance steer of the reference hardpoints is 50 times Table 10's; knuckle points
as offsets over the packaging half-width), so consistency ``c`` is a relative gap. After the
run the final design is re-evaluated from the component level: the kinematics and compliance
of each redesigned axle at the kinematics element's knuckle points and the compliance element's
bushings, substituted for the level-1 targets, then the vehicle metrics.

Hardpoints are reported in **mm** (ISO 8855 axle axes of the suspension plugin: x forward
from the wheel centre, y left from the vehicle centreline, z up from the ground), bushing
stiffnesses in N/mm.
"""

from __future__ import annotations

import contextlib
import time
import warnings
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import openmdao.api as om

import components.units  # noqa: F401  (registers the unit G)
from components.brand_scoring import ATTRIBUTES
from components.vehicle_metrics.parameters import DESIGN_INPUTS
from mdo_handling.atc import (
    ATCDriver,
    ATCModel,
    BlockSubSolver,
    Element,
    GASubSolver,
    GradientSubSolver,
    Hierarchy,
    Link,
    Response,
    SubSolver,
    Variable,
)
from mdo_handling.atc import settings as atc_settings
from mdo_handling.atc.history import LinkColumns
from mdo_handling.om_reports import problem_reports
from mdo_handling.parallel.execution import problem_comm
from mdo_handling.study import StudyError
from mdo_handling.study import schema as s
from mdo_handling.study.design_section import (
    AXLES,
    CASE_STUDY_1_FREE,
    DESIGN_SECTION,
    OBJECTIVE_BUILDERS,
    _is_expanded,
    expand_section,
    register_objective,
)
from mdo_handling.variables import DESIGN_VARIABLES
from mdo_handling.vehicle.elements import (
    COMPLIANCE_IDS,
    KINEMATIC_IDS,
    AxleElementSpec,
    ComplianceElementGroup,
    KinematicsElementGroup,
    SuspensionElementGroup,
    VehicleElementGroup,
    VehicleElementSpec,
    free_links,
)

__all__ = [
    "AXLES",
    "CASE_STUDY_1_FREE",
    "DESIGN_SECTION",
    "VehicleDesignSetup",
    "expand_section",
    "register_objective",
    "run_vehicle_design",
    "study_problem",
]


def study_problem(study: Any, seed: int | None = None) -> om.Problem:
    """The vehicle-design Problem (set up, not run) of a study with a ``design`` section.

    The objective comes from the kind's registered builder; a kind without one gets a
    goal objective with zero weights (the same model structure).
    """
    if "design" not in study.data:
        raise StudyError([s.Problem(str(study.file), None, "design",
                                    f"study kind {study.kind!r} has no 'design' section: it "
                                    "does not build the vehicle hierarchy")])
    builder = OBJECTIVE_BUILDERS.get(study.kind)
    objective = (builder(study) if builder is not None else
                 {"kind": "goal", "targets": {}, "weights": {}})
    objective = {k: v for k, v in objective.items() if k in ("kind", "targets", "weights",
                                                             "metrics")}
    setup = VehicleDesignSetup(study.data["design"], objective)
    return setup.problem(seed=study.seed if seed is None else seed)


@contextlib.contextmanager
def _quiet_unitless():
    """Silence OpenMDAO's notice that a 'unitless' input takes an output without units.

    The metric plugins declare dimensionless metrics as ``unitless`` and the vehicle model
    as ``None``; the two are the same quantity.
    """
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*with units of 'unitless' is connected")
        yield


def _units(name: str) -> str | None:
    units = DESIGN_VARIABLES[name].units
    return None if units == "deg/deg" else units


def _catalogue_value(vehicle, name: str) -> float:
    """The vehicle file's value of subsystem variable ``name`` in the catalogue's units."""
    return float(vehicle.values[name])


def recentred_bounds(lower: float, upper: float, table10: float, realized: float
                     ) -> tuple[float, float]:
    """Table 22's bounds widened to hold their band about Table 10 moved onto ``realized``.

    Table 22 gives each coefficient a band about its Table 10 value (e.g. -50 %/+50 % for the
    compliance steer, -20 %/+20 % for the camber compliance). Our compliance model of the
    reference hardpoints and bushings does not reproduce Table 10's compliances
    (docs/suspension.md), so that band may exclude the realizable reference design. The same
    relative band is laid about the reference components' value ``realized``
    (``realized + (bound - table10) |realized / table10|``, sign-agnostic) and the union with
    Table 22's bounds returned; a value inside Table 22's bounds leaves them unchanged (the
    kinematic coefficients, which the reference hardpoints reproduce exactly). With a zero
    Table 10 value the band is shifted, not scaled.
    """
    if lower <= realized <= upper:
        return (lower, upper)
    factor = abs(realized / table10) if table10 != 0.0 else 1.0
    lo = realized + (lower - table10) * factor
    hi = realized + (upper - table10) * factor
    return (float(min(lower, lo)), float(max(upper, hi)))


class _ProgressATCDriver(ATCDriver):
    """The ATC driver with its progress lines sent to a callable."""

    progress_callback: Callable[[str], Any] | None = None

    def _log(self, text: str) -> None:
        if self.progress_callback is not None:
            self.progress_callback(text)


class VehicleDesignSetup:
    """The hierarchy, element specifications and scalings of one vehicle design run.

    Parameters
    ----------
    section : mapping
        An expanded ``design`` section.
    objective : mapping
        ``{"kind": "goal", "targets": {attr: y}, "weights": {attr: w}}`` or
        ``{"kind": "benchmark", "metrics": {id: value}, "weights": {id: u}}``.
    """

    def __init__(self, section: Mapping[str, Any], objective: Mapping[str, Any]) -> None:
        from mdo_handling import registry
        from mdo_handling.registry import metric_definitions
        from mdo_handling.vehicle import load_vehicle

        self.section = section
        self._evaluation_problems: dict[str, om.Problem] = {}  # of evaluate_vehicle
        self.vehicle = load_vehicle(section["vehicle"])
        self.metrics = metric_definitions(with_attributes_only=False)
        self.metric_units = {m.id: (None if m.units == "unitless" else m.units)
                             for m in self.metrics}
        self.axles = list(dict.fromkeys(section["redesigned_axles"]))
        self.suspensions = {}
        reg = registry.suspensions()
        for axle in self.axles:
            name = section["suspensions"].get(axle) or self.vehicle.suspensions[axle]
            susp = reg.get(name)()
            if susp.axle != axle:
                raise StudyError([s.Problem("design section", None, f"design.suspensions.{axle}",
                                            f"suspension type {name!r} is a {susp.axle} "
                                            f"suspension, not {axle}")])
            points = section["movable_points"].get(axle)
            if points:
                for p in points:
                    susp.point_index(p)
                susp.design_points = (lambda pts=tuple(points): pts)
            if axle in section["packaging"]:
                susp.packaging_mm = float(section["packaging"][axle])
            self.suspensions[axle] = susp
        self.si = self.vehicle.model_inputs()
        self.fixed = {k: float(v[0]) for k, v in self.si.items()}
        # one tire: the compliance elements use the vehicle file's radial stiffness (N/mm)
        self.tire_stiffness = self.fixed["tire_vertical_stiffness"] * 1e-3
        self._bounds()
        self._objective(objective)
        self._elements()

    # -- variables -------------------------------------------------------------------------
    def _bounds(self) -> None:
        sec = self.section
        cascaded = [i for axle in self.axles for i in (*KINEMATIC_IDS[axle],
                                                        *COMPLIANCE_IDS[axle])]
        self.cascaded = cascaded
        free = list(dict.fromkeys([*sec["free_variables"], *cascaded]))
        unused = [v for v in free if v not in DESIGN_INPUTS]
        if unused:
            raise StudyError([s.Problem("design section", None, "design.free_variables",
                                        f"variables {unused} are not inputs of the vehicle "
                                        "model")])
        self.free = free
        self.bounds: dict[str, tuple[float, float]] = {}
        problems = []
        for name in free:
            var = DESIGN_VARIABLES[name]
            lo, hi = sec["bounds"].get(name, (var.lower, var.upper))[:2]
            if not lo < hi:
                problems.append(s.Problem("design section", None, f"design.bounds.{name}",
                                          f"lower {lo} must be below upper {hi}"))
            self.bounds[name] = (float(lo), float(hi))
        for name in sec["bounds"]:
            if name not in DESIGN_VARIABLES:
                problems.append(s.Problem("design section", None, f"design.bounds.{name}",
                                          f"unknown variable {name!r}"))
        lo_r, hi_r = sec["bushing_ratio_bounds"][:2]
        if not lo_r <= 1.0 <= hi_r:
            problems.append(s.Problem("design section", None, "design.bushing_ratio_bounds",
                                      f"[{lo_r}, {hi_r}] must contain 1 (the reference "
                                      "bushings)"))
        if problems:
            raise StudyError(problems)
        self.scale = {name: abs(DESIGN_VARIABLES[name].default) for name in cascaded}
        self.reference_values = {name: _catalogue_value(self.vehicle, name)
                                 for name in DESIGN_VARIABLES if name in DESIGN_INPUTS}
        self.reference_components = {axle: self._reference_components(axle)
                                     for axle in self.axles}
        self.widened_bounds: dict[str, dict[str, list[float]]] = {}
        recentre = sec["coefficient_bounds"] == "recentred"
        for axle in self.axles:
            for name, value in self.reference_components[axle]["values"].items():
                # Links compare values scaled by their magnitude: |Table 10 value|, or the
                # reference components' value where that is larger (the rear compliance
                # steer is 50 times Table 10's), so c is a relative gap of what is realized.
                self.scale[name] = max(self.scale[name], abs(value))
                if not recentre or name in sec["bounds"]:
                    continue
                lo, hi = self.bounds[name]
                new = recentred_bounds(lo, hi, DESIGN_VARIABLES[name].default, value)
                if new != (lo, hi):
                    self.bounds[name] = new
                    self.widened_bounds[name] = {"table22": [lo, hi], "used": list(new),
                                                 "reference_components": value}

    def _objective(self, objective: Mapping[str, Any]) -> None:
        kind = objective.get("kind")
        self.reference_metrics = self.evaluate_vehicle(self.reference_values, scored=False)[
            "metrics"]
        self.scored = [m for m in self.metrics
                       if m.attributes and self.reference_metrics.get(m.id, 0.0) != 0.0]
        if kind == "goal":
            targets, weights = objective.get("targets", {}), objective.get("weights", {})
            unknown = sorted((set(targets) | set(weights)) - set(ATTRIBUTES))
            if unknown:
                raise KeyError(f"objective: unknown attribute(s) {unknown}; known: "
                               f"{', '.join(ATTRIBUTES)}")
            self.objective = {"kind": "goal",
                              "targets": [float(targets.get(a, 0.0)) for a in ATTRIBUTES],
                              "weights": [float(weights.get(a, 0.0)) for a in ATTRIBUTES]}
        elif kind == "benchmark":
            bench = dict(objective.get("metrics", {}))
            ids = {m.id for m in self.scored}
            unknown = sorted(set(bench) - ids)
            if unknown:
                raise KeyError(f"objective: metric(s) {unknown} cannot be matched (known, "
                               f"scored metrics: {', '.join(sorted(ids))})")
            zero = [k for k, v in bench.items() if v == 0.0]
            if zero:
                raise ValueError(f"objective: benchmark value 0 of {zero} cannot normalize "
                                 "the difference")
            weights = dict(objective.get("weights", {}))
            self.objective = {"kind": "benchmark", "benchmark": bench,
                              "weights": {k: float(weights.get(k, 1.0)) for k in bench}}
        else:
            raise ValueError(f"objective kind must be 'goal' or 'benchmark', got {kind!r}")

    def _vehicle_spec(self, targets: Mapping[str, tuple[str | None, float]],
                      local: Mapping[str, str | None]) -> VehicleElementSpec:
        return VehicleElementSpec(
            metrics=self.metrics, scored=getattr(self, "scored", []) or self.metrics_scored_all,
            fixed=self.fixed, local=dict(local), targets=dict(targets),
            objective=getattr(self, "objective", {"kind": "goal", "targets": [0.0] * 4,
                                                  "weights": [0.0] * 4}),
            reference_metrics=getattr(self, "reference_metrics", None)
            or {m.id: m.reference_value for m in self.metrics},
            steering=self.vehicle.steering_system())

    @property
    def metrics_scored_all(self) -> list[Any]:
        """Metrics with attributes (used before the reference is known)."""
        return [m for m in self.metrics if m.attributes]

    # -- the hierarchy ----------------------------------------------------------------------
    def _elements(self) -> None:
        local = [n for n in self.free if n not in self.cascaded]
        self.local = local
        lo_hi = self.bounds
        local_vars = []
        for name in local:
            lo, hi = lo_hi[name]
            x0 = float(np.clip(self.reference_values[name], lo, hi))
            local_vars.append(Variable(name, lo, hi, x0, units=_units(name),
                                       path=f"subsystem.{name}"))
        start = dict(self.reference_values)
        if self.section["initial_targets"] == "components":
            for axle in self.axles:
                start.update(self.reference_components[axle]["values"])
        targets = []
        for name in self.cascaded:
            lo, hi = sorted(np.array(lo_hi[name]) / self.scale[name])
            x0 = float(np.clip(start[name] / self.scale[name], lo, hi))
            targets.append(Variable(name, float(lo), float(hi), x0, path=f"subsystem.{name}"))
        self.axle_specs: dict[str, dict[str, AxleElementSpec]] = {}
        elements, links = [], []
        lo_r, hi_r = self.section["bushing_ratio_bounds"][:2]
        joint = self.section["level2"]["partition"] == "axle"
        for axle in self.axles:
            susp = self.suspensions[axle]
            d = len(susp.design_points())
            self.axle_specs[axle] = self._axle_specs(axle)
            kin, comp = self.axle_specs[axle]["kinematics"], self.axle_specs[axle]["compliance"]
            u = Variable("u", -1.0, 1.0, 0.0, shape=(d, 3), path="u")
            nf = len(comp.free_links)
            bushings = Variable("bushings", lo_r, hi_r, 1.0, shape=nf, path="bushings.ratio")
            if joint:
                both = self.axle_specs[axle]["suspension"]
                elements.append(Element(
                    f"suspension_{axle}", 2, lambda n, spec=both: SuspensionElementGroup(
                        spec=spec, vec_size=n), parent="vehicle", local_vars=[u, bushings],
                    responses=[Response(i, path=f"responses.{i}") for i in both.ids],
                    objective="objective.objective"))
                links += [Link("vehicle", i, f"suspension_{axle}", i) for i in both.ids]
                continue
            targets.append(Variable(f"hp_{axle}", -1.0, 1.0, 0.0, shape=(d, 3)))
            hp = Response("hp", path="link.u_copy", shape=(d, 3))
            elements.append(Element(
                f"kinematics_{axle}", 2, lambda n, spec=kin: KinematicsElementGroup(
                    spec=spec, vec_size=n), parent="vehicle", local_vars=[u],
                responses=[*(Response(i, path=f"responses.{i}") for i in kin.ids), hp],
                objective="objective.objective"))
            elements.append(Element(
                f"compliance_{axle}", 2, lambda n, spec=comp: ComplianceElementGroup(
                    spec=spec, vec_size=n), parent="vehicle",
                local_vars=[u, bushings],
                responses=[*(Response(i, path=f"responses.{i}") for i in comp.ids), hp],
                objective="objective.objective"))
            for kind, spec in (("kinematics", kin), ("compliance", comp)):
                links += [Link("vehicle", i, f"{kind}_{axle}", i) for i in spec.ids]
                links.append(Link("vehicle", f"hp_{axle}", f"{kind}_{axle}", "hp"))
        self.vehicle_spec = self._vehicle_spec(
            {n: (_units(n), self.scale[n]) for n in self.cascaded},
            {n: _units(n) for n in local})
        top = Element("vehicle", 1, lambda n: VehicleElementGroup(spec=self.vehicle_spec,
                                                                  vec_size=n),
                      local_vars=local_vars, targets=targets, objective="objective.objective")
        self.hierarchy = Hierarchy([top, *elements], links)

    def history_columns(self) -> dict[str, LinkColumns]:
        """How ``history.csv`` shows each link: physical units, readable names.

        A cascaded coefficient is ``value / scale`` in the ATC, written as the value in its
        catalogue units (``roll steer front (deg/deg)``); a knuckle point's copy ``u`` is
        written as its coordinates in mm (reference + packaging half-width times ``u``),
        one column per point and axis (``kinematics front lower ball joint x (mm)``).
        """
        out: dict[str, LinkColumns] = {}
        for link in self.hierarchy.links:
            if link.response != "hp":
                out[link.name] = LinkColumns(  # the catalogue's units (deg/deg, not None)
                    link.response.replace("_", " "), DESIGN_VARIABLES[link.response].units,
                    self.scale[link.response])
                continue
            kind, axle = link.child.split("_", 1)
            spec = self.axle_specs[axle][kind]
            points = spec.suspension.design_points()
            labels = [f"{kind} {axle} {p.replace('_', ' ')} {c}" for p in points
                      for c in "xyz"]
            out[link.name] = LinkColumns(labels, "mm", spec.half_width * 1e3,
                                         spec.reference_points * 1e3)
        return out

    def _axle_specs(self, axle: str) -> dict[str, AxleElementSpec]:
        """The element specifications of ``axle``: ``kinematics``, ``compliance`` (the
        ``split`` partition) and ``suspension`` (both components, the ``axle`` partition)."""
        susp = self.suspensions[axle]

        def spec(ids: tuple[str, ...]) -> AxleElementSpec:
            return AxleElementSpec(axle, susp, ids, {i: self.scale[i] for i in ids},
                                   free_links=free_links(susp),
                                   tire_vertical_stiffness=self.tire_stiffness)

        return {"kinematics": spec(KINEMATIC_IDS[axle]),
                "compliance": spec(COMPLIANCE_IDS[axle]),
                "suspension": spec((*KINEMATIC_IDS[axle], *COMPLIANCE_IDS[axle]))}

    def _reference_components(self, axle: str) -> dict[str, Any]:
        """Coefficients of the suspension plugin's reference hardpoints and bushings."""
        specs = self._axle_specs(axle)
        d = len(self.suspensions[axle].design_points())
        return self.evaluate_axle(axle, np.zeros((d, 3)),
                                  np.ones(len(specs["compliance"].free_links)), specs=specs)

    def penalty_comps(self) -> list[Any]:
        """Every infeasibility-penalty component built so far (all problems)."""
        comps = list(self.vehicle_spec.penalty_comps)
        for specs in self.axle_specs.values():
            for spec in specs.values():
                comps += spec.penalty_comps
        return comps

    # -- stand-alone evaluations ------------------------------------------------------------
    def evaluate_vehicle(self, values: Mapping[str, float], scored: bool = True
                         ) -> dict[str, Any]:
        """Vehicle metrics, attributes and objective of subsystem ``values`` (catalogue units).

        Runs the level-1 analysis group (tire, steering, vehicle metrics, brand scoring) for
        one design. Absent variables take the vehicle file's values.
        """
        names = [n for n in DESIGN_VARIABLES if n in DESIGN_INPUTS]
        prob = self._evaluation_problem(names, scored)
        for n in names:
            prob.set_val(f"vehicle.subsystem.{n}", values.get(n, self.reference_values[n]),
                         units=_units(n))
        prob.run_model()
        metrics = {m.id: float(prob.get_val(f"vehicle.vehicle.{m.id}",
                                            units=self.metric_units[m.id])[0])
                   for m in self.metrics}
        attrs = {a: float(prob.get_val(f"vehicle.brand.{a}")[0]) for a in ATTRIBUTES}
        return {"metrics": metrics, "attributes": attrs,
                "objective": float(prob.get_val("vehicle.objective.objective")[0]),
                "infeasible": bool(prob.get_val("vehicle.objective.infeasible")[0] > 0.5)}

    def _evaluation_problem(self, names: list[str], scored: bool) -> om.Problem:
        """The one-design level-1 analysis problem of :meth:`evaluate_vehicle`.

        Set up once per content of its specification (the scored metrics, the objective,
        the reference metrics and the fixed values) and reused: every call sets all of
        ``names`` before it runs, so a reused problem gives the same values as a new one.
        """
        spec = self._vehicle_spec({}, {n: _units(n) for n in names})
        if not scored:
            spec.scored = self.metrics_scored_all
        key = repr((tuple(m.id for m in spec.scored), spec.objective, spec.reference_metrics,
                    spec.fixed))
        cache = self._evaluation_problems
        if key not in cache:
            prob = om.Problem(reports=problem_reports(), comm=problem_comm())
            prob.model.add_subsystem("vehicle", VehicleElementGroup(spec=spec, vec_size=1))
            with _quiet_unitless():
                prob.setup()
                prob.final_setup()
            cache[key] = prob
        return cache[key]

    def evaluate_axle(self, axle: str, u: np.ndarray, bushings: np.ndarray,
                      specs: Mapping[str, AxleElementSpec] | None = None) -> dict[str, Any]:
        """Kinematic and compliance coefficients of one component-level design of ``axle``.

        Parameters
        ----------
        u : (D, 3)
            Scaled offsets of the knuckle points (one set, used by both components).
        bushings : (F,)
            Free links' bushing stiffness over the reference.
        specs : mapping, optional
            The axle's element specifications (default: those of the hierarchy).
        """
        specs = self.axle_specs[axle] if specs is None else specs
        prob = om.Problem(reports=problem_reports(),
                          comm=problem_comm())
        prob.model.add_subsystem("kin", KinematicsElementGroup(spec=specs["kinematics"]))
        prob.model.add_subsystem("comp", ComplianceElementGroup(spec=specs["compliance"]))
        prob.setup()
        prob.set_val("kin.u", np.asarray(u)[None])
        prob.set_val("comp.u", np.asarray(u)[None])
        prob.set_val("comp.bushings.ratio", np.asarray(bushings)[None])
        prob.run_model()
        values = {i: float(prob.get_val(f"kin.kinematics.{i}", units=_units(i))[0])
                  for i in specs["kinematics"].ids}
        values.update({i: float(prob.get_val(f"comp.compliance.{i}", units=_units(i))[0])
                       for i in specs["compliance"].ids})
        susp = self.suspensions[axle]
        hard = prob.get_val("kin.assembly.hardpoints", units="mm")[0]
        links = prob.get_val("comp.bushings.link_stiffness", units="N/mm")[0]
        return {"values": values,
                "hardpoints": {p: [float(x) for x in hard[i]]
                               for i, p in enumerate(susp.point_names)},
                "bushings": {n: float(links[i]) for i, n in enumerate(susp.link_names())}}

    # -- the problem --------------------------------------------------------------------------
    def problem(self, seed: int = 0, folder: Any = None,
                progress: Callable[[str], Any] | None = None) -> om.Problem:
        """The whole hierarchy as one Problem with its configured ATC driver (set up)."""
        sec = self.section
        ga = sec["ga"]
        polish = None if ga["polish"] == "none" else ga["polish"]
        top: SubSolver = GASubSolver(
            pop_size=int(ga["pop_size"]), max_gen=int(ga["max_generations"]),
            ftol=float(ga["function_tolerance"]), stall_generations=int(ga["stall_generations"]),
            polish_method=polish, polish_maxiter=int(ga["polish_maxiter"]),
            polish_scaling=ga["polish_scaling"], warm_start_radius=ga["warm_start_radius"],
            carry_population=bool(ga["carry_population"]) and ga["targets"] != "genome")
        if ga["targets"] != "genome":
            n_targets = len(self.cascaded)
            if ga["targets"] == "gradient":
                step = GASubSolver(pop_size=n_targets + 1, max_gen=1, polish_method="L-BFGS-B",
                                   polish_maxiter=int(ga["target_maxiter"]),
                                   polish_scaling=ga["polish_scaling"], warm_start_radius=0.0)
            else:
                step = GASubSolver(pop_size=max(int(ga["pop_size"]), n_targets + 1),
                                   max_gen=int(ga["target_generations"]),
                                   ftol=float(ga["function_tolerance"]),
                                   stall_generations=int(ga["stall_generations"]),
                                   polish_method="L-BFGS-B",
                                   polish_maxiter=int(ga["target_maxiter"]),
                                   polish_scaling=ga["polish_scaling"],
                                   warm_start_radius=ga["warm_start_radius"])
            top = BlockSubSolver(local=top, targets=step)
        lv2 = sec["level2"]
        if lv2["kind"] == "gradient":
            sub = GradientSubSolver(method="SLSQP", tol=float(lv2["tol"]),
                                    maxiter=int(lv2["maxiter"]))
        else:
            lv2_polish = None if lv2["polish"] == "none" else lv2["polish"]
            sub = GASubSolver(pop_size=int(lv2["pop_size"]),
                              max_gen=int(lv2["max_generations"]),
                              ftol=float(ga["function_tolerance"]),
                              stall_generations=int(ga["stall_generations"]),
                              polish_method=lv2_polish, polish_maxiter=int(lv2["maxiter"]),
                              polish_relative_ftol=float(lv2["polish_ftol"]),
                              polish_scaling=lv2["polish_scaling"],
                              warm_start_radius=lv2["warm_start_radius"])
        base = atc_settings.driver_from_settings(sec["atc"], seed=seed)
        driver = _ProgressATCDriver()
        for key in (*atc_settings.DRIVER_KEYS, "patience", "seed"):
            driver.options[key] = base.options[key]
        driver.options["subsolver"] = top
        driver.options["element_subsolvers"] = {
            el.name: sub for el in self.hierarchy.elements if el.level == 2}
        driver.options["run_folder"] = None if folder is None else str(folder.root)
        driver.options["history_columns"] = self.history_columns()
        driver.progress_callback = progress
        return recorded_problem(ATCModel(hierarchy=self.hierarchy), driver, folder)


def recorded_problem(model: om.Group, driver: Any, folder: Any = None) -> om.Problem:
    """The set-up Problem of ``model`` and ``driver``, recording to ``folder/cases.sql``.

    OpenMDAO's reports follow ``--reports``; the unitless-units notice is silenced.
    """
    prob = om.Problem(model, driver=driver, reports=problem_reports(),
                      comm=problem_comm())
    if folder is not None:
        driver.add_recorder(om.SqliteRecorder(str(folder.path("cases.sql"))))
    with _quiet_unitless():
        prob.setup()
        prob.final_setup()
    return prob


def _physical_targets(setup: VehicleDesignSetup, design: Mapping[str, Any]) -> dict[str, float]:
    vals = {n: float(np.ravel(design["vehicle"][n])[0]) for n in setup.local}
    vals.update({n: float(np.ravel(design["vehicle"][n])[0]) * setup.scale[n]
                 for n in setup.cascaded})
    return vals


def _variable_units(setup: VehicleDesignSetup) -> dict[str, str | None]:
    return {n: DESIGN_VARIABLES[n].units for n in setup.reference_values}


def result_blocks(setup: VehicleDesignSetup, local: Mapping[str, float],
                  axles: Mapping[str, tuple[np.ndarray, np.ndarray]]) -> dict[str, Any]:
    """The reference, component-level and final blocks of a vehicle design result.

    Parameters
    ----------
    setup : VehicleDesignSetup
        The design.
    local : mapping
        Level-1 free variables (catalogue units).
    axles : mapping
        ``axle -> (u (D, 3), bushing ratios (F,))``: the component-level design of every
        redesigned axle (one set of knuckle points used by both components).

    Returns
    -------
    dict
        ``reference`` (the reference car bottom-up, the one every report's reference
        column shows: the vehicle file's level-1 values with the coefficients of every
        redesigned axle's reference components, evaluated; the same car as the file when
        the file is consistent and names the designed suspension; ``component_design``
        repeats its evaluation; ``vehicle_file``: the file's own variables evaluated, which
        differ where an axle's suspension is another type than the file's),
        ``level2`` (per axle: hardpoints in mm, bushings in N/mm, the coefficients they give
        as ``responses``, the suspension type), ``final`` (the level-1 variables with the
        coefficients of the components in place, re-evaluated: metrics, attributes,
        objective) and ``units``.
    """
    file_car = setup.evaluate_vehicle(setup.reference_values)
    ref_axles = setup.reference_components
    ref_components = dict(setup.reference_values)
    for axle in setup.axles:
        ref_components.update(ref_axles[axle]["values"])
    ref_component_eval = setup.evaluate_vehicle(ref_components)
    final_vars = {**setup.reference_values, **local}
    level2 = {}
    for axle, (u, ratio) in axles.items():
        comp_level = setup.evaluate_axle(axle, u, ratio)
        level2[axle] = {"hardpoints": comp_level["hardpoints"],
                        "bushings": comp_level["bushings"],
                        "responses": comp_level["values"],
                        "suspension": setup.suspensions[axle].id}
        final_vars.update(comp_level["values"])
    final_eval = setup.evaluate_vehicle(final_vars)
    units = _variable_units(setup)
    units.update(setup.metric_units)
    return {
        "reference": {
            "vehicle": str(setup.vehicle.file),
            "variables": {n: ref_components[n] for n in setup.free},
            "metrics": ref_component_eval["metrics"],
            "attributes": ref_component_eval["attributes"],
            "objective": ref_component_eval["objective"],
            "hardpoints": {a: r["hardpoints"] for a, r in ref_axles.items()},
            "bushings": {a: r["bushings"] for a, r in ref_axles.items()},
            "component_responses": {a: r["values"] for a, r in ref_axles.items()},
            "component_design": {"metrics": ref_component_eval["metrics"],
                                 "attributes": ref_component_eval["attributes"],
                                 "objective": ref_component_eval["objective"]},
            "vehicle_file": {"variables": {n: setup.reference_values[n] for n in setup.free},
                             "metrics": file_car["metrics"],
                             "attributes": file_car["attributes"],
                             "objective": file_car["objective"]},
        },
        "level2": level2,
        "final": {"variables": {n: final_vars[n] for n in setup.free},
                  "metrics": final_eval["metrics"], "attributes": final_eval["attributes"],
                  "objective": final_eval["objective"], "infeasible": final_eval["infeasible"]},
        "units": {**units, "hardpoints": "mm", "bushings": "N/mm"},
    }


def run_vehicle_design(study_section: Mapping[str, Any], objective: Mapping[str, Any], *,
                       seed: int, progress: Callable[[str], Any] = print,
                       folder: Any = None, base_dir: str | Path = ".") -> dict[str, Any]:
    """Run the vehicle design and return every level's design (JSON-serializable).

    ``design.method`` chooses the two-level ATC (``atc``, the default) or the all-in-one
    optimization (``all_in_one``, :func:`mdo_handling.vehicle.all_in_one.run_all_in_one`).

    Parameters
    ----------
    study_section : mapping
        The ``design`` section (expanded, or raw: it is validated and its defaults filled,
        paths relative to ``base_dir``).
    objective : mapping
        ``{"kind": "goal", "targets": {attr: y}, "weights": {attr: w}}`` (Eq. 5) or
        ``{"kind": "benchmark", "metrics": {metric_id: value}, "weights": {id: u}}``.
    seed : int
        Base seed of every sub-problem (same seed, same run).
    progress : callable
        Receives progress lines.
    folder : RunFolder, optional
        Gets ``history.csv``, ``atc_solves.csv`` (ATC) and the recorder ``cases.sql``.

    Returns
    -------
    dict
        ``method``, ``converged``, ``stop_reason``, ``iterations``, ``model_evaluations``,
        ``wall_time_s``, ``seeds``, ``reference``, ``level1``, ``level2``, ``final``,
        ``consistency``, ``units``, ``history`` (see the contract in docs/vehicle_design.md).
    """
    t0 = time.perf_counter()
    section = (dict(study_section) if _is_expanded(study_section)
               else expand_section(study_section, base_dir))
    if section["method"] == "all_in_one":
        from mdo_handling.vehicle.all_in_one import run_all_in_one

        return run_all_in_one(section, objective, seed=seed, progress=progress, folder=folder)
    setup = VehicleDesignSetup(section, objective)
    progress(f"vehicle design: {len(setup.local)} level-1 variables, "
             f"{len(setup.cascaded)} cascaded targets, redesigned axles "
             f"{', '.join(setup.axles) or 'none'}")
    prob = setup.problem(seed=seed, folder=folder, progress=progress)
    with _quiet_unitless():
        prob.run_driver()
    res = prob.driver.atc_result
    prob.cleanup()

    design = res.design
    level1_vars = _physical_targets(setup, design)
    level1_eval = setup.evaluate_vehicle({**setup.reference_values, **level1_vars})
    joint = section["level2"]["partition"] == "axle"
    kin_el, comp_el = (("suspension", "suspension") if joint else ("kinematics", "compliance"))
    axles = {a: (np.asarray(design[f"{kin_el}_{a}"]["u"]),
                 np.asarray(design[f"{comp_el}_{a}"]["bushings"])) for a in setup.axles}
    blocks = result_blocks(setup, {n: level1_vars[n] for n in setup.local}, axles)
    per_variable: dict[str, float] = {}
    for axle, lv in blocks["level2"].items():
        u_kin = axles[axle][0]
        u_comp = np.asarray(design[f"{comp_el}_{axle}"]["u"])
        lv["targets"] = {i: level1_vars[i] for i in lv["responses"]}
        lv["hardpoint_copy_gap_mm"] = float(np.max(np.abs(u_kin - u_comp) * setup.axle_specs[
            axle]["kinematics"].half_width) * 1e3)
        for i, r in lv["responses"].items():
            per_variable[i] = abs(lv["targets"][i] - r) / setup.scale[i]
        if not joint:  # the knuckle points' level-1 target and its two copies
            hp_t = np.asarray(design["vehicle"][f"hp_{axle}"])
            per_variable[f"hardpoints_{axle}"] = float(max(np.max(np.abs(hp_t - u_kin)),
                                                           np.max(np.abs(hp_t - u_comp))))
    history = [{k: (float(v) if isinstance(v, (float, np.floating)) else v)
                for k, v in row.items() if ":" not in k} for row in res.history]
    for row in history:
        row["max_abs_c"] = row.get("consistency_norm")
    comps = setup.penalty_comps()
    seeds = {"base": int(seed),
             "subproblems": [{"element": r.element, "iteration": r.iteration, "inner": r.inner,
                              "seed": int(r.seed)} for r in res.solve_log]}
    max_abs = max((float(np.max(np.abs(c))) for c in res.consistency.values()), default=0.0)
    return {
        "method": "atc",
        "converged": bool(res.converged), "stop_reason": res.reason,
        "iterations": int(res.iterations), "model_evaluations": int(res.evaluations),
        "subproblem_solves": int(res.solves),
        "infeasible_evaluations": int(sum(c.infeasible_total for c in comps)),
        "wall_time_s": time.perf_counter() - t0, "seeds": seeds,
        "tolerances": {k: prob.driver.tolerance(k)
                       for k in ("consistency", "change", "multiplier", "dual",
                                 "objective")},
        **blocks,
        "level1": {"variables": {n: level1_vars[n] for n in setup.free},
                   "objective": level1_eval["objective"], "metrics": level1_eval["metrics"],
                   "attributes": level1_eval["attributes"]},
        "consistency": {"max_abs": max_abs,
                        "max_rel": max(per_variable.values(), default=0.0),
                        "per_variable": per_variable,
                        "scale": {n: setup.scale[n] for n in setup.cascaded}},
        "objective": dict(objective),
        "free_variables": list(setup.free), "cascaded_variables": list(setup.cascaded),
        "bounds": {n: list(setup.bounds[n]) for n in setup.free},
        "widened_bounds": setup.widened_bounds,
        "history": history,
    }
