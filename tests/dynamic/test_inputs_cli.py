"""Drives, configurations as data, the result object and the CLI commands."""

import json

import numpy as np
import pandas as pd
import pytest

from brakecalc.cli import main
from brakecalc.dynamic import (CONFIGS, COLUMNS, force_ramp, from_frame, from_table,
                               simulate, travel_ramp)
from brakecalc.errors import ParameterError
from brakecalc.fileio.rigdata import read_rig_data
from brakecalc.fileio.rigtemplate import write_rig_data
from brakecalc.params import default


def test_force_ramp_shape():
    d = force_ramp(150.0, 100.0, 0.5, release_rate_N_per_s=300.0, rest_s=0.1)
    assert d.kind == "force"
    np.testing.assert_allclose(d.time, [0.0, 1.5, 2.0, 2.5, 2.6])
    assert d.at(1.75) == 150.0 and d.at(2.25) == pytest.approx(75.0)


def test_travel_ramp_is_in_metres_inside():
    d = travel_ramp(40.0, 50.0, 1.0)
    assert d.kind == "travel" and d.value.max() == pytest.approx(0.040)
    assert d.duration == pytest.approx(0.8 + 1.0 + 0.8 + 0.2)


@pytest.mark.parametrize("bad", [dict(peak_N=0.0), dict(peak_N=100.0, rate_N_per_s=-1.0)])
def test_ramps_refuse_non_positive_values(bad):
    with pytest.raises(ParameterError):
        force_ramp(**bad)


def test_tables_must_increase_in_time():
    with pytest.raises(ParameterError, match="increase strictly"):
        from_table([0.0, 1.0, 1.0], [0.0, 10.0, 20.0], "force")


def test_rig_frame_drives_with_its_travel_channel_when_present():
    frame = pd.DataFrame({"time_s": [0.0, 0.5, 1.0], "pedal_travel_mm": [0.0, 20.0, -0.1],
                          "pedal_force_N": [0.0, 40.0, 0.0]})
    d = from_frame(frame)
    assert d.kind == "travel" and d.value.tolist() == [0.0, 0.020, 0.0]  # negatives clipped
    assert from_frame(frame, "pedal_force_N").kind == "force"
    with pytest.raises(ParameterError, match="pressure_primary_bar"):
        from_frame(frame, "pressure_primary_bar")


def test_configurations_are_the_eight_of_the_issue():
    assert set(CONFIGS) == {"mc_only", "mc_front", "mc_rear", "mc_front_rear", "no_booster",
                            "full", "booster_failed", "circuit_failed"}
    assert CONFIGS["mc_front_rear"].wheel_counts("diagonal") == ((1, 0), (0, 1))
    assert CONFIGS["full"].wheel_counts("diagonal") == ((1, 1), (1, 1))
    assert CONFIGS["full"].wheel_counts("front_rear") == ((2, 0), (0, 2))


def test_result_object_columns_summary_and_solver_block(params):
    result = simulate(params, "full", force_ramp(150.0, 150.0, 0.3), rate_hz=500.0)
    frame = result.to_frame()
    assert list(frame.columns[:9]) == list(COLUMNS[:9])
    assert np.allclose(np.diff(frame["time_s"]), 0.002)
    summary = result.summary()
    for key in ("peak_pressure_bar", "threshold_force_N", "jump_in_pressure_bar",
                "travel_at_10_bar_mm", "travel_at_50_bar_mm", "hysteresis_pressure_force_bar_N"):
        assert key in summary
    info = result.solver.to_dict()
    assert info["method"] == "implicit_euler_return_mapping"
    # the 1 ms integration step, whatever the output rate
    assert info["step_s"] == 1e-3 and info["wall_time_s"] > 0
    assert info["n_steps"] == round(result.drive.duration / 1e-3) == 2 * (len(frame) - 1)


def test_cli_simulate_json(capsys):
    assert main(["simulate", "--config", "no_booster", "--force-ramp", "400", "--rate", "800",
                 "--hold", "0.2", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["config"] == "no_booster"
    assert 20.0 < doc["summary"]["peak_pressure_bar"] < 40.0
    assert {"method", "wall_time_s", "n_steps"} <= set(doc["solver"])


def test_cli_simulate_without_effect_and_travel_ramp(capsys):
    assert main(["simulate", "--travel-ramp", "40", "--speed", "80", "--hold", "0.1",
                 "--without", "booster_jump_in,seal_friction", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert "booster_jump_in" not in doc["effects"] and "seal_friction" not in doc["effects"]
    assert doc["summary"]["peak_pedal_travel_mm"] == pytest.approx(40.0)


def test_cli_simulate_writes_xlsx_csv_json_and_reads_a_rig_file(tmp_path, capsys):
    for suffix in (".xlsx", ".csv", ".json"):
        out = tmp_path / f"sim{suffix}"
        assert main(["simulate", "--force-ramp", "120", "--hold", "0.1", "--rate-hz", "200",
                     "--out", str(out)]) == 0
        assert out.stat().st_size > 0
    doc = json.loads((tmp_path / "sim.json").read_text())
    assert set(COLUMNS) <= set(doc["channels"]) and "parameters" in doc
    # a rig record drives the model with its own input channel (travel here)
    record = pd.read_csv(tmp_path / "sim.csv")
    canonical = record[["time_s", "pedal_force_N", "pedal_travel_mm", "pressure_primary_bar"]]
    rig_file = write_rig_data(canonical, tmp_path / "rig.xlsx")
    rig = read_rig_data(rig_file)
    assert rig.input_channel == "pedal_travel_mm"
    capsys.readouterr()
    assert main(["simulate", "--input", str(rig_file), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["drive"] == "rig channel pedal_travel_mm"
    # driven by the travel it produced, the model gives back the force it was driven with
    assert doc["summary"]["peak_pedal_force_N"] == pytest.approx(120.0, rel=0.05)


def test_cli_errors_are_messages_not_tracebacks(capsys):
    assert main(["simulate", "--force-ramp", "100", "--travel-ramp", "30"]) == 2
    assert "only one of" in capsys.readouterr().err
    assert main(["simulate", "--without", "nonsense"]) == 2
    assert "unknown effect 'nonsense'" in capsys.readouterr().err
    assert main(["simulate", "--input", "missing.xlsx"]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_cli_effects_lists_the_catalogue(capsys):
    assert main(["effects", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["effects"]
    assert [r["id"] for r in rows][:3] == ["dead_travel", "pad_clearance", "seal_deformation"]
    assert main(["effects"]) == 0
    text = capsys.readouterr().out
    assert "booster_hysteresis" in text and "acts on" in text


def test_readme_simulate_json_table_matches_the_output(params):
    from pathlib import Path

    from brakecalc.dynamic import quasi_static

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    table = readme.split("### `brakecalc simulate --json`")[1].split("\n\n`--out")[0]
    keys = {row.split("|")[1].strip() for row in table.splitlines() if row.startswith("| `")}
    drive = force_ramp(100.0, 400.0, 0.1)
    doc = simulate(params, "no_booster", drive, rate_hz=100.0).to_dict()
    for key in doc:
        assert any(f"`{key}" in k for k in keys), key
    method_row = next(row for row in table.splitlines() if row.startswith("| `solver.method`"))
    assert f"`{doc['solver']['method']}`" in method_row
    assert f"`{quasi_static(params, 'full', drive).solver.method}`" in method_row


def test_cli_simulate_input_takes_the_configuration_from_the_record_metadata(tmp_path, capsys):
    drive = travel_ramp(30.0, 50.0, 0.2)
    simulate_frame = simulate(default(), "no_booster", drive, rate_hz=200.0).to_frame()
    canonical = simulate_frame[["time_s", "pedal_force_N", "pedal_travel_mm",
                                "pressure_primary_bar"]]
    rig_file = write_rig_data(canonical, tmp_path / "rig.xlsx",
                              meta={"rig_configuration": "no_booster"})
    capsys.readouterr()
    assert main(["simulate", "--input", str(rig_file), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["config"] == "no_booster"
    assert ("configuration 'no_booster' from the record's metadata (rig_configuration)"
            in doc["notes"])
    # an explicit --config wins, with a note on the metadata it contradicts
    assert main(["simulate", "--input", str(rig_file), "--config", "full", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["config"] == "full"
    assert any("metadata says rig_configuration 'no_booster'" in n for n in doc["notes"])
    # without --input the default stays the full car
    assert main(["simulate", "--force-ramp", "100", "--hold", "0", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["config"] == "full"
