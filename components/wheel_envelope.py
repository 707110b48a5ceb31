"""Clearance of suspension joints from the wheel and tyre (a packaging check).

A joint centre may sit either inboard of the tyre's inner sidewall or inside the rim
(within the rim barrel's free radius about the wheel axis); anywhere else it is inside
the tyre or the rim. At the design position the wheel has zero camber and toe (the
contact patch is below the wheel centre, ``docs/suspension.md``), so the wheel axis is
the line through the wheel centre along ISO y, and the tyre occupies
``|y - y_c| <= width / 2``. The points that move with the carrier keep this relation when
the wheel steers or travels, so the check at the design position holds for them in every
pose; body-side points are only checked at the design position (steering lock and bump
sweep of the tyre are not modelled).

Tyre and rim sizes follow ETRTO/ISO 4000-1 designations: section width and rim diameter
from the size code (e.g. 205/45 R17: 205 mm section width, 17 in = 431.8 mm rim diameter).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

INCH = 0.0254


@dataclass(frozen=True)
class WheelEnvelope:
    """Wheel and tyre space of one wheel (m).

    Attributes
    ----------
    section_width : float
        Tyre section width (the size code's first number), m.
    aspect_ratio : float
        Sidewall height / section width.
    rim_diameter : float
        Nominal rim (bead-seat) diameter, m.
    rim_wall : float
        Rim barrel wall and running clearance to a joint centre, m: the free radius
        inside the rim is ``rim_diameter / 2 - rim_wall``.
    sidewall_clearance : float
        Clearance of a joint centre inboard of the tyre's inner sidewall, m.
    """

    section_width: float
    aspect_ratio: float
    rim_diameter: float
    rim_wall: float = 0.006
    sidewall_clearance: float = 0.010

    @property
    def free_radius(self) -> float:
        """Radius about the wheel axis inside which a joint clears the rim (m)."""
        return 0.5 * self.rim_diameter - self.rim_wall

    @property
    def tyre_radius(self) -> float:
        """Unloaded tyre radius (m): rim radius plus sidewall height."""
        return 0.5 * self.rim_diameter + self.aspect_ratio * self.section_width

    def margin(self, points: np.ndarray, wheel_center: np.ndarray) -> np.ndarray:
        """Return each point's clearance (m): >= 0 outside the tyre and rim, < 0 inside.

        Parameters
        ----------
        points : numpy.ndarray, shape (N, M, 3)
            Joint centres of a left wheel (ISO axes, y to the left), real or complex.
        wheel_center : numpy.ndarray, shape (N, 3)
            Wheel centres.

        Returns
        -------
        numpy.ndarray, shape (N, M)
            The larger of the distance inboard of the sidewall plane (less the clearance)
            and the distance inside the free radius: a point is clear if either is >= 0.
        """
        d = points - wheel_center[:, None, :]
        inboard = -d[..., 1] - 0.5 * self.section_width - self.sidewall_clearance
        inside_rim = self.free_radius - np.sqrt(d[..., 0] ** 2 + d[..., 2] ** 2)
        return np.where(np.real(inboard) >= np.real(inside_rim), inboard, inside_rim)


REFERENCE_WHEEL = WheelEnvelope(section_width=0.205, aspect_ratio=0.45, rim_diameter=17 * INCH)
"""The reference coupe's 205/45 R17 (dissertation, Figures 63-64, Appendix B tire model):
tyre radius 308.2 mm, free radius inside the rim 209.9 mm, sidewall at 102.5 mm from the
wheel's centre plane."""
