"""Calling the metric plugins on a population, guarded (no physics here).

A metric plugin is third-party code: it may raise, return the wrong shape or a non-number,
or return NaN/inf. :func:`metric_values` calls every plugin once on the population and

* stops with :class:`MetricPluginError` (a failed run, exit 1) when a plugin raises or
  returns something that is not ``N`` numbers, naming the plugin's entry point and
  distribution (the registry stamps ``plugin_entry`` on the classes it loads) and the metric;
* returns non-finite values as they are: the callers make such a design infeasible and
  count it (``not_finite``), and a single design whose metric is non-finite stops with
  :class:`MetricPluginError` too (:func:`require_finite`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np


class MetricPluginError(RuntimeError):
    """A metric plugin failed (raised, or returned an unusable value)."""


def describe(metric: Any) -> str:
    """``metric 'id' of plugin <entry point (distribution version)>`` for messages."""
    cls = type(metric)
    where = getattr(metric, "plugin_entry", None) or f"{cls.__module__}:{cls.__qualname__}"
    return f"metric {getattr(metric, 'id', '?')!r} of plugin {where}"


def metric_values(metrics: Sequence[Any], responses: Mapping[str, np.ndarray], n: int
                  ) -> dict[str, np.ndarray]:
    """Return ``{id: values (n,)}`` of every metric plugin on a population of ``n``.

    Raises
    ------
    MetricPluginError
        If a plugin raises, or its result is not ``n`` real numbers.
    """
    out = {}
    for m in metrics:
        try:
            with np.errstate(all="ignore"):
                raw = m.compute(responses)
        except Exception as exc:  # third-party code may raise anything
            raise MetricPluginError(f"{describe(m)} raised {type(exc).__name__}: {exc}"
                                    ) from exc
        try:
            value = np.asarray(raw, dtype=float)
        except (TypeError, ValueError) as exc:
            raise MetricPluginError(f"{describe(m)} returned {type(raw).__name__}, not "
                                    f"numbers: {exc}") from None
        if value.shape == () and n == 1:
            value = value.reshape(1)
        if value.shape != (n,):
            raise MetricPluginError(f"{describe(m)} returned shape {value.shape}; expected "
                                    f"({n},), one value per design")
        out[m.id] = value
    return out


def require_finite(metrics: Sequence[Any], values: Mapping[str, np.ndarray]) -> None:
    """Raise :class:`MetricPluginError` naming the first metric with a non-finite value."""
    for m in metrics:
        bad = ~np.isfinite(values[m.id])
        if bad.any():
            raise MetricPluginError(f"{describe(m)} returned {values[m.id][bad][0]} for a "
                                    "design whose vehicle model is feasible; a metric must be "
                                    "finite there")
