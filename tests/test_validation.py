"""Tests of brakecalc.validation: the thesis suite loads and every row parses, the measures
read what their definitions say on hand-made records, the runner gives finite numbers in the
rows' units on a handful of rows (two of them checked by hand), and a malformed row is
refused with the file, line, id and column named.

Not tuned to pass counts: how many rows the model meets is the suite's result, not a test.
"""

import math

import numpy as np
import pandas as pd
import pytest

from brakecalc.configs import CONFIGS
from brakecalc.params import BrakeSystem, field_specs
from brakecalc.validation import (MeasureError, Record, SuiteError, load_suite, parse_measure,
                                  run)
from brakecalc.validation import measures
from brakecalc.validation.runner import make_drive
from brakecalc.validation.suite import COLUMNS, PROPOSED_CONFIGS, SOURCES

HEADER = ",".join(COLUMNS)


@pytest.fixture(scope="module")
def suite():
    return load_suite()


# ---- the suite ----------------------------------------------------------------------------

def test_suite_covers_the_thesis_studies(suite):
    studies = set(suite.studies())
    for study in ("pedal_ratio", "stmc_rig", "mc_seal_friction", "mc_spring_model",
                  "rig_configurations", "seal_deformation_fea", "spreadsheet_model",
                  "booster_rig", "booster_release", "air_valve_spring", "booster_depression",
                  "reaction_disc_model", "rounded_plunger", "reaction_disc_fea", "vehicle_human",
                  "vehicle_robot_static", "vehicle_robot_pedal_speed", "vehicle_speed",
                  "brake_feel_index"):
        assert study in studies
    assert {r.source for r in suite} == set(SOURCES)
    assert len({r.id for r in suite}) == len(suite) >= 100


def test_every_row_parses(suite):
    specs = field_specs()
    for row in suite:
        assert row.config in CONFIGS or row.config in PROPOSED_CONFIGS, row.id
        assert parse_measure(row.measure.text).unit == row.unit, row.id
        unknown = [path for path in row.changes if path not in specs and path != "preset"]
        assert not unknown or not row.expressible, (row.id, unknown)
        if row.expressible:
            assert row.measure.implemented, row.id
            if row.drive is not None:
                drive = make_drive(row.drive)
                assert drive.duration > 0
        if row.flags:
            assert row.notes, row.id


def test_trend_rows_have_a_baseline_of_the_same_study(suite):
    by_id = suite.by_id()
    for row in suite:
        if row.trend:
            base = by_id[row.baseline_id]
            assert base.study == row.study and base.unit == row.unit


# ---- the measures on hand-made records ------------------------------------------------------

def ramp_hold_release():
    """Force 0 → 100 N in 1 s, 1 s hold, back to 0 in 1 s; pressure 0.5 bar/N above 20 N,
    rising 2 bar more during the hold, falling only after 10 N of release."""
    t = np.linspace(0.0, 3.0, 3001)
    F = np.interp(t, [0, 1, 2, 3], [0, 100, 100, 0])
    p = np.where(t <= 1, np.maximum(0.5 * (F - 20), 0), 0.0)
    p = np.where((t > 1) & (t <= 2), 40 + 2 * (t - 1), p)
    p = np.where(t > 2, np.minimum(42, np.maximum(0.5 * (F - 20) + 7, 0)), p)
    frame = pd.DataFrame({"time_s": t, "pedal_force_N": F, "pedal_travel_mm": F / 4,
                          "pressure_primary_bar": p})
    return Record(frame, "pedal_force_N")


def test_value_at_reads_the_first_crossing_and_a_settled_hold():
    rec = ramp_hold_release()
    m = parse_measure("pressure_primary_bar@pedal_force_N=60")
    assert m.evaluate(rec) == pytest.approx(20.0, abs=1e-6)  # 0.5 × (60 − 20)
    # at the peak force the drive holds: the value at the end of the hold, 40 + 2 bar
    assert parse_measure("pressure_primary_bar@pedal_force_N=100").evaluate(rec) == \
        pytest.approx(42.0, abs=1e-3)
    # release branch: at 60 N on the way down, 0.5 × 40 + 7 = 27 bar
    assert parse_measure("pressure_primary_bar@pedal_force_N=60;release").evaluate(rec) == \
        pytest.approx(27.0, abs=1e-3)
    assert parse_measure("pressure_primary_bar@pedal_force_N=150").evaluate(rec) is None
    assert parse_measure("increase:pedal_travel_mm@pressure_primary_bar=10..30").evaluate(rec) \
        == pytest.approx(10.0, abs=1e-3)  # 40 → 80 N, a quarter of it in mm


def test_features_follow_their_definitions():
    rec = ramp_hold_release()
    # the pressure reaches 1 bar (brakecalc.features) at 22 N; 3 N later it is 0.5 × 5 = 2.5 bar
    assert measures.threshold_force(rec) == pytest.approx(22.0, abs=1e-3)
    assert measures.jump_in_pressure(rec) == pytest.approx(2.5, abs=1e-2)
    # threshold + 10 N = 32 N, at a quarter mm per N
    assert measures.non_reaction_stroke(rec) == pytest.approx(32 / 4, abs=1e-3)
    # the pressure holds 42 bar until 0.5 (F − 20) + 7 = 41 bar, i.e. F = 88 N: a 12 N drop
    assert measures.release_force_drop(rec) == pytest.approx(12.0, abs=0.05)


def test_parse_measure_refuses_bad_measures_with_the_reason():
    for text, words in (("pressure_primary_bar", "needs a condition"),
                        ("peak:pressure_primary_bar@pedal_force_N=3", "takes no condition"),
                        ("ratio:pressure_rear_bar@pedal_force_N=3", "two channels"),
                        ("parameter:booster.no_such_thing", "unknown parameter"),
                        ("pad_stiffness_N_per_m", "needs an argument"),
                        ("pressure_primary_bar@pedal_force_N=3;hold", "not apply or release"),
                        ("pressure@pedal_force_N=3", "not a channel name")):
        with pytest.raises(MeasureError, match=words):
            parse_measure(text)


# ---- the runner -----------------------------------------------------------------------------

def test_runner_on_a_handful_of_rows(suite):
    ids = ["pad_stiffness_front", "pedal_output_98N", "spreadsheet_b4_knee_pressure",
           "rig_no_booster_58bar_800N", "amesim_air_spring_1800_travel_150N",
           "reaction_disc_flat_plunger_4000N", "reaction_disc_stiffness_compression"]
    result = run(suite, ids=ids)
    frame = result.to_frame().set_index("id")
    # the trend's baseline is run with it
    assert "amesim_air_spring_1500_travel_150N" in frame.index
    by_id = suite.by_id()
    for row_id in ids[:-1]:
        row = frame.loc[row_id]
        assert row["status"] == "evaluated", row_id
        assert math.isfinite(row["model_value"])
        assert row["unit"] == by_id[row_id].unit
        assert row["within_band"] in (True, False)
    assert frame.loc["rig_no_booster_58bar_800N", "static_value"] is not None
    assert frame.loc["reaction_disc_stiffness_compression", "status"] == "not expressible"
    # the FEA law at 4000 N: its end point, 2.4 mm (thesis 6.7)
    assert frame.loc["reaction_disc_flat_plunger_4000N", "model_value"] == pytest.approx(2.4)
    # by hand: k = A / C = π/4 · 0.057² m² / 1.8e-11 m/Pa = 1.4178e8 N/m
    assert frame.loc["pad_stiffness_front", "model_value"] == pytest.approx(1.4178e8, rel=1e-3)
    # by hand: 98.1 N × 311.5/119.7 = 255.3 N (no preload on the pedal spring)
    assert frame.loc["pedal_output_98N", "model_value"] == pytest.approx(255.29, abs=0.01)
    summary = result.summary()
    assert summary["rows"] == len(frame)
    assert summary["expressible"]["yes"] + summary["expressible"]["no"] == len(frame)
    trend = frame.loc["amesim_air_spring_1800_travel_150N"]
    assert trend["trend_model"] in ("+", "-", "0") and trend["trend_right"] in (True, False)
    doc = result.to_dict()
    assert doc["format"] == "brakecalc-validate/1" and len(doc["rows"]) == len(frame)


# ---- malformed suites -------------------------------------------------------------------------

GOOD = ("a_row,s,4.5.4,Fig 4.18,3103,measured,dynamic,no_booster,"
        '"{""force_ramp"": {""peak_N"": 800, ""rate_N_per_s"": 400}}",,'
        "pressure_primary_bar@pedal_force_N=800,58,bar,,,,yes,,,")


def write(tmp_path, *lines):
    path = tmp_path / "suite.csv"
    path.write_text("\n".join([HEADER, *lines]) + "\n", encoding="utf-8")
    return path


def test_a_good_row_loads(tmp_path):
    assert len(load_suite(write(tmp_path, GOOD))) == 1


@pytest.mark.parametrize("old, new, column, words", [
    ('"{""force_ramp"": {""peak_N"": 800, ""rate_N_per_s"": 400}}"', '"{force_ramp: 800}"',
     "drive", "not JSON"),
    (",,pressure_primary_bar", ',"{""booster.no_such_spring"": 1}",pressure_primary_bar',
     "changes", "unknown parameter path"),
    (",58,bar,", ",58,mm,", "unit", "not the unit of the measure"),
    ("pressure_primary_bar@pedal_force_N=800", "pressure_primary_bar@800", "measure",
     "does not follow the grammar"),
    (",dynamic,no_booster,", ",dynamic,no_such_rig,", "config", "unknown configuration"),
    (",,pressure_primary_bar", ',"{""preset"": ""thesis_bike""}",pressure_primary_bar',
     "changes", "unknown preset 'thesis_bike'"),
    (",58,bar,,,,yes,", ",58,bar,,+,,yes,", "baseline_id", "needs a baseline_id"),
    (",yes,,,", ",no,,,", "missing", "says what it lacks"),
])
def test_a_malformed_row_names_file_line_id_and_column(tmp_path, old, new, column, words):
    assert old in GOOD
    path = write(tmp_path, GOOD.replace(old, new))
    with pytest.raises(SuiteError) as err:
        load_suite(path)
    message = str(err.value)
    assert str(path) in message and "line 2 (id a_row)" in message
    assert f"column {column!r}" in message and words in message


def test_a_row_starts_from_the_preset_it_names(suite):
    from brakecalc.validation.suite import parameter_set

    road = parameter_set({"preset": "thesis_car_road", "vehicle.road_adhesion": 0.8})
    assert road.lines.rear_restriction == 2.0 and road.vehicle.front_axle_load == 10320.0
    assert road.vehicle.road_adhesion == 0.8
    assert parameter_set({}) == BrakeSystem()
    # the car-road rows use it
    car_rows = [r for r in suite if r.study.startswith("vehicle_") and r.config == "full"]
    assert car_rows and all(r.changes.get("preset") == "thesis_car_road" for r in car_rows)


def test_a_pipe_and_an_over_long_field_are_refused_with_one_message(tmp_path):
    import csv
    import os

    fifo = tmp_path / "suite.csv"
    os.mkfifo(fifo)
    with pytest.raises(SuiteError, match="named pipe .FIFO., not a file saved on disk"):
        load_suite(fifo)  # returns at once: a pipe with no writer is not waited for
    long_field = tmp_path / "long.csv"
    long_field.write_text(HEADER + "\n" + '"' + "x" * (csv.field_size_limit() + 10) + '"\n',
                          encoding="utf-8")
    with pytest.raises(SuiteError, match="line 2: not readable as CSV"):
        load_suite(long_field)


def test_wrong_header_and_repeated_ids_are_refused(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("id,study\n", encoding="utf-8")
    with pytest.raises(SuiteError, match="line 1 .header.: missing column"):
        load_suite(path)
    with pytest.raises(SuiteError, match="repeats the id of line 2"):
        load_suite(write(tmp_path, GOOD, GOOD))


def test_a_release_level_above_the_peak_is_not_reached():
    rec = ramp_hold_release()
    assert parse_measure("pressure_primary_bar@pedal_force_N=120;release").evaluate(rec) is None


def test_a_fault_in_one_threaded_run_is_raised_and_the_rest_not_waited_for(suite, monkeypatch):
    import time

    from brakecalc.validation import runner

    calls = []

    def broken(params, config, spec):
        calls.append(config)
        if len(calls) == 2:
            raise RuntimeError("a fault no input explains")
        if len(calls) > 2:
            time.sleep(0.2)  # the other worker is slow: the fault is seen while it works
        return real(params, config, spec)

    real = runner.dynamic_record
    monkeypatch.setattr(runner, "dynamic_record", broken)
    with pytest.raises(RuntimeError, match="no input explains"):
        run(suite, studies=["air_valve_spring", "mc_seal_friction"], workers=2)
    assert len(calls) < 9  # the study's nine dynamic runs were not all made
