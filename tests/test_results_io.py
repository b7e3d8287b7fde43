"""Tests of brakecalc.fileio.results_io: the summary sheet's units, for every key written;
streamed writes give the content the whole-document writes gave, and leave nothing on failure."""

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



# --- streaming ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def simulation():
    from brakecalc.dynamic import quasi_static
    from brakecalc.dynamic.inputs import force_ramp

    params = default()
    return quasi_static(params, "full", force_ramp(200.0, 400.0, 0.3), rate_hz=500.0), params


def _simulation_tables(result):
    summary = {"config": result.config, "drive": result.drive.description, **result.summary(),
               "solver": result.solver.to_dict()}
    return {"channels": result.to_frame()}, summary


def _cells(path):
    wb = openpyxl.load_workbook(path)
    return {ws.title: {"rows": list(ws.values), "dimension": ws.calculate_dimension(),
                       "freeze": ws.freeze_panes,
                       "widths": {k: d.width for k, d in ws.column_dimensions.items() if d.width}}
            for ws in wb.worksheets}


def test_the_streamed_workbook_holds_what_the_whole_workbook_held(tmp_path, simulation):
    from brakecalc.fileio.results_io import build_workbook, write_tables

    result, params = simulation
    tables, summary = _simulation_tables(result)
    whole = tmp_path / "whole.xlsx"
    build_workbook(tables, summary, params).save(whole)  # every cell in memory, then saved
    streamed = write_tables(tmp_path / "streamed.xlsx", tables, summary=summary, params=params)
    expected, got = _cells(whole), _cells(streamed)
    assert list(got) == ["summary", "channels", "parameters"]
    assert got == expected
    assert len(got["channels"]["rows"]) == len(result.to_frame()) + 1
    # a streamed workbook declares its size, as a whole one does
    assert got["channels"]["dimension"] == f"A1:T{len(result.to_frame()) + 1}"


def test_the_streamed_json_is_the_text_json_dumps_gives(tmp_path, simulation):
    import json

    from brakecalc.cli.commands_dynamic import write_simulation
    from brakecalc.fileio.params_io import params_to_json_dict
    from brakecalc.jsonable import clean

    result, params = simulation
    frame = result.to_frame()
    frame.loc[3, "pressure_rear_bar"] = float("nan")  # written null, as clean() makes it
    document = result.to_dict()
    document["channels"] = {c: clean(frame[c].tolist()) for c in frame.columns}
    document["parameters"] = params_to_json_dict(params)
    expected = json.dumps(document, indent=2, ensure_ascii=False) + "\n"
    path = write_simulation(result, params, tmp_path / "run.json")
    assert path.read_text(encoding="utf-8") == expected
    assert json.loads(expected)["channels"]["pressure_rear_bar"][3] is None


def test_the_streamed_csv_is_the_text_to_csv_gives(tmp_path, simulation, monkeypatch):
    import io

    import numpy as np
    import pandas as pd

    from brakecalc.fileio import results_io
    from brakecalc.fileio.excel import safe_cell_text

    monkeypatch.setattr(results_io, "CHUNK_ROWS", 7)  # many chunks of a small table
    result, _ = simulation
    mixed = pd.DataFrame({"x": [0.1, np.nan, 1e16, -0.0, 1 / 3, 2.0, 3.0, 4.0, 5.0],
                          "n": range(9), "text": ["a", "=1+1", None, "-2", "ok", "@x", "b",
                                                  "c", "d"]})
    for frame in (result.to_frame(), mixed):
        expected = io.StringIO()
        frame.map(safe_cell_text).to_csv(expected, index=False)
        path = results_io.write_tables(tmp_path / "t.csv", {"t": frame})
        assert path.read_text(encoding="utf-8") == expected.getvalue()


@pytest.fixture
def system_temp(tmp_path, monkeypatch):
    """The system's temporary folder for this test only (openpyxl keeps sheet files there)."""
    import tempfile

    folder = tmp_path / "system_temp"
    folder.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(folder))
    return folder


@pytest.mark.parametrize("suffix", [".xlsx", ".json", ".csv"])
def test_a_failure_part_way_leaves_no_file_behind(tmp_path, system_temp, monkeypatch, suffix):
    import pandas as pd

    from brakecalc.fileio import results_io

    out = tmp_path / "out"
    out.mkdir()
    target = out / f"results{suffix}"
    target.write_text("the previous results")
    frame = pd.DataFrame({"time_s": [i * 1e-3 for i in range(25_000)],
                          "note": ["ok"] * 24_999 + [{"not": "writable"}]})
    document = {"summary": {"a": 1}, "table": results_io.TableColumns(frame[["time_s"]]),
                "after": object()}  # json cannot write it: fails after the table
    if suffix == ".csv":  # a full disk while the second chunk is written
        real = pd.DataFrame.to_csv
        calls = []

        def failing(self, *args, **kwargs):
            calls.append(1)
            if len(calls) == 2:
                raise OSError(28, "No space left on device")
            return real(self, *args, **kwargs)

        monkeypatch.setattr(pd.DataFrame, "to_csv", failing)
    with pytest.raises((ValueError, TypeError, OSError, results_io.InputFileError)):
        results_io.write_tables(target, {"t": frame}, summary={"a": 1}, document=document)
    assert target.read_text() == "the previous results"
    assert sorted(p.name for p in out.iterdir()) == [target.name]
    assert list(system_temp.iterdir()) == []


def test_the_streamed_calc_json_is_the_text_json_dumps_gives(tmp_path):
    import json

    from brakecalc.calc import calculate
    from brakecalc.cli.commands_static import write_calc_results
    from brakecalc.fileio.params_io import params_to_json_dict

    result = calculate(default(), n_points=21)
    document = result.to_dict()
    document["parameters"] = params_to_json_dict(result.params)
    expected = json.dumps(document, indent=2, ensure_ascii=False) + "\n"
    assert write_calc_results(result, tmp_path / "r.json").read_text(encoding="utf-8") == expected
