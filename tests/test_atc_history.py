"""``history.csv`` of the vehicle ATC: physical units under readable names (issue 19).

The ATC compares scaled values (a coefficient over its Table 10 scale, a knuckle point's
offset over its packaging half-width); the history written for a chassis engineer gives the
physical values with their units in the column names, and stays readable by
:func:`mdo_handling.atc.history.read_history_csv`.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from mdo_handling import api
from mdo_handling.atc.history import LinkColumns, physical_history, read_history_csv
from tests.test_resume import _study

SINGLE = """  single:                      # one concept, the smallest real budget
    brand_concepts:
      brands: [MINI]
    design:
      ga: {pop_size: 4, max_generations: 1, stall_generations: 1}
      level2: {pop_size: 4, max_generations: 1, maxiter: 2}
      atc: {max_iter: 2}
"""


def test_physical_history_maps_every_kind_of_entry():
    rows = [{"iteration": 1, "objective": 0.5,
             "t:k__roll_steer": np.array([0.5]), "r:k__roll_steer": np.array([0.25]),
             "c:k__roll_steer": np.array([0.25]), "v:k__roll_steer": np.array([2.0]),
             "w:k__roll_steer": np.array([4.0]),
             "t:k__hp": np.array([[0.5, -1.0, 0.0]]), "c:k__hp": np.array([[0.1, 0, 0]]),
             "t:other": np.array([3.0])}]
    columns = {"k__roll_steer": LinkColumns("roll steer front", "deg/deg", 0.2),
               "k__hp": LinkColumns(["p x", "p y", "p z"], "mm", 25.0,
                                    np.array([[100.0, 200.0, 300.0]]))}
    (row,) = physical_history(rows, columns)
    assert row["iteration"] == 1 and row["objective"] == 0.5
    assert row["target roll steer front (deg/deg)"] == pytest.approx(0.1)
    assert row["response roll steer front (deg/deg)"] == pytest.approx(0.05)
    assert row["gap roll steer front (deg/deg)"] == pytest.approx(0.05)
    # the penalty v c + (w c)^2 per physical unit of the gap
    assert row["multiplier roll steer front (per deg/deg)"] == pytest.approx(10.0)
    assert row["weight roll steer front (per deg/deg)"] == pytest.approx(20.0)
    assert [row[f"target p {c} (mm)"] for c in "xyz"] == pytest.approx([112.5, 175.0, 300.0])
    assert row["gap p x (mm)"] == pytest.approx(2.5)
    np.testing.assert_array_equal(row["t:other"], [3.0])  # a link without columns
    assert physical_history(rows, None)[0].keys() == rows[0].keys()


@pytest.mark.slow
def test_vehicle_history_csv_is_physical_and_readable(tmp_path):
    study = _study(tmp_path)
    study.write_text(study.read_text(encoding="utf-8") + SINGLE, encoding="utf-8")
    out = api.run_study(study, tmp_path / "run", profile="single", quiet=True)
    rows = read_history_csv(out / "concepts" / "mini" / "history.csv")
    results = json.loads((out / "results.json").read_text())["concepts"]["MINI"]
    assert len(rows) == results["iterations"]
    names = list(rows[0])
    assert names[0] == "iteration" and "objective" in names
    assert not [n for n in names if ":" in n]  # no scaled t:/r:/c: columns left
    for kind in ("target", "response", "gap"):
        assert f"{kind} roll steer front (deg/deg)" in names
        assert f"{kind} lat force compliance steer front (deg/N)" in names
    assert "multiplier roll steer front (per deg/deg)" in names
    # knuckle points: the first targets are the reference points, in mm
    from mdo_handling.registry import suspensions

    susp = suspensions().get("double_wishbone")()
    for point in susp.design_points():
        ref = susp.reference_hardpoints()[susp.point_index(point)] * 1e3
        label = f"kinematics front {point.replace('_', ' ')}"
        first = [rows[0][f"target {label} {c} (mm)"] for c in "xyz"]
        assert first == pytest.approx(ref, abs=1e-6)
        assert f"response compliance front {point.replace('_', ' ')} x (mm)" in names
    # the concept's cases.sql shows the whole run: ATC cases and every GA generation
    import openmdao.api as om

    reader = om.CaseReader(str(out / "concepts" / "mini" / "cases.sql"))
    names = reader.list_cases("driver", recurse=False, out_stream=None)
    whole = [c for c in names if "|GA." not in c]
    assert len(whole) == results["iterations"] + 1
    generations = [json.loads(reader.get_case(c).msg) for c in names if "|GA." in c]
    elements = {g["element"] for g in generations}
    assert {"vehicle", "kinematics_front", "compliance_front"} <= elements
    for g in generations:
        assert g.get("final") or {"generation", "best", "mean", "pop_size"} <= set(g)
        # the last responses are the level-2 coefficients the run reports, in their units:
        # the kinematic ones exactly; the report builds the car on the kinematics element's
        # knuckle points, so a compliance differs from its element's own (on its copy of the
        # points) by the copy gap, within the consistency tolerance of 1 %
    last = rows[-1]
    for name, value in results["level2"]["front"]["responses"].items():
        tol = 1e-2 if "compliance" in name else 1e-9
        assert last[f"response {name.replace('_', ' ')} ({_units(name)})"] == pytest.approx(
            value, rel=tol, abs=1e-12), name


def _units(name: str) -> str:
    from mdo_handling.variables import DESIGN_VARIABLES

    return DESIGN_VARIABLES[name].units or "-"

