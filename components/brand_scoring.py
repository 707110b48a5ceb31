"""Brand scoring: metrics -> normalized metrics -> attributes -> objectives (§4.3, Eq. 2, 5).

Formulas
--------
* Normalization (§4.3): ``K_k = m_k / m_ref,k``; for metrics declared ``abs_ratio``
  ``K_k = |m_k / m_ref,k|`` (case study 5's abs(K17)). Table 5's directions are stated for
  the dissertation's reference vehicle, whose metric signs the definitions carry
  (``s_k = sign(reference_value)``, Table 8). When the reference handed in has that sign,
  ``K_k = m_k / m_ref,k`` exactly. When a model's reference comes out with the opposite sign
  (e.g. a torque lead instead of a lag), ``m / m_ref`` would silently reverse Table 5's
  direction, so the ratio's first-order continuation ``K_k = 1 + s_k (m_k - m_ref,k) /
  |m_ref,k|`` is used instead: it is 1 at the reference and grows with ``m`` exactly as the
  ratio does for a reference of the expected sign. The general form used for every metric is
  therefore ``K = 1 + s (m - r) / |r|``, which equals ``m / r`` whenever ``sign(r) = s``.
* Attributes (Eq. 2 with Table 5): ``A_j = (sum_{k max} K_k - sum_{k min} K_k) / n_j``,
  where ``n_j`` is the number of metrics associated with attribute ``j``. The associations
  come from the metric definitions handed in as an option, never from this module.
* Weighted goal programming (Eq. 5): ``f_goal = sum_j w_j |A_j - y_j|`` with brand DNA
  weights ``w`` and desired attribute targets ``y``.
* Benchmark matching (case study 4): ``f_bench = sum_k u_k |m_k - b_k| / |b_k|``, the
  weighted sum of each metric's difference from the benchmark vehicle relative to the
  benchmark value (the same absolute-deviation form as Eq. 5).

Every input and output carries a leading population axis of length ``vec_size``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import openmdao.api as om

from components.units import declared_units

ATTRIBUTES: tuple[str, ...] = ("sporty", "fun_to_drive", "comfort", "safety")


def _cabs(x: np.ndarray) -> np.ndarray:
    """Absolute value that stays analytic under complex step."""
    return np.where(np.real(x) < 0.0, -x, x)


def _csign(x: np.ndarray) -> np.ndarray:
    return np.where(np.real(x) < 0.0, -1.0, 1.0)


def association_matrix(metrics: Sequence[Any]) -> np.ndarray:
    """Return ``A`` (4 x M): ``A[j, k] = sign / n_j`` from the metrics' Table 5 associations.

    Parameters
    ----------
    metrics : sequence
        Objects with ``id`` and ``attributes`` (mapping attribute -> +1/-1).
    """
    A = np.zeros((len(ATTRIBUTES), len(metrics)))
    for k, m in enumerate(metrics):
        for attr, sign in m.attributes.items():
            A[ATTRIBUTES.index(attr), k] = sign
    counts = np.count_nonzero(A, axis=1)
    return A / np.where(counts == 0, 1, counts)[:, None]


def expected_signs(metrics: Sequence[Any]) -> np.ndarray:
    """Return ``s_k``: the sign of each definition's reference value (+1 when unknown)."""
    return np.array([-1.0 if (m.reference_value or 1.0) < 0 else 1.0 for m in metrics])


def normalize(values: np.ndarray, reference: np.ndarray, abs_mask: np.ndarray,
              signs: np.ndarray | None = None) -> np.ndarray:
    """Return the normalized metrics ``K`` (N x M), see the module notes.

    ``K = 1 + s (m - r) / |r|`` (= ``m / r`` when ``sign(r) = s``), and ``|m / r|`` where
    ``abs_mask``. ``signs`` (``s``) defaults to the reference's own signs (plain ratio).
    """
    s = _csign(reference) if signs is None else signs
    continued = 1.0 + s * (values - reference) / _cabs(reference)
    return np.where(abs_mask, _cabs(values / reference), continued)


def rowwise_product(x: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return ``x @ b`` (``x`` (N, K), ``b`` (K,) or (K, J)) row by row.

    A BLAS product's rounding can depend on how many rows it is given, so a design's
    attributes would differ in the last bit between a population of 7 and the 4 rows one
    MPI rank evaluates of it (measured: Eq. 5 by 2e-15, which a polish's forward
    differences magnify to 1e-7). A product summed along the last axis is the same for
    every row whatever the batch.
    """
    if b.ndim == 1:
        return (x * b).sum(axis=-1)
    return (x[:, None, :] * b.T[None, :, :]).sum(axis=-1)


def attributes(
    values: np.ndarray, reference: np.ndarray, metrics: Sequence[Any]
) -> np.ndarray:
    """Return the four attributes (N x 4) of metric values (N x M) against a reference (M,)."""
    abs_mask = np.array([m.normalization == "abs_ratio" for m in metrics])
    K = normalize(np.atleast_2d(values), np.asarray(reference, float), abs_mask,
                  expected_signs(metrics))
    return rowwise_product(K, association_matrix(metrics).T)


def goal_deviation(attrs: np.ndarray, targets: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Return Eq. 5, ``sum_j w_j |A_j - y_j|``, for each row of ``attrs`` (N x 4)."""
    return rowwise_product(_cabs(np.atleast_2d(attrs) - targets), np.asarray(weights))


class BrandScoringComp(om.ExplicitComponent):
    """Normalized metrics, brand attributes and the goal/benchmark objectives.

    Options
    -------
    metrics : list
        Metric definitions (objects with ``id``, ``units``, ``attributes``,
        ``normalization``, ``reference_value``), usually the metric plugins.
    vec_size : int
        Population size N.

    Inputs
    ------
    <id> : (N,)
        Metric values in the metric's units.
    <id>_ref : (1,)
        Reference vehicle's value (default: the definition's ``reference_value``).
    <id>_benchmark : (1,)
        Benchmark vehicle's value (case study 4); defaults to the reference value.
    attribute_targets, attribute_weights : (4,)
        Desired attributes ``y`` and brand DNA weights ``w`` of Eq. 5.
    benchmark_weights : (M,)
        Weights ``u`` of the benchmark-matching objective.

    Outputs
    -------
    <id>_normalized : (N,)
        ``K_k``.
    sporty, fun_to_drive, comfort, safety : (N,)
        The attributes of Eq. 2.
    goal_deviation : (N,)
        Eq. 5.
    benchmark_deviation : (N,)
        Benchmark-matching objective.
    """

    def initialize(self) -> None:
        self.options.declare("metrics", types=(list, tuple), desc="metric definitions")
        self.options.declare("vec_size", default=1, types=int, lower=1, desc="population size")

    def setup(self) -> None:
        metrics = list(self.options["metrics"])
        if not metrics:
            raise ValueError(f"{self.msginfo}: option 'metrics' is empty")
        n = self.options["vec_size"]
        self._ids = [m.id for m in metrics]
        self._A = association_matrix(metrics)
        self._abs = np.array([m.normalization == "abs_ratio" for m in metrics])
        self._sign = expected_signs(metrics)
        for m in metrics:
            ref = m.reference_value
            if ref is None or ref == 0.0:
                raise ValueError(
                    f"{self.msginfo}: metric {m.id!r} needs a non-zero reference value to be "
                    f"normalized, got {ref!r}"
                )
            units = declared_units(m.units)
            self.add_input(m.id, np.full(n, ref), units=units, desc=m.description)
            self.add_input(f"{m.id}_ref", ref, units=units, desc="reference vehicle value")
            self.add_input(f"{m.id}_benchmark", ref, units=units, desc="benchmark value")
            self.add_output(f"{m.id}_normalized", np.ones(n), desc="metric / reference")
        self.add_input("attribute_targets", np.zeros(len(ATTRIBUTES)), desc="Eq. 5 goals y")
        self.add_input("attribute_weights", np.full(len(ATTRIBUTES), 0.25), desc="Eq. 5 weights w")
        self.add_input("benchmark_weights", np.ones(len(metrics)), desc="benchmark weights u")
        for attr in ATTRIBUTES:
            self.add_output(attr, np.zeros(n), desc=f"{attr} attribute (Eq. 2)")
        self.add_output("goal_deviation", np.zeros(n), desc="weighted goal programming (Eq. 5)")
        self.add_output("benchmark_deviation", np.zeros(n), desc="benchmark-matching objective")

        # per output, the inputs of the diagonal pattern (a design's metric) and of the
        # first-column pattern (a scalar reference or benchmark); one declaration each
        pairs: dict[str, tuple[list[str], list[str]]] = {}
        for k, mid in enumerate(self._ids):
            associated = [a for j, a in enumerate(ATTRIBUTES) if self._A[j, k] != 0.0]
            # a metric no attribute uses moves neither the attributes nor Eq. 5's objective
            for out in (f"{mid}_normalized", *associated,
                        *(["goal_deviation"] if associated else [])):
                diag_wrt, first_wrt = pairs.setdefault(out, ([], []))
                diag_wrt.append(mid)
                first_wrt.append(f"{mid}_ref")
            diag_wrt, first_wrt = pairs.setdefault("benchmark_deviation", ([], []))
            diag_wrt.append(mid)
            first_wrt.append(f"{mid}_benchmark")
        diag = np.arange(n)
        zeros = np.zeros(n, dtype=int)
        for out, (diag_wrt, first_wrt) in pairs.items():
            self.declare_partials(out, diag_wrt, rows=diag, cols=diag)
            self.declare_partials(out, first_wrt, rows=diag, cols=zeros)
        self.declare_partials("goal_deviation", ["attribute_targets", "attribute_weights"])
        self.declare_partials("benchmark_deviation", "benchmark_weights")

    def _gather(self, inputs):
        m = np.stack([inputs[i] for i in self._ids], axis=1)
        ref = np.array([inputs[f"{i}_ref"][0] for i in self._ids])
        bench = np.array([inputs[f"{i}_benchmark"][0] for i in self._ids])
        return m, ref, bench

    def compute(self, inputs, outputs) -> None:
        m, ref, bench = self._gather(inputs)
        K = normalize(m, ref, self._abs, self._sign)
        A = rowwise_product(K, self._A.T)
        for k, mid in enumerate(self._ids):
            outputs[f"{mid}_normalized"] = K[:, k]
        for j, attr in enumerate(ATTRIBUTES):
            outputs[attr] = A[:, j]
        outputs["goal_deviation"] = goal_deviation(
            A, inputs["attribute_targets"], inputs["attribute_weights"]
        )
        outputs["benchmark_deviation"] = rowwise_product(
            _cabs(m - bench) / _cabs(bench), inputs["benchmark_weights"])

    def compute_partials(self, inputs, partials) -> None:
        m, ref, bench = self._gather(inputs)
        ratio = m / ref
        s_abs = _csign(ratio)  # d|ratio|/d(ratio)
        absr = _cabs(ref)
        # K = 1 + s (m - r)/|r|:  dK/dm = s/|r|,  dK/dr = -s/|r| - s (m - r) sign(r)/r**2
        dK_dm = np.where(self._abs, s_abs / ref, self._sign / absr)  # (N, M)
        dK_dref = np.where(
            self._abs, -s_abs * m / ref**2,
            -self._sign / absr - self._sign * (m - ref) * _csign(ref) / ref**2,
        )
        A = rowwise_product(normalize(m, ref, self._abs, self._sign), self._A.T)
        gsign = _csign(A - inputs["attribute_targets"]) * inputs["attribute_weights"]  # (N, 4)
        dg_dK = rowwise_product(gsign, self._A)  # (N, M)
        dsign = _csign(m - bench)
        u = inputs["benchmark_weights"]
        absb = _cabs(bench)
        for k, mid in enumerate(self._ids):
            partials[f"{mid}_normalized", mid] = dK_dm[:, k]
            partials[f"{mid}_normalized", f"{mid}_ref"] = dK_dref[:, k]
            for j, attr in enumerate(ATTRIBUTES):
                if self._A[j, k] == 0.0:
                    continue
                partials[attr, mid] = self._A[j, k] * dK_dm[:, k]
                partials[attr, f"{mid}_ref"] = self._A[j, k] * dK_dref[:, k]
            if np.any(self._A[:, k] != 0.0):
                partials["goal_deviation", mid] = dg_dK[:, k] * dK_dm[:, k]
                partials["goal_deviation", f"{mid}_ref"] = dg_dK[:, k] * dK_dref[:, k]
            partials["benchmark_deviation", mid] = u[k] * dsign[:, k] / absb[k]
            partials["benchmark_deviation", f"{mid}_benchmark"] = u[k] * (
                -dsign[:, k] / absb[k]
                - _cabs(m[:, k] - bench[k]) * _csign(bench[k]) / bench[k] ** 2
            )
        partials["goal_deviation", "attribute_targets"] = -gsign
        partials["goal_deviation", "attribute_weights"] = _cabs(A - inputs["attribute_targets"])
        partials["benchmark_deviation", "benchmark_weights"] = _cabs(m - bench) / absb
