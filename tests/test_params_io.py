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
    # cached values it is None, which must not read as "is empty"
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


# --- hostile and odd files ------------------------------------------------------------------


def _rewrite_sheet(src, dst, edit):
    """Copy a workbook, passing its sheet XML through `edit` (bytes -> bytes)."""
    import zipfile

    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            data = zin.read(info)
            if info.filename == "xl/worksheets/sheet1.xml":
                data = edit(data)
            zout.writestr(info, data)
    return dst


def _row_of(path, param_path):
    group, name = param_path.split(".")
    return next(i for i, r in enumerate(openpyxl.load_workbook(path)[SHEET].values, start=1)
                if r[0] == group and r[1] == name)


def test_a_row_numbered_far_down_without_dimension_is_refused(tmp_path, workbook):
    import re

    last = _row_of(workbook, "effects.seal_friction")

    def far_down(xml):
        xml = re.sub(rb"<dimension[^>]*/>", b"", xml)
        xml = xml.replace(b'<row r="%d"' % last, b'<row r="2000000000"')
        return re.sub(rb'r="([A-Z]+)%d"' % last, rb'r="\g<1>2000000000"', xml)

    path = _rewrite_sheet(workbook, tmp_path / "far.xlsx", far_down)
    assert path.stat().st_size < 20_000
    with pytest.raises(InputFileError) as err:
        read_params(path)
    message = str(err.value)
    assert "sheet 'parameters' of 'far.xlsx' has more than 100000 rows" in message
    assert "one row per parameter" in message


@pytest.mark.parametrize("dimension", ["A1:H40", "A1"])
def test_rows_outside_a_stale_dimension_are_read(tmp_path, workbook, dimension):
    import re

    row = _row_of(workbook, "fluid.bulk_modulus")
    assert row > 40
    bad = _edit(workbook, tmp_path / "bad.xlsx", {"fluid.bulk_modulus": {"value": 1e6}})
    stale = _rewrite_sheet(bad, tmp_path / "stale.xlsx", lambda xml: re.sub(
        rb'<dimension ref="[^"]*"', b'<dimension ref="%s"' % dimension.encode(), xml))
    with pytest.raises(ParameterError) as err:
        read_params(stale)
    assert f"fluid.bulk_modulus (at parameters!C{row})" in str(err.value)
    good = _edit(workbook, tmp_path / "good.xlsx", {"fluid.bulk_modulus": {"value": 1.2}})
    stale = _rewrite_sheet(good, tmp_path / "stale_good.xlsx", lambda xml: re.sub(
        rb'<dimension ref="[^"]*"', b'<dimension ref="%s"' % dimension.encode(), xml))
    assert read_params(stale).fluid.bulk_modulus == 1.2


def test_deeply_nested_json_is_refused(tmp_path):
    path = tmp_path / "deep.json"
    path.write_text('{"parameters": ' + "[" * 100_000 + "]" * 100_000 + "}")
    with pytest.raises(InputFileError, match="nested far too deeply"):
        read_params(path)
    path.write_text('{"parameters": ' + '{"a": ' * 40 + "1" + "}" * 40 + "}")
    with pytest.raises(InputFileError, match=r"parameters\.a\.a.* is nested 33 levels deep; at most 32"):
        read_params(path)


@pytest.mark.parametrize("digits", [400, 5000])
def test_an_integer_too_long_for_a_float_is_refused_with_its_place(tmp_path, digits):
    path = tmp_path / "big.json"
    path.write_text('{"parameters": {\n  "master_cylinder": {"bore": ' + "9" * digits + "}}}")
    with pytest.raises(InputFileError) as err:
        read_params(path)
    assert f"line 2, column 31: a number of {digits} digits" in str(err.value)
    assert len(str(err.value)) < 300


@pytest.mark.parametrize("value, message", [
    ("1,500", "'1,500' is ambiguous: 1.5 with a decimal comma or 1500 with a thousands "
              "separator; write 1.5 or 1500"),
    ("1,500,000", "'1,500,000' is not a number; write numbers without thousands separators"),
    ("1.500,5", "'1.500,5' is not a number; write numbers without thousands separators"),
])
def test_a_thousands_separator_is_never_read_silently(tmp_path, workbook, value, message):
    path = _edit(workbook, tmp_path / "sep.xlsx", {"booster.return_spring_preload": {"value": value}})
    with pytest.raises(ParameterError) as err:
        read_params(path)
    assert message in str(err.value)
    assert f"booster.return_spring_preload at parameters!C{_row_of(path, 'booster.return_spring_preload')}" \
        in str(err.value)
    doc = {"parameters": {"booster": {"return_spring_preload": {"value": value, "unit": "N"}}}}
    (tmp_path / "sep.json").write_text(json.dumps(doc))
    with pytest.raises(ParameterError, match="parameters.booster.return_spring_preload"):
        read_params(tmp_path / "sep.json")


def test_a_decimal_comma_is_read(tmp_path, workbook):
    path = _edit(workbook, tmp_path / "comma.xlsx", {"master_cylinder.bore": {"value": "22,2"},
                                                     "booster.boost_ratio": {"value": "0,5E1"}})
    params = read_params(path)
    assert params.master_cylinder.bore == 22.2 and params.booster.boost_ratio == 5.0


def test_a_repeated_json_key_is_refused_naming_it(tmp_path):
    path = tmp_path / "twice.json"
    path.write_text('{"parameters": {"master_cylinder": {"bore": 22.0, "bore": 20.0}}}')
    with pytest.raises(InputFileError) as err:
        read_params(path)
    assert ("parameters.master_cylinder: the key 'bore' is given more than once in the same "
            "object") in str(err.value)
    path.write_text('{"name": "a", "name": "b", "parameters": {}}')
    with pytest.raises(InputFileError, match="at the top level: the key 'name' is given more"):
        read_params(path)


@pytest.mark.parametrize("name", [[1, 2], {"a": 1}, True])
def test_the_set_name_must_be_a_text(tmp_path, name):
    path = tmp_path / "name.json"
    path.write_text(json.dumps({"name": name, "parameters": {}}))
    with pytest.raises(ParameterError, match=r"the name of the parameter set at name = .* must be a text"):
        read_params(path)


def test_a_number_as_the_set_name_is_its_text(tmp_path):
    path = tmp_path / "name.json"
    path.write_text(json.dumps({"name": 2024, "parameters": {}}))
    assert read_params(path).name == "2024"


@pytest.mark.parametrize("text, message", [
    ('{"parameters": {"master_cylinder": {"bore": 1e400}}}', "= inf is not a finite number"),
    ('{"parameters": {"master_cylinder": {"bore": NaN}}}', "= nan is not a finite number"),
    ('{"parameters": {"front": {"pistons_per_caliper": 1e400}}}', "is not a finite number"),
    ('{"parameters": {"master_cylinder": {"bore": {"value": 1e307, "unit": "in"}}}}', "too large"),
])
def test_non_finite_values_are_refused(tmp_path, text, message):
    path = tmp_path / "inf.json"
    path.write_text(text)
    with pytest.raises(ParameterError, match=message):
        read_params(path)


def test_many_unknown_names_list_the_first_few_and_count_the_rest(tmp_path, monkeypatch):
    from brakecalc.fileio import params_io

    calls = []
    real = params_io.unknown_parameter_message
    monkeypatch.setattr(params_io, "unknown_parameter_message",
                        lambda path: calls.append(path) or real(path))
    path = tmp_path / "many.json"
    path.write_text(json.dumps({"parameters": {f"x{i}": 1 for i in range(20_000)}}))
    with pytest.raises(ParameterError) as err:
        read_params(path)
    message = str(err.value)
    assert message.startswith(f"{path}: 20000 parameter problems; the first 20:")
    assert message.count("\n  - ") == 20 and "'x19'" in message and "'x20'" not in message
    assert message.endswith("... and 19980 more (19980 unknown parameter names); mend these "
                            "and read the file again")
    assert len(message) < 10_000
    assert len(calls) == 20  # the close matches (slow) are looked for only for those shown


def test_a_long_unknown_key_is_shown_cut(tmp_path):
    path = tmp_path / "long.json"
    path.write_text(json.dumps({"parameters": {"master_cylinder": {"x" * 100_000: 1}}}))
    with pytest.raises(ParameterError) as err:
        read_params(path)
    assert "unknown parameter 'master_cylinder.xxx" in str(err.value)
    assert len(str(err.value)) < 500


@pytest.mark.skipif(not hasattr(__import__("os"), "mkfifo"), reason="needs named pipes")
def test_a_named_pipe_is_refused_without_blocking(tmp_path):
    import os
    import threading

    fifo = tmp_path / "params.json"
    os.mkfifo(fifo)
    outcome = []

    def read():
        try:
            read_params(fifo)
        except InputFileError as exc:
            outcome.append(str(exc))

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    reader.join(60)  # reading a pipe blocks for ever: then the test fails instead of hanging
    assert len(outcome) == 1 and "is a named pipe (FIFO), not a file saved on disk" in outcome[0]


def test_a_parameter_file_over_the_size_limit_is_refused(tmp_path, monkeypatch):
    from brakecalc.fileio import params_io

    monkeypatch.setattr(params_io, "MAX_FILE_BYTES", 1000)
    path = tmp_path / "p.json"
    path.write_text(json.dumps({"parameters": {}, "padding": "x" * 2000}))
    with pytest.raises(InputFileError, match="larger than the .* allowed for a parameter file"):
        read_params(path)


def test_a_workbook_of_many_unknown_names_lists_the_first_few(tmp_path):
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = SHEET
    ws.append(["group", "name", "value", "unit"])
    for i in range(20_000):
        ws.append(["master_cylinder", f"unknown_{i}", 1.0, "mm"])
    wb.save(tmp_path / "many.xlsx")
    with pytest.raises(ParameterError) as err:
        read_params(tmp_path / "many.xlsx")
    message = str(err.value)
    assert "20000 parameter problems; the first 20:" in message
    assert "(at parameters!B2)" in message and "(at parameters!B21)" in message
    assert "parameters!B22" not in message
    assert message.endswith("... and 19980 more (19980 unknown parameter names); mend these and "
                            "read the file again")
