"""The reference vehicle is one car: its subsystem level is its component level bottom-up.

The vehicle file's kinematic and compliance coefficients of both axles must be what the
suspension plugins' reference hardpoints and bushings (and the file's tire radial stiffness)
give, evaluated through the level-2 element groups; then every report's reference column
(the vehicle file evaluated) is the bottom-up evaluation of the reference car.
``tools/reference_coefficients.py --write`` keeps the file so.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from mdo_handling.vehicle import load_vehicle
from mdo_handling.vehicle.design import VehicleDesignSetup, expand_section

VEHICLE = Path(__file__).resolve().parents[1] / "studies" / "vehicles" / "rwd_coupe_reference.yaml"


@pytest.fixture(scope="module")
def setup():
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*with units of 'unitless'")
        section = expand_section({"vehicle": str(VEHICLE), "redesigned_axles": ["front", "rear"]})
        return VehicleDesignSetup(section, {"kind": "goal", "targets": {}, "weights": {}})


def test_vehicle_file_coefficients_are_the_reference_components(setup):
    vehicle = load_vehicle(VEHICLE)
    for axle in ("front", "rear"):
        for name, value in setup.reference_components[axle]["values"].items():
            # the file stores six significant digits
            assert float(vehicle.values[name]) == pytest.approx(value, rel=6e-6, abs=1e-12), name


def test_reference_column_is_the_bottom_up_car(setup):
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*with units of 'unitless'")
        values = dict(setup.reference_values)
        for axle in ("front", "rear"):
            values.update(setup.reference_components[axle]["values"])
        bottom_up = setup.evaluate_vehicle(values)["metrics"]
        file_metrics = setup.evaluate_vehicle(setup.reference_values)["metrics"]
    for k, v in bottom_up.items():
        assert file_metrics[k] == pytest.approx(v, rel=1e-4, abs=1e-9), k
