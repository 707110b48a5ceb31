"""Responses of every evaluated individual, addressed by an integer id (the engines keep
only ids and genome rows; pymoo's individuals carry the id as one ``ga_id`` attribute)."""

from __future__ import annotations

import numpy as np

from mdo_handling.ga.evaluation import Evaluation

FIELDS = ("F", "F_model", "C_model", "cv")


class Archive:
    """Growable arrays ``F`` (driver-scaled objectives), ``F_model``, ``C_model``, ``cv``.

    Parameters
    ----------
    n_obj, n_con : int
        Objective and constraint columns per individual.
    """

    def __init__(self, n_obj: int, n_con: int, capacity: int = 256):
        self.n = 0
        widths = {"F": n_obj, "F_model": n_obj, "C_model": n_con}
        self._data = {k: np.empty((capacity, widths[k])) for k in widths}
        self._data["cv"] = np.empty(capacity)

    def add(self, ev: Evaluation, cv: np.ndarray) -> np.ndarray:
        """Store one evaluated batch; return the ids of its rows."""
        m = ev.F.shape[0]
        cap = self._data["cv"].shape[0]
        if self.n + m > cap:
            new = max(2 * cap, self.n + m)
            for k, arr in self._data.items():
                grown = np.empty((new, *arr.shape[1:]))
                grown[: self.n] = arr[: self.n]
                self._data[k] = grown
        sl = slice(self.n, self.n + m)
        self._data["F"][sl] = ev.F
        self._data["F_model"][sl] = ev.F_model
        self._data["C_model"][sl] = ev.C_model
        self._data["cv"][sl] = cv
        ids = np.arange(self.n, self.n + m)
        self.n += m
        return ids

    def take(self, ids: np.ndarray, field: str) -> np.ndarray:
        """``field`` of the individuals with archive ids ``ids``."""
        return self._data[field][np.asarray(ids, dtype=int)]
