"""Read measured brake-rig data (.xlsx, .csv, .txt) into canonical channels and units.

:func:`read_rig_data` finds the header row (title rows above it are fine), maps each header to
a canonical channel of :mod:`brakecalc.channels`, converts every column to the channel's unit
with :mod:`brakecalc.units`, and returns a :class:`RigData` holding a DataFrame and the
provenance of every decision (which column became which channel, which units were converted,
which rows were dropped and why). A time column is required: the comparison with the dynamic
model needs it, and guessing a sample rate would hide mistakes.

Anything wrong with the file is an :class:`~brakecalc.errors.InputFileError` that says what,
where (sheet and cell, or line and column) and what is allowed: a value outside what its kind
of quantity can be (:data:`brakecalc.channels.PLAUSIBLE`), a text file mixing decimal points
and decimal commas, a sheet longer than its row limit. What the reader read but a user should
know is a note: hidden sheets passed over, formulas without a saved result (read as missing),
gaps in the channel that drives the models. The file is only read, and only a regular file.
"""

from __future__ import annotations

import array
import contextlib
import csv
import datetime
import hashlib
import itertools
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from brakecalc.channels import (ALL_CHANNELS, CHANNELS, PLAUSIBLE, accepted_headers_text,
                                match_header, split_header_unit)
from brakecalc.errors import InputFileError, UnitError, shown
from brakecalc.fileio.excel import (
    EXCEL_MAX_ROWS,
    MB,
    cell_ref,
    open_regular_file,
    open_workbook_readonly,
    require_regular_file,
    sheet_rows,
)
from brakecalc.units import convert, parse_unit

__all__ = ["RigData", "read_rig_data", "config_from_metadata", "metadata_value",
           "ACCEPTED_SUFFIXES", "HEADER_SEARCH_ROWS"]

ACCEPTED_SUFFIXES = (".xlsx", ".csv", ".txt")
"""File types read_rig_data accepts."""

HEADER_SEARCH_ROWS = 30
"""The header row must be within this many rows of the top of the sheet."""

METADATA_MAX_ROWS = 1000
"""Rows read of the metadata sheet (a dozen key/value rows); a longer one is refused."""

CELLS_NAMED = 5
"""Cells a message or note names in full before it counts the rest."""

_SKIPPED_SHEETS = ("metadata", "instructions")
_CSV_DELIMITERS = (",", ";", "\t")
_PRESSURES = tuple(name for name, c in CHANNELS.items() if c.kind == "pressure")


@dataclass
class RigData:
    """Measured rig data in canonical channels, with its provenance.

    Attributes
    ----------
    data : pandas.DataFrame
        Canonical columns (see :data:`brakecalc.channels.CHANNELS`) in canonical units, float64,
        ``time_s`` strictly increasing; then the model states of a simulation export
        (:data:`brakecalc.channels.MODEL_STATES`), when the file has them.
    meta : dict
        Provenance: file, sha256, file_type, sheet, header_row (1-based), columns
        {header: channel}, unit_conversions [{column, from, to}], units_assumed {header: unit},
        ignored_columns (headers not read as a channel), empty_columns (recognised but without
        any value, left out of data), rows_dropped {reason: count}, missing_values
        {channel: count}, n_rows, title (text above the header), metadata (key/values of the
        metadata sheet), hidden_sheets (not read), unsaved_formulas (cells read as missing)
        and notes (what the import left out or assumed, in words: the ignored columns, the
        units assumed, hidden sheets, unsaved formulas, gaps in the input channel).
    """

    data: pd.DataFrame
    meta: dict = field(default_factory=dict)

    @property
    def input_channel(self):
        """The channel the rig controlled: pedal travel when measured (travel-controlled rig,
        e.g. a brake robot), else pedal force."""
        return "pedal_travel_mm" if "pedal_travel_mm" in self.data.columns else "pedal_force_N"

    @property
    def notes(self):
        """What the import left out or assumed, in words (``meta["notes"]``)."""
        return list(self.meta.get("notes", []))


@dataclass
class _Column:
    """One recognised column of the file and the numbers read from it."""

    index: int  # 0-based position in the row
    header: str
    channel: str
    unit: str | None  # as written; None -> canonical unit assumed
    values: array.array = field(default_factory=lambda: array.array("d"))


class _Source:
    """Where rows come from, for messages: a sheet of a workbook or a CSV file."""

    def __init__(self, path, sheet=None):
        self.path = Path(path)
        self.sheet = sheet

    def where(self, row, col):
        """"'run.xlsx' data!C17" for a sheet, "'run.csv' line 17, column 3" for a CSV file."""
        return f"{self.path.name!r} {self.cell(row, col)}"

    def cell(self, row, col):
        """'data!C17' for a sheet, 'line 17, column 3' for a CSV file."""
        if self.sheet is not None:
            return cell_ref(self.sheet, row, col)
        return f"line {row}, column {col}"

    def __str__(self):
        if self.sheet is not None:
            return f"sheet {self.sheet!r} of {self.path.name!r}"
        return repr(self.path.name)


def read_rig_data(path, sheet=None, max_file_bytes=50 * MB, max_rows=EXCEL_MAX_ROWS,
                  columns=None):
    """Read a rig measurement into canonical channels and units.

    Parameters
    ----------
    path : str or os.PathLike
        An .xlsx workbook, or a .csv/.txt file delimited by comma, semicolon or tab [-]
    sheet : str, optional
        Sheet to read; by default the first sheet holding recognisable data [-]
    max_file_bytes : int, default 50 MB
        Largest file accepted [byte]
    max_rows : int, default 1048576
        Most rows read (the Excel limit) [-]
    columns : dict, optional
        The user's own reading of headers: ``{header as in the file: channel or None}``. A
        header mapped to a channel is read as that channel (its unit still comes from the
        header, else the channel's canonical unit); one mapped to None is ignored. Headers
        not named keep the automatic reading. For when the automatic map guessed wrong or
        did not recognise a column [-]

    Returns
    -------
    RigData

    Raises
    ------
    InputFileError
        The file is not a spreadsheet, is unsafe or damaged, or its content is not rig data
        brakecalc can use; the message says what, where and what is allowed.

    Notes
    -----
    The header row is the first of the top :data:`HEADER_SEARCH_ROWS` rows in which at least
    two cells name channels. It may be followed by a row of units. Headers without a unit are
    taken to be in the channel's canonical unit (listed in ``meta["units_assumed"]``). Rows
    with no value in any recognised column are dropped and counted. A sheet named "metadata"
    (any case) is read as key/value pairs in its first two columns; in a CSV file, lines
    ``# key: value`` above the header are. Without `sheet`, hidden sheets are not read (an old
    run kept out of sight is not the record). A delimited text file uses one decimal separator:
    with ``;`` or tab between fields either a point or a comma, and a file that shows both is
    refused.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in ACCEPTED_SUFFIXES:
        hint = " (save .xls workbooks as .xlsx)" if suffix in (".xls", ".xlsb", ".ods") else ""
        raise InputFileError(
            f"{path.name!r} is not a rig data file brakecalc reads: accepted types are "
            f"{', '.join(ACCEPTED_SUFFIXES)}{hint}"
        )
    size = require_regular_file(path).st_size
    if size > max_file_bytes:
        raise InputFileError(
            f"{path.name!r} is {size / MB:.1f} MB, more than the {max_file_bytes / MB:.1f} MB "
            "allowed for rig data; split the record or remove unused columns and sheets"
        )
    overrides = _check_overrides(columns)
    if suffix == ".xlsx":
        data, meta = _read_xlsx(path, sheet, max_file_bytes, max_rows, overrides)
    else:
        if sheet is not None:
            raise InputFileError(f"{path.name!r} is a text file, it has no sheet {sheet!r}")
        data, meta = _read_csv(path, max_rows, overrides)
    meta = {"file": str(path), "sha256": _sha256(path), **meta}
    if overrides:
        meta["mapping_overrides"] = dict(overrides)
    del meta["_row_numbers"]
    return RigData(data=data, meta=meta)


def metadata_value(rig, key: str):
    """The value of ``key`` in the record's metadata sheet (``rig.meta["metadata"]``), or None.

    Examples
    --------
    >>> metadata_value(RigData(pd.DataFrame(), {"metadata": {"vacuum_bar": 0.8}}), "vacuum_bar")
    0.8
    >>> metadata_value(RigData(pd.DataFrame(), {}), "vacuum_bar") is None
    True
    """
    return ((getattr(rig, "meta", None) or {}).get("metadata") or {}).get(key)


def config_from_metadata(rig, explicit=None):
    """The configuration to model a record in, and a note saying where it came from.

    The record's metadata key ``rig_configuration`` names the configuration it was measured
    in (``no_booster``; case, spaces and hyphens do not matter: "No booster"). It is the
    default; a configuration asked for explicitly wins, with a note when the metadata says
    another.

    Parameters
    ----------
    rig : RigData
        The record (``rig.meta["metadata"]`` holds its metadata sheet)
    explicit : str, optional
        The configuration the user asked for (``--config``); None: the record's, else ``full``

    Returns
    -------
    config : str
        Configuration name (an explicit one as given, checked by whoever runs it)
    note : str or None
        In words: the configuration taken from the metadata, a metadata value that is no
        configuration name, or an explicit configuration that contradicts the metadata.

    Examples
    --------
    >>> rig = RigData(pd.DataFrame(), {"metadata": {"rig_configuration": "no_booster"}})
    >>> config_from_metadata(rig)
    ('no_booster', "configuration 'no_booster' from the record's metadata (rig_configuration)")
    >>> config_from_metadata(rig, "full")[1]
    "configuration 'full' as asked, but the record's metadata says rig_configuration 'no_booster'"
    >>> config_from_metadata(RigData(pd.DataFrame(), {}))
    ('full', None)
    """
    from brakecalc.configs import CONFIGS

    value = metadata_value(rig, "rig_configuration")
    text = "" if value is None else str(value).strip()
    recorded = re.sub(r"[\s\-]+", "_", text.lower()) if text else None
    if recorded is not None and recorded not in CONFIGS:
        if explicit is not None:
            return explicit, None
        return "full", (f"the record's rig_configuration {text!r} is not a configuration name "
                        f"({', '.join(CONFIGS)}); modelled as 'full'")
    if explicit is None:
        if recorded is None:
            return "full", None
        return recorded, f"configuration {recorded!r} from the record's metadata (rig_configuration)"
    if recorded is not None and recorded != explicit:
        return explicit, (f"configuration {explicit!r} as asked, but the record's metadata says "
                          f"rig_configuration {recorded!r}")
    return explicit, None


def _sha256(path):
    digest = hashlib.sha256()
    with open_regular_file(path) as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


# --- header row -----------------------------------------------------------------------------


def _check_overrides(columns):
    """The user's header → channel map, checked against the canonical channels."""
    if not columns:
        return {}
    bad = {h: c for h, c in columns.items() if c is not None and c not in ALL_CHANNELS}
    if bad:
        raise InputFileError(
            f"column mapping names unknown channels {bad}; allowed: {', '.join(ALL_CHANNELS)} "
            "or None to ignore a column")
    return {str(h).strip(): c for h, c in columns.items()}


def _header_columns(row, overrides=None):
    """Recognised columns of a candidate header row (may be empty)."""
    overrides = overrides or {}
    columns = []
    for index, value in enumerate(row):
        if isinstance(value, str) and value.strip():
            text = value.strip()
            channel, unit = match_header(value)
            if text in overrides:
                channel = overrides[text]
                if channel is not None:
                    _, unit = split_header_unit(text)
            if channel is not None:
                columns.append(_Column(index, text, channel, unit))
    return columns


def _find_header(rows, overrides=None):
    """Position of the header row in `rows` (a list of the top rows) and its columns.

    Returns (None, []) when no row names at least two channels.
    """
    for position, row in enumerate(rows[:HEADER_SEARCH_ROWS]):
        columns = _header_columns(row, overrides)
        if len(columns) >= 2:
            return position, columns
    return None, []


def _cell_texts(row):
    return ["" if v is None else str(v).strip() for v in row]


def _texts(row):
    return [text for text in _cell_texts(row) if text]


def _check_columns(columns, header_row, source):
    """Refuse two columns for one channel, no pressure, or no time."""
    seen = {}
    for col in columns:
        if col.channel in seen:
            first = seen[col.channel]
            raise InputFileError(
                f"{source}: both {first.header!r} ({source.where(header_row, first.index + 1)}) and "
                f"{col.header!r} ({source.where(header_row, col.index + 1)}) are read as "
                f"{col.channel}; rename or delete one of them"
            )
        seen[col.channel] = col
    headers = [c.header for c in columns]
    if not any(c.channel in _PRESSURES for c in columns):
        raise _NotRigData(
            f"{source}: no recognisable pressure column in the header row {header_row} "
            f"(recognised: {headers})",
            f"name it as one of: {accepted_headers_text(_PRESSURES)}",
        )
    if "time_s" not in seen:
        raise _NotRigData(
            f"{source}: no time column in the header row {header_row} (recognised: {headers})",
            f"add one named {accepted_headers_text(['time_s'])} -- brakecalc needs the time of "
            "every sample",
        )


def _is_units_row(row, columns):
    """Whether the row below the header holds units for the recognised columns."""
    found = False
    for col in columns:
        value = row[col.index] if col.index < len(row) else None
        if value is None or (isinstance(value, str) and not value.strip()):
            continue
        if not isinstance(value, str):
            return False
        try:
            parse_unit(value, ALL_CHANNELS[col.channel].kind)
        except UnitError:
            return False
        found = True
    return found


def _resolve_units(columns, header_row, units_row, source):
    """Canonical unit spelling of each column; unknown units are errors naming the header."""
    for col in columns:
        kind = ALL_CHANNELS[col.channel].kind
        _check_name_unit(col, kind, header_row, source)
        below = units_row[col.index] if units_row is not None and col.index < len(units_row) else None
        if isinstance(below, str) and below.strip():
            below = parse_unit(below, kind)  # _is_units_row checked that it parses
        else:
            below = None
        if col.unit is None:
            col.unit = below
            continue
        try:
            col.unit = parse_unit(col.unit, kind)
        except UnitError as exc:
            raise InputFileError(
                f"{source.where(header_row, col.index + 1)}: header {col.header!r}: {exc}"
            ) from None
        if below is not None and below != col.unit:
            raise InputFileError(
                f"{source.where(header_row + 1, col.index + 1)}: the units row says {below!r} "
                f"but the header {col.header!r} says {col.unit!r}; make them agree"
            )


def _check_name_unit(col, kind, header_row, source):
    """Refuse a header whose name carries one unit and whose brackets another
    ("pressure_primary_bar [psi]")."""
    name, bracketed = split_header_unit(col.header)
    named = match_header(name)[1] if bracketed is not None else None
    if named is None:
        return
    try:
        same = parse_unit(named, kind) == parse_unit(bracketed, kind)
    except UnitError:
        return  # an unknown bracketed unit is reported with the unit's own message
    if not same:
        raise InputFileError(
            f"{source.where(header_row, col.index + 1)}: the header {col.header!r} gives two "
            f"units, {named!r} in its name and {bracketed!r} in brackets; keep the one the "
            "values are in"
        )


def _import_notes(ignored, assumed, header_row, source, overrides):
    """The import's notes: columns not read, and headers read in an assumed unit."""
    notes = []
    unknown = [(i, h) for i, h in ignored if h not in overrides]
    if unknown:
        notes.append(
            "columns not read (their headers name no channel brakecalc knows): "
            + ", ".join(f"{h!r} ({source.cell(header_row, i + 1)})" for i, h in unknown)
            + "; if one holds a channel, give it a recognised header (see the rig-data "
            "template) or map it with the app's column mapping")
    mapped_out = [h for _, h in ignored if h in overrides]
    if mapped_out:
        notes.append("columns not read, as the column mapping says: "
                     + ", ".join(map(repr, mapped_out)))
    if assumed:
        notes.append("no unit in the headers, read in the channel's unit: "
                     + ", ".join(f"{h!r} in {u}" for h, u in assumed.items()))
    return notes


# --- data rows ------------------------------------------------------------------------------


class _DecimalMarks:
    """The decimal separator of a ';' or tab delimited file, as its numbers show it.

    Such files come from locales that write a decimal comma, but a point is read too; a file
    that shows both ("12,5" in one cell, "12.5" in another) has one of them as a thousands
    separator, and which one cannot be told: it is refused, naming a cell of each.
    """

    def __init__(self, source):
        self.source = source
        self.first = {}  # "." or "," -> (text, row, column) of the first number using it

    def saw(self, mark, text, row, col):
        if mark in self.first:
            return
        self.first[mark] = (text, row, col)
        if len(self.first) == 2:
            (t_dot, r_dot, c_dot), (t_comma, r_comma, c_comma) = self.first["."], self.first[","]
            raise InputFileError(
                f"{self.source}: numbers are written with a decimal point at "
                f"{self.source.cell(r_dot, c_dot)} ({shown(t_dot)}) and with a decimal comma at "
                f"{self.source.cell(r_comma, c_comma)} ({shown(t_comma)}); one of them must be a "
                "thousands separator, and which cannot be told. Export the file again with one "
                "decimal separator and no thousands separators")


_COMMA_NUMBER = re.compile(r"[+-]?\d*,\d+(?:[eE][+-]?\d+)?")


def _parse_number(text, marks):
    """float of a numeric text ("1.5", "1,5" when `marks` tracks a decimal comma file, "NaN"
    -> nan), else None; the separator used is told to `marks`."""
    try:
        number = float(text)
    except ValueError:
        if marks is None or not _COMMA_NUMBER.fullmatch(text):
            return None, None
        return float(text.replace(",", ".")), ","
    return number, ("." if "." in text else None)


def _to_float(value, col, row_number, source, marks=None):
    """A cell value as float (NaN when empty); text that is not a number is an error."""
    if value is None:
        return np.nan
    if isinstance(value, bool) or isinstance(value, (datetime.date, datetime.time, datetime.timedelta)):
        kind = "a true/false" if isinstance(value, bool) else "a date/time"
        raise InputFileError(
            f"{source.where(row_number, col.index + 1)} holds {kind} value {value!r} in the "
            f"numeric column {col.header!r}; it must hold a number"
        )
    if isinstance(value, (int, float)):
        try:
            return float(value)
        except OverflowError:
            raise InputFileError(
                f"{source.where(row_number, col.index + 1)} holds the number {shown(value, 30)} "
                f"in the column {col.header!r}, too large for any measurement") from None
    text = str(value).strip()
    if not text:
        return np.nan
    number, mark = _parse_number(text, marks)
    if number is not None and not math.isinf(number):
        if mark is not None and marks is not None:
            marks.saw(mark, text, row_number, col.index + 1)
        return number
    thousands = (", without thousands separators" if re.fullmatch(r"[+-]?[\d.,' ]*\d", text)
                 else "")
    raise InputFileError(
        f"{source.where(row_number, col.index + 1)} holds the text {shown(text)} in the numeric "
        f"column {col.header!r}; it must hold a number{thousands} (delete or fix the cell, or "
        "move notes to the metadata sheet)"
    )


def _collect(rows, columns, source, max_rows, decimal_comma=False):
    """Read numbers from the data rows into the columns; return (row numbers, dropped counts).

    `rows` yields (row number, values) for the rows below the header (and units row).
    """
    row_numbers = array.array("q")
    dropped = {}
    marks = _DecimalMarks(source) if decimal_comma else None
    for row_number, row in rows:
        if row_number > max_rows:
            raise InputFileError(
                f"{source} has more than {max_rows} rows; reading stopped at row {row_number}. "
                "Split the record into several files"
            )
        cells = [row[c.index] if c.index < len(row) else None for c in columns]
        if all(v is None or (isinstance(v, str) and not v.strip()) for v in cells):
            reason = "blank" if not _texts(row) else "no_channel_data"
            dropped[reason] = dropped.get(reason, 0) + 1
            continue
        for col, value in zip(columns, cells):
            col.values.append(_to_float(value, col, row_number, source, marks))
        row_numbers.append(row_number)
    return row_numbers, dropped


def _check_time(time, time_col, row_numbers, source):
    """Time must be present and rise strictly from row to row."""
    missing = np.flatnonzero(np.isnan(time))
    if missing.size:
        row = row_numbers[missing[0]]
        raise InputFileError(
            f"{source.where(row, time_col.index + 1)}: the time is empty in a row that holds "
            "other data; every sample needs a time"
        )
    steps = np.diff(time)
    bad = np.flatnonzero(steps <= 0)
    if bad.size:
        i = bad[0]
        here, before = source.where(row_numbers[i + 1], time_col.index + 1), row_numbers[i]
        what = "repeats" if steps[i] == 0 else "goes back to"
        raise InputFileError(
            f"{here}: the time {what} {time[i + 1]:g} s after {time[i]:g} s in row {before}; "
            "times must increase strictly from row to row (sort the rows or remove repeated ones)"
        )


def _cells_text(cells, total):
    """'data!C3, data!C4 and 12 more' from the first cells named and the total."""
    more = f" and {total - len(cells)} more" if total > len(cells) else ""
    return ", ".join(cells) + more


def _check_plausible(values, raw, col, row_numbers, source):
    """Refuse values outside what the channel's kind of quantity can be, naming the cells;
    return the note on values below its flag bound (read as they are), or None."""
    channel = ALL_CHANNELS[col.channel]
    low, high, why, flag_below, flag_why = PLAUSIBLE[channel.kind]
    unit = col.unit or channel.unit

    def cells(rows):
        return [source.cell(row_numbers[j], col.index + 1) for j in rows[:CELLS_NAMED]]

    with np.errstate(invalid="ignore"):
        bad = np.flatnonzero(~np.isnan(raw) & ~((values >= low) & (values <= high)))
    if bad.size:
        i = bad[0]
        converted = f" ({values[i]:.6g} {channel.unit})" if unit != channel.unit else ""
        more = (f"; also {_cells_text(cells(bad)[1:], bad.size - 1)} ({bad.size} cells)"
                if bad.size > 1 else "")
        raise InputFileError(
            f"{source.where(row_numbers[i], col.index + 1)} = {raw[i]:.6g} {unit}{converted} in "
            f"{col.header!r} is outside what {_QUANTITY.get(channel.kind, 'a value')} can be, "
            f"{low:g} … {high:g} {channel.unit} ({why}): a sensor fault, a wrong unit or a "
            f"typing error; fix or delete the cell{more}")
    if flag_below is None:
        return None
    with np.errstate(invalid="ignore"):
        low_rows = np.flatnonzero(values < flag_below)
    if not low_rows.size:
        return None
    lowest = low_rows[np.argmin(values[low_rows])]
    return (f"{col.channel} ({col.header!r}) reads below {flag_below:g} {channel.unit} in "
            f"{low_rows.size} {'cell' if low_rows.size == 1 else 'cells'}: "
            f"{_cells_text(cells(low_rows), low_rows.size)} (lowest {values[lowest]:.4g} "
            f"{channel.unit}); {flag_why}? The values are used as they are")


_QUANTITY = {"time": "a time", "force": "a force", "length": "a length", "pressure": "a pressure",
             "acceleration": "an acceleration", "dimensionless": "a state"}


def _build_frame(rows, columns, header_row, units_row, source, max_rows, decimal_comma=False):
    """DataFrame in canonical units, plus the column-related provenance."""
    _check_columns(columns, header_row, source)
    _resolve_units(columns, header_row, units_row, source)
    row_numbers, dropped = _collect(rows, columns, source, max_rows, decimal_comma)
    if not row_numbers:
        raise InputFileError(
            f"{source}: no data rows below the header row {header_row}; fill in the "
            "measured values"
        )
    conversions, assumed, frame, flags = [], {}, {}, []
    for col in columns:
        target = ALL_CHANNELS[col.channel].unit
        raw = values = np.frombuffer(col.values, dtype=np.float64)
        if col.unit is None:
            assumed[col.header] = target
        elif col.unit != target:
            values = convert(values, col.unit, target)  # one too large is refused just below
            conversions.append({"column": col.header, "from": col.unit, "to": target})
        flag = _check_plausible(values, raw, col, row_numbers, source)
        if flag:
            flags.append(flag)
        frame[col.channel] = np.array(values, dtype=np.float64)  # own its memory
    empty = [c.header for c in columns if c.channel != "time_s" and np.isnan(frame[c.channel]).all()]
    for col in columns:
        if col.header in empty:
            del frame[col.channel]
    time_col = next(c for c in columns if c.channel == "time_s")
    _check_time(frame["time_s"], time_col, row_numbers, source)
    order = [name for name in ALL_CHANNELS if name in frame]
    data = pd.DataFrame({name: frame[name] for name in order})
    missing = {name: int(n) for name in order if (n := data[name].isna().sum())}
    meta = {
        "header_row": header_row,
        "units_row": header_row + 1 if units_row is not None else None,
        "columns": {c.header: c.channel for c in columns},
        "unit_conversions": conversions,
        "units_assumed": assumed,
        "rows_dropped": dropped,
        "missing_values": missing,
        "empty_columns": empty,
        "n_rows": len(data),
        "_row_numbers": row_numbers,  # taken out by read_rig_data
    }
    return data, meta, flags


def _read_rows(rows, source, max_rows, decimal_comma=False, overrides=None):
    """Find the header in a stream of (row number, values) and read the data below it.

    Returns (data, meta, columns), or raises the reason the stream holds no rig data.
    """
    top = list(itertools.islice(rows, HEADER_SEARCH_ROWS))
    position, columns = _find_header([r for _, r in top], overrides)
    if position is None:
        non_empty = [(n, _texts(r)) for n, r in top if _texts(r)]
        seen = f"its first non-empty row {non_empty[0][0]} reads {non_empty[0][1]}" if non_empty else "it is empty"
        raise _NotRigData(
            f"{source}: no header row naming at least two channels in the first "
            f"{HEADER_SEARCH_ROWS} rows ({seen})",
            f"accepted headers: {accepted_headers_text()}",
        )
    header_row, header = top[position]
    rest = itertools.chain(top[position + 1:], rows)
    units_row = None
    first = next(rest, None)
    if first is not None:
        if _is_units_row(first[1], columns):
            units_row = first[1]
        else:
            rest = itertools.chain([first], rest)
    used = {c.index for c in columns}
    ignored = [(i, text) for i, text in enumerate(_cell_texts(header)) if text and i not in used]
    data, meta, flags = _build_frame(rest, columns, header_row, units_row, source, max_rows,
                                     decimal_comma)
    title = [" ".join(_texts(r)) for _, r in top[:position] if _texts(r)]
    notes = _import_notes(ignored, meta["units_assumed"], header_row, source, overrides or {})
    notes += flags
    gap = _input_gap_note(data, columns, meta["_row_numbers"], source)
    if gap:
        notes.append(gap)
    return data, {**meta, "ignored_columns": [text for _, text in ignored], "title": title,
                  "notes": notes}, columns


class _NotRigData(InputFileError):
    """A sheet without a usable header row (no header, pressure or time): when the user did
    not name a sheet, the reader tries the next one."""

    def __init__(self, reason, hint):
        super().__init__(f"{reason}; {hint}")
        self.reason, self.hint = reason, hint


# --- xlsx -----------------------------------------------------------------------------------


_TOO_LONG = "Split the record into several files"


def _pick_sheet(wb, names, sheet, path):
    """The sheet names to try, in order, and the hidden sheets passed over."""
    if sheet is not None:
        if sheet in names:
            return [sheet], []
        folded = [n for n in names if n.lower() == str(sheet).lower()]
        if folded:
            return folded[:1], []
        raise InputFileError(
            f"{path.name!r} has no sheet {sheet!r}; its sheets are: {', '.join(map(repr, names))}"
        )
    candidates = [n for n in names if n.lower() not in _SKIPPED_SHEETS]
    hidden = [n for n in candidates if getattr(wb[n], "sheet_state", "visible") != "visible"]
    return [n for n in candidates if n not in hidden], hidden


def _read_metadata_sheet(wb, path, names):
    """Key/value pairs of the sheet named 'metadata' (any case), or {}."""
    name = next((n for n in names if n.lower() == "metadata"), None)
    if name is None:
        return {}
    metadata = {}
    for _, row in sheet_rows(wb[name], path, METADATA_MAX_ROWS, max_col=2, hint=(
            "A metadata sheet holds a few key/value rows: delete the rows below them (a stray "
            "cell far down is enough)")):
        if len(row) < 1 or row[0] is None or not str(row[0]).strip():
            continue
        key = str(row[0]).strip()
        value = row[1] if len(row) > 1 else None
        if key.lower() == "key" and str(value).strip().lower() == "value":
            continue
        if isinstance(value, (datetime.date, datetime.time)):
            value = value.isoformat()
        metadata[key] = value
    return metadata


def _hidden_note(hidden, sheet):
    return (f"hidden sheets not read: {', '.join(map(repr, hidden))}; the record is sheet "
            f"{sheet!r} (name a hidden sheet to read it, e.g. --sheet)")


def _read_xlsx(path, sheet, max_file_bytes, max_rows, overrides=None):
    wb = open_workbook_readonly(path, max_file_bytes=max_file_bytes, max_rows=max_rows)
    try:
        names = list(wb.sheetnames)
        candidates, hidden = _pick_sheet(wb, names, sheet, path)
        reasons = []
        for name in candidates:
            source = _Source(path, name)
            try:
                data, meta, columns = _read_rows(
                    sheet_rows(wb[name], path, max_rows, hint=_TOO_LONG), source, max_rows,
                    overrides=overrides)
            except _NotRigData as exc:
                if sheet is not None or len(candidates) == 1:
                    raise InputFileError(str(exc) + (
                        f" (hidden sheets not read: {', '.join(map(repr, hidden))})"
                        if hidden else "")) from None
                reasons.append(exc)
                continue
            metadata = _read_metadata_sheet(wb, path, names)
            if hidden:
                meta["notes"].append(_hidden_note(hidden, name))
            formulas = _unsaved_formulas(path, name, data, meta, columns, max_rows)
            if formulas:
                meta["notes"].append(formulas)
            return data, {"file_type": "xlsx", "sheet": name, **meta, "metadata": metadata,
                          "hidden_sheets": hidden}
        if not candidates:
            raise InputFileError(
                f"{path.name!r} has no visible sheet to read rig data from (hidden sheets: "
                f"{', '.join(map(repr, hidden))}); name the sheet to read, e.g. --sheet")
        raise InputFileError(
            f"no sheet of {path.name!r} holds rig data (sheets: {', '.join(map(repr, names))}): "
            + "; ".join(exc.reason for exc in reasons)
            + "; " + "; ".join(dict.fromkeys(exc.hint for exc in reasons))
            + (f" (hidden sheets not read: {', '.join(map(repr, hidden))})" if hidden else "")
        )
    finally:
        wb.close()


_FORMULA_TAG = re.compile(rb"<(?:\w+:)?f[\s>/]")


def _has_formulas(path):
    """Whether any worksheet of the workbook holds a formula (a scan of the raw XML, without
    parsing it; the sizes were checked by check_xlsx_safe)."""
    import zipfile

    with zipfile.ZipFile(path) as zf:
        for info in zf.infolist():
            if not (info.filename.startswith("xl/worksheets/") and info.filename.endswith(".xml")):
                continue
            with zf.open(info) as fh:
                tail = b""
                for chunk in iter(lambda: fh.read(1 << 20), b""):
                    if _FORMULA_TAG.search(tail + chunk):
                        return True
                    tail = chunk[-16:]
    return False


def _unsaved_formulas(path, name, data, meta, columns, max_rows):
    """The note on formula cells of the recognised columns that read as missing values.

    The workbook is read with the results a spreadsheet program saved; a formula written by
    another program (a script, a DAQ export) has none and reads as an empty cell. Those cells
    are found by reading the formulas' text, only when something read as missing and the
    workbook holds formulas at all; ``meta["unsaved_formulas"]`` gets their count.
    """
    row_numbers = meta["_row_numbers"]
    missing = any(np.isnan(np.frombuffer(c.values, dtype=np.float64)).any() for c in columns)
    if not (missing or meta["rows_dropped"]) or not _has_formulas(path):
        return None
    first_data_row = (meta["units_row"] or meta["header_row"]) + 1
    kept = np.frombuffer(row_numbers, dtype=np.int64)
    values = [np.frombuffer(c.values, dtype=np.float64) for c in columns]
    cells, count, by_header = [], 0, {}
    source = _Source(path, name)
    wb = open_workbook_readonly(path, data_only=False, max_rows=max_rows)
    try:
        last = max(c.index for c in columns) + 1
        for row_number, row in sheet_rows(wb[name], path, max_rows, max_col=last, hint=_TOO_LONG):
            if row_number < first_data_row:
                continue
            k = int(np.searchsorted(kept, row_number))
            in_data = k < kept.size and kept[k] == row_number
            for col, column_values in zip(columns, values):
                text = row[col.index] if col.index < len(row) else None
                if not (isinstance(text, str) and text.startswith("=")):
                    continue
                if in_data and not np.isnan(column_values[k]):
                    continue
                count += 1
                by_header[col.header] = by_header.get(col.header, 0) + 1
                if len(cells) < CELLS_NAMED:
                    cells.append(source.cell(row_number, col.index + 1))
    finally:
        wb.close()
    if not count:
        return None
    meta["unsaved_formulas"] = count
    more = f" and {count - len(cells)} more" if count > len(cells) else ""
    return (f"{count} formula cells without a saved result were read as missing values: "
            f"{', '.join(cells)}{more} (in {', '.join(map(repr, by_header))}); the file was "
            "written by a program that does not calculate formulas: open and save it in a "
            "spreadsheet program to store their results, or write the values themselves")


def _input_gap_note(data, columns, row_numbers, source):
    """The note on missing values of the channel that drives the models, or None.

    The models interpolate the input linearly across a gap: a few missing samples do not
    matter, a long gap is a drive that was never measured, so the note says how much is
    missing and where the longest gap is.
    """
    channel = RigData(data).input_channel
    if channel not in data.columns:
        return None
    missing = data[channel].isna().to_numpy()
    n = int(missing.sum())
    if not n:
        return None
    edges = np.diff(np.r_[0, missing.astype(np.int8), 0])
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    longest = int(np.argmax(ends - starts))
    first, last = int(starts[longest]), int(ends[longest])
    t = data["time_s"].to_numpy()
    before, after = max(first - 1, 0), min(last + 1, len(t) - 1)
    col = next(c for c in columns if c.channel == channel)
    span = source.cell(row_numbers[first], col.index + 1)
    if last > first:
        span += f" to {source.cell(row_numbers[last], col.index + 1)}"
    return (f"the input channel {channel} ({col.header!r}), which drives the models, has no "
            f"value in {n} of {len(missing)} rows ({100.0 * n / len(missing):.0f} %); the "
            f"longest gap, {span}, spans {t[after] - t[before]:.6g} s, across which the models "
            "take the input as a straight line")


# --- csv ------------------------------------------------------------------------------------


def _check_text_file(path):
    with open_regular_file(path) as fh:
        head = fh.read(8192)
    if head.startswith(b"PK\x03\x04"):
        raise InputFileError(
            f"{path.name!r} is an .xlsx workbook, not a text file; rename it to .xlsx"
        )
    if head.startswith(b"\xd0\xcf\x11\xe0") or b"\0" in head:
        raise InputFileError(
            f"{path.name!r} is a binary file, not comma/semicolon/tab separated text; "
            "export the data as .csv or save it as .xlsx"
        )


def _csv_rows(path, encoding, delimiter, metadata):
    """Stream (line number, cells) of a CSV file; '#' comment lines are skipped, and those of
    the form '# key: value' fill `metadata`."""
    with open_regular_file(path, "r", newline="", encoding=encoding) as fh:
        reader = csv.reader(fh, delimiter=delimiter)
        while True:
            with _csv_errors(path, lambda: reader.line_num):
                cells = next(reader, None)
            if cells is None:
                return
            if cells and cells[0].lstrip().startswith("#"):
                text = delimiter.join(cells).lstrip()[1:]
                key, sep, value = text.partition(":")
                if sep and key.strip():
                    metadata[key.strip()] = value.strip()
                continue
            yield reader.line_num, cells


@contextlib.contextmanager
def _csv_errors(path, line):
    """csv.Error (a field longer than the csv module takes, a NUL byte) as InputFileError."""
    try:
        yield
    except csv.Error as exc:
        limit = csv.field_size_limit()
        hint = (f"a field is longer than the {limit} characters a field may have (a missing "
                "closing quote makes the rest of the file one field?)" if "larger than field limit"
                in str(exc) else f"{exc}")
        raise InputFileError(f"{path.name!r} line {line()}: cannot be read as delimited text: "
                             f"{hint}; fix the line or export the data again") from None


def _sniff_delimiter(path, encoding, overrides=None):
    """The delimiter that splits a header row into at least two channel names."""
    with open_regular_file(path, "r", newline="", encoding=encoding) as fh:
        sample = list(itertools.islice(fh, HEADER_SEARCH_ROWS))
    for delimiter in _CSV_DELIMITERS:
        reader = csv.reader(sample, delimiter=delimiter)
        with _csv_errors(path, lambda: reader.line_num):
            rows = list(reader)
        if _find_header(rows, overrides)[0] is not None:
            return delimiter
    return None


def _read_csv(path, max_rows, overrides=None):
    _check_text_file(path)
    for encoding in ("utf-8-sig", "cp1252", "latin-1"):
        try:
            delimiter = _sniff_delimiter(path, encoding, overrides)
            source = _Source(path)
            if delimiter is None:
                # no header with any delimiter: let the comma reader explain what it saw
                delimiter = ","
            metadata = {}
            rows = _csv_rows(path, encoding, delimiter, metadata)
            try:
                data, meta, _ = _read_rows(rows, source, max_rows,
                                           decimal_comma=delimiter != ",", overrides=overrides)
            except _NotRigData as exc:
                raise InputFileError(str(exc)) from None
        except UnicodeDecodeError:
            continue
        return data, {
            "file_type": "csv", "sheet": None, "delimiter": delimiter, "encoding": encoding,
            **meta, "metadata": metadata,
        }
    raise InputFileError(f"{path.name!r} is not readable text")  # pragma: no cover
