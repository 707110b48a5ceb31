"""Augmented-Lagrangian relaxation of the target/response consistency (Eq. 3-4, DESIGN.md §5).

For every link (a parent target ``t`` tied to a child response ``r``):

* consistency ``c = t - r``;
* penalty (Eq. 4) ``pi(c) = v^T c + ||w o c||_2^2`` with multipliers ``v`` and weights ``w``;
* multiplier update (method of multipliers, Tosserams et al. 2006, Eq. 20)
  ``v <- v + 2 w o w o c``;
* weight update (Tosserams et al. 2006, Eq. 21) ``w_i <- beta w_i`` where
  ``|c_i| > gamma |c_i(previous)|`` (the consistency did not shrink enough), otherwise
  unchanged; capped at ``w_max`` (DESIGN.md §5: uncapped growth freezes alternating
  sub-problems at consistent but non-optimal points).

:class:`ALPenaltyComp` evaluates ``c``, ``pi`` and ``sum_j f_j + sum pi`` for a whole
population (leading axis ``vec_size``) with sparse analytic partials.
"""

from __future__ import annotations

import numpy as np
import openmdao.api as om


def al_penalty(c: np.ndarray, v: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Return ``v^T c + ||w o c||^2`` for each row of ``c`` (shape ``(N, n)`` -> ``(N,)``)."""
    c = np.atleast_2d(c)
    return c @ v + (c * c) @ (w * w)


def update_multipliers(v: np.ndarray, w: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Return ``v + 2 w o w o c`` (first-order multiplier update of the method of multipliers)."""
    return v + 2.0 * w * w * c


def update_weights(w: np.ndarray, c: np.ndarray, c_previous: np.ndarray, beta: float,
                   gamma: float, w_max: float, hold_below: float = 0.0) -> np.ndarray:
    """Return the weights multiplied by ``beta`` where ``|c| > gamma |c_previous|``, capped.

    The rule of Tosserams et al. (2006, Eq. 19). With ``hold_below > 0`` an entry whose
    ``|c|`` is already at or below ``hold_below`` keeps its weight: with a stochastic
    sub-solver the gaps of consistent entries scatter about the solver's noise floor, the
    classic rule then grows their weights every other iteration, and the multiplier update
    ``2 w**2 c`` and the dual residual grow with ``w**2`` until the run cannot converge
    (measured: the maximum-performance Sporty concept, gaps below 3e-4 from iteration 18,
    dual residual rising from 7e-3 to 0.13 by iteration 25).

    Parameters
    ----------
    w : numpy.ndarray
        Current weights (positive).
    c, c_previous : numpy.ndarray
        Consistency of this and of the previous outer iteration.
    beta : float
        Growth factor, ``>= 1`` (``1`` keeps the weights constant).
    gamma : float
        Required reduction ratio in ``(0, 1]``.
    w_max : float
        Cap on every weight.
    hold_below : float
        Entries with ``|c| <= hold_below`` do not grow (0: the classic rule).
    """
    grow = (np.abs(c) > gamma * np.abs(c_previous)) & (np.abs(c) > hold_below)
    return np.minimum(np.where(grow, beta * w, w), w_max)


def balance_weights(w: np.ndarray, c: np.ndarray, step: np.ndarray, ratio: float,
                    factor: float, consistent: float, w_min: float) -> np.ndarray:
    """Return the weights divided by ``factor`` where a consistent target outruns its gap.

    Residual balancing of ADMM (Boyd et al. 2011, "Distributed optimization and statistical
    learning via ADMM", sec. 3.4.1; He, Yang & Wang 2000, JOTA 106), per entry and in the
    target's own units: an entry whose gap is within ``consistent`` and whose target moved
    more than ``ratio`` times that gap in the last outer iteration (``|t_k - t_(k-1)| >
    ratio |c|``) is limited by its step, not by its consistency. The parent's step of such a
    target is ``-(grad_t f + v) / (2 w**2)`` (the stationarity of Eq. 3's penalty), so
    dividing ``w`` by ``factor`` lets it move ``factor**2`` farther along a direction its
    child follows, where with a constant weight it creeps by about the gap per iteration
    (measured on the maximum-performance Comfort concept: the scrub-radius target moved
    0.17 mm per iteration for 35 iterations at a gap of 0.024 mm). Entries outside
    ``consistent`` are left to :func:`update_weights`, so a gap that opens gains weight again.

    Parameters
    ----------
    w : numpy.ndarray
        Current weights (positive).
    c : numpy.ndarray
        Consistency ``t - r`` of this outer iteration.
    step : numpy.ndarray
        The target's change ``t_k - t_(k-1)`` over this outer iteration.
    ratio : float
        Step-to-gap ratio above which the weight is lowered (``> 0``).
    factor : float
        Division factor, ``> 1``.
    consistent : float
        Only entries with ``|c| <= consistent`` are lowered.
    w_min : float
        Floor of a lowered weight (a weight already below it is left as it is).
    """
    shrink = (np.abs(c) <= consistent) & (np.abs(step) > ratio * np.abs(c))
    return np.where(shrink, np.maximum(w / factor, np.minimum(w, w_min)), w)


class ALPenaltyComp(om.ExplicitComponent):
    """Consistency, augmented-Lagrangian penalty and penalized objective of a population.

    Options
    -------
    vec_size : int
        Population size ``N``.
    links : list of (name, shape, units)
        One entry per link; inputs ``t__<name>`` and ``r__<name>`` of shape ``(N, *shape)``,
        multipliers ``v__<name>`` and weights ``w__<name>`` of shape ``shape``, output
        ``c__<name> = t - r``.
    objectives : list of str
        Names of objective inputs ``f__<name>`` (shape ``(N,)``) added to the penalty.

    Outputs
    -------
    penalty : (N,)
        ``sum_links pi(c)``.
    objective : (N,)
        ``sum_objectives f + penalty`` (Eq. 3 restricted to the links and objectives given).
    """

    def initialize(self) -> None:
        self.options.declare("vec_size", types=int, default=1, lower=1)
        self.options.declare("links", types=list, default=[])
        self.options.declare("objectives", types=list, default=[])
        self.evaluations = 0
        self.gradient_evaluations = 0

    def setup(self) -> None:
        N = self.options["vec_size"]
        rows_diag = np.arange(N)
        for name in self.options["objectives"]:
            self.add_input(f"f__{name}", shape=(N,), desc=f"objective of element {name}")
        self.add_output("penalty", shape=(N,), desc="sum of AL penalties of the links")
        self.add_output("objective", shape=(N,), desc="objectives plus AL penalties (Eq. 3)")
        for name in self.options["objectives"]:
            self.declare_partials("objective", f"f__{name}", rows=rows_diag, cols=rows_diag,
                                  val=1.0)
        for name, shape, units in self.options["links"]:
            dims = (shape,) if isinstance(shape, int) else tuple(shape)
            n = int(np.prod(dims))
            self.add_input(f"t__{name}", shape=(N, *dims), units=units, desc="target")
            self.add_input(f"r__{name}", shape=(N, *dims), units=units, desc="response")
            self.add_input(f"v__{name}", val=0.0, shape=dims, desc="Lagrange multipliers")
            self.add_input(f"w__{name}", val=1.0, shape=dims, desc="penalty weights")
            self.add_output(f"c__{name}", shape=(N, *dims), units=units,
                            desc="consistency t - r")
            ar = np.arange(N * n)
            self.declare_partials(f"c__{name}", f"t__{name}", rows=ar, cols=ar, val=1.0)
            self.declare_partials(f"c__{name}", f"r__{name}", rows=ar, cols=ar, val=-1.0)
            rows = np.repeat(np.arange(N), n)
            for out in ("penalty", "objective"):
                self.declare_partials(out, [f"t__{name}", f"r__{name}"], rows=rows, cols=ar)
                self.declare_partials(out, [f"v__{name}", f"w__{name}"])

    def _gaps(self, inputs):
        N = self.options["vec_size"]
        for name, _shape, _units in self.options["links"]:
            t = inputs[f"t__{name}"].reshape(N, -1)
            r = inputs[f"r__{name}"].reshape(N, -1)
            v = inputs[f"v__{name}"].ravel()
            w = inputs[f"w__{name}"].ravel()
            yield name, t - r, v, w

    def compute(self, inputs, outputs) -> None:
        N = self.options["vec_size"]
        self.evaluations += N
        total = np.zeros(N, dtype=inputs._get_data().dtype)
        for name, c, v, w in self._gaps(inputs):
            outputs[f"c__{name}"] = c.reshape(outputs[f"c__{name}"].shape)
            total = total + al_penalty(c, v, w)
        outputs["penalty"] = total
        for name in self.options["objectives"]:
            total = total + inputs[f"f__{name}"]
        outputs["objective"] = total

    def compute_partials(self, inputs, partials) -> None:
        self.gradient_evaluations += 1
        for name, c, v, w in self._gaps(inputs):
            dpi_dc = (v + 2.0 * w * w * c).ravel()
            for out in ("penalty", "objective"):
                partials[out, f"t__{name}"] = dpi_dc
                partials[out, f"r__{name}"] = -dpi_dc
                partials[out, f"v__{name}"] = c
                partials[out, f"w__{name}"] = 2.0 * w * c * c

