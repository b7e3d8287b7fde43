"""Tests of brakecalc.checks: the criteria as data, evaluated on static characteristics."""

import json
import math

import pytest

from brakecalc.calc import calculate
from brakecalc.checks import CRITERIA
from brakecalc.cli.commands_static import summary_text
from brakecalc.params import default


def _row(result, check_id):
    return result.checks.set_index("id").loc[check_id]


def test_rear_lift_off_inside_the_window_fails_the_adhesion_check_as_unbounded():
    # CG 1400 mm on a 1500 mm wheelbase: the rear axle is unloaded at z = 0.4837 (see
    # test_static), inside R13-H's 0.15-0.80 window, so the rear would need infinite adhesion
    result = calculate(default().with_values({"vehicle.cg_height": 1400.0,
                                              "vehicle.wheelbase": 1500.0}), n_points=101)
    row = _row(result, "r13h_adhesion_rear_first")
    assert math.isinf(row["value"]) and bool(row["passed"]) is False
    doc = json.loads(json.dumps(result.to_dict()))
    check = next(c for c in doc["checks"] if c["id"] == "r13h_adhesion_rear_first")
    assert check["value"] is None and check["passed"] is False
    assert "unbounded" in summary_text(result)
    # the service-brake check sees the lift-off deceleration, 0.4837 g = 4.74 m/s²
    assert _row(result, "r13h_type0")["value"] == pytest.approx(4.743, abs=1e-3)
    assert bool(_row(result, "r13h_type0")["passed"]) is False


def test_thesis_car_adhesion_check_is_finite_and_passes():
    row = _row(calculate(default(), n_points=101), "r13h_adhesion_rear_first")
    assert math.isfinite(row["value"]) and row["value"] < 0 and bool(row["passed"]) is True


def test_every_criterion_has_a_comparison_and_a_document():
    for c in CRITERIA:
        assert c.comparison in (">=", "<=") and c.document and c.source and c.status
