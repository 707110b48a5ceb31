"""Analytic hierarchical problems from the ATC literature, as ATC hierarchies.

* :func:`quadratic_hierarchy` — a convex quadratic two-level problem with a vector local
  variable, a target used by the parent's analysis and a linking variable ``s`` shared by the
  two children (held as one copy per child).
* :func:`geometric_hierarchy` — the geometric-programming problem of Kim et al. (2003),
  decomposed in two levels as in Tosserams et al. (2006, J. Mech. Des. 128(1), example 1):
  the top element minimizes ``z1^2 + z2^2``, the children compute ``z3`` and ``z6``, and
  ``z11`` is a linking variable shared by both children. All-in-one optimum
  ``f* = 17.59`` (Kim et al. 2003).
* :func:`creep_hierarchy` — a top that wants its target at 3 and a child that can only
  reach 1: with a large constant weight the outer iteration creeps to the bound (the
  optimum ``a = u = 1``, ``f* = 4.01``) by a fixed fraction of the rest per iteration.

The element groups are vectorized over the population axis (``vec_size``). The tests compute
the all-in-one optima independently (see ``quadratic_all_in_one``/``geometric_all_in_one``).
"""

from __future__ import annotations

import numpy as np
import openmdao.api as om
from scipy.optimize import minimize

from mdo_handling.atc import Constraint, Element, Hierarchy, Link, Response, Variable

# -- quadratic two-level problem with a linking variable ---------------------------------------


def quadratic_top(n: int) -> om.Group:
    """f0 = (x0 - 1)^2 + (a - 2)^2 + (b - x0)^2 + (s - 0.5)^2 (a, b, s are targets)."""
    g = om.Group()
    g.add_subsystem("f", om.ExecComp(
        "f0 = (x0 - 1)**2 + (a - 2)**2 + (b - x0)**2 + (s - 0.5)**2",
        f0={"shape": (n,)}, x0={"shape": (n,)}, a={"shape": (n,)}, b={"shape": (n,)},
        s={"shape": (n,)}, has_diag_partials=True), promotes=["*"])
    return g


def quadratic_child_a(n: int) -> om.Group:
    """ra = u0 + u1, fa = (u0 - 1)^2 + u1^2 + (s - u0)^2; returns ra and its copy of s."""
    g = om.Group()
    g.add_subsystem("f", om.ExecComp(
        ["fa = (u[:, 0] - 1)**2 + u[:, 1]**2 + (s - u[:, 0])**2", "ra = u[:, 0] + u[:, 1]",
         "s_out = s"],
        fa={"shape": (n,)}, ra={"shape": (n,)}, u={"shape": (n, 2)}, s={"shape": (n,)},
        s_out={"shape": (n,)}, do_coloring=False), promotes=["*"])
    return g


def quadratic_child_b(n: int) -> om.Group:
    """rb = p0 - p1, fb = p0^2 + p1^2 + 0.5 p0 + (s + p1 - 1)^2; returns rb and its s."""
    g = om.Group()
    g.add_subsystem("f", om.ExecComp(
        ["fb = p[:, 0]**2 + p[:, 1]**2 + 0.5 * p[:, 0] + (s + p[:, 1] - 1)**2",
         "rb = p[:, 0] - p[:, 1]", "s_out = s"],
        fb={"shape": (n,)}, rb={"shape": (n,)}, p={"shape": (n, 2)}, s={"shape": (n,)},
        s_out={"shape": (n,)}, do_coloring=False), promotes=["*"])
    return g


def quadratic_hierarchy(box: float = 5.0) -> Hierarchy:
    """The quadratic problem as a two-level hierarchy (top; children a and b)."""
    top = Element(
        name="top", level=1, factory=quadratic_top, objective="f0",
        local_vars=[Variable("x0", -box, box, 0.0, path="x0")],
        targets=[Variable("a", -box, box, 0.0, path="a"), Variable("b", -box, box, 0.0, path="b"),
                 Variable("s", -box, box, 0.0, path="s")])
    child_a = Element(
        name="a", level=2, parent="top", factory=quadratic_child_a, objective="fa",
        local_vars=[Variable("u", -box, box, 0.0, shape=2, path="u"),
                    Variable("s", -box, box, 0.0, path="s")],
        responses=[Response("ra", "ra"), Response("s", "s_out")])
    child_b = Element(
        name="b", level=2, parent="top", factory=quadratic_child_b, objective="fb",
        local_vars=[Variable("p", -box, box, 0.0, shape=2, path="p"),
                    Variable("s", -box, box, 0.0, path="s")],
        responses=[Response("rb", "rb"), Response("s", "s_out")])
    links = [Link("top", "a", "a", "ra"), Link("top", "s", "a", "s"),
             Link("top", "b", "b", "rb"), Link("top", "s", "b", "s")]
    return Hierarchy([top, child_a, child_b], links)


def quadratic_all_in_one() -> tuple[np.ndarray, float]:
    """All-in-one optimum ``([x0, u0, u1, p0, p1, s], f*)``, computed with SciPy BFGS."""

    def f(z: np.ndarray) -> float:
        x0, u0, u1, p0, p1, s = z
        a, b = u0 + u1, p0 - p1
        return ((x0 - 1) ** 2 + (a - 2) ** 2 + (b - x0) ** 2 + (s - 0.5) ** 2
                + (u0 - 1) ** 2 + u1 ** 2 + (s - u0) ** 2
                + p0 ** 2 + p1 ** 2 + 0.5 * p0 + (s + p1 - 1) ** 2)

    sol = minimize(f, np.zeros(6), method="BFGS", options={"gtol": 1e-12})
    return sol.x, float(sol.fun)


# -- geometric-programming problem (Kim et al. 2003; Tosserams et al. 2006) -------------------


def geometric_top(n: int) -> om.Group:
    """f = z1^2 + z2^2 with z1^2 = z3^2 + z4^-2 + z5^2, z2^2 = z5^2 + z6^2 + z7^2; g1, g2."""
    sh = {"shape": (n,)}
    g = om.Group()
    g.add_subsystem("f", om.ExecComp(
        ["f = z3**2 + z4**-2 + 2 * z5**2 + z6**2 + z7**2",
         "g1 = (z3**-2 + z4**2) * z5**-2 - 1", "g2 = (z5**2 + z6**-2) * z7**-2 - 1"],
        f=sh, g1=sh, g2=sh, z3=sh, z4=sh, z5=sh, z6=sh, z7=sh, has_diag_partials=True),
        promotes=["*"])
    return g


def geometric_child_1(n: int) -> om.Group:
    """z3 = sqrt(z8^2 + z9^-2 + z10^-2 + z11^2); g3, g4."""
    sh = {"shape": (n,)}
    g = om.Group()
    g.add_subsystem("f", om.ExecComp(
        ["z3 = (z8**2 + z9**-2 + z10**-2 + z11**2)**0.5", "z11_out = z11",
         "g3 = (z8**2 + z9**2) * z11**-2 - 1", "g4 = (z8**-2 + z10**2) * z11**-2 - 1"],
        z3=sh, z11_out=sh, g3=sh, g4=sh, z8=sh, z9=sh, z10=sh, z11=sh,
        has_diag_partials=True), promotes=["*"])
    return g


def geometric_child_2(n: int) -> om.Group:
    """z6 = sqrt(z11^2 + z12^2 + z13^2 + z14^2); g5, g6."""
    sh = {"shape": (n,)}
    g = om.Group()
    g.add_subsystem("f", om.ExecComp(
        ["z6 = (z11**2 + z12**2 + z13**2 + z14**2)**0.5", "z11_out = z11",
         "g5 = (z11**2 + z12**-2) * z13**-2 - 1", "g6 = (z11**2 + z12**2) * z14**-2 - 1"],
        z6=sh, z11_out=sh, g5=sh, g6=sh, z11=sh, z12=sh, z13=sh, z14=sh,
        has_diag_partials=True), promotes=["*"])
    return g


GEOMETRIC_BOUNDS = (0.1, 5.0)


def geometric_hierarchy() -> Hierarchy:
    """The geometric-programming problem as a two-level hierarchy with linking ``z11``."""
    lo, hi = GEOMETRIC_BOUNDS

    def var(name: str, path: str | None = None) -> Variable:
        return Variable(name, lo, hi, 1.0, path=path)

    top = Element(
        name="top", level=1, factory=geometric_top, objective="f",
        local_vars=[var("z4", "z4"), var("z5", "z5"), var("z7", "z7")],
        targets=[var("z3", "z3"), var("z6", "z6"), var("z11")],
        constraints=[Constraint("g1", upper=0.0), Constraint("g2", upper=0.0)])
    c1 = Element(
        name="c1", level=2, parent="top", factory=geometric_child_1,
        local_vars=[var("z8", "z8"), var("z9", "z9"), var("z10", "z10"), var("z11", "z11")],
        responses=[Response("z3", "z3"), Response("z11", "z11_out")],
        constraints=[Constraint("g3", upper=0.0), Constraint("g4", upper=0.0)])
    c2 = Element(
        name="c2", level=2, parent="top", factory=geometric_child_2,
        local_vars=[var("z11", "z11"), var("z12", "z12"), var("z13", "z13"),
                    var("z14", "z14")],
        responses=[Response("z6", "z6"), Response("z11", "z11_out")],
        constraints=[Constraint("g5", upper=0.0), Constraint("g6", upper=0.0)])
    links = [Link("top", "z3", "c1", "z3"), Link("top", "z11", "c1", "z11"),
             Link("top", "z6", "c2", "z6"), Link("top", "z11", "c2", "z11")]
    return Hierarchy([top, c1, c2], links)


def geometric_all_in_one(starts: int = 8, seed: int = 1) -> tuple[np.ndarray, float]:
    """All-in-one optimum over ``z1..z14`` (SLSQP with the equalities h1-h4, best of starts).

    Returns ``(z, f*)`` with ``z[0]`` = z1 ... ``z[13]`` = z14.
    """
    lo, hi = GEOMETRIC_BOUNDS

    def ineq(z: np.ndarray) -> np.ndarray:  # >= 0 form of g1..g6
        z3, z4, z5, z6, z7, z8, z9, z10, z11, z12, z13, z14 = z[2:]
        return -np.array([
            (z3 ** -2 + z4 ** 2) * z5 ** -2 - 1, (z5 ** 2 + z6 ** -2) * z7 ** -2 - 1,
            (z8 ** 2 + z9 ** 2) * z11 ** -2 - 1, (z8 ** -2 + z10 ** 2) * z11 ** -2 - 1,
            (z11 ** 2 + z12 ** -2) * z13 ** -2 - 1, (z11 ** 2 + z12 ** 2) * z14 ** -2 - 1])

    def eq(z: np.ndarray) -> np.ndarray:
        z1, z2, z3, z4, z5, z6, z7, z8, z9, z10, z11, z12, z13, z14 = z
        return np.array([
            z1 ** 2 - (z3 ** 2 + z4 ** -2 + z5 ** 2), z2 ** 2 - (z5 ** 2 + z6 ** 2 + z7 ** 2),
            z3 ** 2 - (z8 ** 2 + z9 ** -2 + z10 ** -2 + z11 ** 2),
            z6 ** 2 - (z11 ** 2 + z12 ** 2 + z13 ** 2 + z14 ** 2)])

    rng = np.random.default_rng(seed)
    best = None
    for _ in range(starts):
        z0 = rng.uniform(0.5, 3.0, 14)
        sol = minimize(lambda z: z[0] ** 2 + z[1] ** 2, z0, method="SLSQP",
                       bounds=[(lo, hi)] * 2 + [(lo, hi)] * 12,
                       constraints=[{"type": "ineq", "fun": ineq}, {"type": "eq", "fun": eq}],
                       options={"ftol": 1e-12, "maxiter": 500})
        feasible = np.all(ineq(sol.x) >= -1e-8) and np.all(np.abs(eq(sol.x)) <= 1e-8)
        if sol.success and feasible and (best is None or sol.fun < best.fun):
            best = sol
    assert best is not None, "no feasible all-in-one solution found"
    return best.x, float(best.fun)


# -- three-level chain: top -> mid -> bottom ----------------------------------------------------


def chain_top(n: int) -> om.Group:
    """f = (x - 1)^2 + (m - 2x)^2; m is the target for the mid element."""
    sh = {"shape": (n,)}
    g = om.Group()
    g.add_subsystem("f", om.ExecComp("f = (x - 1)**2 + (m - 2 * x)**2", f=sh, x=sh, m=sh,
                                     has_diag_partials=True), promotes=["*"])
    return g


def chain_mid(n: int) -> om.Group:
    """m = y + b (b: target for the bottom element), f = (y - 0.5)^2."""
    sh = {"shape": (n,)}
    g = om.Group()
    g.add_subsystem("f", om.ExecComp(["f = (y - 0.5)**2", "m = y + b"], f=sh, y=sh, b=sh, m=sh,
                                     has_diag_partials=True), promotes=["*"])
    return g


def chain_bottom(n: int) -> om.Group:
    """b = z0 - 2 z1, f = z0^2 + z1^2."""
    g = om.Group()
    g.add_subsystem("f", om.ExecComp(["f = z[:, 0]**2 + z[:, 1]**2", "b = z[:, 0] - 2 * z[:, 1]"],
                                     f={"shape": (n,)}, b={"shape": (n,)}, z={"shape": (n, 2)},
                                     do_coloring=False),
                    promotes=["*"])
    return g


def chain_hierarchy() -> Hierarchy:
    """Three levels; the mid element both returns a response and sets a target."""
    top = Element("top", 1, chain_top, objective="f",
                  local_vars=[Variable("x", -5.0, 5.0, 0.0, path="x")],
                  targets=[Variable("m", -5.0, 5.0, 0.0, path="m")])
    mid = Element("mid", 2, chain_mid, parent="top", objective="f",
                  local_vars=[Variable("y", -5.0, 5.0, 0.0, path="y")],
                  targets=[Variable("b", -5.0, 5.0, 0.0, path="b")],
                  responses=[Response("m", "m")])
    bottom = Element("bottom", 3, chain_bottom, parent="mid", objective="f",
                     local_vars=[Variable("z", -5.0, 5.0, 0.0, shape=2, path="z")],
                     responses=[Response("b", "b")])
    return Hierarchy([top, mid, bottom],
                     [Link("top", "m", "mid", "m"), Link("mid", "b", "bottom", "b")])


def chain_all_in_one() -> tuple[np.ndarray, float]:
    """All-in-one optimum ``([x, y, z0, z1], f*)`` by SciPy BFGS."""

    def f(v: np.ndarray) -> float:
        x, y, z0, z1 = v
        return ((x - 1) ** 2 + (y + z0 - 2 * z1 - 2 * x) ** 2 + (y - 0.5) ** 2
                + z0 ** 2 + z1 ** 2)

    sol = minimize(f, np.zeros(4), method="BFGS", options={"gtol": 1e-12})
    return sol.x, float(sol.fun)


# -- designs in the all-in-one order -----------------------------------------------------------


def quadratic_design(res):
    """ATC design in the all-in-one order [x0, u0, u1, p0, p1, s] (s: the parent target)."""
    d = res.design
    return np.array([d["top"]["x0"][0], *d["a"]["u"], *d["b"]["p"], d["top"]["s"][0]])


def geometric_design(res):
    """ATC design z3..z14 (z11 as the parent's target) in the all-in-one order."""
    d = res.design
    top, c1, c2 = d["top"], d["c1"], d["c2"]
    return np.concatenate([top["z3"], top["z4"], top["z5"], top["z6"], top["z7"], c1["z8"],
                           c1["z9"], c1["z10"], top["z11"], c2["z12"], c2["z13"], c2["z14"]])


def quadratic_coordination_top(n: int) -> om.Group:
    """f0 = (x0 - 1)^2 + (a - 2)^2 + (b - x0)^2 (a, b are targets; s only links a and b)."""
    g = om.Group()
    g.add_subsystem("f", om.ExecComp(
        "f0 = (x0 - 1)**2 + (a - 2)**2 + (b - x0)**2", f0={"shape": (n,)}, x0={"shape": (n,)},
        a={"shape": (n,)}, b={"shape": (n,)}, has_diag_partials=True), promotes=["*"])
    return g


def quadratic_coordination_hierarchy(box: float = 5.0) -> Hierarchy:
    """The quadratic problem whose shared ``s`` is a pure coordination target of the top.

    As :func:`quadratic_hierarchy` without the top's ``(s - 0.5)^2`` term: ``s`` has no
    input path, it only ties the copies of children a and b (the knuckle points of the
    vehicle hierarchy are such a target).
    """
    h = quadratic_hierarchy(box)
    top = h["top"]
    targets = [t if t.name != "s" else Variable("s", -box, box, 0.0) for t in top.targets]
    new_top = Element(name="top", level=1, factory=quadratic_coordination_top, objective="f0",
                      local_vars=top.local_vars, targets=targets)
    return Hierarchy([new_top, h["a"], h["b"]], list(h.links))


def quadratic_coordination_all_in_one() -> tuple[np.ndarray, float]:
    """All-in-one optimum ``([x0, u0, u1, p0, p1, s], f*)`` of the coordination variant."""

    def f(z: np.ndarray) -> float:
        x0, u0, u1, p0, p1, s = z
        a, b = u0 + u1, p0 - p1
        return ((x0 - 1) ** 2 + (a - 2) ** 2 + (b - x0) ** 2
                + (u0 - 1) ** 2 + u1 ** 2 + (s - u0) ** 2
                + p0 ** 2 + p1 ** 2 + 0.5 * p0 + (s + p1 - 1) ** 2)

    sol = minimize(f, np.zeros(6), method="BFGS", options={"gtol": 1e-12})
    return sol.x, float(sol.fun)


# -- a target that creeps to the child's bound ---------------------------------------------


def creep_top(n: int) -> om.Group:
    """f0 = (a - 3)^2: the top wants its target a at 3."""
    g = om.Group()
    g.add_subsystem("f", om.ExecComp("f0 = (a - 3)**2", f0={"shape": (n,)},
                                     a={"shape": (n,)}, has_diag_partials=True),
                    promotes=["*"])
    return g


def _tracking_child(n: int, cost: float) -> om.Group:
    """fc = cost u^2 and the response r = u (the bounds of u are the element's)."""
    g = om.Group()
    g.add_subsystem("f", om.ExecComp([f"fc = {cost!r} * u**2", "r = u"], fc={"shape": (n,)},
                                     u={"shape": (n,)}, r={"shape": (n,)},
                                     has_diag_partials=True), promotes=["*"])
    return g


def creep_child(n: int) -> om.Group:
    """fc = 0.01 u^2, r = u with -1 <= u <= 1: the child reaches at most 1."""
    return _tracking_child(n, 0.01)


def _top_and_child(child_factory, reach: float) -> Hierarchy:
    """The top of :func:`creep_top` over one child whose ``u`` lies in ``[-reach, reach]``."""
    top = Element(name="top", level=1, factory=creep_top, objective="f0",
                  targets=[Variable("a", -5.0, 5.0, 0.0, path="a")])
    child = Element(name="c", level=2, parent="top", factory=child_factory, objective="fc",
                    local_vars=[Variable("u", -reach, reach, 0.0, path="u")],
                    responses=[Response("r", "r")])
    return Hierarchy([top, child], [Link("top", "a", "c", "r")])


def creep_hierarchy() -> Hierarchy:
    """The creep problem (module notes): optimum a = u = 1, f* = (1 - 3)^2 + 0.01 = 4.01."""
    return _top_and_child(creep_child, 1.0)


# -- a target that drifts along a direction its child follows ------------------------------


def drift_child(n: int) -> om.Group:
    """fc = 0.1 u^2, r = u with -5 <= u <= 5: the child follows any target in reach."""
    return _tracking_child(n, 0.1)


def drift_hierarchy() -> Hierarchy:
    """The drift problem: f0 = (a - 3)^2 at the top (:func:`creep_top`), fc = 0.1 u^2 and
    r = u in the child (no bound active). All-in-one optimum u = a = 3 / 1.1,
    f* = 0.9 / 1.1 = 0.8181... With a weight w large against the objectives' curvature the
    child follows the target at once and the target steps ``-(f0'(a) + v) / (2 w^2)``: it
    drifts toward the optimum by about 2 / (2 w^2) of the distance per iteration while every
    gap stays small."""
    return _top_and_child(drift_child, 5.0)
