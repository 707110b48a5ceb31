"""Market research to brand targets (dissertation §4.1, case study 1 steps one to four).

Formulas
--------
With brand ratings ``R_b,a`` on a 1-5 scale for attribute ``a`` (Table 2):

* % difference from the reference brand (Table 2, right half):
  ``p_b,a = 100 (R_b,a / R_ref,a - 1)``. The file's published values are used when given.
* Brand DNA weights (Table 3): each brand's ratings normalized to sum to one,
  ``w_b,a = R_b,a / sum_a' R_b,a'``. This reproduces every entry of Table 3 to 0.001.
* Desired attribute targets (case study 1, step three): the reference vehicle's attribute
  moved by the brand's % difference, ``y_b,a = A_ref,a + |A_ref,a| p_b,a / 100``. For the
  negative reference attributes of the dissertation this equals its printed
  ``A_ref (1 - p/100)``; writing it with ``|A_ref|`` keeps "a positive % difference is an
  improvement" true when a reference attribute is positive.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mdo_handling import ATTRIBUTES
from mdo_handling import schema as s
from mdo_handling.documents import load_document
from mdo_handling.registry import metric_definitions

_ratings = s.section({a: s.number(f"{a} rating", minimum=1.0, maximum=5.0) for a in ATTRIBUTES})
_percents = s.section({a: s.number(f"{a} % difference", minimum=-100.0) for a in ATTRIBUTES})
_weights = s.section({a: s.number(f"{a} weight", minimum=0.0, maximum=1.0) for a in ATTRIBUTES})

MARKET_SCHEMA = s.section(
    {
        "schema_version": s.integer("Version of the market-data schema.", choices=[1]),
        "kind": s.string("Must be 'market_data'.", choices=["market_data"]),
        "name": s.string("Data-set name.", default=""),
        "source": s.string("Where the ratings come from.", default=""),
        "reference_brand": s.string("Brand the % differences are taken against."),
        "attributes": s.list_of(s.string(choices=list(ATTRIBUTES)), "Attribute order.",
                                default=list(ATTRIBUTES)),
        "ratings": s.mapping_of(_ratings, "Absolute ratings per brand (Table 2)."),
        "published_percent_difference": s.mapping_of(
            _percents, "Published % differences (Table 2); computed when absent.", default={}),
        "tradeoff_weights": s.mapping_of(
            _weights, "Named weight sets, e.g. Table 12's maximum-performance sets.", default={}),
    },
    "Brand ratings from market research.",
)


@dataclass
class MarketData:
    """Brand ratings and derived quantities.

    Attributes
    ----------
    ratings : dict
        Brand -> attribute ratings, shape ``(4,)`` in :data:`ATTRIBUTES` order.
    reference_brand : str
        The brand the % differences are taken against.
    published_pct : dict
        Brand -> published % differences (may be empty).
    tradeoff_weights : dict
        Name -> weight set, shape ``(4,)``.
    file : str
        Where the data came from.
    """

    ratings: dict[str, np.ndarray]
    reference_brand: str
    published_pct: dict[str, np.ndarray]
    tradeoff_weights: dict[str, np.ndarray]
    file: str = ""

    @property
    def brands(self) -> list[str]:
        """Brands other than the reference, in file order."""
        return [b for b in self.ratings if b != self.reference_brand]

    def computed_pct_difference(self, brand: str) -> np.ndarray:
        """Return the % differences of ``brand`` computed from the ratings."""
        return percent_difference(self.ratings[brand], self.ratings[self.reference_brand])

    def pct_difference(self, brand: str) -> np.ndarray:
        """Return the published % differences of ``brand`` if given, else computed ones."""
        if brand in self.published_pct:
            return self.published_pct[brand]
        return self.computed_pct_difference(brand)

    def dna_weights(self, brand: str) -> np.ndarray:
        """Return the brand DNA weights of ``brand`` (Table 3)."""
        return dna_weights(self.ratings[brand])

    def desired_targets(self, brand: str, reference_attributes: np.ndarray) -> np.ndarray:
        """Return the desired attribute targets of ``brand`` (case study 1, step three)."""
        return desired_targets(reference_attributes, self.pct_difference(brand))


def percent_difference(ratings: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Return ``100 (ratings / reference - 1)`` (Table 2's % difference)."""
    return 100.0 * (np.asarray(ratings, float) / np.asarray(reference, float) - 1.0)


def dna_weights(ratings: np.ndarray) -> np.ndarray:
    """Return ratings normalized to sum to one (Table 3's brand DNA weights)."""
    r = np.asarray(ratings, float)
    return r / r.sum(axis=-1, keepdims=True)


def desired_targets(reference_attributes: np.ndarray, pct: np.ndarray) -> np.ndarray:
    """Return ``A_ref + |A_ref| pct / 100`` (case study 1, step three)."""
    a = np.asarray(reference_attributes, float)
    return a + np.abs(a) * np.asarray(pct, float) / 100.0


def load_market(file: str | Path) -> MarketData:
    """Read and validate a market-data YAML file.

    Raises
    ------
    StudyError
        On any problem, naming the file, line and key; also when the reference brand has
        no ratings or a published % difference names an unknown brand.
    """
    data = load_document(file, MARKET_SCHEMA)
    order = data["attributes"]
    if sorted(order) != sorted(ATTRIBUTES):
        _fail(file, "attributes", f"must list each of {', '.join(ATTRIBUTES)} once")

    def vec(d: dict) -> np.ndarray:
        return np.array([d[a] for a in ATTRIBUTES], float)

    ratings = {b: vec(r) for b, r in data["ratings"].items()}
    if data["reference_brand"] not in ratings:
        _fail(file, "reference_brand", f"{data['reference_brand']!r} has no ratings; brands: "
              f"{', '.join(ratings)}")
    for brand in data["published_percent_difference"]:
        if brand not in ratings:
            _fail(file, f"published_percent_difference.{brand}",
                  f"brand {brand!r} has no ratings; brands: {', '.join(ratings)}")
    return MarketData(
        ratings=ratings,
        reference_brand=data["reference_brand"],
        published_pct={b: vec(p) for b, p in data["published_percent_difference"].items()},
        tradeoff_weights={n: vec(w) for n, w in data["tradeoff_weights"].items()},
        file=str(file),
    )


def _fail(file: str | Path, key: str, message: str) -> None:
    from mdo_handling.schema import Problem, StudyError

    raise StudyError([Problem(str(file), None, key, message)])


def _metric_vector(metrics: list[Any], values: dict[str, float], what: str) -> np.ndarray:
    unknown = sorted(set(values) - {m.id for m in metrics})
    if unknown:
        raise KeyError(
            f"{what}: unknown metric id(s) {', '.join(unknown)}; known: "
            f"{', '.join(m.id for m in metrics)}"
        )
    return np.array([values.get(m.id, m.reference_value) for m in metrics], float)


def reference_attributes(
    reference_metrics: dict[str, float] | None = None,
    vehicle_metrics: dict[str, float] | None = None,
) -> dict[str, float]:
    """Return the attributes (Eq. 2) of a vehicle's metrics normalized by a reference's.

    With no arguments both are the metric plugins' reference values (Table 8), every
    normalized metric is one and the result is case study 1's step one.
    """
    from components.brand_scoring import attributes

    metrics = metric_definitions()
    ref = _metric_vector(metrics, reference_metrics or {}, "reference_metrics")
    veh = ref if vehicle_metrics is None else _metric_vector(metrics, vehicle_metrics,
                                                              "vehicle_metrics")
    a = attributes(veh, ref, metrics)[0]
    return dict(zip(ATTRIBUTES, map(float, a), strict=True))


def market_report(
    market_file: str | Path,
    brands: list[str] | None = None,
    reference_metrics: dict[str, float] | None = None,
    vehicle_metrics: dict[str, float] | None = None,
) -> dict[str, Any]:
    """Return % differences, DNA weights and desired targets for every brand.

    Parameters
    ----------
    market_file : str or Path
        Market-data YAML file.
    brands : list of str, optional
        Subset of brands; all when omitted.
    reference_metrics : dict, optional
        Reference vehicle's metrics (defaults: Table 8 via the metric plugins).
    vehicle_metrics : dict, optional
        A vehicle to score against the reference (its attributes are reported too).
    """
    market = load_market(market_file)
    chosen = brands or market.brands
    unknown = [b for b in chosen if b not in market.ratings]
    if unknown:
        raise KeyError(f"unknown brand(s) {', '.join(unknown)} in {market_file}; brands: "
                       f"{', '.join(market.brands)}")
    ref_attrs = reference_attributes(reference_metrics)
    ref_vec = np.array([ref_attrs[a] for a in ATTRIBUTES])

    def named(v: np.ndarray) -> dict[str, float]:
        return dict(zip(ATTRIBUTES, map(float, v), strict=True))

    out: dict[str, Any] = {
        "market_file": str(market_file),
        "reference_brand": market.reference_brand,
        "reference_attributes": ref_attrs,
        "brands": {},
        "tradeoff_weights": {n: named(w) for n, w in market.tradeoff_weights.items()},
    }
    if vehicle_metrics is not None:
        out["vehicle_attributes"] = reference_attributes(reference_metrics, vehicle_metrics)
    for b in chosen:
        out["brands"][b] = {
            "ratings": named(market.ratings[b]),
            "percent_difference": named(market.pct_difference(b)),
            "percent_difference_source": "published" if b in market.published_pct else "computed",
            "percent_difference_computed": named(market.computed_pct_difference(b)),
            "dna_weights": named(market.dna_weights(b)),
            "desired_targets": named(market.desired_targets(b, ref_vec)),
        }
    return out
