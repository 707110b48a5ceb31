"""Optional local polish of the GA's best design with ``scipy.optimize.minimize``.

The GA locates the basin; a local method refines the design inside it (the "noise floor"
remedy of DESIGN.md §5). The polished design is accepted only if it is feasible and its
objective is lower than the GA's best. Gradients for gradient-based methods are forward
differences evaluated as one batch: with a vectorized model the ``n_var + 1`` stencil
points fill one model run.

With ``scaling="bounds"`` the method works on the variables mapped onto the unit box by
their bounds (:class:`UnitBox`, ``x = xl + s (xu - xl)``), the scaling by transformation of
variables of Gill, Murray and Wright, "Practical Optimization" (1981), sec. 8.7, and Nocedal
and Wright, "Numerical Optimization" (2nd ed.), sec. 2.2. SLSQP's and L-BFGS-B's
quasi-Newton matrices start from the identity, so on raw variables whose ranges differ by
orders of magnitude (the vehicle element's steering ratio spans 0.5, its tire ``a3`` 968
N/deg) their first steps follow the widest variable and they stop far from the optimum.
The default, ``"none"``, keeps the raw variables; of the shipped studies the brand-concept
ones set ``"bounds"`` (docs/performance.md, sections 12 and 13, give what the scaling
changes in each).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import Bounds, minimize

from mdo_handling.ga.evaluation import Evaluation, ModelEvaluator

CONSTRAINED_METHODS = ("SLSQP", "COBYLA", "COBYQA", "trust-constr")
GRADIENT_METHODS = ("SLSQP", "L-BFGS-B", "trust-constr", "BFGS", "CG", "TNC")
RELATIVE_FTOL_METHODS = ("SLSQP", "L-BFGS-B")
"""Methods whose ``ftol`` option :func:`polish`'s ``relative_ftol`` sets."""
STENCIL_WITH_VALUE_METHODS = ("L-BFGS-B",)
"""Methods that ask for the gradient at every point whose value they ask for (L-BFGS-B's
line search evaluates both together): their value comes from the forward-difference
stencil's first row, so each point costs one model run instead of two (a padded one-row
run for the value, then the stencil). SLSQP's line search asks for values alone."""


@dataclass
class PolishResult:
    """Outcome of a local polish.

    Attributes
    ----------
    method : str
        SciPy method name.
    accepted : bool
        Whether the polished design replaced the GA's best.
    f_before, f_after : float
        Driver-scaled objective at the start and the end.
    feasible : bool
        Whether the polished end point satisfies every constraint.
    n_evaluations : int
        Individuals evaluated by the polish.
    message : str
        SciPy's message.
    x : ndarray
        Polished genome (driver-scaled), accepted or not.
    """

    method: str
    accepted: bool
    f_before: float
    f_after: float
    feasible: bool
    n_evaluations: int
    message: str
    x: np.ndarray


SCALINGS = ("none", "bounds")
"""Variables the polish's method works on: the raw ones, or the unit box of the bounds."""


class UnitBox:
    """The affine map of the box ``[xl, xu]`` onto ``[0, 1]`` per variable.

    A variable with ``xu == xl`` keeps a unit scale and the bounds ``[0, 0]`` (it is held).
    ``scaled=False`` is the identity on the raw variables, bounds ``[xl, xu]``.
    """

    def __init__(self, xl, xu, scaled: bool = True):
        xl = np.asarray(xl, dtype=float)
        xu = np.asarray(xu, dtype=float)
        self.scaled = scaled
        if scaled:
            free = xu > xl
            self.xl, self.span = xl, np.where(free, xu - xl, 1.0)
            self.bounds = Bounds(np.zeros_like(self.span), free.astype(float))
        else:
            self.xl, self.span = np.zeros_like(xl), np.ones_like(xl)
            self.bounds = Bounds(xl, xu)

    def to_x(self, s) -> np.ndarray:
        """The design of coordinates ``s``."""
        s = np.asarray(s, dtype=float)
        return self.xl + s * self.span if self.scaled else s

    def to_s(self, x) -> np.ndarray:
        """The coordinates of design ``x``."""
        x = np.asarray(x, dtype=float)
        return (x - self.xl) / self.span if self.scaled else x

    def gradient(self, g) -> np.ndarray:
        """A gradient in ``x`` (last axis the variables) as one in ``s``."""
        return g * self.span if self.scaled else g


class _CachedModel:
    """Evaluate points and forward-difference stencils once, share them between callbacks."""

    def __init__(self, evaluator: ModelEvaluator, xl, xu, fd_step: float):
        self.evaluator, self.xl, self.xu, self.h = evaluator, xl, xu, fd_step
        self.cache: dict[bytes, Evaluation] = {}
        self.grad_cache: dict[bytes, tuple] = {}

    def at(self, x) -> Evaluation:
        x = np.clip(np.asarray(x, dtype=float), self.xl, self.xu)
        key = x.tobytes()
        if key not in self.cache:
            self.cache[key] = self.evaluator(x[None, :])
        return self.cache[key]

    def gradients(self, x):
        """Forward differences of F[0], G and H, stepping inward at the upper bound."""
        x = np.clip(np.asarray(x, dtype=float), self.xl, self.xu)
        key = x.tobytes()
        if key not in self.grad_cache:
            step = self.h * np.maximum(1.0, np.abs(x))
            step = np.where(x + step > self.xu, -step, step)
            pts = np.vstack([x, x + np.diag(step)])
            ev = self.evaluator(pts)
            self.cache.setdefault(key, Evaluation(*(a[:1] for a in (
                ev.F, ev.G, ev.H, ev.F_model, ev.C_model, ev.failed))))
            d = step[:, None]
            self.grad_cache[key] = (
                (ev.F[1:, 0] - ev.F[0, 0]) / step,
                ((ev.G[1:, :-1] - ev.G[0, :-1]) / d).T,
                ((ev.H[1:] - ev.H[0]) / d).T,
            )
        return self.grad_cache[key]


def is_feasible(ev: Evaluation, ieq_tol: float, eq_tol: float) -> bool:
    """Inequalities ``<= ieq_tol``, equalities within ``eq_tol``, evaluation not failed."""
    return bool(np.all(ev.G[0, :-1] <= ieq_tol) and not ev.failed[0]
                and np.all(np.abs(ev.H[0]) <= eq_tol))


def polish(evaluator: ModelEvaluator, x0, f0: float, xl, xu, method: str, maxiter: int,
           ieq_tol: float, eq_tol: float, fd_step: float = 1e-6,
           relative_ftol: float | None = None, scaling: str = "none") -> PolishResult:
    """Minimize the first objective from ``x0`` with ``scipy.optimize.minimize``.

    Constraints are handed to methods in :data:`CONSTRAINED_METHODS` (``g <= 0`` becomes
    SciPy's ``-g >= 0``); other methods see the bounds only and their end point must
    still pass the feasibility check to be accepted.

    With ``relative_ftol`` the method minimizes ``f / |f0|`` with that ``ftol``. SLSQP's
    ``ftol`` is absolute (its default 1e-6 stops a penalty-only objective of size 1e-5, an
    ATC child tracking its targets, at gaps of about 1 %), and L-BFGS-B's is relative to
    ``max(|f|, 1)``; on the objective scaled by its starting value both stop at the same
    relative improvement whatever the objective's magnitude. The argmin is unchanged.

    ``scaling`` (:data:`SCALINGS`): ``"bounds"`` runs the method on the unit box of the
    bounds (:class:`UnitBox`; the forward-difference steps stay those of ``x``).
    """
    if scaling not in SCALINGS:
        raise ValueError(f"polish scaling {scaling!r}: expected one of {SCALINGS}")
    n0 = evaluator.n_evaluations
    model = _CachedModel(evaluator, np.asarray(xl), np.asarray(xu), fd_step)
    box = UnitBox(xl, xu, scaled=scaling == "bounds")
    use_grad = method in GRADIENT_METHODS
    options: dict = {"maxiter": maxiter}
    scale = 1.0
    if relative_ftol is not None:
        scale = 1.0 / max(abs(float(f0)), np.finfo(float).tiny)
        if method in RELATIVE_FTOL_METHODS:
            options["ftol"] = relative_ftol
    kwargs: dict = {"method": method, "bounds": box.bounds, "options": options}
    if use_grad:  # d/ds = d/dx * (xu - xl): the stencil steps stay those of x
        kwargs["jac"] = lambda s: scale * box.gradient(model.gradients(box.to_x(s))[0])
    lay = evaluator.layout
    if method in CONSTRAINED_METHODS:
        cons = []
        if lay.n_ieq:
            c = {"type": "ineq", "fun": lambda s: -model.at(box.to_x(s)).G[0, :-1]}
            if use_grad:
                c["jac"] = lambda s: -box.gradient(model.gradients(box.to_x(s))[1])
            cons.append(c)
        if lay.n_eq:
            c = {"type": "eq", "fun": lambda s: model.at(box.to_x(s)).H[0]}
            if use_grad:
                c["jac"] = lambda s: box.gradient(model.gradients(box.to_x(s))[2])
            cons.append(c)
        if cons:
            kwargs["constraints"] = cons

    def objective(s) -> float:
        x = box.to_x(s)
        if method in STENCIL_WITH_VALUE_METHODS:
            model.gradients(x)  # the value is the stencil's first row: one model run
        return scale * float(model.at(x).F[0, 0])

    res = minimize(objective, box.to_s(x0), **kwargs)
    x = np.clip(box.to_x(res.x), xl, xu)
    ev = model.at(x)
    feasible = is_feasible(ev, ieq_tol, eq_tol)
    f_after = float(ev.F[0, 0])
    return PolishResult(method, feasible and f_after < f0, float(f0), f_after, feasible,
                        evaluator.n_evaluations - n0, str(res.message), x)
