"""The vehicle in one package: its file, its analysis, and its design by the cascade.

* :mod:`~mdo_handling.vehicle.file` — the vehicle YAML (schema, loading, checks):
  :func:`load_vehicle`, :class:`Vehicle` (re-exported here);
* :mod:`~mdo_handling.vehicle.analysis` — the metrics of one vehicle file (the ``metrics``
  verb);
* :mod:`~mdo_handling.vehicle.elements` — the ATC elements of the vehicle hierarchy (axle
  kinematics and compliance groups, affine maps, bushings, infeasibility penalty);
* :mod:`~mdo_handling.vehicle.design` — the two-level vehicle design (``run_vehicle_design``);
* :mod:`~mdo_handling.vehicle.all_in_one` — the all-in-one optimization and the cascade's
  yardstick (``run_design``).
"""

from mdo_handling.vehicle.file import VEHICLE_SCHEMA_VERSION, Vehicle, declaration, load_vehicle

__all__ = ["VEHICLE_SCHEMA_VERSION", "Vehicle", "declaration", "load_vehicle"]
