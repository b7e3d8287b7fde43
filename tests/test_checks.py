"""Tests of brakecalc.checks: the criteria as data, evaluated on static characteristics."""

import json
import math
import re
from pathlib import Path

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


def test_readme_checks_table_agrees_with_the_criteria():
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    table = readme.split("### The checks", 1)[1].split("\n\n", 2)[1]
    rows = {m.group(1): m.group(2) for m in re.finditer(r"^\| `(\w+)` \| (.+?) \|", table,
                                                        re.MULTILINE)}
    assert set(rows) == {c.id for c in CRITERIA}
    sign = {">=": "≥", "<=": "≤"}
    for c in CRITERIA:
        assert sign[c.comparison] in rows[c.id], c.id
        assert "<" not in rows[c.id] and ">" not in rows[c.id], c.id  # no strict comparisons
        assert f"{c.limit:g}" in rows[c.id].replace(" ", ""), c.id


def test_limpert_guideline_is_not_exceed_90_mm():
    # thesis §6.2.2: "pedal travel should not exceed approximately 90 mm" — 90 mm passes
    c = next(c for c in CRITERIA if c.id == "limpert_pedal_travel")
    assert (c.limit, c.comparison) == (90.0, "<=") and "not exceed" in c.source
