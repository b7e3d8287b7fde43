"""brakecalc study, end to end."""

import json

import openpyxl
import pandas as pd
import pytest

from brakecalc.cli import main

SPEC = {"format": "brakecalc-study/1", "name": "cli", "kind": "sensitivity", "model": "static",
        "parameters": {"master_cylinder.bore": {"values": [19.05, 22.22]},
                       "booster.boost_ratio": {"values": [5.0, 8.0]}},
        "outputs": ["pedal_force_N_at_0_9g", "pedal_travel_mm_at_0_9g"]}


def run(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def spec_file(tmp_path):
    path = tmp_path / "spec.json"
    path.write_text(json.dumps(SPEC))
    return path


def test_json_has_runs_backend_time_statistics_and_tornado(capsys, spec_file):
    code, out, err = run(capsys, "study", "--spec", str(spec_file), "--json", "--workers", "1")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["n_runs"] == 5 and doc["backend"] == "local" and doc["workers"] == 1
    assert doc["wall_time_s"] > 0
    force = doc["outputs"]["pedal_force_N_at_0_9g"]
    assert force["unit"] == "N" and force["n"] == 5 and force["min"] < force["mean"] < force["max"]
    ranking = doc["tornado"]["pedal_force_N_at_0_9g"]
    assert [e["parameter"] for e in ranking] == ["booster.boost_ratio", "master_cylinder.bore"]
    assert "study: 5/5 runs (100 %)" in err


def test_text_output_and_each_results_format(capsys, spec_file, tmp_path):
    code, out, _ = run(capsys, "study", "--spec", str(spec_file))
    assert code == 0
    assert "sensitivity over the static model, 5 runs (0 failed)" in out
    assert "Tornado of pedal_force_N_at_0_9g" in out
    frames = {}
    for suffix in (".parquet", ".csv", ".xlsx"):
        out_file = tmp_path / f"runs{suffix}"
        code, _, err = run(capsys, "study", "--spec", str(spec_file), "--out", str(out_file))
        assert code == 0, err
        assert not (tmp_path / f"runs{suffix}.parts").exists()  # chunks gone once written
        if suffix == ".parquet":
            frames[suffix] = pd.read_parquet(out_file)
            from brakecalc.fileio.study_io import read_study_metadata

            meta = read_study_metadata(out_file)
            assert meta["spec"]["parameters"] == SPEC["parameters"]
            assert meta["summary"]["n_runs"] == 5
        elif suffix == ".csv":
            frames[suffix] = pd.read_csv(out_file)
        else:
            wb = openpyxl.load_workbook(out_file, read_only=True)
            assert {"runs", "statistics", "tornado", "parameters"} <= set(wb.sheetnames)
            wb.close()
            frames[suffix] = pd.read_excel(out_file, sheet_name="runs")
    for frame in frames.values():
        assert list(frame.columns) == ["run", "master_cylinder.bore", "booster.boost_ratio",
                                       "varied", "pedal_force_N_at_0_9g",
                                       "pedal_travel_mm_at_0_9g", "status"]
        pd.testing.assert_series_equal(frame["pedal_force_N_at_0_9g"],
                                       frames[".parquet"]["pedal_force_N_at_0_9g"])


def test_errors_are_one_message_and_exit_code_2(capsys, spec_file, tmp_path):
    code, _, err = run(capsys, "study")
    assert code == 2 and "needs --spec" in err
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({**SPEC, "kind": "factorial"}))
    code, _, err = run(capsys, "study", "--spec", str(bad))
    assert code == 2 and "bad.json: 'kind' must be one of" in err and "Traceback" not in err
    code, _, err = run(capsys, "study", "--spec", str(spec_file), "--out", str(spec_file))
    assert code == 2 and "use one of .parquet, .xlsx, .csv" in err
    target = tmp_path / "spec.csv"
    code, _, err = run(capsys, "study", "--spec", str(target))
    assert code == 2
    code, _, err = run(capsys, "study", "--spec", str(spec_file), "--scheduler",
                       "tcp://127.0.0.1:9")
    assert code == 2 and "cannot reach the Dask scheduler" in err


def test_ready_specs_are_listed_and_run_by_name(capsys):
    code, out, _ = run(capsys, "study", "--list-specs")
    assert code == 0 and "thesis_boost_ratio" in out and "tolerance_stack" in out
    code, out, err = run(capsys, "study", "--spec", "thesis_boost_ratio", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["n_runs"] == 2 and doc["parameters"] == ["booster.boost_ratio"]
    # boost ratio 4 against 6: the lower ratio's knee lies at a higher pushrod force
    knee = doc["outputs"]["knee_point.pushrod_force_N"]
    assert knee["max"] > knee["min"] + 300


def test_outputs_are_listed_with_units(capsys):
    code, out, _ = run(capsys, "study", "--list-outputs", "static")
    assert code == 0
    assert "pedal_force_N_at_0_9g  [N]" in out and "checks.r13h_type0  [m/s²]" in out
    code, out, _ = run(capsys, "study", "--list-outputs", "dynamic")
    assert "peak_pressure_bar  [bar]" in out and "hysteresis_force_travel_J  [J]" in out


def test_dynamic_study_keeps_chunks_while_running_and_resumes(capsys, tmp_path, monkeypatch):
    spec = tmp_path / "dyn.json"
    spec.write_text(json.dumps({
        "format": "brakecalc-study/1", "kind": "sweep", "model": "dynamic",
        "drive": {"force_ramp": {"peak_N": 100, "rate_N_per_s": 200}, "hold_s": 0.1,
                  "rest_s": 0.1},
        "parameters": {"master_cylinder.bore": {"values": [19.05, 20.64, 22.22]}},
        "outputs": ["peak_pressure_bar"]}))
    out = tmp_path / "dyn.parquet"
    import brakecalc.studies.run as run_module

    monkeypatch.setattr(run_module, "DYNAMIC_CHUNK_ROWS", 1)
    real = run_module.compute_chunk

    def interrupted(task, pool=None):
        if task.index == 2:
            raise KeyboardInterrupt
        return real(task, pool)

    monkeypatch.setattr(run_module, "compute_chunk", interrupted)
    assert main(["study", "--spec", str(spec), "--out", str(out)]) in (1, 130)  # Ctrl-C
    capsys.readouterr()
    parts = tmp_path / "dyn.parquet.parts"
    assert len(list(parts.glob("chunk_*.parquet"))) == 2 and not out.exists()
    monkeypatch.setattr(run_module, "compute_chunk", real)
    assert main(["study", "--spec", str(spec), "--out", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["chunks_resumed"] == 2 and doc["n_runs"] == 3
    assert not parts.exists()
    pressures = pd.read_parquet(out)["peak_pressure_bar"]
    assert pressures.is_monotonic_decreasing  # a larger bore, less pressure for 100 N
