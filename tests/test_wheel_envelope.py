"""Wheel and tyre envelope of suspension joints (components/wheel_envelope.py)."""

from __future__ import annotations

import numpy as np
import pytest

from components.wheel_envelope import INCH, REFERENCE_WHEEL, WheelEnvelope
from plugins.suspensions.double_wishbone import DoubleWishbone
from plugins.suspensions.five_link import FiveLink


def test_sizes_of_a_205_45_r17():
    # ISO 4000-1 size code: 205 mm section width, 45 % aspect ratio, 17 in rim.
    assert REFERENCE_WHEEL.tyre_radius == pytest.approx(0.5 * 17 * 25.4e-3 + 0.45 * 0.205)
    assert REFERENCE_WHEEL.tyre_radius == pytest.approx(0.30815)
    assert REFERENCE_WHEEL.free_radius == pytest.approx(0.2159 - 0.006)


def test_margin_against_closed_form():
    env = WheelEnvelope(section_width=0.2, aspect_ratio=0.5, rim_diameter=16 * INCH,
                        rim_wall=0.01, sidewall_clearance=0.02)
    wc = np.array([[0.0, 0.75, 0.3]])
    r_free = 8 * 25.4e-3 - 0.01
    points = np.array([[
        [0.0, 0.75, 0.3 - 0.15],     # inside the rim, 0.15 m below the axis
        [0.0, 0.75, 0.3 - 0.25],     # in the tyre (between rim and tread)
        [0.3, 0.50, 0.3],            # far inboard: clears the sidewall by 0.13 m
        [0.12, 0.63, 0.3 + 0.16],    # just inboard of the sidewall plane band
    ]])
    m = env.margin(points, wc)[0]
    assert m[0] == pytest.approx(r_free - 0.15)
    assert m[1] == pytest.approx(r_free - 0.25) and m[1] < 0.0
    assert m[2] == pytest.approx(0.25 - 0.1 - 0.02)
    # 0.12 m inboard of the centre plane = exactly at the sidewall clearance: margin 0.
    assert m[3] == pytest.approx(max(0.0, r_free - np.hypot(0.12, 0.16)), abs=1e-12)


@pytest.mark.parametrize("susp", [DoubleWishbone(), FiveLink()], ids=lambda s: s.id)
def test_reference_joints_clear_the_wheel(susp):
    P = susp.reference_hardpoints()[None]
    wc = P[:, susp.point_index(susp.wheel_center)]
    joints = [i for i, p in enumerate(susp.point_names) if p != susp.wheel_center]
    assert np.min(REFERENCE_WHEEL.margin(P[:, joints], wc)) >= 0.0
