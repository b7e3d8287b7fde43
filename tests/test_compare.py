"""Tests of brakecalc.compare: metrics against hand-made cases, features, report, CLI."""

import json

import numpy as np
import openpyxl
import pandas as pd
import pytest

from brakecalc.cli import main
from brakecalc.compare import compare, error_metrics, predict_static
from brakecalc.fileio.reports import write_report
from brakecalc.synthetic import SAMPLE_RIG_DATA
from brakecalc.effects import REGIONS
from brakecalc.errors import InputFileError
from brakecalc.fileio.rigdata import RigData, read_rig_data
from brakecalc.fileio.rigtemplate import write_rig_data
from brakecalc.params import default


def ramp_record(n=301, peak=250.0):
    """Force ramp up, hold, down: 0 → peak → 0 N, 1 kHz."""
    up = np.linspace(0.0, peak, n)
    force = np.r_[up, np.full(20, peak), up[::-1]]
    return pd.DataFrame({"time_s": np.arange(force.size) * 1e-3, "pedal_force_N": force})


def static_as_measured(offset_bar=0.0):
    """A 'measurement' that is the static model itself, its pressure shifted by an offset."""
    frame = ramp_record()
    pred = predict_static(frame, default())
    data = pred[["time_s", "pedal_force_N", "pedal_travel_mm", "pressure_primary_bar",
                 "deceleration_mps2"]].copy()
    data["pressure_primary_bar"] += offset_bar
    return RigData(data=data, meta={"file": "hand-made", "sheet": None})


def test_error_metrics_by_hand():
    # errors 3, -4: rmse = sqrt((9 + 16) / 2) = 3.5355, largest 4, bias -0.5
    m = error_metrics([3.0, -4.0, np.nan], "bar")
    assert m["rmse"] == pytest.approx(np.sqrt(12.5))
    assert m["max_error"] == 4.0 and m["bias"] == -0.5 and m["n"] == 2 and m["unit"] == "bar"
    assert error_metrics([], "bar")["rmse"] is None


def test_known_offset_gives_rmse_and_max_of_the_offset():
    result = compare(static_as_measured(offset_bar=-2.0), default(), model="static")
    pressure = result.metrics["static"]["pressure_primary_bar"]
    for region in ("overall", *REGIONS):
        assert pressure[region]["n"] > 0, region
        assert pressure[region]["rmse"] == pytest.approx(2.0, abs=1e-9), region
        assert pressure[region]["max_error"] == pytest.approx(2.0, abs=1e-9), region
        assert pressure[region]["bias"] == pytest.approx(2.0, abs=1e-9)  # predicted above
    # the other channels were not shifted
    assert result.metrics["static"]["pedal_travel_mm"]["overall"]["rmse"] == pytest.approx(0.0)


def test_identical_data_gives_zero_error_and_equal_features():
    result = compare(static_as_measured(), default(), model="static")
    frame = result.metrics_frame()
    assert (frame["rmse"].fillna(0) == 0).all() and (frame["max_error"].fillna(0) == 0).all()
    assert set(frame["channel"]) == {"pedal_travel_mm", "pressure_primary_bar",
                                     "deceleration_mps2"}  # not the driving force itself
    meas, stat = result.features["measured"], result.features["static"]
    for key, value in meas.items():
        assert value == pytest.approx(stat[key]), key
    assert result.driven_by == {"static": "pedal_force_N"}


@pytest.mark.parametrize("on", ["pedal_force_N", "pedal_travel_mm"])
def test_alignment_on_force_or_travel_keeps_the_offset(on):
    result = compare(static_as_measured(offset_bar=-2.0), default(), model="static", align_on=on)
    p = result.metrics["static"]["pressure_primary_bar"]
    if on == "pedal_force_N":
        # the curves are identical in force, so the error is the offset everywhere
        assert p["overall"]["rmse"] == pytest.approx(2.0, abs=1e-6)
    assert p["overall"]["n"] > 100
    assert set(result.aligned["branch"]) == {"apply", "release"}
    assert on in result.aligned.columns


def test_hold_region_of_a_force_driven_record_in_the_comparison():
    # the hold of a force-driven record with 1 N noise is its true hold within a few samples
    t = np.arange(0.0, 5.5, 1.0 / 200.0)
    profile = np.interp(t, [0.0, 0.25, 2.25, 3.25, 5.25], [0.0, 0.0, 1.0, 1.0, 0.0])
    held = (t >= 2.25 - 1e-9) & (t <= 3.25 + 1e-9)
    rng = np.random.default_rng(7)
    frame = pd.DataFrame({"time_s": t, "pedal_force_N": 300.0 * profile})
    data = predict_static(frame, default())[["time_s", "pedal_force_N", "pressure_primary_bar"]]
    data["pedal_force_N"] += rng.normal(0.0, 1.0, t.size)
    data["pressure_primary_bar"] += rng.normal(0.0, 0.3, t.size)
    result = compare(RigData(data=data, meta={"file": "hand-made"}), default(), model="static")
    n_hold = result.metrics["static"]["pressure_primary_bar"]["hold"]["n"]
    assert abs(n_hold - held.sum()) <= 4
    hold_times = result.aligned.loc[result.aligned["region"] == "hold", "time_s"]
    assert hold_times.min() >= 2.24 and hold_times.max() <= 3.26


def test_static_driven_by_travel_inverts_the_travel_curve():
    forward = predict_static(ramp_record(), default())
    travel_only = forward[["time_s", "pedal_travel_mm"]]
    back = predict_static(travel_only, default(), driven_by="pedal_travel_mm")
    applied = forward["pressure_primary_bar"] > 16  # above the jump-in, travel is one-to-one
    np.testing.assert_allclose(back["pressure_primary_bar"][applied],
                               forward["pressure_primary_bar"][applied], rtol=1e-3, atol=0.05)


def test_to_dict_and_report(tmp_path):
    rig = read_rig_data(SAMPLE_RIG_DATA)
    result = compare(rig, default(), model="static")
    doc = json.loads(json.dumps(result.to_dict()))
    overall = doc["metrics"]["static"]["pressure_primary_bar"]["overall"]
    assert set(overall) >= {"rmse", "max_error", "unit", "n"} and overall["unit"] == "bar"
    assert doc["provenance"]["sheet"] == "data" and doc["driven_by"] == {"static": "pedal_force_N"}
    assert "SIMULATED" in doc["provenance"]["metadata"]["notes"]
    out = write_report(result, tmp_path / "report.xlsx")
    wb = openpyxl.load_workbook(out)
    assert {"summary", "charts", "metrics", "features", "aligned", "parameters"} <= set(wb.sheetnames)
    assert len(wb["charts"]._charts) >= 3
    with pytest.raises(InputFileError, match="input file"):
        write_report(result, SAMPLE_RIG_DATA)


def test_cli_compare(tmp_path, capsys):
    out = tmp_path / "r.xlsx"
    assert main(["compare", "--data", str(SAMPLE_RIG_DATA), "--model", "static", "--json",
                 "--out", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["metrics"]["static"]["pressure_primary_bar"]["overall"]["rmse"] > 0
    assert out.exists()
    assert main(["compare", "--data", str(tmp_path / "missing.xlsx")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["compare", "--data", str(SAMPLE_RIG_DATA), "--config", "mc_only",
                 "--model", "static"]) == 2
    assert main(["compare", "--data", str(SAMPLE_RIG_DATA), "--out",
                 str(SAMPLE_RIG_DATA)]) == 2


def test_cli_compare_reports_an_ignored_column(tmp_path, capsys):
    # P1 under a header brakecalc does not know: the comparison runs on P2 and says so
    record = tmp_path / "run.csv"
    record.write_text("Time [s],Pedal force [N],Kanal 3 [psi],P2 [bar]\n"
                      + "".join(f"{i * 0.01},{5.0 * i},{14.5 * i},{i}\n" for i in range(40)))
    assert main(["compare", "--data", str(record), "--model", "static"]) == 0
    text = capsys.readouterr().out
    assert "note: import: columns not read (their headers name no channel brakecalc knows): " \
           "'Kanal 3 [psi]' (line 1, column 3)" in text
    assert main(["compare", "--data", str(record), "--model", "static", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert any("'Kanal 3 [psi]'" in note for note in doc["notes"])
    assert doc["provenance"]["ignored_columns"] == ["Kanal 3 [psi]"]
    assert set(doc["metrics"]["static"]) == {"pressure_secondary_bar"}


def _record_with_metadata(tmp_path, name, **changes):
    rig = read_rig_data(SAMPLE_RIG_DATA)
    return write_rig_data(rig.data, tmp_path / name, meta={**rig.meta["metadata"], **changes})


def test_cli_compare_takes_the_configuration_from_the_metadata(tmp_path, capsys):
    record = _record_with_metadata(tmp_path, "rig.xlsx", rig_configuration="no_booster",
                                   vacuum_bar=0)
    assert main(["compare", "--data", str(record), "--model", "static", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["config"] == "no_booster"
    assert "configuration 'no_booster' from the record's metadata (rig_configuration)" in doc["notes"]
    assert not any("vacuum" in note for note in doc["notes"])  # no booster: the vacuum is moot
    assert main(["compare", "--data", str(record), "--model", "static"]) == 0
    text = capsys.readouterr().out
    assert "configuration 'no_booster', aligned on time" in text
    assert "note: configuration 'no_booster' from the record's metadata" in text
    # asked for another: it is run, with notes on the metadata it contradicts
    assert main(["compare", "--data", str(record), "--model", "static", "--config", "full",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["config"] == "full"
    assert ("configuration 'full' as asked, but the record's metadata says rig_configuration "
            "'no_booster'") in doc["notes"]
    assert any(note.startswith("the record's metadata says vacuum_bar 0 bar: a booster without "
                               "depression gives no assist") for note in doc["notes"])


def test_a_metadata_vacuum_other_than_the_parameters_is_noted_not_applied(tmp_path):
    record = _record_with_metadata(tmp_path, "rig.csv", rig_configuration="full", vacuum_bar=0.5)
    result = compare(read_rig_data(record), default(), model="static")
    assert result.config == "full"
    assert ("the record's metadata says vacuum_bar 0.5 bar, the parameter set's booster.vacuum is "
            "0.7 bar; the model uses 0.7 bar (set booster.vacuum to model the test's depression)"
            ) in result.notes
    assert result.params.booster.vacuum == 0.7
    same = compare(read_rig_data(_record_with_metadata(tmp_path, "same.csv", vacuum_bar=0.7)),
                   default(), model="static")
    assert not any("vacuum" in note for note in same.notes)
    failed = compare(read_rig_data(record), default(), config="booster_failed", model="static")
    assert ("the record's metadata says vacuum_bar 0.5 bar, but configuration 'booster_failed' "
            "models the booster without depression") in failed.notes


def _column_ends(line):
    """Indices just past each run of non-blank text, allowing single spaces inside a cell."""
    import re

    return [m.end() for m in re.finditer(r"\S+(?: \S+)*", line)]


def test_cli_compare_text_tables_are_aligned_and_a_csv_has_no_sheet(tmp_path, capsys):
    record = _record_with_metadata(tmp_path, "rig.csv")
    assert main(["compare", "--data", str(record), "--model", "static"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "brakecalc comparison: rig.csv (CSV, 1100 rows)"
    header = next(i for i, line in enumerate(lines) if line.lstrip().startswith("channel"))
    table = lines[header:lines.index("", header)]
    ends = _column_ends(table[0])
    assert len(ends) == 8  # channel and the seven regions
    for row in table[1:]:
        assert _column_ends(row)[1:] == ends[1:], row  # numbers end under their header
    features = lines[lines.index("Features") + 1:]
    ends = _column_ends(features[0])
    assert len(ends) == 3
    for row in features[1:]:
        assert _column_ends(row)[1:] == ends[1:], row


def test_sample_data_round_trips_through_the_template_writer(tmp_path):
    rig = read_rig_data(SAMPLE_RIG_DATA)
    copy = write_rig_data(rig.data, tmp_path / "copy.csv", meta=rig.meta["metadata"])
    pd.testing.assert_frame_equal(read_rig_data(copy).data, rig.data)
