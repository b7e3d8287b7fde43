"""The calc, params and template commands, end to end."""

import json
import subprocess
import sys

import openpyxl
import pytest

from brakecalc.cli import main
from brakecalc.fileio.params_io import read_params
from brakecalc.params import default


def run(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_calc_prints_key_figures_and_checks(capsys):
    code, out, err = run(capsys, "calc")
    assert code == 0, err
    assert "pedal ratio                    2.602" in out
    assert "knee point" in out and "bar" in out
    assert "PASS" in out and "Checks" in out
    assert "Volume budget" in out


def test_calc_text_prints_checks_and_budget_sensibly(capsys):
    _, out, _ = run(capsys, "calc")
    lines = out.splitlines()
    adhesion = next(line for line in lines if "Rear axle must not need" in line)
    # a ratio: no '-' unit after the value or the limit (the value, the largest excess on the
    # curve's points with z in 0.15-0.80, is at its lowest such point)
    assert adhesion.rstrip().endswith("-0.13 (limit ≤ 0; UN R13-H, regulation (verify))")
    limpert = next(line for line in lines if "Pedal travel at 0.9 g" in line)
    assert "(limit ≤ 90 mm; Limpert" in limpert
    # normal operation: no row for the free stroke of a failed circuit's piston
    assert "failed circuit" not in out
    # the pushrod-side strokes have no volume: the plunger at lap, 3 mm × 2.602 = 7.8 mm pedal
    plunger = next(line for line in lines if "booster input-rod stroke" in line)
    assert "cm³" not in plunger and "7.8 mm pedal" in plunger
    # JSON keeps every row
    _, doc, _ = run(capsys, "calc", "--json")
    rows = {r["loss"]: r for r in json.loads(doc)["volume_budget"]}
    assert rows["failed_chamber"]["volume_cm3"] == 0.0


def test_calc_json_schema_and_done_when_numbers(capsys):
    code, out, _ = run(capsys, "calc", "--json")
    assert code == 0
    doc = json.loads(out)
    s = doc["summary"]
    assert s["pedal_ratio"] == pytest.approx(2.6, abs=0.01)
    assert set(s["knee_point"]) == {"pushrod_force_N", "pedal_force_N", "pressure_bar",
                                    "deceleration_mps2"}
    assert s["knee_point"]["pressure_bar"] >= 80
    assert 50 <= s["pressure_bar_at_0_9g"] <= 60
    assert 20 <= s["pedal_travel_mm_at_0_9g"] <= 90
    assert 50 <= s["pedal_force_N_at_0_9g"] <= 300
    point = doc["curve"][10]
    assert set(point) >= {"pedal_force_N", "pushrod_force_N", "pressure_bar",
                          "deceleration_mps2", "pedal_travel_mm"}
    assert {row["loss"] for row in doc["volume_budget"]} >= {"pad_clearance", "hoses", "fluid"}
    check = doc["checks"][0]
    assert set(check) >= {"id", "description", "value", "limit", "unit", "passed", "margin",
                          "source"}
    assert set(doc["degraded"]) == {"booster_failed", "primary_failed", "secondary_failed"}


def test_results_workbook_reproduces_itself(tmp_path, capsys):
    out1 = tmp_path / "results.xlsx"
    code, _, err = run(capsys, "calc", "--out", str(out1))
    assert code == 0, err
    wb = openpyxl.load_workbook(out1)
    assert wb.sheetnames == ["summary", "curve", "volume_budget", "checks", "parameters"]
    out2 = tmp_path / "again.xlsx"
    code, _, err = run(capsys, "calc", "--params", str(out1), "--out", str(out2))
    assert code == 0, err
    wb2 = openpyxl.load_workbook(out2)
    for sheet in wb.sheetnames:
        assert list(wb[sheet].values) == list(wb2[sheet].values), sheet


def test_calc_writes_json_and_csv(tmp_path, capsys):
    assert run(capsys, "calc", "--out", str(tmp_path / "r.json"))[0] == 0
    doc = json.loads((tmp_path / "r.json").read_text())
    assert doc["parameters"]["parameters"]["master_cylinder"]["bore"]["value"] == 20.64
    assert run(capsys, "calc", "--out", str(tmp_path / "r.csv"))[0] == 0
    header = (tmp_path / "r.csv").read_text().splitlines()[0]
    assert header.startswith("pedal_force_N,pushrod_force_N,pressure_bar")


def test_calc_refuses_to_overwrite_its_input(tmp_path, capsys):
    params = tmp_path / "p.xlsx"
    assert run(capsys, "params", "--out", str(params))[0] == 0
    before = params.read_bytes()
    code, _, err = run(capsys, "calc", "--params", str(params), "--out", str(params))
    assert code == 2 and "input file" in err
    assert params.read_bytes() == before


def test_without_changes_the_result(capsys):
    _, full, _ = run(capsys, "calc", "--json")
    _, reduced, _ = run(capsys, "calc", "--json", "--without", "pad_clearance,dead_travel")
    t_full = json.loads(full)["summary"]["pedal_travel_mm_at_0_9g"]
    t_reduced = json.loads(reduced)["summary"]["pedal_travel_mm_at_0_9g"]
    assert t_reduced < t_full - 10  # clearance ≈ 8.6 mm and dead stroke ≈ 5.2 mm of pedal
    code, _, err = run(capsys, "calc", "--without", "pad_clearence")
    assert code == 2 and "pad_clearance" in err


def test_params_and_template_commands(tmp_path, capsys):
    assert run(capsys, "params", "--out", str(tmp_path / "p.json"))[0] == 0
    assert read_params(tmp_path / "p.json") == default()
    code, out, _ = run(capsys, "template", "--out", str(tmp_path / "tpl"))
    assert code == 0
    assert (tmp_path / "tpl" / "parameters_template.xlsx").exists()
    assert (tmp_path / "tpl" / "rig_data_template.xlsx").exists()


def test_bad_parameter_file_exits_2_without_traceback(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"parameters": {"master_cylinder": {"bore": -3}}}))
    proc = subprocess.run([sys.executable, "-m", "brakecalc", "calc", "--params", str(bad)],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert "master_cylinder.bore" in proc.stderr and "10 … 40 mm" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_unknown_option_is_a_usage_error(capsys):
    code, _, err = run(capsys, "calc", "--nonsense")
    assert code == 2 and "No such option" in err
