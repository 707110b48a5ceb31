"""Joint fit of hardpoints and bushings to Table 10, under packaging constraints.

Used by ``python tools/fit_reference_hardpoints.py --joint`` (docs/suspension.md, "Joint
fit"). Per axle, the variables are

* the suspension type's design (knuckle) points inside ``packaging_bounds()`` (±25 mm);
* the links' body-side points inside ±:data:`BODY_BOX_MM` about the reference (the spring's
  body point stays, the spring rate is re-derived from the wheel rate);
* the radial stiffness of every non-rigid link as a multiple of the reference (Table 11
  front, Table 20 rear) inside the study default ``bushing_ratio_bounds`` [0.2, 4]
  (log scale); the tie rod stays rigid.

Constraints: the Table 10 kinematic coefficients within ±:data:`KINEMATIC_TOLERANCE`
(relative), every joint centre outside the 205/45 R17 wheel and tyre
(:data:`components.wheel_envelope.REFERENCE_WHEEL`). The objective is the sum of the
squared relative residuals of the three AXLE compliances
(:func:`components.suspension_compliance.axle_coefficients`); the main spring follows the
Table 10 wheel rate (spring rate = wheel rate / installation ratio², as in the kinematic
fit). SLSQP (scipy) with exact complex-step gradients, from the reference and seeded
random starts. The reach problems fit one compliance at a time (the other two free) with
the kinematics held to 1 % only: if even that falls short of Table 10, the value is out
of reach within the constraints (to the local optimality of a multi-start SLSQP), and the
active constraints at that optimum say which limit holds it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from components.geometry import plucker_lines
from components.suspension_compliance import (
    AXLE_COEFFICIENTS,
    analyze_compliance,
    axle_coefficients,
)
from components.suspension_kinematics import first_order_coefficients, steer_axis_geometry
from components.suspension_linkage import bump_twist
from components.wheel_envelope import REFERENCE_WHEEL
from mdo_handling.variables import DESIGN_VARIABLES as DV

BODY_BOX_MM = 30.0
"""Half-width of the box of the links' body-side points (assumed: a bracket change on an
unchanged subframe/body, comparable to the knuckle box ``packaging_mm`` = 25 mm)."""
BUSHING_RATIO_BOUNDS = (0.2, 4.0)
"""Bushing stiffness / reference: the study default ``design.bushing_ratio_bounds``."""
KINEMATIC_TOLERANCE = 0.01
"""Allowed relative deviation of each kinematic coefficient from Table 10."""
RIGID_LINK = 1e8
"""Links at least this stiff (N/mm) are rigid (the tie rod's 1.0E+09) and stay fixed."""
FEASIBLE = 1e-6
"""Largest constraint violation (relative kinematics, m of envelope) counted as feasible."""
POINT_SCALE = 0.01
"""Optimizer scale of a point coordinate (m)."""


def si(var_id: str) -> float:
    """Return a catalogue default in SI (rad, m)."""
    v = DV[var_id]
    return v.default * {"deg": np.pi / 180.0, "mm": 1e-3}.get(v.units, 1.0)


@dataclass
class Solution:
    """One optimizer result: the variables, values and the active constraints."""

    x: np.ndarray
    values: dict
    objective: float
    violation: float
    active: list[str]
    message: str


class JointFit:
    """The joint fit problem of one suspension type (see the module docstring).

    Parameters
    ----------
    susp : SuspensionType
        The plugin instance; its reference is the centre of every box.
    kinematic_targets : sequence of (result key, catalogue id)
        The kinematic coefficients held at Table 10.
    wheel_rate_id : str
        Catalogue id of the wheel rate the spring must give.
    """

    def __init__(self, susp, kinematic_targets, wheel_rate_id: str) -> None:
        self.susp = susp
        self.kin = list(kinematic_targets)
        self.kin_target = np.array([si(cid) for _, cid in self.kin])
        self.comp_ids = [f"{k}_{susp.axle}" for k in AXLE_COEFFICIENTS]
        self.comp_target = np.array([DV[c].default for c in self.comp_ids])
        self.wheel_rate = DV[wheel_rate_id].default
        self.ref = susp.reference_hardpoints()
        lo, hi = susp.packaging_bounds()
        body = {lk.body_point for lk in susp.links}
        for name in body:
            i = susp.point_index(name)
            lo[i], hi[i] = self.ref[i] - BODY_BOX_MM * 1e-3, self.ref[i] + BODY_BOX_MM * 1e-3
        self.coords = [(i, c) for i in range(len(self.ref)) for c in range(3)
                       if hi[i, c] > lo[i, c]]
        self.kinds = ["body" if susp.point_names[i] in body else "knuckle"
                      for i, _ in self.coords]
        self.links, _, self.tire = susp.reference_stiffness()
        self.free_links = [j for j, k in enumerate(self.links) if k < RIGID_LINK]
        self.n_pts = n_pts = len(self.coords)
        n_links = len(self.free_links)
        self.lower, self.upper = (
            np.concatenate([[(b[i, c] - self.ref[i, c]) / POINT_SCALE for i, c in self.coords],
                            np.full(n_links, np.log(r))])
            for b, r in zip((lo, hi), BUSHING_RATIO_BOUNDS, strict=True))
        self.change_scale = np.where(np.arange(self.lower.size) < n_pts,
                                     np.maximum(np.abs(self.lower), np.abs(self.upper)),
                                     np.log(BUSHING_RATIO_BOUNDS[1]))
        self.checked = [i for i, p in enumerate(susp.point_names) if p != susp.wheel_center]
        self._cache: tuple[bytes, dict, dict] | None = None

    # -- variables -> design ----------------------------------------------------------
    def design(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return hardpoints (N, P, 3) m and link stiffness (N, 5) N/mm of variables X (N, n)."""
        n = X.shape[0]
        P = np.broadcast_to(self.ref, (n, *self.ref.shape)).astype(X.dtype)
        for col, (i, c) in enumerate(self.coords):
            P[:, i, c] = self.ref[i, c] + POINT_SCALE * X[:, col]
        k = np.broadcast_to(self.links, (n, 5)).astype(X.dtype)
        k[:, self.free_links] = self.links[self.free_links] * np.exp(X[:, self.n_pts:])
        return P, k

    def evaluate(self, X: np.ndarray) -> dict:
        """Return kinematics (SI), wheel and axle compliances (deg units), spring, margins."""
        susp = self.susp
        P, k = self.design(X)
        pts = susp.linkage_points(P)
        twist = bump_twist(pts)
        kin = first_order_coefficients(twist, pts.wheel_center, pts.contact,
                                       susp.anti_pitch_point,
                                       1.0 if susp.axle == "front" else -1.0)
        lower, upper, _ = susp.steer_axis(P)
        kin.update(steer_axis_geometry(lower, upper, pts.contact))
        sb, sc = (P[:, susp.point_index(p)] for p in susp.spring)
        ratio = np.sum(plucker_lines(sb[:, None], sc[:, None], pts.wheel_center)[:, 0] * twist,
                       axis=-1)
        spring = self.wheel_rate / ratio**2
        wheel, status, reasons = analyze_compliance(susp, P, k * 1e3, spring * 1e3,
                                                    np.full(X.shape[0], self.tire * 1e3))
        if np.any(status != 0):
            raise ValueError(f"{susp.id}: compliance not evaluable: {reasons}")
        axle = axle_coefficients(wheel)
        deg = 180.0 / np.pi
        return {
            "kin": np.stack([kin[key] for key, _ in self.kin], axis=1),
            "wheel": np.stack([wheel[c] * deg for c in AXLE_COEFFICIENTS], axis=1),
            "axle": np.stack([axle[c] * deg for c in AXLE_COEFFICIENTS], axis=1),
            "spring": spring,
            "margin": REFERENCE_WHEEL.margin(P[:, self.checked], pts.wheel_center),
        }

    def value_and_jacobian(self, x: np.ndarray) -> tuple[dict, dict]:
        """Return the values and their exact derivatives (complex step, all at once)."""
        key = x.tobytes()
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1], self._cache[2]
        h = 1e-30
        X = np.tile(x.astype(complex), (x.size + 1, 1))
        X[1:] += 1j * h * np.eye(x.size)
        out = self.evaluate(X)
        val = {k: np.real(v[0]) for k, v in out.items()}
        jac = {k: np.moveaxis(np.imag(v[1:]) / h, 0, -1) for k, v in out.items()}
        self._cache = (key, val, jac)
        return val, jac

    # -- optimization -------------------------------------------------------------------
    def _constraints(self, tol: float, band: np.ndarray | None) -> list[dict]:
        t = self.kin_target
        scale = np.abs(t)

        def kin(x):
            return self.value_and_jacobian(x)[0]["kin"]

        def dkin(x):
            return self.value_and_jacobian(x)[1]["kin"]

        cons = [
            {"type": "ineq", "fun": lambda x: tol - (kin(x) - t) / scale,
             "jac": lambda x: -dkin(x) / scale[:, None]},
            {"type": "ineq", "fun": lambda x: tol + (kin(x) - t) / scale,
             "jac": lambda x: dkin(x) / scale[:, None]},
            {"type": "ineq", "fun": lambda x: self.value_and_jacobian(x)[0]["margin"] / 0.01,
             "jac": lambda x: self.value_and_jacobian(x)[1]["margin"] / 0.01},
        ]
        if band is None:
            return cons
        c, s = self.comp_target, np.abs(self.comp_target)

        def comp(x):
            return self.value_and_jacobian(x)[0]["axle"]

        def dcomp(x):
            return self.value_and_jacobian(x)[1]["axle"]

        return [
            *cons,
            {"type": "ineq", "fun": lambda x: band - (comp(x) - c) / s,
             "jac": lambda x: -dcomp(x) / s[:, None]},
            {"type": "ineq", "fun": lambda x: band + (comp(x) - c) / s,
             "jac": lambda x: dcomp(x) / s[:, None]},
        ]

    def relative_residual(self, values: dict) -> np.ndarray:
        """Return the relative residuals of the axle compliances."""
        return (values["axle"] - self.comp_target) / np.abs(self.comp_target)

    def solve(self, objective, x0: np.ndarray, tol: float = KINEMATIC_TOLERANCE,
              band: np.ndarray | None = None) -> Solution:
        """Minimize ``objective(values, jac, x) -> (f, grad)`` from x0 under the constraints.

        ``tol``: relative band of the kinematic coefficients; ``band``: relative band of
        each axle compliance about Table 10 (None: unconstrained).
        """
        def fun(x):
            return objective(*self.value_and_jacobian(x), x)

        res = minimize(lambda x: fun(x)[0], x0, jac=lambda x: fun(x)[1], method="SLSQP",
                       bounds=list(zip(self.lower, self.upper, strict=True)),
                       constraints=self._constraints(tol, band),
                       options={"maxiter": 300, "ftol": 1e-12})
        values = self.value_and_jacobian(res.x)[0]
        violation = max(0.0, float(np.max(np.abs(self.kin_relative(values)))) - tol,
                        -float(np.min(values["margin"])))
        return Solution(res.x, values, fun(res.x)[0], violation,
                        self.active_set(res.x, values, tol), str(res.message))

    def fit_objective(self, values: dict, jac: dict, x: np.ndarray) -> tuple[float, np.ndarray]:
        """Half the sum of squared relative compliance residuals and its gradient."""
        r = self.relative_residual(values)
        return 0.5 * float(r @ r), (r / np.abs(self.comp_target)) @ jac["axle"]

    def reach_objective(self, j: int):
        """Objective of compliance j alone: its squared relative residual (the others free)."""
        def objective(values, jac, x):
            r = self.relative_residual(values)[j]
            return 0.5 * float(r * r), r / abs(self.comp_target[j]) * jac["axle"][j]
        return objective

    def change_objective(self, values: dict, jac: dict, x: np.ndarray) -> tuple[float, np.ndarray]:
        """Squared size of the change from the reference: each variable over its box
        half-width (points) or over ln 4 (bushing ratios)."""
        w = self.change_scale
        return float(np.sum((x / w) ** 2)), 2.0 * x / w**2

    def starts(self, n_random: int, seed: int) -> list[np.ndarray]:
        """Return the reference (zero) and seeded uniform random starts in the box."""
        rng = np.random.default_rng(seed)
        x0 = np.zeros_like(self.lower)
        return [x0] + [rng.uniform(self.lower, self.upper) for _ in range(n_random)]

    def best(self, objective, n_random: int, seed: int, tol: float = KINEMATIC_TOLERANCE):
        """Return the best feasible multi-start solution (or the least infeasible)."""
        sols = []
        for x0 in self.starts(n_random, seed):
            try:
                sols.append(self.solve(objective, x0, tol))
            except ValueError:
                continue
        # Feasible ones (violation <= FEASIBLE) by objective, then the least infeasible.
        return min(sols, key=lambda s: (s.violation > FEASIBLE,
                                        s.violation if s.violation > FEASIBLE else s.objective))

    def kin_relative(self, values: dict) -> np.ndarray:
        """Return the relative deviations of the kinematic coefficients from Table 10."""
        return (values["kin"] - self.kin_target) / np.abs(self.kin_target)

    def active_set(self, x: np.ndarray, values: dict, tol: float) -> list[str]:
        """Return the constraints active at x (bounds, kinematic bands, wheel envelope)."""
        names = self.susp.point_names
        out = []
        for col, (i, c) in enumerate(self.coords):
            for bound, side in ((self.lower[col], "-"), (self.upper[col], "+")):
                if abs(x[col] - bound) < 1e-4:
                    out.append(f"{self.kinds[col]} box {names[i]}.{'xyz'[c]}{side}")
        links = self.susp.link_names()
        for col, j in enumerate(self.free_links):
            for bound, side in ((self.lower, "0.2x"), (self.upper, "4x")):
                if abs(x[self.n_pts + col] - bound[self.n_pts + col]) < 1e-4:
                    out.append(f"bushing {links[j]} at {side}")
        for (_, cid), d in zip(self.kin, self.kin_relative(values), strict=True):
            if abs(d) > tol - 1e-5:
                out.append(f"kinematics {cid} at {d * 100:+.1f} %")
        for i, m in zip(self.checked, values["margin"], strict=True):
            if m < 1e-5:
                out.append(f"wheel envelope {names[i]} ({m * 1e3:+.2f} mm)")
        return out

    def describe(self, sol: Solution) -> dict:
        """Return the moves (mm) and bushing ratios of a solution."""
        P, k = self.design(sol.x[None])
        moves = np.abs(P[0] - self.ref) * 1e3
        i = int(np.argmax(moves.max(axis=1)))
        return {"points_mm": P[0] * 1e3, "links": k[0], "ratios": k[0] / self.links,
                "largest_move_mm": float(moves.max()),
                "largest_move_point": self.susp.point_names[i],
                "spring": float(sol.values["spring"])}
