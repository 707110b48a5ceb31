"""A third-party metric: steady-state lateral-acceleration gain.

Derived from two responses the vehicle-level model provides: the yaw-rate gain per
steering-wheel angle and the forward speed. In a steady turn a_y = V r, so the lateral
acceleration per steering-wheel angle is V times the yaw-rate gain (Gillespie 1992, §6).
"""

from __future__ import annotations

import numpy as np

from mdo_handling.plugin_api import Metric

STANDARD_GRAVITY = 9.80665


class LateralAccelGain(Metric):
    """Lateral acceleration per 100 deg of steering-wheel angle, in g."""

    id = "lateral_accel_gain"
    units = "unitless"
    description = "Steady-state lateral acceleration (g) per 100 deg steering-wheel angle."
    direction = "max"
    attributes = {"sporty": +1}
    reference_value = 1.21  # Table 8: 0.307 1/s at 80 km/h -> 22.2*0.307/9.81*1.745
    reads = ("yaw_rate_gain", "speed")  # the responses compute() uses (sparse derivatives)

    def compute(self, responses):
        """Return ``V * yaw_rate_gain`` in g per 100 deg (yaw-rate gain in 1/s, V in m/s)."""
        gain = np.asarray(responses["yaw_rate_gain"]) * np.asarray(responses["speed"])
        return gain / STANDARD_GRAVITY * np.deg2rad(100.0)
