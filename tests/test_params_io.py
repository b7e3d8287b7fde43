"""Parameter workbook and JSON: round trips, unit conversion, and every bad-input message."""

import hashlib
import json

import openpyxl
import pytest

from brakecalc.errors import InputFileError, ParameterError
from brakecalc.fileio.params_io import (SHEET, parameter_rows, read_params, write_params)
from brakecalc.params import default, field_specs


def _edit(src, dst, changes):
    """Copy a parameter workbook, applying {name: {column: value}} to the rows of those names."""
    wb = openpyxl.load_workbook(src)
    ws = wb[SHEET]
    header = [c.value for c in ws[1]]
    for row in ws.iter_rows(min_row=2):
        path = f"{row[0].value}.{row[1].value}" if row[0].value else row[1].value
        for column, value in changes.get(path, {}).items():
            row[header.index(column)].value = value
    wb.save(dst)
    return dst


@pytest.fixture()
def workbook(tmp_path):
    return write_params(default(), tmp_path / "params.xlsx")


def test_workbook_round_trip_is_lossless(tmp_path, workbook):
    params = default().with_values({"master_cylinder.bore": 22.22, "pedal.ratio": 3.1,
                                    "effects.residual_air": False, "lines.split": "front_rear"})
    path = write_params(params, tmp_path / "p.xlsx")
    again = read_params(path)
    assert again == params
    # workbook → parameters → workbook: the same cell values
    path2 = write_params(again, tmp_path / "p2.xlsx")
    rows1 = list(openpyxl.load_workbook(path)[SHEET].values)
    rows2 = list(openpyxl.load_workbook(path2)[SHEET].values)
    assert rows1 == rows2


def test_json_round_trip_is_lossless(tmp_path):
    params = default().with_values({"front.running_clearance": 0.27, "name": "test car"})
    path = write_params(params, tmp_path / "p.json")
    assert read_params(path) == params
    doc = json.loads(path.read_text())
    assert doc["parameters"]["master_cylinder"]["bore"] == {"value": 20.64, "unit": "mm"}


def test_workbook_has_one_row_per_parameter_with_unit_range_description_source(workbook):
    rows = list(openpyxl.load_workbook(workbook)[SHEET].values)
    assert rows[0] == ("group", "name", "value", "unit", "allowed_min", "allowed_max",
                       "description", "source")
    assert len(rows) == 2 + len(field_specs())  # header, set name, fields
    bore = next(r for r in rows if r[1] == "bore")
    assert bore[:6] == ("master_cylinder", "bore", 20.64, "mm", 10, 40)
    assert "13/16" in bore[6] and "3.3.5" in bore[7]


def test_other_units_are_converted(tmp_path, workbook):
    path = _edit(workbook, tmp_path / "in.xlsx", {
        "master_cylinder.bore": {"value": 0.8125, "unit": "in"},        # 13/16 in
        "booster.vacuum": {"value": 10.1526, "unit": "psi"},            # 0.7 bar
        "booster.return_spring_preload": {"value": 20.0, "unit": "kgf"},
    })
    params = read_params(path)
    assert params.master_cylinder.bore == pytest.approx(20.6375)
    assert params.booster.vacuum == pytest.approx(0.7, rel=1e-4)
    assert params.booster.return_spring_preload == pytest.approx(196.133)


def test_partial_workbook_keeps_defaults(tmp_path):
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = SHEET
    ws.append(["group", "name", "value", "unit"])
    ws.append(["booster", "boost_ratio", 4.0, "-"])
    wb.save(tmp_path / "partial.xlsx")
    params = read_params(tmp_path / "partial.xlsx")
    assert params.booster.boost_ratio == 4.0
    assert params.master_cylinder.bore == default().master_cylinder.bore


@pytest.mark.parametrize("changes, expected", [
    ({"master_cylinder.bore": {"value": -20.64}},
     ["master_cylinder.bore", "parameters!C", "-20.64", "mm", "10 … 40 mm"]),
    ({"booster.boost_ratio": {"value": 0.5}}, ["booster.boost_ratio", "0.5", "1 … 15"]),
    ({"booster.vacuum": {"value": 1.2}}, ["booster.vacuum", "1.2", "bar", "0 … 1.1 bar"]),
    ({"booster.vacuum": {"value": 1.05}}, ["booster.vacuum", "below", "atmospheric"]),
    ({"front.pad_friction": {"value": 3}}, ["front.pad_friction", "3", "0.05 … 1"]),
    ({"master_cylinder.bore": {"name": "boer"}}, ["master_cylinder.boer", "did you mean",
                                                   "master_cylinder.bore"]),
    ({"master_cylinder.bore": {"value": "twenty"}}, ["master_cylinder.bore", "'twenty'",
                                                      "not a number", "parameters!C"]),
    ({"master_cylinder.bore": {"unit": "bar"}}, ["master_cylinder.bore", "'bar'", "mm"]),
    ({"master_cylinder.bore": {"unit": "furlong"}}, ["master_cylinder.bore", "furlong"]),
    ({"effects.seal_friction": {"value": "maybe"}}, ["effects.seal_friction", "true or false"]),
])
def test_bad_parameters_name_path_value_unit_and_range(tmp_path, workbook, changes, expected):
    path = _edit(workbook, tmp_path / "bad.xlsx", changes)
    before = hashlib.sha256(path.read_bytes()).hexdigest()
    with pytest.raises(ParameterError) as err:
        read_params(path)
    for text in expected:
        assert text in str(err.value)
    assert str(path) in str(err.value)
    assert hashlib.sha256(path.read_bytes()).hexdigest() == before  # input untouched


def test_duplicated_row_is_refused(tmp_path, workbook):
    wb = openpyxl.load_workbook(workbook)
    ws = wb[SHEET]
    ws.append(["master_cylinder", "bore", 22.0, "mm"])
    wb.save(tmp_path / "dup.xlsx")
    with pytest.raises(ParameterError, match="given twice"):
        read_params(tmp_path / "dup.xlsx")


@pytest.mark.parametrize("content, message", [
    ("{not json", "not valid JSON"),
    ("[1, 2]", "JSON object"),
    ('{"parameters": {"master_cylinder": {"bore": {"value": 5, "unit": "mm"}}}}',
     "master_cylinder.bore"),
    ('{"parameters": {"master_cylinder": {"bore": {"value": 1, "unit": "in"}}}}', None),
])
def test_json_inputs(tmp_path, content, message):
    path = tmp_path / "p.json"
    path.write_text(content)
    if message is None:
        assert read_params(path).master_cylinder.bore == pytest.approx(25.4)
        return
    with pytest.raises((InputFileError, ParameterError), match=message):
        read_params(path)


def test_missing_file_and_wrong_suffix(tmp_path):
    with pytest.raises(InputFileError, match="does not exist"):
        read_params(tmp_path / "nope.xlsx")
    (tmp_path / "p.txt").write_text("x")
    with pytest.raises(InputFileError, match=".xlsx workbooks or .json"):
        read_params(tmp_path / "p.txt")


def test_text_that_looks_like_a_formula_stays_text(tmp_path):
    params = default().with_values({"name": "=HYPERLINK(\"http://evil\")"})
    path = write_params(params, tmp_path / "p.xlsx")
    wb = openpyxl.load_workbook(path)
    cell = wb[SHEET]["C2"]
    assert cell.data_type == "s" and cell.value.startswith("=HYPERLINK")
    assert read_params(path).name == params.name


def test_parameter_rows_cover_every_field():
    rows = parameter_rows(default())
    paths = {f"{r[0]}.{r[1]}" for r in rows[2:]}
    assert paths == set(field_specs())


def test_results_json_is_a_parameter_file(tmp_path, capsys):
    from brakecalc.cli import main

    params = default().with_values({"master_cylinder.bore": 22.22, "name": "my car"})
    given = write_params(params, tmp_path / "p.json")
    assert main(["calc", "--params", str(given), "--out", str(tmp_path / "results.json")]) == 0
    assert read_params(tmp_path / "results.json") == params
    # and calc --params results.json reproduces results.json
    assert main(["calc", "--params", str(tmp_path / "results.json"),
                 "--out", str(tmp_path / "again.json")]) == 0
    capsys.readouterr()
    assert json.loads((tmp_path / "again.json").read_text()) == json.loads(
        (tmp_path / "results.json").read_text())


def test_simulation_json_is_a_parameter_file(tmp_path, capsys):
    from brakecalc.cli import main

    params = default().with_values({"booster.boost_ratio": 5.0})
    given = write_params(params, tmp_path / "p.json")
    assert main(["simulate", "--params", str(given), "--force-ramp", "150", "--rate", "500",
                 "--hold", "0.1", "--out", str(tmp_path / "run.json")]) == 0
    capsys.readouterr()
    assert read_params(tmp_path / "run.json") == params


@pytest.mark.parametrize("doc, message", [
    ({"format": "brakecalc-parameters/9", "parameters": {}},
     ["format 'brakecalc-parameters/9' is not supported", "'brakecalc-parameters/1'"]),
    ({"format": "brakecalc-calc/1", "parameters": {"format": "brakecalc-parameters/9",
                                                   "parameters": {}}},
     ["parameters.format 'brakecalc-parameters/9' is not supported"]),
    ({"format": "brakecalc-compare/1", "metrics": {}},
     ["'brakecalc-compare/1' document", "not a parameter file", "brakecalc-parameters/1"]),
    ({"format": 9, "parameters": {}}, ["'format' must be a text"]),
])
def test_json_format_is_checked(tmp_path, doc, message):
    path = tmp_path / "p.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(InputFileError) as err:
        read_params(path)
    for text in message:
        assert text in str(err.value)


def test_unsaved_formula_is_named_as_a_formula_not_empty(tmp_path, workbook):
    # openpyxl (like any program but Excel) saves a formula without its result; read with
    # cached values it is None, which used to be reported as "is empty"
    path = _edit(workbook, tmp_path / "formula.xlsx", {"master_cylinder.bore": {"value": "=20+2"}})
    with pytest.raises(ParameterError) as err:
        read_params(path)
    message = str(err.value)
    assert "master_cylinder.bore" in message and "parameters!C" in message
    assert "formula '=20+2'" in message and "write the value" in message
    assert "empty" not in message
    # a truly empty cell is still "empty"
    path = _edit(workbook, tmp_path / "empty.xlsx", {"master_cylinder.bore": {"value": None}})
    with pytest.raises(ParameterError, match="is empty"):
        read_params(path)


def test_misspelt_name_points_at_the_name_cell(tmp_path, workbook):
    path = _edit(workbook, tmp_path / "bad.xlsx", {"master_cylinder.bore": {"name": "boer"}})
    row = next(i for i, r in enumerate(openpyxl.load_workbook(path)[SHEET].values, start=1)
               if r[1] == "boer")
    with pytest.raises(ParameterError) as err:
        read_params(path)
    assert f"(at parameters!B{row})" in str(err.value)  # the name, column B, not the value C
    # a misspelt group: its cell, column A
    path = _edit(workbook, tmp_path / "group.xlsx", {"master_cylinder.bore": {"group": "mastr"}})
    with pytest.raises(ParameterError) as err:
        read_params(path)
    assert f"(at parameters!A{row})" in str(err.value)


def test_workbook_reports_every_bad_row(tmp_path, workbook):
    path = _edit(workbook, tmp_path / "bad.xlsx", {
        "booster.boost_ratio": {"value": 0.5},              # out of range
        "master_cylinder.bore": {"value": -3},              # out of range
        "front.pad_friction": {"value": "x"},               # not a number
        "rear.piston_diameter": {"name": "piston_diamter"},  # misspelt
    })
    with pytest.raises(ParameterError) as err:
        read_params(path)
    message = str(err.value)
    assert "4 parameter problems" in message
    lines = message.splitlines()[1:]
    # in the order of the rows
    assert ["booster.boost_ratio" in lines[0], "master_cylinder.bore" in lines[1],
            "front.pad_friction" in lines[2], "rear.piston_diamter" in lines[3]] == [True] * 4


@pytest.mark.parametrize("doc, expected, unexpected", [
    ({"parameters": {"master_cylinder": {"bore": {"valu": 20}}}},
     ["parameters.master_cylinder.bore", "unknown key 'valu'", "expected 'value'", "'unit'",
      '{"value": 20.64, "unit": "mm"}'], "empty"),
    ({"parameters": {"master_cylinder": {"bore": {"unit": "mm"}}}},
     ["parameters.master_cylinder.bore has no 'value'"], "empty"),
    ({"parameters": {"master_cylinder": [20.64]}},
     ["parameters.master_cylinder must be an object", "not a list", '"bore"'], "did you mean"),
    ({"parameters": {"master_cylinder": {"bore": -3, "boer": 2}, "booster": {"boost_ratio": 0.5}}},
     ["3 parameter problems", "master_cylinder.bore", "'master_cylinder.boer'",
      "booster.boost_ratio"], None),
])
def test_json_structure_messages(tmp_path, doc, expected, unexpected):
    path = tmp_path / "p.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(ParameterError) as err:
        read_params(path)
    for text in expected:
        assert text in str(err.value)
    if unexpected:
        assert unexpected not in str(err.value)


def test_json_flat_paths_still_work(tmp_path):
    path = tmp_path / "p.json"
    path.write_text(json.dumps({"parameters": {"master_cylinder.bore": 22.0}}))
    assert read_params(path).master_cylinder.bore == 22.0


def test_set_name_row_is_the_row_after_the_header_as_the_readme_says(tmp_path, workbook):
    from pathlib import Path

    rows = list(openpyxl.load_workbook(workbook)[SHEET].values)
    assert rows[0][:3] == ("group", "name", "value")
    assert rows[1][:3] == (None, "name", default().name)
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    assert "the row after the header (group empty, name\n`name`) holds the set's name" in readme
    # files with the name row elsewhere (or none) are read as before
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = SHEET
    ws.append(["group", "name", "value", "unit"])
    ws.append(["booster", "boost_ratio", 4.0, "-"])
    ws.append([None, "name", "last row", "-"])
    wb.save(tmp_path / "old.xlsx")
    params = read_params(tmp_path / "old.xlsx")
    assert params.name == "last row" and params.booster.boost_ratio == 4.0
