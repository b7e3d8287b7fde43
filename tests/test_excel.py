"""Tests of brakecalc.fileio.excel: refusing unsafe workbooks, formula-safe text, atomic writes."""

import os
import resource
import time
import zipfile

import openpyxl
import pytest

from brakecalc.errors import InputFileError
from brakecalc.fileio import excel
from brakecalc.fileio.excel import (
    append_row,
    atomic_save_workbook,
    atomic_write_bytes,
    atomic_write_text,
    cell_ref,
    check_xlsx_safe,
    open_workbook_readonly,
    safe_cell_text,
    write_cell,
)

MB = 1024 * 1024


def _small_workbook(path):
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = "data"
    ws.append(["time_s", "pressure_primary_bar"])
    ws.append([0.0, 1.0])
    wb.save(path)
    return path


def _rezip(src, dst, replace):
    """Copy the zip `src` to `dst`, writing members named in `replace` with a callable."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            if info.filename in replace:
                with zout.open(info.filename, "w", force_zip64=True) as fh:
                    replace[info.filename](fh)
            else:
                zout.writestr(info, zin.read(info))
    return dst


def _spaces_sheet(n_bytes):
    """Writer of a valid sheet XML padded with n_bytes of whitespace (compresses ~1000x)."""

    def write(fh):
        fh.write(b'<?xml version="1.0"?><worksheet xmlns="http://schemas.openxmlformats.org/'
                 b'spreadsheetml/2006/main"><sheetData>')
        chunk = b" " * (4 * MB)
        for _ in range(n_bytes // len(chunk)):
            fh.write(chunk)
        fh.write(b"</sheetData></worksheet>")

    return write


@pytest.fixture(scope="module")
def zip_bomb(tmp_path_factory):
    """A real workbook whose sheet expands to 1 GB of whitespace from about 1 MB."""
    tmp = tmp_path_factory.mktemp("bomb")
    good = _small_workbook(tmp / "good.xlsx")
    return _rezip(good, tmp / "bomb.xlsx", {"xl/worksheets/sheet1.xml": _spaces_sheet(1024 * MB)})


def test_good_workbook_passes_and_opens(tmp_path):
    path = _small_workbook(tmp_path / "good.xlsx")
    assert check_xlsx_safe(path) is None
    wb = open_workbook_readonly(path)
    try:
        assert [list(r) for r in wb["data"].iter_rows(values_only=True)] == [
            ["time_s", "pressure_primary_bar"], [0.0, 1.0]]
    finally:
        wb.close()


def test_text_file_renamed_xlsx(tmp_path):
    path = tmp_path / "notes.xlsx"
    path.write_text("time,pressure\n0,1\n")
    with pytest.raises(InputFileError, match=r"'notes.xlsx' is not an .xlsx workbook \(not a zip file\)"):
        check_xlsx_safe(path)


def test_encrypted_workbook_signature(tmp_path):
    path = tmp_path / "locked.xlsx"
    path.write_bytes(b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1" + b"\0" * 4096)
    with pytest.raises(InputFileError, match="encrypted or legacy .xls workbook; save it as an unencrypted .xlsx"):
        open_workbook_readonly(path)


def test_missing_file(tmp_path):
    with pytest.raises(InputFileError, match="does not exist"):
        check_xlsx_safe(tmp_path / "nope.xlsx")


def test_file_size_limit(tmp_path):
    path = _small_workbook(tmp_path / "good.xlsx")
    with pytest.raises(InputFileError, match="more than the 0.0 MB allowed"):
        check_xlsx_safe(path, max_file_bytes=100)


def test_zip_bomb_refused_fast_without_memory(zip_bomb):
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    start = time.perf_counter()
    with pytest.raises(InputFileError, match=r"would expand to 1024.\d MB .* zip bomb"):
        open_workbook_readonly(zip_bomb)
    assert time.perf_counter() - start < 2.0
    rss_after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
    assert rss_after - rss_before < 100 * 1024


def test_high_ratio_member_refused_under_total_limit(tmp_path):
    good = _small_workbook(tmp_path / "good.xlsx")
    bomb = _rezip(good, tmp_path / "dense.xlsx", {"xl/worksheets/sheet1.xml": _spaces_sheet(64 * MB)})
    with pytest.raises(InputFileError, match="expands .* times .* as zip bombs do"):
        check_xlsx_safe(bomb)
    # the ratio limit is what refused it: a looser one lets it through
    check_xlsx_safe(bomb, max_ratio=5000)


def test_declared_dimension_too_many_rows(tmp_path):
    good = _small_workbook(tmp_path / "good.xlsx")

    def huge_dimension(fh):
        fh.write(b'<?xml version="1.0"?><worksheet xmlns="http://schemas.openxmlformats.org/'
                 b'spreadsheetml/2006/main"><dimension ref="A1:C2000000"/><sheetData/></worksheet>')

    path = _rezip(good, tmp_path / "tall.xlsx", {"xl/worksheets/sheet1.xml": huge_dimension})
    with pytest.raises(InputFileError, match="declares the range A1:C2000000, more than 1048576 rows"):
        check_xlsx_safe(path)


def test_entity_expansion_refused(tmp_path):
    good = _small_workbook(tmp_path / "good.xlsx")

    def billion_laughs(fh):
        fh.write(b'<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol">'
                 b'<!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">]>'
                 b'<worksheet xmlns="http://schemas.openxmlformats.org/spreadsheetml/2006/main">'
                 b'<sheetData><row r="1"><c r="A1" t="inlineStr"><is><t>&lol2;</t></is></c></row>'
                 b'</sheetData></worksheet>')

    path = _rezip(good, tmp_path / "lol.xlsx", {"xl/worksheets/sheet1.xml": billion_laughs})
    with pytest.raises(InputFileError, match="'lol.xlsx': its XML was refused .*Entities"):
        wb = open_workbook_readonly(path)  # openpyxl may refuse on opening ...
        with excel.workbook_errors(path):  # ... or while streaming the rows
            list(wb.worksheets[0].iter_rows(values_only=True))


def test_corrupt_workbook_missing_part(tmp_path):
    good = _small_workbook(tmp_path / "good.xlsx")
    broken = tmp_path / "broken.xlsx"
    with zipfile.ZipFile(good) as zin, zipfile.ZipFile(broken, "w") as zout:
        for info in zin.infolist():
            if info.filename != "xl/workbook.xml":
                zout.writestr(info, zin.read(info))
    with pytest.raises(InputFileError, match="'broken.xlsx'"):
        open_workbook_readonly(broken)


@pytest.mark.parametrize("text", ["=1+1", "=HYPERLINK(\"http://evil\",\"x\")", "+1", "-2+3", "@SUM(A1)", "\t=1"])
def test_write_cell_keeps_formula_like_text_as_text(tmp_path, text):
    wb = openpyxl.Workbook()
    ws = wb.active
    write_cell(ws, 1, 1, text)
    append_row(ws, [text, 2.5])
    path = atomic_save_workbook(wb, tmp_path / "out.xlsx")
    for read_only in (True, False):
        back = openpyxl.load_workbook(path, read_only=read_only)
        rows = list(back.active.iter_rows())
        assert rows[0][0].value == text and rows[0][0].data_type == "s"
        assert rows[1][0].value == text and rows[1][0].data_type == "s"
        assert rows[1][1].value == 2.5
        back.close()
    with zipfile.ZipFile(path) as zf:
        assert b"<f>" not in zf.read("xl/worksheets/sheet1.xml")


def test_append_row_write_only_workbook(tmp_path):
    wb = openpyxl.Workbook(write_only=True)
    ws = wb.create_sheet("data")
    append_row(ws, ["=cmd|' /C calc'!A0", 1.0, None])
    path = atomic_save_workbook(wb, tmp_path / "wo.xlsx")
    back = openpyxl.load_workbook(path)
    assert back["data"]["A1"].value == "=cmd|' /C calc'!A0"
    assert back["data"]["A1"].data_type == "s"


def test_plain_openpyxl_would_make_a_formula(tmp_path):
    """Shows why write_cell exists: openpyxl alone turns '=..' into a formula."""
    wb = openpyxl.Workbook()
    wb.active["A1"] = "=1+1"
    assert wb.active["A1"].data_type == "f"


def test_safe_cell_text():
    assert safe_cell_text("=1+1") == "'=1+1"
    assert safe_cell_text("@x") == "'@x"
    assert safe_cell_text("\rx") == "'\rx"
    assert safe_cell_text("front caliper") == "front caliper"
    assert safe_cell_text(3.0) == 3.0
    assert safe_cell_text(None) is None


def test_atomic_save_refuses_input(tmp_path):
    src = _small_workbook(tmp_path / "in.xlsx")
    before = src.read_bytes()
    wb = openpyxl.Workbook()
    with pytest.raises(InputFileError, match="refusing to write .*in.xlsx.*input file"):
        atomic_save_workbook(wb, src, refuse_overwrite_of=src)
    # same file reached through another spelling of the path
    other = tmp_path / "sub" / ".." / "in.xlsx"
    (tmp_path / "sub").mkdir()
    with pytest.raises(InputFileError, match="refusing to write"):
        atomic_write_text(other, "x", refuse_overwrite_of=[tmp_path / "x.csv", src])
    assert src.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.xlsx", "sub"]


def test_atomic_write_replaces_and_leaves_no_temp(tmp_path):
    path = tmp_path / "out.txt"
    atomic_write_text(path, "first")
    atomic_write_bytes(path, b"second")
    assert path.read_bytes() == b"second"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]
    umask = os.umask(0)
    os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask  # not mkstemp's private 0600


def test_atomic_write_failure_keeps_old_file(tmp_path):
    path = tmp_path / "out.xlsx"
    path.write_bytes(b"old")

    class Boom:
        def save(self, filename):
            with open(filename, "wb") as fh:
                fh.write(b"partial")
            raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        atomic_save_workbook(Boom(), path)
    assert path.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.xlsx"]


def test_atomic_write_error_names_the_target_not_the_temporary_file(tmp_path):
    path = tmp_path / "out.xlsx"
    path.write_bytes(b"old")

    class DiskFull:
        def save(self, filename):
            with open(filename, "wb") as fh:
                fh.write(b"partial")
            raise OSError(28, "No space left on device", filename)

    with pytest.raises(InputFileError) as info:
        atomic_save_workbook(DiskFull(), path)
    assert str(info.value) == f"cannot write {str(path)!r}: No space left on device"
    assert path.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.xlsx"]


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs Linux /proc")
def test_atomic_write_into_a_folder_that_takes_no_files():
    # /proc exists but no file can be made in it: the temporary file fails first
    with pytest.raises(InputFileError) as info:
        atomic_save_workbook(openpyxl.Workbook(), "/proc/x.xlsx")
    assert str(info.value) == "cannot write '/proc/x.xlsx': No such file or directory"


def test_atomic_write_missing_folder(tmp_path):
    with pytest.raises(InputFileError, match="does not exist"):
        atomic_write_text(tmp_path / "no" / "out.csv", "x")


def test_cell_ref():
    assert cell_ref("data", 17, 3) == "data!C17"
    assert cell_ref("Run 1", 2, 1) == "'Run 1'!A2"
    assert cell_ref("it's", 1, 16384) == "'it''s'!XFD1"


def test_corrupt_deflate_stream_in_sheet(tmp_path):
    good = _small_workbook(tmp_path / "good.xlsx")
    data = bytearray(good.read_bytes())
    with zipfile.ZipFile(good) as zf:
        info = zf.getinfo("xl/worksheets/sheet1.xml")
    start = info.header_offset + 30 + len(info.filename) + len(info.extra)
    data[start:start + 20] = b"\xff" * 20  # garble the compressed sheet
    bad = tmp_path / "garbled.xlsx"
    bad.write_bytes(bytes(data))
    with pytest.raises(InputFileError, match="'garbled.xlsx' is a damaged"):
        check_xlsx_safe(bad)


# --- streaming rows whatever the sheet declares -------------------------------------------


def _sheet_xml(dimension, rows):
    """Sheet XML with an optional <dimension> and rows {row number: [numbers]}."""
    from openpyxl.utils import get_column_letter

    body = b"".join(
        b'<row r="%d">' % r + b"".join(b'<c r="%s%d"><v>%r</v></c>' % (
            get_column_letter(c).encode(), r, v) for c, v in enumerate(values, 1)) + b"</row>"
        for r, values in rows.items())
    dim = b'<dimension ref="%s"/>' % dimension.encode() if dimension else b""
    return (b'<?xml version="1.0"?><worksheet xmlns="http://schemas.openxmlformats.org/'
            b'spreadsheetml/2006/main">' + dim + b"<sheetData>" + body + b"</sheetData></worksheet>")


def _workbook_with_sheet(tmp_path, xml):
    good = _small_workbook(tmp_path / "good.xlsx")
    return _rezip(good, tmp_path / "crafted.xlsx", {"xl/worksheets/sheet1.xml": lambda fh: fh.write(xml)})


def _rows(path, **kwargs):
    wb = open_workbook_readonly(path)
    try:
        return list(excel.sheet_rows(wb["data"], path, **kwargs))
    finally:
        wb.close()


def test_sheet_rows_stops_at_the_limit_before_a_row_numbered_far_down(tmp_path):
    # no <dimension>, so check_xlsx_safe has nothing to refuse; openpyxl alone would yield the
    # 2 * 10^9 empty rows before it (a list of them is gigabytes)
    path = _workbook_with_sheet(tmp_path, _sheet_xml(None, {1: [1.0], 2_000_000_000: [2.0]}))
    with pytest.raises(InputFileError,
                       match=r"sheet 'data' of 'crafted.xlsx' has more than 100 rows; reading "
                             r"stopped at row 101\. Delete the rows below"):
        _rows(path, max_rows=100)


def test_sheet_rows_reads_past_a_stale_dimension(tmp_path):
    rows = {1: [1.0, 2.0], 2: [3.0, 4.0], 60: [5.0, 6.0, 7.0]}
    for dimension in ("A1:B2", "A1"):
        path = _workbook_with_sheet(tmp_path, _sheet_xml(dimension, rows))
        read = _rows(path)
        assert len(read) == 60
        assert read[0] == (1, (1.0, 2.0)) and read[59] == (60, (5.0, 6.0, 7.0))
        assert all(row == () for _, row in read[2:59])  # the blank rows between, as openpyxl


def test_sheet_rows_max_col_and_hint(tmp_path):
    path = _workbook_with_sheet(tmp_path, _sheet_xml("A1:C3", {1: [1, 2, 3], 2: [4, 5, 6], 3: [7, 8, 9]}))
    assert _rows(path, max_col=2) == [(1, (1, 2)), (2, (4, 5)), (3, (7, 8))]
    with pytest.raises(InputFileError, match="rows; reading stopped at row 3. Keep it short"):
        _rows(path, max_rows=2, hint="Keep it short")


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs named pipes")
def test_open_regular_file_refuses_a_pipe_without_blocking(tmp_path):
    import threading

    fifo = tmp_path / "params.json"
    os.mkfifo(fifo)
    outcome = []

    def read():
        try:
            with excel.open_regular_file(fifo):
                outcome.append("opened")
        except InputFileError as exc:
            outcome.append(str(exc))

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    reader.join(60)  # a blocking open never returns: the test fails instead of hanging
    assert outcome == [f"{str(fifo)!r} is a named pipe (FIFO), not a file saved on disk; "
                       "brakecalc reads only regular files"]
    with pytest.raises(InputFileError, match="is a named pipe"):
        excel.require_regular_file(fifo)
    with pytest.raises(InputFileError, match="is a folder"):
        excel.open_regular_file(tmp_path)
    with pytest.raises(InputFileError, match="is a folder"):
        excel.require_regular_file(tmp_path)
    with pytest.raises(InputFileError, match="does not exist"):
        excel.open_regular_file(tmp_path / "nope.csv")
    with pytest.raises(InputFileError, match="is a named pipe"):
        check_xlsx_safe(fifo)
    (tmp_path / "ok.txt").write_text("x")
    with excel.open_regular_file(tmp_path / "ok.txt", "r", encoding="utf-8") as fh:
        assert fh.read() == "x"


def test_atomic_open_writes_in_pieces_and_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out.csv"
    with excel.atomic_open(target, "w", encoding="utf-8", newline="") as fh:
        for i in range(3):
            fh.write(f"{i}\n")
    assert target.read_text() == "0\n1\n2\n"
    with pytest.raises(RuntimeError, match="half way"):
        with excel.atomic_open(target, "w", encoding="utf-8") as fh:
            fh.write("new content that must not land\n")
            raise RuntimeError("half way")
    assert target.read_text() == "0\n1\n2\n"  # the old file stands
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]  # no temporary file
    with pytest.raises(InputFileError, match="refusing to write"):
        with excel.atomic_open(target, "w", refuse_overwrite_of=target):
            pass
