"""Tests of brakecalc.fileio.rigdata and rigtemplate: many layouts, one canonical truth;
every bad file gives an InputFileError saying what and where."""

import datetime
import hashlib
import json
import zipfile
from pathlib import Path

import numpy as np
import openpyxl
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from brakecalc.errors import InputFileError, ParameterError
from brakecalc.fileio.rigdata import RigData, config_from_metadata, read_rig_data
from brakecalc.fileio.rigtemplate import (
    main,
    template_sheets,
    write_rig_data,
    write_rig_data_template,
)

MB = 1024 * 1024
PSI = 6894.757293168 / 1e5  # bar per psi, from 1 lbf/in² (NIST SP 811)
LBF = 4.4482216152605  # N per lbf
G0 = 9.80665  # m/s² per g
REPO = Path(__file__).resolve().parents[1]


@pytest.fixture
def truth():
    """A pedal apply in canonical units: 40 samples, 10 ms apart."""
    t = np.arange(40) * 0.01
    force = 300.0 * np.sin(np.pi * t / 0.8) ** 2
    return pd.DataFrame({
        "time_s": t,
        "pedal_force_N": force,
        "pedal_travel_mm": 0.25 * force,
        "pressure_primary_bar": 0.3 * force,
        "pressure_secondary_bar": 0.29 * force,
        "deceleration_mps2": 0.02 * force,
    })


def _sha(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _xlsx(path, sheets):
    """Write a workbook from {title: rows}."""
    wb = openpyxl.Workbook()
    wb.remove(wb.active)
    for title, rows in sheets.items():
        ws = wb.create_sheet(title)
        for row in rows:
            ws.append(row)
    wb.save(path)
    return path


def _check(rig, truth, rtol=1e-12):
    assert isinstance(rig, RigData)
    assert list(rig.data.columns) == list(truth.columns)
    assert all(rig.data.dtypes == np.float64)
    assert_allclose(rig.data.to_numpy(), truth.to_numpy(), rtol=rtol, atol=1e-12)


# --- good files -----------------------------------------------------------------------------


def test_xlsx_title_rows_imperial_units_extra_columns_blank_rows_metadata(tmp_path, truth):
    rows = [
        ["Brake rig test 42 -- pedal apply"],
        ["exported 2026-03-14"],
        [],
        ["Comment", "Time [ms]", "Pedal force [lbf]", "Travel (in)", "Line pressure [psi]",
         "P2 (kPa)", "Decel (g)", "Fluid temperature (°C)"],
    ]
    for i, r in truth.iterrows():
        rows.append([
            "start" if i == 0 else None, r.time_s * 1000, r.pedal_force_N / LBF,
            r.pedal_travel_mm / 25.4, r.pressure_primary_bar / PSI,
            r.pressure_secondary_bar * 100, r.deceleration_mps2 / G0, 21.5,
        ])
        if i in (5, 6, 20):
            rows.append([])
    rows.append([None, None, None, None, None, None, None, None])
    path = _xlsx(tmp_path / "imperial.xlsx", {
        "summary": [["see sheet 'run 1'"]],
        "run 1": rows,
        "Metadata": [["key", "value"], ["rig_configuration", "full rig"], ["vacuum_bar", 0.8],
                     ["date", datetime.datetime(2026, 3, 14)], ["operator", "A. Driver"]],
    })
    before = _sha(path)
    rig = read_rig_data(path)
    assert _sha(path) == before == rig.meta["sha256"]
    _check(rig, truth)
    meta = rig.meta
    assert meta["sheet"] == "run 1" and meta["header_row"] == 4 and meta["file_type"] == "xlsx"
    assert meta["columns"] == {
        "Time [ms]": "time_s", "Pedal force [lbf]": "pedal_force_N", "Travel (in)": "pedal_travel_mm",
        "Line pressure [psi]": "pressure_primary_bar", "P2 (kPa)": "pressure_secondary_bar",
        "Decel (g)": "deceleration_mps2"}
    assert {"column": "Decel (g)", "from": "g", "to": "m/s²"} in meta["unit_conversions"]
    assert {"column": "Time [ms]", "from": "ms", "to": "s"} in meta["unit_conversions"]
    assert len(meta["unit_conversions"]) == 6
    assert meta["ignored_columns"] == ["Comment", "Fluid temperature (°C)"]
    assert meta["rows_dropped"] == {"blank": 4}
    assert meta["title"] == ["Brake rig test 42 -- pedal apply", "exported 2026-03-14"]
    assert meta["metadata"] == {"rig_configuration": "full rig", "vacuum_bar": 0.8,
                                "date": "2026-03-14T00:00:00", "operator": "A. Driver"}
    assert rig.input_channel == "pedal_travel_mm"
    assert json.loads(json.dumps(rig.meta)) == rig.meta  # provenance can go into a JSON report


def test_csv_semicolon_decimal_comma(tmp_path, truth):
    lines = ["Rig run 7;;;", "t (s);F_pedal;Pedal travel mm;Pressure (bar);P2;Deceleration [m/s^2]"]
    for r in truth.itertuples(index=False):
        lines.append(";".join(repr(v).replace(".", ",") for v in r))
    path = tmp_path / "run.csv"
    path.write_text("\n".join(lines) + "\n", encoding="cp1252")
    before = _sha(path)
    rig = read_rig_data(path)
    assert _sha(path) == before
    _check(rig, truth)
    assert rig.meta["delimiter"] == ";" and rig.meta["header_row"] == 2
    assert rig.meta["units_assumed"] == {"F_pedal": "N", "P2": "bar"}
    assert rig.meta["unit_conversions"] == []


def test_tab_txt_with_units_row(tmp_path, truth):
    header = ["Time", "Pedal force", "Pedal travel", "P1", "P2", "Decel"]
    units = ["ms", "daN", "cm", "MPa", "psi", "m/s2"]
    scale = [1000, 0.1, 0.1, 0.1, 1 / PSI, 1]
    lines = ["\t".join(header), "\t".join(units)]
    for r in truth.itertuples(index=False):
        lines.append("\t".join(repr(v * s) for v, s in zip(r, scale)))
    path = tmp_path / "run.txt"
    path.write_text("\r\n".join(lines), encoding="utf-8")
    rig = read_rig_data(path)
    _check(rig, truth)
    assert rig.meta["delimiter"] == "\t" and rig.meta["units_row"] == 2


def test_csv_comma_with_comment_metadata(tmp_path, truth):
    body = truth[["time_s", "pedal_force_N", "pressure_primary_bar"]].rename(
        columns={"time_s": "Time [s]", "pedal_force_N": "Pedal Force (N)", "pressure_primary_bar": "P1 bar"})
    path = tmp_path / "run.csv"
    path.write_text("# rig_configuration: pedal + booster\n# vacuum_bar: 0.7\n" + body.to_csv(index=False))
    rig = read_rig_data(path)
    _check(rig, truth[["time_s", "pedal_force_N", "pressure_primary_bar"]])
    assert rig.meta["metadata"] == {"rig_configuration": "pedal + booster", "vacuum_bar": "0.7"}
    assert rig.input_channel == "pedal_force_N"


def test_layouts_agree_with_each_other(tmp_path, truth):
    """The same measurement in canonical xlsx, canonical csv and a psi/inch workbook."""
    a = read_rig_data(write_rig_data(truth, tmp_path / "a.xlsx")).data
    b = read_rig_data(write_rig_data(truth, tmp_path / "b.csv")).data
    rows = [["Time [s]", "Pedal force [N]", "Travel [inch]", "Pressure primary [psi]",
             "Pressure secondary [psi]", "Deceleration (g)"]]
    rows += [[r[0], r[1], r[2] / 25.4, r[3] / PSI, r[4] / PSI, r[5] / G0]
             for r in truth.itertuples(index=False)]
    c = read_rig_data(_xlsx(tmp_path / "c.xlsx", {"Sheet1": rows})).data
    assert_allclose(a.to_numpy(), b.to_numpy(), rtol=1e-15)
    assert_allclose(a.to_numpy(), c.to_numpy(), rtol=1e-12, atol=1e-12)


def test_chosen_sheet_and_partial_values(tmp_path, truth):
    rows = [["time_s", "pressure_front_bar", "pressure_rear_bar"]]
    rows += [[t, 1.0, None if i % 10 == 0 else 0.5] for i, t in enumerate(truth.time_s)]
    path = _xlsx(tmp_path / "two.xlsx", {"first": [["time_s", "P1"], [0, 1], [1, 2]], "second": rows})
    rig = read_rig_data(path, sheet="SECOND")
    assert rig.meta["sheet"] == "second"
    assert list(rig.data.columns) == ["time_s", "pressure_front_bar", "pressure_rear_bar"]
    assert rig.meta["missing_values"] == {"pressure_rear_bar": 4}
    assert np.isnan(rig.data.pressure_rear_bar[0]) and rig.data.pressure_rear_bar[1] == 0.5
    assert read_rig_data(path).meta["sheet"] == "first"


def test_integer_and_numeric_text_cells_accepted(tmp_path):
    path = _xlsx(tmp_path / "ints.xlsx", {"data": [["time_s", "P1"], [0, "1.5"], [1, " 2 "]]})
    assert_allclose(read_rig_data(path).data.pressure_primary_bar, [1.5, 2.0])


# --- template and writer ----------------------------------------------------------------------


def test_template_filled_in_reads_back(tmp_path, truth):
    path = write_rig_data_template(tmp_path / "rig_data_template.xlsx")
    wb = openpyxl.load_workbook(path)
    assert wb.sheetnames == ["instructions", "data", "metadata"]
    header = [c.value for c in wb["data"][1]]
    for r in truth.itertuples(index=False):
        rec = dict(zip(truth.columns, r))
        wb["data"].append([rec.get(h) for h in header])
    wb["metadata"]["B2"] = "pedal + booster + master cylinder"
    wb.save(tmp_path / "filled.xlsx")
    rig = read_rig_data(tmp_path / "filled.xlsx")
    _check(rig, truth)
    assert rig.meta["sheet"] == "data"
    assert rig.meta["empty_columns"] == ["pushrod_force_N", "pressure_front_bar", "pressure_rear_bar"]
    assert rig.meta["metadata"]["rig_configuration"] == "pedal + booster + master cylinder"
    assert set(rig.meta["metadata"]) >= {"rig_configuration", "vacuum_bar", "fluid_temperature_C",
                                         "date", "operator", "notes"}


def test_empty_template_is_refused_as_no_data(tmp_path):
    path = write_rig_data_template(tmp_path / "t.xlsx")
    with pytest.raises(InputFileError, match="no data rows below the header row 1"):
        read_rig_data(path)


def _cells(path):
    wb = openpyxl.load_workbook(path)
    return {ws.title: [[c for c in row] for row in ws.iter_rows(values_only=True)]
            for ws in wb.worksheets}


def _trim(rows):
    """Rows without trailing None cells (openpyxl pads rows to the sheet width)."""
    out = []
    for row in rows:
        row = list(row)
        while row and row[-1] is None:
            row.pop()
        out.append(row)
    return out


def test_template_file_matches_template_sheets(tmp_path):
    path = write_rig_data_template(tmp_path / "t.xlsx")
    assert {k: _trim(v) for k, v in _cells(path).items()} == {
        k: _trim(v) for k, v in template_sheets().items()}


def test_committed_template_matches_code(tmp_path):
    committed = REPO / "templates" / "rig_data_template.xlsx"
    if not committed.exists():
        pytest.skip("templates/rig_data_template.xlsx not committed yet (python -m brakecalc.fileio.rigtemplate)")
    fresh = tmp_path / "fresh.xlsx"
    assert main([str(fresh)]) == 0
    assert _cells(committed) == _cells(fresh), "regenerate: python -m brakecalc.fileio.rigtemplate"


@pytest.mark.parametrize("suffix", [".xlsx", ".csv"])
def test_write_then_read_round_trip(tmp_path, truth, suffix):
    data = truth.copy()
    data.loc[3, "deceleration_mps2"] = np.nan
    path = write_rig_data(data, tmp_path / f"out{suffix}", meta={"operator": "=HYPERLINK(1)"}, note="re-export")
    rig = read_rig_data(path)
    if suffix == ".csv":
        pd.testing.assert_frame_equal(rig.data, data)  # exact: floats written with repr
    else:
        # openpyxl writes 16 significant digits
        assert_allclose(rig.data.to_numpy(), data.to_numpy(), rtol=2e-16 * 8, atol=0)
    assert rig.meta["metadata"] == {"operator": "=HYPERLINK(1)", "note": "re-export"}
    if suffix == ".xlsx":  # the size is declared, so readers need not scan the sheet for it
        with zipfile.ZipFile(path) as zf:
            assert b'<dimension ref="A1:F41"' in zf.read("xl/worksheets/sheet1.xml")[:2000]


def test_write_rig_data_refuses_its_input_and_bad_frames(tmp_path, truth):
    src = write_rig_data(truth, tmp_path / "in.xlsx")
    rig = read_rig_data(src)
    before = _sha(src)
    with pytest.raises(InputFileError, match="refusing to write .*input file"):
        write_rig_data(rig, src)
    assert _sha(src) == before
    write_rig_data(rig, tmp_path / "copy.csv")  # a RigData writes fine elsewhere
    with pytest.raises(ParameterError, match=r"\['Pressure'\] are not canonical channels"):
        write_rig_data(truth.rename(columns={"pressure_primary_bar": "Pressure"}), tmp_path / "x.csv")
    with pytest.raises(ParameterError, match="needs a time_s column"):
        write_rig_data(truth[["pedal_force_N", "pressure_primary_bar"]], tmp_path / "x.csv")
    with pytest.raises(ParameterError, match="written to .xlsx or .csv"):
        write_rig_data(truth, tmp_path / "x.json")


# --- bad files ------------------------------------------------------------------------------


def _good_rows(n=30):
    rows = [["Time [s]", "Pedal force [N]", "Pressure [bar]"]]
    rows += [[i * 0.01, 10.0 * i, 3.0 * i] for i in range(n)]
    return rows


def test_unsupported_type(tmp_path):
    path = tmp_path / "run.xls"
    path.write_bytes(b"\xd0\xcf\x11\xe0")
    with pytest.raises(InputFileError, match=r"accepted types are .xlsx, .csv, .txt \(save .xls workbooks as .xlsx\)"):
        read_rig_data(path)


def test_missing_file(tmp_path):
    with pytest.raises(InputFileError, match="does not exist"):
        read_rig_data(tmp_path / "nope.csv")


def test_text_renamed_xlsx(tmp_path):
    path = tmp_path / "run.xlsx"
    path.write_text("Time [s],Pressure [bar]\n0,1\n")
    with pytest.raises(InputFileError, match=r"not an .xlsx workbook \(not a zip file\)"):
        read_rig_data(path)


def test_xlsx_renamed_csv(tmp_path):
    path = _xlsx(tmp_path / "run.xlsx", {"data": _good_rows()}).rename(tmp_path / "run.csv")
    with pytest.raises(InputFileError, match="is an .xlsx workbook, not a text file; rename it to .xlsx"):
        read_rig_data(path)


def test_encrypted_workbook(tmp_path):
    path = tmp_path / "locked.xlsx"
    path.write_bytes(b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1" + bytes(2048))
    with pytest.raises(InputFileError, match="encrypted or legacy .xls workbook"):
        read_rig_data(path)


def test_file_over_size_limit(tmp_path):
    path = _xlsx(tmp_path / "run.xlsx", {"data": _good_rows()})
    with pytest.raises(InputFileError, match=r"more than the 0.0 MB allowed for rig data"):
        read_rig_data(path, max_file_bytes=1000)


def _replace_sheet(src, dst, sheet_xml_writer):
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            if info.filename == "xl/worksheets/sheet1.xml":
                with zout.open(info.filename, "w", force_zip64=True) as fh:
                    sheet_xml_writer(fh)
            else:
                zout.writestr(info, zin.read(info))
    return dst


_SHEET_START = (b'<?xml version="1.0"?><worksheet xmlns="http://schemas.openxmlformats.org/'
                b'spreadsheetml/2006/main">')


def test_zip_bomb(tmp_path):
    good = _xlsx(tmp_path / "good.xlsx", {"data": _good_rows()})

    def bomb(fh):
        fh.write(_SHEET_START + b"<sheetData>")
        chunk = b" " * (4 * MB)
        for _ in range(160):  # 640 MB of whitespace, about 640 KB compressed
            fh.write(chunk)
        fh.write(b"</sheetData></worksheet>")

    path = _replace_sheet(good, tmp_path / "bomb.xlsx", bomb)
    assert path.stat().st_size < 1 * MB
    with pytest.raises(InputFileError, match="would expand to 640.* zip bomb"):
        read_rig_data(path)


def test_declared_dimension_too_large(tmp_path):
    good = _xlsx(tmp_path / "good.xlsx", {"data": _good_rows()})
    path = _replace_sheet(good, tmp_path / "tall.xlsx", lambda fh: fh.write(
        _SHEET_START + b'<dimension ref="A1:C2000000"/><sheetData/></worksheet>'))
    with pytest.raises(InputFileError, match="A1:C2000000, more than 1048576 rows"):
        read_rig_data(path)


def test_actual_rows_beyond_excel_limit_stop_streaming(tmp_path):
    """No dimension declared, but a row numbered past the Excel limit."""
    good = _xlsx(tmp_path / "good.xlsx", {"data": _good_rows()})

    def sheet(fh):
        fh.write(_SHEET_START + b"<sheetData>"
                 b'<row r="1"><c r="A1" t="inlineStr"><is><t>time_s</t></is></c>'
                 b'<c r="B1" t="inlineStr"><is><t>P1</t></is></c></row>'
                 b'<row r="2"><c r="A2"><v>0</v></c><c r="B2"><v>1</v></c></row>'
                 b'<row r="1048580"><c r="A1048580"><v>1</v></c><c r="B1048580"><v>1</v></c></row>'
                 b"</sheetData></worksheet>")

    path = _replace_sheet(good, tmp_path / "long.xlsx", sheet)
    with pytest.raises(InputFileError, match="more than 1048576 rows; reading stopped at row 1048577"):
        read_rig_data(path)


def test_row_limit_parameter(tmp_path):
    path = _xlsx(tmp_path / "run.xlsx", {"data": _good_rows(200)})
    with pytest.raises(InputFileError, match="more than 100 rows"):
        read_rig_data(path, max_rows=100)
    csv_path = tmp_path / "run.csv"
    csv_path.write_text("\n".join(",".join(map(str, r)) for r in _good_rows(200)))
    with pytest.raises(InputFileError, match="'run.csv' has more than 100 rows"):
        read_rig_data(csv_path, max_rows=100)


def test_entity_tricks_refused(tmp_path):
    good = _xlsx(tmp_path / "good.xlsx", {"data": _good_rows()})
    path = _replace_sheet(good, tmp_path / "xxe.xlsx", lambda fh: fh.write(
        b'<?xml version="1.0"?><!DOCTYPE x [<!ENTITY e SYSTEM "file:///etc/passwd">]>'
        + _SHEET_START[len(b'<?xml version="1.0"?>'):]
        + b'<sheetData><row r="1"><c r="A1" t="inlineStr"><is><t>&e;</t></is></c></row>'
          b"</sheetData></worksheet>"))
    with pytest.raises(InputFileError, match="'xxe.xlsx': its XML was refused"):
        read_rig_data(path)


def test_corrupt_member(tmp_path):
    good = _xlsx(tmp_path / "good.xlsx", {"data": _good_rows()})
    path = _replace_sheet(good, tmp_path / "bad.xlsx", lambda fh: fh.write(b"<worksheet><sheetData><row"))
    with pytest.raises(InputFileError, match="'bad.xlsx'"):
        read_rig_data(path)


def test_text_cell_in_numeric_column_names_the_cell(tmp_path):
    rows = _good_rows()
    rows[16][2] = "n/a"  # row 17 of the sheet, column C
    path = _xlsx(tmp_path / "run.xlsx", {"data": rows})
    with pytest.raises(InputFileError) as info:
        read_rig_data(path)
    message = str(info.value)
    assert "data!C17" in message and "'n/a'" in message and "'Pressure [bar]'" in message


def test_text_cell_in_csv_names_line_and_column(tmp_path):
    path = tmp_path / "run.csv"
    path.write_text("title\nTime [s],Pressure [bar]\n0,1\n0.1,oops\n")
    with pytest.raises(InputFileError, match=r"'run.csv' line 4, column 2 holds the text 'oops'"):
        read_rig_data(path)


def test_date_cell_in_numeric_column(tmp_path):
    rows = _good_rows()
    rows[3][1] = datetime.datetime(2026, 1, 1)
    path = _xlsx(tmp_path / "run.xlsx", {"data": rows})
    with pytest.raises(InputFileError, match=r"data!B4 holds a date/time value"):
        read_rig_data(path)


def test_duplicated_time_gives_row(tmp_path):
    rows = _good_rows()
    rows[10][0] = rows[9][0]  # sheet rows 10 and 11 share a time
    path = _xlsx(tmp_path / "run.xlsx", {"data": rows})
    with pytest.raises(InputFileError, match=r"data!A11: the time repeats 0.08 s after 0.08 s in row 10"):
        read_rig_data(path)


def test_decreasing_time_gives_row(tmp_path):
    rows = _good_rows()
    rows[20][0] = 0.05
    path = _xlsx(tmp_path / "run.xlsx", {"data": rows})
    with pytest.raises(InputFileError, match=r"data!A21: the time goes back to 0.05 s after 0.18 s in row 20"):
        read_rig_data(path)


def test_missing_time_in_data_row(tmp_path):
    rows = _good_rows()
    rows[5][0] = None
    path = _xlsx(tmp_path / "run.xlsx", {"data": rows})
    with pytest.raises(InputFileError, match=r"data!A6: the time is empty"):
        read_rig_data(path)


def test_unknown_unit_in_header(tmp_path):
    rows = _good_rows()
    rows[0][2] = "Pressure [furlong]"
    path = _xlsx(tmp_path / "run.xlsx", {"data": rows})
    with pytest.raises(InputFileError) as info:
        read_rig_data(path)
    assert str(info.value) == (
        "'run.xlsx' data!C1: header 'Pressure [furlong]': unit 'furlong' is not known; "
        "allowed for pressure: bar, psi, kPa, MPa, Pa, GPa")


@pytest.mark.parametrize("header, unit", [("Pressure P1 [furlongs]", "furlongs"),
                                          ("pressure_primary_bar [xyz]", "xyz")])
def test_unknown_unit_after_a_pressure_named_by_its_circuit_is_refused(tmp_path, header, unit):
    # the secondary pressure alone must not carry the comparison while P1 is silently dropped
    rows = [["Time [s]", "Pedal force [N]", header, "P2 [bar]"]]
    rows += [[i * 0.01, 10.0 * i, 3.0 * i, 3.0 * i] for i in range(30)]
    path = _xlsx(tmp_path / "run.xlsx", {"data": rows})
    with pytest.raises(InputFileError) as info:
        read_rig_data(path)
    assert str(info.value).startswith(
        f"'run.xlsx' data!C1: header {header!r}: unit {unit!r} is not known; allowed for pressure")


@pytest.mark.parametrize("header, factor", [("Pressure P1 [psi]", PSI), ("P1 pressure (bar)", 1.0),
                                            ("MC pressure 1", 1.0), ("Pressure circuit 1", 1.0)])
def test_pressure_named_by_its_circuit_is_read(tmp_path, header, factor):
    rows = [["Time [s]", "Pedal force [N]", header, "P2 [bar]"]]
    rows += [[i * 0.01, 10.0 * i, 3.0 * i, 2.0 * i] for i in range(30)]
    rig = read_rig_data(_xlsx(tmp_path / "run.xlsx", {"data": rows}))
    assert rig.meta["columns"][header] == "pressure_primary_bar"
    assert_allclose(rig.data["pressure_primary_bar"], 3.0 * np.arange(30) * factor, rtol=1e-12)
    assert rig.meta["ignored_columns"] == []


def test_header_with_two_different_units_is_refused(tmp_path):
    rows = _good_rows()
    rows[0][2] = "pressure_primary_bar [psi]"
    path = _xlsx(tmp_path / "run.xlsx", {"data": rows})
    with pytest.raises(InputFileError, match=r"data!C1: the header 'pressure_primary_bar \[psi\]' "
                                             r"gives two units, 'bar' in its name and 'psi' in brackets"):
        read_rig_data(path)
    rows[0][2] = "pressure_primary_bar [bar]"  # the same unit twice is fine
    assert "pressure_primary_bar" in read_rig_data(_xlsx(tmp_path / "ok.xlsx", {"data": rows})).data


def test_ignored_columns_are_reported_in_the_notes(tmp_path):
    rows = [["Comment", "Time [s]", "Pedal force [N]", "Kanal 3 [bar]", "P2 [bar]"]]
    rows += [["x", i * 0.01, 10.0 * i, 3.0 * i, 3.0 * i] for i in range(30)]
    rig = read_rig_data(_xlsx(tmp_path / "run.xlsx", {"data": rows}))
    assert rig.meta["ignored_columns"] == ["Comment", "Kanal 3 [bar]"]
    assert rig.notes == rig.meta["notes"]
    (note,) = rig.notes
    assert note.startswith("columns not read (their headers name no channel brakecalc knows): "
                           "'Comment' (data!A1), 'Kanal 3 [bar]' (data!D1)")
    # a CSV names the column; a column the user's mapping leaves out is said so; units assumed
    csv = tmp_path / "run.csv"
    csv.write_text("t,Pedal force (N),P1,Kanal 3 [bar]\n0,0,0,0\n0.1,50,9,9\n")
    rig = read_rig_data(csv, columns={"Pedal force (N)": None})
    assert rig.notes == [
        "columns not read (their headers name no channel brakecalc knows): 'Kanal 3 [bar]' "
        "(line 1, column 4); if one holds a channel, give it a recognised header (see the "
        "rig-data template) or map it with the app's column mapping",
        "columns not read, as the column mapping says: 'Pedal force (N)'",
        "no unit in the headers, read in the channel's unit: 't' in s, 'P1' in bar"]


def test_a_clean_file_has_no_notes(tmp_path, truth):
    path = write_rig_data(truth, tmp_path / "run.xlsx")
    assert read_rig_data(path).notes == []


def test_wrong_kind_of_unit_in_header(tmp_path):
    rows = _good_rows()
    rows[0][1] = "Pedal force [mm]"
    path = _xlsx(tmp_path / "run.xlsx", {"data": rows})
    with pytest.raises(InputFileError, match=r"data!B1: header 'Pedal force \[mm\]': 'mm' is a length, expected a force"):
        read_rig_data(path)


def test_no_pressure_column_lists_headers_and_names(tmp_path):
    path = tmp_path / "run.csv"
    path.write_text("Time [s],Pedal force [N],Temperature\n0,1,20\n")
    with pytest.raises(InputFileError) as info:
        read_rig_data(path)
    message = str(info.value)
    assert "no recognisable pressure column" in message
    assert "['Time [s]', 'Pedal force [N]']" in message
    assert "pressure_primary_bar (or e.g. 'P1'" in message


def test_no_time_column(tmp_path):
    path = _xlsx(tmp_path / "run.xlsx", {"data": [["Pedal force", "P1"], [1, 2]]})
    with pytest.raises(InputFileError, match="no time column .* add one named time_s"):
        read_rig_data(path)


def test_empty_sheet_and_no_header(tmp_path):
    path = _xlsx(tmp_path / "empty.xlsx", {"data": []})
    with pytest.raises(InputFileError, match=r"sheet 'data' of 'empty.xlsx': no header row .* \(it is empty\)"):
        read_rig_data(path)
    path = _xlsx(tmp_path / "two.xlsx", {"a": [], "b": [["x"]]})
    with pytest.raises(InputFileError, match=r"no sheet of 'two.xlsx' holds rig data \(sheets: 'a', 'b'\)"
                                             r".*sheet 'b' .* reads \['x'\]"):
        read_rig_data(path)
    path = _xlsx(tmp_path / "words.xlsx", {"data": [["hello", "world"], [1, 2]]})
    with pytest.raises(InputFileError, match=r"first non-empty row 1 reads \['hello', 'world'\]"):
        read_rig_data(path, sheet="data")


def test_header_only_no_data_rows(tmp_path):
    path = tmp_path / "run.csv"
    path.write_text("time_s,pressure_primary_bar\n\n,\n")
    with pytest.raises(InputFileError, match="no data rows below the header row 1"):
        read_rig_data(path)


def test_sheet_not_found_lists_sheets(tmp_path):
    path = _xlsx(tmp_path / "run.xlsx", {"data": _good_rows(), "notes": [["x"]]})
    with pytest.raises(InputFileError, match=r"has no sheet 'run 3'; its sheets are: 'data', 'notes'"):
        read_rig_data(path, sheet="run 3")


def test_two_columns_for_one_channel(tmp_path):
    path = _xlsx(tmp_path / "run.xlsx", {"data": [["time_s", "P1", "Pressure (psi)"], [0, 1, 14.5]]})
    with pytest.raises(InputFileError, match=r"both 'P1' .*data!B1.* and 'Pressure \(psi\)' .*data!C1.* pressure_primary_bar"):
        read_rig_data(path)


def test_input_never_modified_even_on_error(tmp_path):
    rows = _good_rows()
    rows[5][2] = "bad"
    path = _xlsx(tmp_path / "run.xlsx", {"data": rows})
    before, mtime = _sha(path), path.stat().st_mtime_ns
    with pytest.raises(InputFileError):
        read_rig_data(path)
    assert _sha(path) == before and path.stat().st_mtime_ns == mtime
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.xlsx"]


def test_auto_sheet_skips_sheets_without_pressure_or_time(tmp_path, truth):
    summary = [["Pedal force [N]", "Pedal travel [mm]"], [100, 20]]  # a table, but no pressure
    path = _xlsx(tmp_path / "run.xlsx", {"summary": summary, "data": _good_rows()})
    assert read_rig_data(path).meta["sheet"] == "data"
    with pytest.raises(InputFileError, match="sheet 'summary' .* no recognisable pressure column"):
        read_rig_data(path, sheet="summary")


def test_nan_text_is_missing_but_infinity_is_refused(tmp_path):
    path = tmp_path / "run.csv"
    path.write_text("time_s,P1,P2\n0,1,NaN\n1,2,3\n")
    rig = read_rig_data(path)
    assert rig.meta["missing_values"] == {"pressure_secondary_bar": 1}
    path.write_text("time_s,P1\n0,1\n1,inf\n")
    with pytest.raises(InputFileError, match="line 3, column 2 holds the text 'inf'"):
        read_rig_data(path)


# --- the user's own column mapping ---------------------------------------------------------


def _odd_headers_csv(tmp_path):
    path = tmp_path / "odd.csv"
    path.write_text("t (s),Kanal 3 [psi],Pedal force (N),Front pressure (bar)\n"
                    "0.0,0.0,0,0\n0.1,145.0377,50,9\n0.2,290.0755,100,19\n")
    return path


def test_column_override_takes_up_an_unrecognised_column_with_its_unit(tmp_path):
    path = _odd_headers_csv(tmp_path)
    rig = read_rig_data(path, columns={"Kanal 3 [psi]": "pressure_primary_bar"})
    # 145.0377 psi = 10 bar: the unit in the header still counts
    np.testing.assert_allclose(rig.data["pressure_primary_bar"], [0.0, 10.0, 20.0], rtol=1e-6)
    assert rig.meta["columns"]["Kanal 3 [psi]"] == "pressure_primary_bar"
    assert rig.meta["mapping_overrides"] == {"Kanal 3 [psi]": "pressure_primary_bar"}


def test_column_override_can_ignore_and_move_a_column(tmp_path):
    path = _odd_headers_csv(tmp_path)
    automatic = read_rig_data(path, columns={"Kanal 3 [psi]": "pressure_rear_bar"})
    assert "pressure_front_bar" in automatic.data  # "Front pressure (bar)" read automatically
    rig = read_rig_data(path, columns={"Kanal 3 [psi]": "pressure_rear_bar",
                                       "Front pressure (bar)": None})
    assert "pressure_front_bar" not in rig.data
    np.testing.assert_allclose(rig.data["pressure_rear_bar"], [0.0, 10.0, 20.0], rtol=1e-6)


def test_column_override_with_an_unknown_channel_is_refused(tmp_path):
    path = _odd_headers_csv(tmp_path)
    with pytest.raises(InputFileError, match="unknown channels"):
        read_rig_data(path, columns={"Kanal 3 [psi]": "pressure_middle_bar"})


def _with_metadata(**metadata):
    return RigData(data=pd.DataFrame(), meta={"metadata": metadata})


def test_configuration_from_the_metadata():
    assert config_from_metadata(_with_metadata(rig_configuration="no_booster")) == (
        "no_booster", "configuration 'no_booster' from the record's metadata (rig_configuration)")
    assert config_from_metadata(_with_metadata(rig_configuration=" No booster "))[0] == "no_booster"
    assert config_from_metadata(_with_metadata(rig_configuration="mc-front"))[0] == "mc_front"
    assert config_from_metadata(_with_metadata()) == ("full", None)
    assert config_from_metadata(_with_metadata(rig_configuration=None)) == ("full", None)
    assert config_from_metadata(RigData(data=pd.DataFrame(), meta={})) == ("full", None)
    config, note = config_from_metadata(_with_metadata(rig_configuration="pedal + booster"))
    assert config == "full"
    assert note.startswith("the record's rig_configuration 'pedal + booster' is not a "
                           "configuration name (mc_only, ")


def test_an_explicit_configuration_wins_with_a_note_when_the_metadata_says_another():
    rig = _with_metadata(rig_configuration="no_booster")
    assert config_from_metadata(rig, "full") == (
        "full", "configuration 'full' as asked, but the record's metadata says "
                "rig_configuration 'no_booster'")
    assert config_from_metadata(rig, "no_booster") == ("no_booster", None)
    assert config_from_metadata(_with_metadata(rig_configuration="full rig"), "mc_only") == (
        "mc_only", None)


# --- hostile and odd files ------------------------------------------------------------------


def _rows(n=50, pressure=lambda i: 0.5 * i, force=lambda i: 10.0 * i):
    rows = [["time_s", "pedal_force_N", "pressure_primary_bar"]]
    return rows + [[i * 0.01, force(i), pressure(i)] for i in range(n)]


def _rezip_member(src, dst, member, edit):
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            data = zin.read(info)
            zout.writestr(info, edit(data) if info.filename == member else data)
    return dst


def test_a_metadata_row_numbered_far_down_is_refused(tmp_path):
    import re

    good = _xlsx(tmp_path / "good.xlsx", {"data": _rows(), "metadata": [["key", "value"],
                                                                         ["operator", "x"]]})

    def far_down(xml):
        xml = re.sub(rb"<dimension[^>]*/>", b"", xml)
        return xml.replace(b"</sheetData>", b'<row r="2000000000"><c r="A2000000000" '
                                            b't="inlineStr"><is><t>k</t></is></c></row></sheetData>')

    path = _rezip_member(good, tmp_path / "far.xlsx", "xl/worksheets/sheet2.xml", far_down)
    with pytest.raises(InputFileError, match="sheet 'metadata' of 'far.xlsx' has more than 1000 "
                                             "rows; reading stopped at row 1001"):
        read_rig_data(path)


def test_a_hidden_first_sheet_is_passed_over_with_a_note(tmp_path):
    path = _xlsx(tmp_path / "run.xlsx", {"old run": _rows(pressure=lambda i: 99.0), "data": _rows()})
    wb = openpyxl.load_workbook(path)
    wb["old run"].sheet_state = "hidden"
    wb.save(path)
    rig = read_rig_data(path)
    assert rig.meta["sheet"] == "data" and rig.meta["hidden_sheets"] == ["old run"]
    assert rig.data.pressure_primary_bar.iloc[-1] == 0.5 * 49
    assert rig.notes == ["hidden sheets not read: 'old run'; the record is sheet 'data' (name a "
                         "hidden sheet to read it, e.g. --sheet)"]
    assert read_rig_data(path, sheet="old run").data.pressure_primary_bar.iloc[-1] == 99.0
    wb["data"].sheet_state = "hidden"
    wb.active = 0
    wb["old run"].sheet_state = "visible"
    wb.save(path)
    assert read_rig_data(path).meta["sheet"] == "old run"


def test_formulas_without_a_saved_result_are_noted_with_their_cells(tmp_path):
    rows = _rows(30)
    for i in range(1, 8):
        rows[i][2] = f"=B{i + 1}/20"  # openpyxl saves the formula without a result
    rows[9] = [None, "=1+1", "=2+2"]  # a whole row of them: it reads as blank
    path = _xlsx(tmp_path / "formulas.xlsx", {"data": rows})
    rig = read_rig_data(path)
    assert rig.meta["unsaved_formulas"] == 9
    assert rig.meta["missing_values"] == {"pressure_primary_bar": 7}
    (note,) = [n for n in rig.notes if "formula" in n]
    assert note.startswith("9 formula cells without a saved result were read as missing values: "
                           "data!C2, data!C3, data!C4, data!C5, data!C6 and 4 more (in "
                           "'pressure_primary_bar', 'pedal_force_N')")
    assert "open and save it in a spreadsheet program" in note
    # formulas with saved results (as Excel writes them) read as their values, with no note
    def xml_edit(xml):
        assert b"<f>B2/20</f><v />" in xml
        return xml.replace(b"<f>B2/20</f><v />", b"<f>B2/20</f><v>0.5</v>")

    saved = _rezip_member(_xlsx(tmp_path / "one.xlsx", {"data": [rows[0], [0, 1, "=B2/20"], [1, 2, 3]]}),
                          tmp_path / "saved.xlsx", "xl/worksheets/sheet1.xml", xml_edit)
    rig = read_rig_data(saved)
    assert rig.data.pressure_primary_bar.tolist() == [0.5, 3.0] and rig.notes == []


def test_a_gap_in_the_input_channel_is_noted(tmp_path):
    rows = _rows(100)
    for i in range(11, 91):
        rows[i][1] = None
    rig = read_rig_data(_xlsx(tmp_path / "gap.xlsx", {"data": rows}))
    assert rig.input_channel == "pedal_force_N"
    assert rig.notes == [
        "the input channel pedal_force_N ('pedal_force_N'), which drives the models, has no "
        "value in 80 of 100 rows (80 %); the longest gap, data!B12 to data!B91, spans 0.81 s, "
        "across which the models take the input as a straight line"]
    rows = _rows(100)  # a gap in another channel is only counted
    rows[5][2] = None
    rig = read_rig_data(_xlsx(tmp_path / "other.xlsx", {"data": rows}))
    assert rig.notes == [] and rig.meta["missing_values"] == {"pressure_primary_bar": 1}


@pytest.mark.parametrize("header, value, message", [
    ("pressure_primary_bar", 1e30, "'spike.xlsx' data!C19 = 1e+30 bar in 'pressure_primary_bar' "
                                   "is outside what a pressure can be, -10 … 1000 bar"),
    ("pressure_primary_bar", -30.0, "data!C19 = -30 bar in 'pressure_primary_bar' is outside "
                                    "what a pressure can be, -10 … 1000 bar (brake hydraulics"),
    ("Pressure [GPa]", 1e307, "data!C19 = 1e+307 GPa (inf bar) in 'Pressure [GPa]' is outside"),
    ("Pressure [psi]", 1e5, "data!C19 = 100000 psi (6894.76 bar) in 'Pressure [psi]' is outside"),
])
def test_implausible_values_are_refused_with_the_cell(tmp_path, header, value, message):
    rows = _rows(pressure=lambda i: value if i == 17 else 0.0)
    rows[0][2] = header
    path = _xlsx(tmp_path / "spike.xlsx", {"data": rows})
    with pytest.raises(InputFileError) as err:
        read_rig_data(path)
    assert message in str(err.value)
    assert "a sensor fault, a wrong unit or a typing error; fix or delete the cell" in str(err.value)


def test_many_implausible_values_name_the_first_few_and_count(tmp_path):
    rows = _rows(force=lambda i: -5000.0 if i >= 10 else 10.0 * i)  # 40 cells
    with pytest.raises(InputFileError) as err:
        read_rig_data(_xlsx(tmp_path / "neg.xlsx", {"data": rows}))
    assert str(err.value).endswith("fix or delete the cell; also data!B13, data!B14, data!B15, "
                                   "data!B16 and 35 more (40 cells)")


def test_values_at_the_plausible_limits_are_read(tmp_path):
    rows = _rows(pressure=lambda i: -1.0 if i == 0 else (1000.0 if i == 1 else 0.5 * i))
    rig = read_rig_data(_xlsx(tmp_path / "edge.xlsx", {"data": rows}))
    assert rig.data.pressure_primary_bar.iloc[:2].tolist() == [-1.0, 1000.0]
    assert rig.notes == []


def test_a_pressure_below_vacuum_is_read_and_noted_with_its_cells(tmp_path):
    low = {3: -1.5, 4: -2.0, 9: -1.01}
    rows = _rows(pressure=lambda i: low.get(i, 0.5 * i))
    rig = read_rig_data(_xlsx(tmp_path / "low.xlsx", {"data": rows}))
    assert rig.data.pressure_primary_bar.iloc[4] == -2.0
    assert rig.notes == [
        "pressure_primary_bar ('pressure_primary_bar') reads below -1 bar in 3 cells: data!C5, "
        "data!C6, data!C11 (lowest -2 bar); a gauge pressure below -1 bar is a negative "
        "absolute pressure: a sensor offset or noise? The values are used as they are"]


def test_an_integer_too_large_for_a_float_is_refused(tmp_path):
    good = _xlsx(tmp_path / "good.xlsx", {"data": [["time_s", "P1"], [0, 1], [1, 2]]})
    path = _rezip_member(good, tmp_path / "big.xlsx", "xl/worksheets/sheet1.xml",
                         lambda xml: xml.replace(b"<v>2</v>", b"<v>" + b"9" * 400 + b"</v>"))
    with pytest.raises(InputFileError, match=r"'big.xlsx' data!B3 holds the number 9999.* too large"):
        read_rig_data(path)


def test_a_csv_field_over_the_csv_limit_is_refused_with_its_line(tmp_path):
    path = tmp_path / "long.csv"
    path.write_text('time_s,pedal_force_N,pressure_primary_bar\n0,1,2\n1,"' + "x" * 200_000 + '",3\n')
    with pytest.raises(InputFileError) as err:
        read_rig_data(path)
    assert str(err.value).startswith("'long.csv' line 3: cannot be read as delimited text: a "
                                     "field is longer than the 131072 characters")
    assert len(str(err.value)) < 400
    path.write_text('time_s,"' + "x" * 200_000 + '"\n')  # in the lines the delimiter is sniffed from
    with pytest.raises(InputFileError, match="'long.csv' line 1: cannot be read as delimited text"):
        read_rig_data(path)


def test_a_long_text_cell_is_quoted_short(tmp_path):
    path = _xlsx(tmp_path / "text.xlsx", {"data": [["time_s", "P1"], [0, 1], [1, "y" * 50_000]]})
    with pytest.raises(InputFileError) as err:
        read_rig_data(path)
    assert "data!B3 holds the text 'yyy" in str(err.value) and len(str(err.value)) < 400


def test_a_text_file_mixing_decimal_point_and_comma_is_refused(tmp_path):
    path = tmp_path / "mixed.csv"
    path.write_text("time_s;pedal_force_N;pressure_primary_bar\n0;1,5;2\n1;2.5;3\n2;3;1,500\n")
    with pytest.raises(InputFileError) as err:
        read_rig_data(path)
    assert str(err.value).startswith(
        "'mixed.csv': numbers are written with a decimal point at line 3, column 2 ('2.5') and "
        "with a decimal comma at line 2, column 2 ('1,5'); one of them must be a thousands "
        "separator")


@pytest.mark.parametrize("delimiter", [";", "\t"])
def test_a_text_file_with_one_decimal_separator_is_read(tmp_path, delimiter):
    path = tmp_path / "run.csv"
    for text, expected in (("1,500", 1.5), ("1.500", 1.5)):
        lines = [["time_s", "pedal_force_N", "pressure_primary_bar"], ["0", text, "2"],
                 ["1", "2", text]]
        path.write_text("\n".join(delimiter.join(line) for line in lines) + "\n")
        assert read_rig_data(path).data.pedal_force_N.tolist() == [expected, 2.0]


def test_a_thousands_separator_in_a_comma_file_is_refused(tmp_path):
    path = tmp_path / "run.csv"
    path.write_text('time_s,pedal_force_N,pressure_primary_bar\n0,"1,500",2\n')
    with pytest.raises(InputFileError, match=r"line 2, column 2 holds the text '1,500' in the "
                                             r"numeric column 'pedal_force_N'; it must hold a "
                                             r"number, without thousands separators"):
        read_rig_data(path)


@pytest.mark.skipif(not hasattr(__import__("os"), "mkfifo"), reason="needs named pipes")
@pytest.mark.parametrize("name", ["rig.csv", "rig.xlsx"])
def test_a_named_pipe_is_refused(tmp_path, name):
    import os

    os.mkfifo(tmp_path / name)
    with pytest.raises(InputFileError, match="is a named pipe"):
        read_rig_data(tmp_path / name)


# --- brakecalc's own output read back -------------------------------------------------------


@pytest.mark.parametrize("suffix", [".xlsx", ".csv"])
def test_a_simulation_export_reads_back_cleanly_with_every_channel(tmp_path, suffix):
    from brakecalc.channels import ALL_CHANNELS
    from brakecalc.cli.commands_dynamic import write_simulation
    from brakecalc.compare import compare
    from brakecalc.dynamic import quasi_static
    from brakecalc.dynamic.inputs import force_ramp
    from brakecalc.params import default

    params = default()
    result = quasi_static(params, "full", force_ramp(150.0, 300.0, 0.2), rate_hz=200.0)
    frame = result.to_frame()
    path = write_simulation(result, params, tmp_path / f"run{suffix}")
    rig = read_rig_data(path)
    assert rig.notes == [] and rig.meta["ignored_columns"] == []
    assert rig.meta["units_assumed"] == {} and rig.meta["unit_conversions"] == []
    assert list(rig.data.columns) == list(frame.columns) == list(ALL_CHANNELS)
    assert_allclose(rig.data.to_numpy(), frame.to_numpy(float), rtol=1e-15, atol=0)
    again = read_rig_data(write_rig_data(rig, tmp_path / f"again{suffix}"))
    assert_allclose(again.data.to_numpy(), frame.to_numpy(float), rtol=1e-15, atol=0)
    comparison = compare(rig, params, model="static")
    assert not [n for n in comparison.notes if n.startswith("import:")]


def test_the_chunked_csv_writer_writes_what_one_to_csv_wrote(tmp_path, truth, monkeypatch):
    from brakecalc.fileio import rigtemplate

    monkeypatch.setattr(rigtemplate, "CSV_CHUNK_ROWS", 7)  # many chunks of a small record
    frame = truth.copy()
    frame.loc[5, "pedal_travel_mm"] = np.nan
    path = write_rig_data(frame, tmp_path / "run.csv", meta={"operator": "A. N. Other",
                                                             "vacuum_bar": 0.7})
    expected = ("# operator: A. N. Other\n# vacuum_bar: 0.7\n"
                + frame.to_csv(index=False, lineterminator="\n"))
    assert path.read_text(encoding="utf-8") == expected
