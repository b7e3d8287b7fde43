"""Low-level workbook I/O shared by every reader and writer of .xlsx files in brakecalc.

Reading: :func:`check_xlsx_safe` refuses files that are not workbooks, encrypted or legacy
workbooks, oversized files, zip bombs and sheets declaring more rows than Excel allows, all
before any XML is parsed; :func:`open_workbook_readonly` then opens the workbook with
openpyxl (read-only, cached values), :func:`sheet_rows` streams a sheet's rows up to a row
limit whatever size the sheet declares, and :func:`workbook_errors` turns whatever openpyxl,
zipfile or the XML parser raise -- also later, while rows are streamed -- into an
:class:`~brakecalc.errors.InputFileError` naming the file. :func:`open_regular_file` is how
every reader opens an input file: only a regular file, never a pipe or a device.

Writing: :func:`write_cell` and :func:`append_row` store strings as text, never as formulas;
:func:`safe_cell_text` neutralises formula-like text for CSV; the ``atomic_*`` functions write
to a temporary file in the target directory and move it into place, so a crash never leaves a
half-written file, and they refuse to overwrite the file the data came from.
"""

from __future__ import annotations

import contextlib
import os
import re
import stat
import tempfile
import zipfile
import zlib
from pathlib import Path

from brakecalc.errors import InputFileError

__all__ = [
    "EXCEL_MAX_ROWS",
    "EXCEL_MAX_COLUMNS",
    "require_regular_file",
    "open_regular_file",
    "check_xlsx_safe",
    "open_workbook_readonly",
    "workbook_errors",
    "sheet_rows",
    "safe_cell_text",
    "write_cell",
    "append_row",
    "refuse_overwrite",
    "atomic_save_workbook",
    "atomic_write_text",
    "atomic_write_bytes",
    "atomic_open",
    "cell_ref",
]

EXCEL_MAX_ROWS = 1_048_576
"""Rows in an Excel sheet; a sheet declaring more is refused."""

EXCEL_MAX_COLUMNS = 16_384
"""Columns in an Excel sheet (XFD)."""

MB = 1024 * 1024
_CFB_SIGNATURE = b"\xd0\xcf\x11\xe0"
_DIMENSION_RE = re.compile(rb'<(?:\w+:)?dimension\s+ref="\$?([A-Za-z]{1,3})\$?(\d+)(?::\$?([A-Za-z]{1,3})\$?(\d+))?"')
_DIMENSION_SCAN_BYTES = 16 * 1024
_MAX_MEMBERS = 10_000
_RATIO_MIN_BYTES = 1 * MB  # small parts (styles, themes) may compress oddly well; ignore them
_FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")


def _size_text(n_bytes):
    return f"{n_bytes / MB:.1f} MB"


def _column_number(letters):
    number = 0
    for letter in letters.upper():
        number = number * 26 + ord(letter) - ord("A") + 1
    return number


_FILE_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a named pipe (FIFO)"),
               (stat.S_ISCHR, "a device"), (stat.S_ISBLK, "a device"),
               (stat.S_ISSOCK, "a socket"))


def _not_regular(path, mode):
    kind = next((text for test, text in _FILE_KINDS if test(mode)), "not a regular file")
    return InputFileError(f"{str(path)!r} is {kind}, not a file saved on disk; brakecalc reads "
                          "only regular files")


def require_regular_file(path):
    """Refuse a path that does not exist or is not a regular file (a folder, a pipe, a device).

    Parameters
    ----------
    path : str or os.PathLike
        The input file [-]

    Returns
    -------
    os.stat_result
        The file's status (its size is ``st_size``).

    Raises
    ------
    InputFileError
        Saying what the path is instead.
    """
    try:
        status = os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        raise InputFileError(f"{str(path)!r} does not exist or is not a file") from None
    except OSError as exc:
        raise InputFileError(f"cannot read {str(path)!r}: {exc.strerror or exc}") from None
    if not stat.S_ISREG(status.st_mode):
        raise _not_regular(path, status.st_mode)
    return status


def open_regular_file(path, mode="rb", **kwargs):
    """Open an input file for reading, refusing anything but a regular file.

    The file is opened without blocking (a named pipe with no writer would block ``open``
    forever) and checked on the open descriptor, so what is read is what was checked.

    Parameters
    ----------
    path : str or os.PathLike
        The input file [-]
    mode : {"rb", "r"}
        Binary or text [-]
    **kwargs
        Passed to :func:`open` for text mode (encoding, newline, errors) [-]

    Returns
    -------
    file object

    Raises
    ------
    InputFileError
        The path does not exist, cannot be read or is not a regular file.
    """
    if mode not in ("rb", "r"):
        raise ValueError(f"open_regular_file reads only, not mode {mode!r}")
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except (FileNotFoundError, NotADirectoryError):
        raise InputFileError(f"{str(path)!r} does not exist or is not a file") from None
    except IsADirectoryError:
        raise InputFileError(f"{str(path)!r} is a folder, not a file") from None
    except OSError as exc:
        raise InputFileError(f"cannot read {str(path)!r}: {exc.strerror or exc}") from None
    try:
        status = os.fstat(fd)
        if not stat.S_ISREG(status.st_mode):
            raise _not_regular(path, status.st_mode)
        return os.fdopen(fd, mode, **kwargs)
    except BaseException:
        os.close(fd)
        raise


def check_xlsx_safe(
    path,
    max_file_bytes=50 * MB,
    max_uncompressed_bytes=500 * MB,
    max_ratio=200.0,
    max_rows=EXCEL_MAX_ROWS,
):
    """Refuse a file that is not a plain .xlsx workbook safe to parse.

    Checks, in this order and without parsing any XML: the file exists and is at most
    `max_file_bytes`; it is not an OLE/CFB file (encrypted or legacy .xls workbook); it is a zip
    archive; the uncompressed sizes its members declare sum to at most
    `max_uncompressed_bytes` and no large member compresses more than `max_ratio`; the
    ``<dimension>`` each worksheet declares (read from its first few KB) has at most `max_rows`
    rows.

    Parameters
    ----------
    path : str or os.PathLike
        The workbook [-]
    max_file_bytes : int, default 50 MB
        Largest file accepted [byte]
    max_uncompressed_bytes : int, default 500 MB
        Largest sum of declared uncompressed member sizes [byte]
    max_ratio : float, default 200
        Largest uncompressed/compressed ratio of any member over 1 MB; real sheets compress
        10-60 times, zip bombs about 1000 times [-]
    max_rows : int, default 1048576
        Most rows a sheet may declare [-]

    Returns
    -------
    None

    Raises
    ------
    InputFileError
        Saying what is wrong with the file and what to do.

    Notes
    -----
    Python's zipfile never yields more bytes than a member's declared size (it stops and
    reports a CRC error), so the declared sizes bound what any later parsing can see.
    """
    path = Path(path)
    name = path.name
    size = require_regular_file(path).st_size
    if size > max_file_bytes:
        raise InputFileError(
            f"{name!r} is {_size_text(size)}, more than the {_size_text(max_file_bytes)} "
            "allowed for a workbook; split the data or remove unused sheets"
        )
    with open_regular_file(path) as fh:
        head = fh.read(8)
    if head.startswith(_CFB_SIGNATURE):
        raise InputFileError(
            f"{name!r} is an encrypted or legacy .xls workbook; save it as an unencrypted "
            ".xlsx (Excel: File > Save As > Excel Workbook, with no password)"
        )
    if not zipfile.is_zipfile(path):
        raise InputFileError(
            f"{name!r} is not an .xlsx workbook (not a zip file); save it from the spreadsheet "
            "program as Excel Workbook (.xlsx), or export it as .csv"
        )
    try:
        with zipfile.ZipFile(path) as zf:
            members = zf.infolist()
            _check_zip_sizes(name, members, max_uncompressed_bytes, max_ratio)
            _check_sheet_dimensions(name, zf, members, max_rows)
    except (zipfile.BadZipFile, zipfile.LargeZipFile, NotImplementedError, EOFError, OSError,
            zlib.error, RuntimeError) as exc:  # RuntimeError: a password-protected zip member
        raise InputFileError(
            f"{name!r} is a damaged or password-protected .xlsx workbook ({exc}); re-save it "
            "from Excel as an unencrypted .xlsx"
        ) from exc


def _check_zip_sizes(name, members, max_uncompressed_bytes, max_ratio):
    if len(members) > _MAX_MEMBERS:
        raise InputFileError(
            f"{name!r} holds {len(members)} parts, more than the {_MAX_MEMBERS} a workbook may have"
        )
    total = sum(info.file_size for info in members)
    if total > max_uncompressed_bytes:
        raise InputFileError(
            f"{name!r} would expand to {_size_text(total)} when opened, more than the "
            f"{_size_text(max_uncompressed_bytes)} allowed (a zip bomb or a far too large "
            "workbook); it was not opened"
        )
    for info in members:
        if info.file_size < _RATIO_MIN_BYTES:
            continue
        ratio = info.file_size / max(info.compress_size, 1)
        if ratio > max_ratio:
            raise InputFileError(
                f"{name!r}: part {info.filename!r} expands {ratio:.0f} times "
                f"(more than {max_ratio:.0f}), as zip bombs do; it was not opened"
            )


def _check_sheet_dimensions(name, zf, members, max_rows):
    for info in members:
        if not (info.filename.startswith("xl/worksheets/") and info.filename.endswith(".xml")):
            continue
        with zf.open(info) as fh:
            head = fh.read(_DIMENSION_SCAN_BYTES)
        match = _DIMENSION_RE.search(head)
        if match is None:
            continue
        last_col, last_row = match.group(3) or match.group(1), match.group(4) or match.group(2)
        rows, cols = int(last_row), _column_number(last_col.decode())
        if rows > max_rows or cols > EXCEL_MAX_COLUMNS:
            ref = match.group(0).decode(errors="replace").split('"')[1]
            raise InputFileError(
                f"{name!r}: sheet part {info.filename!r} declares the range {ref}, more than "
                f"{max_rows} rows and {EXCEL_MAX_COLUMNS} columns allowed; it was not opened"
            )


def _xml_errors():
    """Exception types the XML layer may raise while openpyxl parses a workbook."""
    from xml.etree.ElementTree import ParseError

    errors = [ParseError]
    try:
        from defusedxml import DefusedXmlException

        errors.append(DefusedXmlException)
    except ImportError:  # pragma: no cover - defusedxml is a dependency
        pass
    return tuple(errors)


def _xml_cause(exc):
    """The XML error behind `exc` (openpyxl wraps them in ValueError), or None."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, _xml_errors()):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


@contextlib.contextmanager
def workbook_errors(path, doing="reading"):
    """Context manager turning openpyxl, zip and XML errors into InputFileError.

    Use it around opening a workbook and around streaming its rows (a read-only workbook
    parses sheets lazily, so bad XML surfaces only while iterating).

    Parameters
    ----------
    path : str or os.PathLike
        The workbook, named in the message [-]
    doing : str
        What was being done, for the message, e.g. "reading sheet 'data' of" [-]

    Examples
    --------
    >>> with workbook_errors("rig.xlsx"):
    ...     raise KeyError("xl/workbook.xml")
    Traceback (most recent call last):
    ...
    brakecalc.errors.InputFileError: error while reading 'rig.xlsx': the workbook is damaged or not a valid .xlsx (KeyError: 'xl/workbook.xml'); re-save it from Excel as .xlsx
    """
    name = Path(path).name
    try:
        yield
    except InputFileError:
        raise
    except (*_xml_errors(), zipfile.BadZipFile, zlib.error, KeyError, ValueError, TypeError,
            IndexError, AttributeError, EOFError, OSError) as exc:
        xml_exc = _xml_cause(exc)
        if xml_exc is not None:
            raise InputFileError(
                f"error while {doing} {name!r}: its XML was refused ({type(xml_exc).__name__}: "
                f"{xml_exc}); workbooks with XML entities or DTDs are not accepted, re-save it "
                "from Excel as .xlsx"
            ) from exc
        raise InputFileError(
            f"error while {doing} {name!r}: the workbook is damaged or not a valid .xlsx "
            f"({type(exc).__name__}: {exc}); re-save it from Excel as .xlsx"
        ) from exc


def open_workbook_readonly(path, data_only: bool = True, **limits):
    """Open a workbook for reading after :func:`check_xlsx_safe`.

    Parameters
    ----------
    path : str or os.PathLike
        The .xlsx workbook [-]
    data_only : bool
        Cells give the cached formula results (default) or, False, the formulas' text [-]
    **limits
        Passed to :func:`check_xlsx_safe` (max_file_bytes, max_uncompressed_bytes, ...) [-]

    Returns
    -------
    openpyxl.Workbook
        Read-only, with cached formula results unless ``data_only`` is False. Close it with
        ``.close()``; stream its rows inside :func:`workbook_errors`.

    Raises
    ------
    InputFileError
        The file is unsafe or cannot be read as a workbook.
    """
    import openpyxl
    from openpyxl.reader.excel import ExcelReader

    if not openpyxl.DEFUSEDXML:  # pragma: no cover - defusedxml is a dependency
        raise InputFileError(
            "the 'defusedxml' package is missing, so workbooks cannot be read safely; "
            "install it with: pip install defusedxml"
        )
    check_xlsx_safe(path, **limits)
    with workbook_errors(path, "opening"):
        # what openpyxl.load_workbook does, but closing the archive when reading fails
        reader = ExcelReader(path, read_only=True, keep_vba=False, data_only=data_only,
                             keep_links=False)
        try:
            reader.read()
        except BaseException:
            # openpyxl may leave a sheet stream open, which keeps the file open past close()
            fp = reader.archive.fp
            reader.archive.close()
            if fp is not None:
                fp.close()
            raise
        return reader.wb


def sheet_rows(ws, path, max_rows=EXCEL_MAX_ROWS, max_col=None, hint=None):
    """Stream the rows of a read-only sheet as (row number, values), up to a row limit.

    The sheet's declared size is not trusted: a stale ``<dimension>`` would hide the rows
    below it, so it is reset and every row is read. Rows the file leaves out (blank rows) come
    as empty tuples, as openpyxl gives them, which is why a row numbered far down (a stray
    cell at row 2 000 000 000) must stop the reading at the limit instead of being reached.

    Parameters
    ----------
    ws : openpyxl ReadOnlyWorksheet
        Sheet of a workbook from :func:`open_workbook_readonly` [-]
    path : str or os.PathLike
        The workbook, named in messages [-]
    max_rows : int, default 1048576
        Most rows read; a sheet with anything below that row is refused [-]
    max_col : int, optional
        Columns read of each row (default: up to its last cell) [-]
    hint : str, optional
        What to do about a sheet that is too long, for the message [-]

    Yields
    ------
    tuple of (int, tuple)
        1-based row number and the row's cell values.

    Raises
    ------
    InputFileError
        The sheet goes on past `max_rows`, or its XML cannot be read.
    """
    ws.reset_dimensions()
    rows = ws.iter_rows(values_only=True, max_col=max_col)
    number = 0
    while True:
        with workbook_errors(path, f"reading sheet {ws.title!r} of"):
            row = next(rows, None)
        if row is None:
            return
        number += 1
        if number > max_rows:
            raise InputFileError(
                f"sheet {ws.title!r} of {Path(path).name!r} has more than {max_rows} rows; "
                f"reading stopped at row {number}. "
                + (hint or "Delete the rows below the data (a stray cell far down is enough)"))
        yield number, tuple(row)


def safe_cell_text(value):
    """Text that a spreadsheet program will not run as a formula (for CSV and plain text).

    Strings starting with ``= + - @``, tab or carriage return get a leading apostrophe, the
    spreadsheet convention for "this is text" (OWASP's advice against CSV injection). Other
    values are returned unchanged. In .xlsx files use :func:`write_cell` or :func:`append_row`
    instead: they store text as text, so it round trips without the apostrophe.

    Parameters
    ----------
    value : object
        Cell value [-]

    Returns
    -------
    object

    Examples
    --------
    >>> safe_cell_text("=HYPERLINK(\\"http://x\\")"), safe_cell_text("-5 bar"), safe_cell_text(-5.0)
    ('\\'=HYPERLINK("http://x")', "'-5 bar", -5.0)
    """
    if isinstance(value, str) and value.startswith(_FORMULA_STARTS):
        return "'" + value
    return value


def _text_safe(cell):
    """Make a cell holding a str store it as text, never as a formula."""
    if isinstance(cell.value, str):
        cell.data_type = "s"
        if cell.value.startswith(_FORMULA_STARTS):
            cell.quotePrefix = True  # Excel keeps it text when the cell is edited
    return cell


def write_cell(ws, row, column, value):
    """Write a value to a worksheet cell; a str is always stored as text, never as a formula.

    Parameters
    ----------
    ws : openpyxl.worksheet.worksheet.Worksheet
        A normal (not write-only) worksheet [-]
    row, column : int
        1-based position [-]
    value : object
        Number, str, date, bool or None [-]

    Returns
    -------
    openpyxl.cell.Cell

    Examples
    --------
    >>> import openpyxl
    >>> ws = openpyxl.Workbook().active
    >>> cell = write_cell(ws, 1, 1, "=1+1")
    >>> cell.value, cell.data_type
    ('=1+1', 's')
    """
    cell = ws.cell(row=row, column=column)
    cell.value = value
    return _text_safe(cell)


def append_row(ws, values):
    """Append a row to a worksheet (normal or write-only); str values are stored as text.

    Parameters
    ----------
    ws : openpyxl worksheet
        Normal or write-only worksheet [-]
    values : iterable
        Cell values of the row [-]
    """
    from openpyxl.cell import WriteOnlyCell

    ws.append([_text_safe(WriteOnlyCell(ws, value=value)) for value in values])


def refuse_overwrite(path, refuse_overwrite_of):
    """Raise InputFileError if `path` is one of the input files in `refuse_overwrite_of`.

    Parameters
    ----------
    path : str or os.PathLike
        File about to be written [-]
    refuse_overwrite_of : path, list of paths or None
        Input files that must not be overwritten [-]

    Examples
    --------
    >>> refuse_overwrite("out.xlsx", ["in.xlsx"])
    >>> refuse_overwrite("in.xlsx", "in.xlsx")
    Traceback (most recent call last):
    ...
    brakecalc.errors.InputFileError: refusing to write 'in.xlsx': it is the input file the data was read from; choose another output file name
    """
    if refuse_overwrite_of is None:
        return
    if isinstance(refuse_overwrite_of, (str, os.PathLike)):
        refuse_overwrite_of = [refuse_overwrite_of]
    target = Path(path)
    for source in refuse_overwrite_of:
        source = Path(source)
        same = (
            target.exists() and source.exists() and os.path.samefile(target, source)
        ) or target.resolve() == source.resolve()
        if same:
            raise InputFileError(
                f"refusing to write {str(target)!r}: it is the input file the data was read "
                "from; choose another output file name"
            )


@contextlib.contextmanager
def _atomic_target(path, refuse_overwrite_of):
    """Yield a temp path beside `path`; move it onto `path` if the block succeeds."""
    path = Path(path)
    refuse_overwrite(path, refuse_overwrite_of)
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise InputFileError(f"cannot write {str(path)!r}: the folder {str(directory)!r} does not exist")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    except OSError as exc:
        raise _cannot_write(path, exc) from None
    os.close(fd)
    try:
        yield tmp
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the usual permissions
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            # the temporary file is ours, not the user's: name the file they asked for
            raise _cannot_write(path, exc) from None
        raise


@contextlib.contextmanager
def atomic_open(path, mode="wb", refuse_overwrite_of=None, **kwargs):
    """Open a temporary file beside `path` to write into; it becomes `path` when the block ends.

    For outputs written in pieces (a long CSV or JSON), so that nothing needs the whole text in
    memory. If the block raises (a full disk, an interrupt, an error while the pieces are
    made) the temporary file is removed and `path` is left as it was.

    Parameters
    ----------
    path : str or os.PathLike
        Destination [-]
    mode : {"wb", "w"}
        Binary or text [-]
    refuse_overwrite_of : path or list of paths, optional
        Input files that must not be overwritten [-]
    **kwargs
        Passed to :func:`open` (encoding, newline) [-]

    Yields
    ------
    file object
    """
    if mode not in ("wb", "w"):
        raise ValueError(f"atomic_open writes a new file, not mode {mode!r}")
    with _atomic_target(path, refuse_overwrite_of) as tmp:
        with open(tmp, mode, **kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())


def _cannot_write(path, exc):
    """'cannot write /proc/x.xlsx: No such file or directory' for an OSError while writing."""
    return InputFileError(f"cannot write {str(path)!r}: {exc.strerror or exc}")


def atomic_save_workbook(wb, path, refuse_overwrite_of=None):
    """Save an openpyxl workbook atomically (temp file in the same folder, then rename).

    Parameters
    ----------
    wb : openpyxl.Workbook
        Workbook to save [-]
    path : str or os.PathLike
        Destination .xlsx [-]
    refuse_overwrite_of : path or list of paths, optional
        Input files that must not be overwritten [-]

    Returns
    -------
    pathlib.Path
        `path`.

    Raises
    ------
    InputFileError
        `path` is one of `refuse_overwrite_of`, its folder does not exist, or it cannot be
        written ("cannot write '/proc/x.xlsx': No such file or directory": the message names
        `path`, never the temporary file).
    """
    with _atomic_target(path, refuse_overwrite_of) as tmp:
        wb.save(tmp)
    return Path(path)


def atomic_write_bytes(path, data, refuse_overwrite_of=None):
    """Write bytes to a file atomically; see :func:`atomic_save_workbook`.

    Parameters
    ----------
    path : str or os.PathLike
        Destination [-]
    data : bytes
        Content [-]
    refuse_overwrite_of : path or list of paths, optional
        Input files that must not be overwritten [-]

    Returns
    -------
    pathlib.Path
    """
    with atomic_open(path, "wb", refuse_overwrite_of) as fh:
        fh.write(data)
    return Path(path)


def atomic_write_text(path, text, encoding="utf-8", refuse_overwrite_of=None):
    """Write text to a file atomically; see :func:`atomic_save_workbook`.

    Parameters
    ----------
    path : str or os.PathLike
        Destination [-]
    text : str
        Content, written as is (no newline translation) [-]
    encoding : str, default "utf-8"
        Text encoding [-]
    refuse_overwrite_of : path or list of paths, optional
        Input files that must not be overwritten [-]

    Returns
    -------
    pathlib.Path
    """
    return atomic_write_bytes(path, text.encode(encoding), refuse_overwrite_of)


def cell_ref(sheet_title, row, col):
    """Excel-style reference to a cell, for messages.

    Parameters
    ----------
    sheet_title : str
        Sheet name; quoted when it holds spaces or punctuation [-]
    row, col : int
        1-based row and column [-]

    Returns
    -------
    str

    Examples
    --------
    >>> cell_ref("data", 17, 3), cell_ref("rig run 2", 1, 28)
    ('data!C17', "'rig run 2'!AB1")
    """
    from openpyxl.utils import get_column_letter

    title = str(sheet_title)
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_.]*", title):
        title = "'" + title.replace("'", "''") + "'"
    return f"{title}!{get_column_letter(col)}{row}"
