"""Analytic test problems with known optima, as population-vectorized OpenMDAO components.

Used by the GA tests and ``benchmarks/bench_ga.py``; every component takes ``vec_size``
(the population axis, default 1) and ``n_var``. Sources of the closed forms:

* Rastrigin (Mühlenbein et al. 1991): ``f = 10 n + sum(x_i^2 - 10 cos(2 pi x_i))``,
  global minimum ``f = 0`` at ``x = 0`` on ``[-5.12, 5.12]^n``.
* Disk-cut quadratic: ``min x0^2 + x1^2`` s.t. ``x0 + x1 >= 1``, optimum ``(0.5, 0.5)``,
  ``f = 0.5`` (KKT: ``2 x = lambda (1, 1)``).
* Bracken & McCormick (1968): ``min (x0 - 2)^2 + (x1 - 1)^2`` s.t. ``x0 - 2 x1 + 1 = 0``,
  ``x0^2 / 4 + x1^2 <= 1``; optimum ``x = (0.822876, 0.911438)``, ``f = 1.393465``.
* ZDT1 (Zitzler, Deb & Thiele 2000): ``f1 = x0``, ``g = 1 + 9 sum(x_1..)/(n - 1)``,
  ``f2 = g (1 - sqrt(f1 / g))``; Pareto front ``f2 = 1 - sqrt(f1)`` at ``g = 1``.
* DTLZ2 (Deb et al. 2002): ``g = sum((x_M - 0.5)^2)`` over the last ``k`` variables,
  ``f_i = (1 + g) prod cos(x_j pi/2) [sin(x_{M-i} pi/2)]``; Pareto front the unit sphere
  octant ``sum f_i^2 = 1``.
* CONSTR (Deb 2001, *Multi-Objective Optimization Using Evolutionary Algorithms*, §14.1):
  ``f1 = x0``, ``f2 = (1 + x1) / x0`` on ``[0.1, 1] x [0, 5]`` s.t. ``g1 = x1 + 9 x0 >= 6``,
  ``g2 = -x1 + 9 x0 >= 1``; Pareto front ``f2 = (7 - 9 f1) / f1`` for ``7/18 <= f1 <= 2/3``
  (on ``g1 = 6``) and ``f2 = 1 / f1`` for ``2/3 <= f1 <= 1`` (``x1 = 0``).
"""

from __future__ import annotations

import abc

import numpy as np
import openmdao.api as om


def _block_pattern(vec_size: int, n_out: int, n_in: int):
    """Rows/cols of a block-diagonal Jacobian (each individual depends on itself only)."""
    r = np.arange(vec_size * n_out).reshape(vec_size, n_out)
    c = np.arange(vec_size * n_in).reshape(vec_size, n_in)
    rows = np.repeat(r, n_in, axis=1).ravel()
    cols = np.tile(c, (1, n_out)).ravel()
    return rows, cols


class _AnalyticComp(om.ExplicitComponent, abc.ABC):
    """Base: input ``x`` (vec_size, n_var) -> outputs named in ``_outputs``."""

    _output_widths: tuple[tuple[str, int | None], ...] = ()

    def initialize(self):
        self.options.declare("vec_size", default=1, types=int, lower=1)
        self.options.declare("n_var", default=2, types=int, lower=1)
        self.options.declare("n_obj", default=2, types=int, lower=2)
        self.n_evaluated = 0

    def setup(self):
        N, n = self.options["vec_size"], self.options["n_var"]
        self.add_input("x", shape=(N, n), val=0.5)
        for name, width in self._widths():
            shape = (N,) if width is None else (N, width)
            self.add_output(name, shape=shape)
            rows, cols = _block_pattern(N, 1 if width is None else width, n)
            exact = type(self).jacobian is not _AnalyticComp.jacobian
            self.declare_partials(name, "x", rows=rows, cols=cols,
                                  method="exact" if exact else "cs")

    def _widths(self):
        return self._output_widths

    def compute(self, inputs, outputs):
        x = inputs["x"]
        self.n_evaluated += x.shape[0]
        for name, val in self.evaluate(x).items():
            outputs[name] = val

    def compute_partials(self, inputs, partials):
        for name, jac in self.jacobian(inputs["x"]).items():
            partials[name, "x"] = jac.ravel()

    @abc.abstractmethod
    def evaluate(self, x):
        """Return ``{output name: values}`` for the population ``x`` (N, n_var)."""

    def jacobian(self, x):
        """Analytic ``{output: d output / d x}`` as (N, width, n_var); base: complex step."""
        return {}


class RastriginComp(_AnalyticComp):
    """Rastrigin function ``f`` (vec_size,) of ``x`` (vec_size, n_var)."""

    _output_widths = (("f", None),)

    def evaluate(self, x):
        n = x.shape[1]
        return {"f": 10.0 * n + np.sum(x**2 - 10.0 * np.cos(2.0 * np.pi * x), axis=1)}

    def jacobian(self, x):
        return {"f": (2.0 * x + 20.0 * np.pi * np.sin(2.0 * np.pi * x))[:, None, :]}


class QuadraticCutComp(_AnalyticComp):
    """``f = x0^2 + x1^2`` and ``g = x0 + x1`` (constrain ``g >= 1``)."""

    _output_widths = (("f", None), ("g", None))

    def evaluate(self, x):
        return {"f": x[:, 0] ** 2 + x[:, 1] ** 2, "g": x[:, 0] + x[:, 1]}

    def jacobian(self, x):
        return {"f": 2.0 * x[:, None, :], "g": np.ones_like(x)[:, None, :]}


class BrackenMcCormickComp(_AnalyticComp):
    """``f``, equality ``h = x0 - 2 x1 + 1`` and inequality ``g = x0^2/4 + x1^2 - 1``."""

    _output_widths = (("f", None), ("h", None), ("g", None))

    def evaluate(self, x):
        x0, x1 = x[:, 0], x[:, 1]
        return {"f": (x0 - 2.0) ** 2 + (x1 - 1.0) ** 2, "h": x0 - 2.0 * x1 + 1.0,
                "g": x0**2 / 4.0 + x1**2 - 1.0}

    def jacobian(self, x):
        x0, x1 = x[:, 0], x[:, 1]
        one = np.ones_like(x0)
        return {"f": np.stack([2.0 * (x0 - 2.0), 2.0 * (x1 - 1.0)], axis=1)[:, None, :],
                "h": np.stack([one, -2.0 * one], axis=1)[:, None, :],
                "g": np.stack([x0 / 2.0, 2.0 * x1], axis=1)[:, None, :]}


class ZDT1Comp(_AnalyticComp):
    """ZDT1 objectives ``f`` (vec_size, 2) of ``x`` in ``[0, 1]^n_var``."""

    def _widths(self):
        return (("f", 2),)

    def evaluate(self, x):
        f1 = x[:, 0]
        g = 1.0 + 9.0 * np.sum(x[:, 1:], axis=1) / (x.shape[1] - 1)
        f2 = g * (1.0 - np.sqrt(f1 / g))
        return {"f": np.stack([f1, f2], axis=1)}


class DTLZ2Comp(_AnalyticComp):
    """DTLZ2 objectives ``f`` (vec_size, n_obj) of ``x`` in ``[0, 1]^n_var``."""

    def _widths(self):
        return (("f", self.options["n_obj"]),)

    def evaluate(self, x):
        M = self.options["n_obj"]
        g = np.sum((x[:, M - 1:] - 0.5) ** 2, axis=1)
        theta = x[:, : M - 1] * np.pi / 2.0
        f = np.empty((x.shape[0], M), dtype=x.dtype)
        for i in range(M):
            term = np.prod(np.cos(theta[:, : M - 1 - i]), axis=1)
            if i > 0:
                term = term * np.sin(theta[:, M - 1 - i])
            f[:, i] = (1.0 + g) * term
        return {"f": f}


class ConstrComp(_AnalyticComp):
    """Deb's CONSTR: objectives ``f`` (vec_size, 2), constraints ``g1``, ``g2`` (vec_size,)."""

    _output_widths = (("f", 2), ("g1", None), ("g2", None))

    def evaluate(self, x):
        x0, x1 = x[:, 0], x[:, 1]
        return {"f": np.stack([x0, (1.0 + x1) / x0], axis=1), "g1": x1 + 9.0 * x0,
                "g2": 9.0 * x0 - x1}


PROBLEMS = {
    "rastrigin": (RastriginComp, -5.12, 5.12),
    "quadratic_cut": (QuadraticCutComp, -2.0, 2.0),
    "bracken_mccormick": (BrackenMcCormickComp, -2.0, 2.0),
    "zdt1": (ZDT1Comp, 0.0, 1.0),
    "dtlz2": (DTLZ2Comp, 0.0, 1.0),
    "constr": (ConstrComp, np.array([0.1, 0.0]), np.array([1.0, 5.0])),
}


def make_problem(kind: str, driver: om.Driver, vec_size: int = 1, n_var: int = 2,
                 n_obj: int = 2, comm=None) -> om.Problem:
    """Build and set up a Problem for one analytic test problem.

    Parameters
    ----------
    kind : str
        One of :data:`PROBLEMS`.
    driver : om.Driver
        The driver (e.g. ``GADriver(vectorized=True, pop_size=vec_size)``).
    vec_size : int
        Population rows of the model (1 for a per-individual model).
    n_var, n_obj : int
        Design variables per individual; objectives (DTLZ2 only).
    comm : mpi4py.MPI.Comm, optional
        The Problem's communicator (``MPI.COMM_SELF`` for one model per rank under MPI).
    """
    cls, lower, upper = PROBLEMS[kind]
    prob = om.Problem(reports=False, comm=comm)
    comp = cls(vec_size=vec_size, n_var=n_var, n_obj=n_obj)
    prob.model.add_subsystem("p", comp)
    if np.ndim(lower):  # per-variable bounds, the same for every individual
        lower, upper = (np.tile(b, (vec_size, 1)) for b in (lower, upper))
    prob.model.add_design_var("p.x", lower=lower, upper=upper)
    prob.model.add_objective("p.f")
    if kind == "quadratic_cut":
        prob.model.add_constraint("p.g", lower=1.0)
    elif kind == "bracken_mccormick":
        prob.model.add_constraint("p.h", equals=0.0)
        prob.model.add_constraint("p.g", upper=0.0)
    elif kind == "constr":
        prob.model.add_constraint("p.g1", lower=6.0)
        prob.model.add_constraint("p.g2", lower=1.0)
    prob.driver = driver
    prob.setup()
    return prob


class RastriginTermComp(om.ExplicitComponent):
    """One Rastrigin term ``t = x^2 - 10 cos(2 pi x) + 10`` of a population column ``x``."""

    def initialize(self):
        self.options.declare("vec_size", default=1, types=int, lower=1)

    def setup(self):
        N = self.options["vec_size"]
        self.add_input("x", shape=(N,))
        self.add_output("t", shape=(N,))
        ar = np.arange(N)
        self.declare_partials("t", "x", rows=ar, cols=ar)

    def compute(self, inputs, outputs):
        x = inputs["x"]
        outputs["t"] = x**2 - 10.0 * np.cos(2.0 * np.pi * x) + 10.0

    def compute_partials(self, inputs, partials):
        x = inputs["x"]
        partials["t", "x"] = 2.0 * x + 20.0 * np.pi * np.sin(2.0 * np.pi * x)


class SumComp(om.ExplicitComponent):
    """``f = sum_i t_i`` over ``n_terms`` inputs ``t0, t1, ...`` of shape (vec_size,)."""

    def initialize(self):
        self.options.declare("vec_size", default=1, types=int, lower=1)
        self.options.declare("n_terms", default=2, types=int, lower=1)

    def setup(self):
        N = self.options["vec_size"]
        self.add_output("f", shape=(N,))
        ar = np.arange(N)
        for i in range(self.options["n_terms"]):
            self.add_input(f"t{i}", shape=(N,))
            self.declare_partials("f", f"t{i}", rows=ar, cols=ar, val=1.0)

    def compute(self, inputs, outputs):
        outputs["f"] = sum(inputs[f"t{i}"] for i in range(self.options["n_terms"]))


def make_rastrigin_group(driver: om.Driver, vec_size: int = 1, n_var: int = 2) -> om.Problem:
    """Rastrigin assembled from one component per dimension and a sum (``n_var + 2``
    systems), the same function as :class:`RastriginComp` in a multi-component model."""
    prob = om.Problem(reports=False)
    model = prob.model
    ivc = model.add_subsystem("dv", om.IndepVarComp())
    ivc.add_output("x", shape=(vec_size, n_var), val=0.5)
    for i in range(n_var):
        model.add_subsystem(f"term{i}", RastriginTermComp(vec_size=vec_size))
        model.connect("dv.x", f"term{i}.x", src_indices=om.slicer[:, i])
        model.connect(f"term{i}.t", f"sum.t{i}")
    model.add_subsystem("sum", SumComp(vec_size=vec_size, n_terms=n_var))
    model.add_design_var("dv.x", lower=-5.12, upper=5.12)
    model.add_objective("sum.f")
    prob.driver = driver
    prob.setup()
    return prob
