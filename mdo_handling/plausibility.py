"""Plausibility of a vehicle file for a passenger car: warnings, and refusals where the model
would be meaningless.

The schema's bounds only exclude what is physically impossible (a negative mass). Values
that are possible but not a passenger car's (a CG height of 500 m, every length in
millimetres, a 90 deg kingpin, 5000 km/h) would still be evaluated, giving absurd metrics.
Here, a value outside the plausible range of :data:`PLAUSIBLE` is warned about with its
file and line; one more than :data:`REFUSE_FACTOR` range widths outside it (a wrong unit, a
typing slip) is refused, and so is a static stability factor at or below the operating
lateral acceleration (the car would tip over before the operating point, so the linear
model's metrics mean nothing).

The ranges are deliberately wide, from production-car data (Gillespie, *Fundamentals of
Vehicle Dynamics*, 1992, Ch. 1 and 9; Milliken and Milliken, *Race Car Vehicle Dynamics*,
1995, Ch. 19: steering ratios 12-24, kingpin inclination 7-15 deg, caster 0-10 deg; NHTSA
static stability factors 1.0-1.5 for cars, about 1.05 for SUVs).
"""

from __future__ import annotations

from typing import Any

from mdo_handling.schema import Context

# section, key: (low, high) in the file's units
PLAUSIBLE: dict[tuple[str, str], tuple[float, float]] = {
    ("vehicle", "mass_total"): (400.0, 4000.0),
    ("vehicle", "sprung_mass"): (300.0, 3800.0),
    ("vehicle", "yaw_inertia"): (300.0, 12000.0),
    ("vehicle", "roll_inertia"): (100.0, 3000.0),
    ("vehicle", "pitch_inertia"): (300.0, 12000.0),
    ("vehicle", "wheelbase"): (1.8, 4.0),
    ("vehicle", "track_width"): (1.1, 2.0),
    ("vehicle", "vehicle_width"): (1.3, 2.3),
    ("vehicle", "vehicle_height"): (1.0, 2.5),
    ("vehicle", "cg_height"): (0.25, 1.2),
    ("vehicle", "sprung_cg_height"): (0.25, 1.3),
    ("vehicle", "unsprung_cg_height_front"): (0.15, 0.6),
    ("vehicle", "unsprung_cg_height_rear"): (0.15, 0.6),
    ("vehicle", "tire_vertical_stiffness"): (100.0, 500.0),
    ("vehicle", "friction_coefficient"): (0.1, 1.6),
    ("subsystem", "steering_ratio"): (8.0, 30.0),
    ("subsystem", "kingpin_inclination"): (0.0, 20.0),
    ("subsystem", "caster_angle"): (-2.0, 12.0),
    ("subsystem", "mechanical_trail"): (-10.0, 80.0),
    ("subsystem", "scrub_radius"): (-40.0, 90.0),
    ("subsystem", "relaxation_length"): (100.0, 1500.0),
    ("scenario", "speed"): (10.0, 250.0),
}

REFUSE_FACTOR = 3.0
"""A value more than this many widths ``high - low`` beyond the range is refused."""


def _refused(value: float, low: float, high: float) -> bool:
    span = high - low
    return value > high + REFUSE_FACTOR * span or value < low - REFUSE_FACTOR * span


def check_vehicle(data: dict[str, Any], ctx: Context, keypath: tuple = ()) -> None:
    """Warn about implausible values of a validated vehicle file; refuse absurd ones."""
    for (section, key), (low, high) in PLAUSIBLE.items():
        value = data.get(section, {}).get(key)
        if value is None or low <= value <= high:
            continue
        where = (*keypath, section, key)
        text = (f"{key} = {value:g} is outside the plausible range [{low:g}, {high:g}] of a "
                "passenger car")
        if _refused(float(value), low, high):
            ctx.add(where, text + "; refused (a wrong unit?)")
        else:
            ctx.warn(where, text)
    vehicle, scenario = data.get("vehicle", {}), data.get("scenario", {})
    track, height = vehicle.get("track_width"), vehicle.get("cg_height")
    ay = scenario.get("lateral_accel")
    if track and height and ay and track / (2.0 * height) <= ay:
        ctx.add((*keypath, "vehicle", "cg_height"),
                f"static stability factor track_width / (2 cg_height) = {track:g} / (2 * "
                f"{height:g}) = {track / (2.0 * height):.3g} is not above the operating "
                f"lateral acceleration scenario.lateral_accel = {ay:g} G: the vehicle would "
                "tip over before the operating point; refused")
