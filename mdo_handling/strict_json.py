"""Strict JSON out of results: no ``NaN``/``Infinity`` literals (a bottom module).

Python's ``json`` writes non-finite floats as ``NaN``, ``Infinity`` and ``-Infinity``,
which no strict JSON parser accepts. Every JSON the package writes (``--json`` output,
``results.json``, ``status.json``) goes through :func:`dumps`, which writes a non-finite
number as ``null`` (README: "Output"); a run whose results hold one is refused before it
could be called finished (:func:`non_finite_paths`).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np


def _plain(obj: Any) -> Any:
    """``obj`` with numpy values as Python ones and non-finite floats as None."""
    if isinstance(obj, dict):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, np.generic):
        return _plain(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, Path):
        return str(obj)
    return obj


def dumps(obj: Any, **kw: Any) -> str:
    """Serialize ``obj`` as strict JSON (numpy arrays as lists, non-finite as ``null``)."""
    return json.dumps(_plain(obj), allow_nan=False, **kw)
