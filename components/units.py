"""Units that the dissertation uses and OpenMDAO lacks.

Table 4 of the dissertation reports gradients "per G" (deg/G, Nm/G): G is the standard
acceleration of gravity, 9.80665 m/s**2 (ISO 80000-3). Registering it lets every
component declare those units directly and lets OpenMDAO convert them.
"""

from openmdao.utils.units import _UNIT_LIB, add_unit

STANDARD_GRAVITY = 9.80665
"""Standard gravity in m/s**2."""

if "G" not in _UNIT_LIB.unit_table:
    add_unit("G", f"{STANDARD_GRAVITY}*m/s**2", "standard gravity (lateral acceleration in g)")


def declared_units(units: str | None) -> str | None:
    """Units as a component declares them: None for a dimensionless quantity.

    The metric plugins spell a dimensionless metric ``"unitless"``; a component that
    declares it so while its source declares None makes OpenMDAO warn of a 'unitless'
    input fed by an output without units. Every component uses this function, so both
    ends of a connection say None.
    """
    return None if units in (None, "", "unitless") else units
