"""Tests of brakecalc.fileio.results_io: the summary sheet's units, for every key written."""

import openpyxl
import pytest

from brakecalc.cli import main
from brakecalc.compare import compare
from brakecalc.features import FEATURES
from brakecalc.fileio.reports import write_report
from brakecalc.synthetic import SAMPLE_RIG_DATA
from brakecalc.fileio.results_io import flatten, unit_of
from brakecalc.fileio.rigdata import read_rig_data
from brakecalc.params import default
from brakecalc import units

# The unit of every summary key of `calc --out`, `simulate --out` and the compare report: the
# token(s) right after the quantity's name, never those of an "at ..." condition.
CALC = {
    "name": "-", "mode": "-", "pedal_ratio": "-", "boost_ratio": "-",
    "master_cylinder_area_mm2": "mm²", "max_assist_force_N": "N",
    "boost_start_pedal_force_N": "N", "jump_in_pressure_bar": "bar",
    "knee_point.pushrod_force_N": "N", "knee_point.pedal_force_N": "N",
    "knee_point.pressure_bar": "bar", "knee_point.deceleration_mps2": "m/s²",
    "brake_gain_front_N_per_bar": "N/bar", "brake_gain_rear_N_per_bar": "N/bar",
    "brake_force_distribution_rear": "-",
    "pressure_bar_at_0_9g": "bar", "pedal_force_N_at_0_9g": "N",
    "pedal_travel_mm_at_0_9g": "mm", "max_deceleration_mps2": "m/s²",
    "deceleration_mps2_at_500N": "m/s²", "pedal_travel_mm_at_500N": "mm",
    "volume_budget_pressure_bar": "bar", "system_compliance_mm3_per_bar": "mm³/bar",
    "total_volume_cm3": "cm³",
}
SIMULATE = {
    "config": "-", "drive": "-", "peak_pressure_bar": "bar", "peak_pressure_secondary_bar": "bar",
    "peak_pedal_force_N": "N", "peak_pedal_travel_mm": "mm", "peak_deceleration_mps2": "m/s²",
    "duration_s": "s",
    # the pedal-feel features, each with the unit brakecalc.features gives it
    **{name: unit for name, (unit, _) in FEATURES.items()},
    "solver.method": "-", "solver.wall_time_s": "s", "solver.n_steps": "-",
    "solver.n_newton_iterations": "-", "solver.step_s": "s", "solver.compiled": "-",
}
COMPARE = {
    "config": "-", "align_on": "-", "rows": "-", "models": "-", "static_driven_by": "-",
    "dynamic_driven_by": "-", "static_rmse_pressure_primary_bar": "bar",
    "static_max_error_pressure_primary_bar": "bar", "dynamic_rmse_pressure_primary_bar": "bar",
    "dynamic_max_error_pressure_primary_bar": "bar", "notes": "-",
}


def _summary_sheet(path):
    rows = list(openpyxl.load_workbook(path)["summary"].values)
    assert rows[0] == ("key", "value", "unit")
    return {key: unit for key, _, unit in rows[1:]}


def test_calc_workbook_summary_units(tmp_path, capsys):
    assert main(["calc", "--out", str(tmp_path / "results.xlsx")]) == 0
    capsys.readouterr()
    assert _summary_sheet(tmp_path / "results.xlsx") == CALC


def test_simulate_workbook_summary_units(tmp_path, capsys):
    out = tmp_path / "apply.xlsx"
    assert main(["simulate", "--force-ramp", "200", "--rate", "400", "--hold", "0.2",
                 "--out", str(out)]) == 0
    capsys.readouterr()
    assert _summary_sheet(out) == SIMULATE


def test_compare_report_summary_units(tmp_path):
    result = compare(read_rig_data(SAMPLE_RIG_DATA), default(), model="both")
    write_report(result, tmp_path / "report.xlsx")
    assert _summary_sheet(tmp_path / "report.xlsx") == COMPARE


@pytest.mark.parametrize("key, unit", [
    # conditions are not units, whatever their position
    ("travel_at_10_bar_mm", "mm"), ("pedal_force_at_0_3g_N", "N"),
    ("boost_slope_bar_per_N", "bar/N"), ("hysteresis_pressure_travel_bar_mm", "bar·mm"),
    ("hysteresis_force_travel_J", "J"), ("share_percent", "%"), ("rows", "-"),
    ("jump_in_pressure_bar", "bar"),  # 'in' is a word here, not inches
])
def test_unit_of_other_key_shapes(key, unit):
    assert unit_of(key) == unit


def test_every_unit_written_is_made_of_known_units():
    import re

    for key in {**CALC, **SIMULATE, **COMPARE}:
        unit = unit_of(key)
        if unit == "-":
            continue
        try:
            units.parse_unit(unit)  # m/s², mm³/bar, ...
        except Exception:  # a product or quotient brakecalc.units has no name for: bar·N
            for part in re.split("[/·]", unit):
                units.parse_unit(part)  # raises for a unit a reader could not convert
    assert [k for k, _ in flatten({"a": {"b_N": 1}})] == ["a.b_N"]
