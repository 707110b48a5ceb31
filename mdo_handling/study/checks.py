"""Checks that make ``validate`` the run's own: names, brands and referenced files.

Each helper records problems on a :class:`~mdo_handling.schema.Context` (so they carry the
study's file and line) instead of raising; the problems of a referenced file (a vehicle,
market or benchmark file) keep that file's own name and line. Section declarations attach
these through ``check=`` (:class:`~mdo_handling.schema.Field`), so that ``load_study``, and
therefore ``validate`` and ``run`` before it creates a folder, find everything the run
would reject.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

from mdo_handling.schema import Context, StudyError


def loaded(ctx: Context, load: Callable[[], Any]) -> Any:
    """Return ``load()``, or None after recording its :class:`StudyError`'s problems."""
    try:
        return load()
    except StudyError as exc:
        ctx.extend(exc)
        return None


LISTED = 20
"""At most this many allowed names are listed in a message (a market file may hold
thousands of brands); close matches are looked for among at most 100 times as many."""


def listing(names: Sequence[Any] | Mapping[Any, Any], limit: int = LISTED) -> str:
    """``names`` joined by commas, cut after ``limit`` with the count of the rest."""
    names = list(names)
    shown = ", ".join(map(str, names[:limit])) or "(none)"
    rest = len(names) - limit
    return shown if rest <= 0 else f"{shown}, ... ({rest} more)"


def unique(ctx: Context, keypath: tuple, names: Sequence[Any], what: str) -> None:
    """Record every name given twice in ``names`` (a list at ``keypath``)."""
    seen: set[Any] = set()
    for i, name in enumerate(names):
        if name in seen:
            ctx.add((*keypath, i), f"{what} {name!r} is given twice")
        seen.add(name)


def known(ctx: Context, keypath: tuple, names: Sequence[Any] | Mapping[Any, Any],
          allowed: Sequence[Any], what: str, note: str = "") -> None:
    """Record every name not in ``allowed``, listing the allowed ones.

    ``names`` is a list (problems at ``keypath[i]``) or a mapping whose values are the
    names (problems at ``keypath.key``).
    """
    import difflib

    pairs = names.items() if isinstance(names, Mapping) else enumerate(names)
    try:
        members: set[Any] | Sequence[Any] = set(allowed)
    except TypeError:  # unhashable names
        members = allowed
    for slot, name in pairs:
        try:
            found = name in members
        except TypeError:
            found = False
        if not found:
            close = ([] if ctx.full or len(allowed) > LISTED * 100 else
                     difflib.get_close_matches(str(name), list(map(str, allowed)), n=1))
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            ctx.add((*keypath, slot), f"unknown {what} {name!r}{hint}; allowed: "
                    f"{listing(allowed)}{note}")


def market_brands(ctx: Context, keypath: tuple, market_file: str, brands: list[str],
                  reference_allowed: bool = True) -> Any:
    """Load the market file and check ``brands`` (at ``keypath``) against it.

    Returns the :class:`~mdo_handling.market.MarketData` or None if it does not load.
    """
    from mdo_handling.documents import reused
    from mdo_handling.market import load_market

    market = loaded(ctx, lambda: reused(load_market, market_file,
                                        lambda: load_market(market_file)))
    if market is None:
        return None
    allowed = market.brands if not reference_allowed else list(market.ratings)
    unique(ctx, keypath, brands, "brand")
    known(ctx, keypath, brands, allowed, "brand", "" if reference_allowed else
          f" (the reference brand {market.reference_brand!r} has no concept)")
    return market


def metric_ids(with_attributes_only: bool = False) -> list[str]:
    """The installed metric ids."""
    from mdo_handling.registry import metric_definitions

    return [m.id for m in metric_definitions(with_attributes_only=with_attributes_only)]


def vehicle_file(ctx: Context, file: str) -> Any:
    """Load (and so check) a vehicle file; None if it does not load."""
    from mdo_handling.documents import reused
    from mdo_handling.vehicle import load_vehicle

    return loaded(ctx, lambda: reused(load_vehicle, file, lambda: load_vehicle(file)))


def published_file(ctx: Context, file: str | None) -> Any:
    """Load (and so check) a published-concepts file; None without one or on problems."""
    if file is None:
        return None
    from mdo_handling.documents import reused
    from mdo_handling.study.concept_runs import load_published

    return loaded(ctx, lambda: reused(load_published, file, lambda: load_published(file)))
