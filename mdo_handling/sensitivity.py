"""Design of experiments and global sensitivity of the handling metrics (case study 6).

* DOE: a scrambled Sobol' sequence (``scipy.stats.qmc.Sobol``, Sobol' 1967; the
  dissertation's "quasi-random, low discrepancy design sequence") scaled to the variables'
  Table 25 ranges.
* Target vs target sensitivity: Spearman rank correlation between every pair of metrics
  over the feasible designs (``scipy.stats.spearmanr``; Spearman 1904).
* Beyond the dissertation: variance-based global sensitivity indices (Sobol' 2001) of each
  metric with respect to each design variable, first order ``S_i`` and total ``S_Ti``,
  estimated with Saltelli's (2010) scheme by ``scipy.stats.sobol_indices`` on uniform
  distributions over the same ranges.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from scipy import stats
from scipy.stats import qmc


def is_power_of_two(n: int) -> bool:
    """Return whether ``n`` is a positive power of two."""
    return n > 0 and (n & (n - 1)) == 0


def sobol_design(bounds: np.ndarray, n: int, seed: int) -> np.ndarray:
    """Return ``n`` scrambled Sobol' points ``(n, k)`` scaled to ``bounds`` ``(k, 2)``.

    Raises
    ------
    ValueError
        If ``n`` is not a power of two (the sequence's balance needs one).
    """
    if not is_power_of_two(n):
        raise ValueError(f"samples = {n}: a Sobol' design needs a power of two "
                         f"(e.g. {1 << max(int(n).bit_length() - 1, 1)} or "
                         f"{1 << int(n).bit_length()})")
    bounds = np.asarray(bounds, dtype=float)
    unit = qmc.Sobol(d=bounds.shape[0], scramble=True, seed=seed).random_base2(
        int(np.log2(n)))
    return qmc.scale(unit, bounds[:, 0], bounds[:, 1])


def spearman_matrix(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return the Spearman matrix of the columns of ``values`` and which columns vary.

    Rows with a ``nan`` (infeasible designs) are dropped. Constant columns have no rank
    correlation: their rows and columns are ``nan`` and ``varies`` is False for them.
    """
    values = np.asarray(values, dtype=float)
    rows = np.all(np.isfinite(values), axis=1)
    kept = values[rows]
    m = values.shape[1]
    varies = np.array([np.ptp(kept[:, j]) > 1e-12 * max(1.0, np.abs(kept[:, j]).max())
                       for j in range(m)]) if kept.shape[0] > 1 else np.zeros(m, bool)
    r = np.full((m, m), np.nan)
    idx = np.flatnonzero(varies)
    if idx.size >= 2:
        res = stats.spearmanr(kept[:, idx])
        r[np.ix_(idx, idx)] = np.atleast_2d(res.statistic)
    elif idx.size == 1:
        r[idx[0], idx[0]] = 1.0
    return r, varies


def strong_pairs(r: np.ndarray, ids: Sequence[str], threshold: float) -> list[dict[str, Any]]:
    """Return the metric pairs with ``|r| > threshold`` (upper triangle), strongest first."""
    out = []
    m = len(ids)
    for i in range(m):
        for j in range(i + 1, m):
            if np.isfinite(r[i, j]) and abs(r[i, j]) > threshold:
                out.append({"a": ids[i], "b": ids[j], "r": float(r[i, j])})
    return sorted(out, key=lambda p: -abs(p["r"]))


def sobol_sensitivity(
    func: Callable[[np.ndarray], np.ndarray], bounds: np.ndarray, n: int, seed: int
) -> dict[str, np.ndarray]:
    """Return Sobol' first-order and total indices ``(s, k)`` of a vectorized ``func``.

    Parameters
    ----------
    func : callable
        Takes designs ``(k, N)`` (SciPy's layout) and returns outputs ``(s, N)``.
    bounds : ndarray
        ``(k, 2)`` ranges of uniform inputs.
    n : int
        Base sample size (power of two); the cost is ``n (k + 2)`` evaluations.
    seed : int
        Seed of the sampling.
    """
    if not is_power_of_two(n):
        raise ValueError(f"sobol base_samples = {n}: must be a power of two")
    bounds = np.asarray(bounds, dtype=float)
    dists = [stats.uniform(loc=lo, scale=hi - lo) for lo, hi in bounds]
    res = stats.sobol_indices(func=func, n=n, dists=dists, rng=np.random.default_rng(seed))
    out = {"first_order": np.atleast_2d(res.first_order),
           "total_order": np.atleast_2d(res.total_order)}
    out.update(sobol_confidence(res, seed))
    return out


def sobol_confidence(result: Any, seed: int, level: float = 0.95,
                     n_resamples: int = 999) -> dict[str, np.ndarray]:
    """Bootstrap confidence intervals of Sobol' indices (``SobolResult.bootstrap``).

    SciPy resamples the stored evaluations (no new model runs) and returns BCa intervals;
    the resampling is seeded with ``seed``, so the intervals are reproducible.
    A metric that is constant over the sample has a degenerate bootstrap distribution, for
    which SciPy warns and gives NaN; those NaNs stay (the indices of such a metric are
    dropped by the report anyway) and the warnings are not passed on.

    Returns
    -------
    dict
        ``first_order_low``, ``first_order_high``, ``total_order_low``,
        ``total_order_high``, each ``(s, k)``.
    """
    import warnings

    # SobolResult.bootstrap takes no generator: it resamples with NumPy's global one, which
    # is seeded here (and restored after), so the intervals are the same run to run
    state = np.random.get_state()  # noqa: NPY002 (the global state SciPy uses)
    np.random.seed(seed % 2**32)  # noqa: NPY002
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            warnings.simplefilter("ignore", getattr(stats, "DegenerateDataWarning",
                                                    UserWarning))
            boot = result.bootstrap(confidence_level=level, n_resamples=n_resamples)
    finally:
        np.random.set_state(state)  # noqa: NPY002
    out = {}
    for order in ("first_order", "total_order"):
        ci = getattr(boot, order).confidence_interval
        out[f"{order}_low"] = np.atleast_2d(ci.low)
        out[f"{order}_high"] = np.atleast_2d(ci.high)
    return out
