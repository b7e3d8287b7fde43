"""Writing results: workbooks of named tables, CSV and JSON, always atomically.

Every results workbook also carries the parameter sheet of the set that made it, so that it
can be given back as ``--params`` and reproduce itself.

:func:`write_tables` streams: a workbook is written row by row (openpyxl's write-only mode), a
CSV in chunks of rows, a JSON document piece by piece, a table it carries as
:class:`TableColumns` column by column in chunks; so writing needs little memory beyond the
tables themselves, and a failure part way leaves no file behind. :func:`build_workbook` makes
the same sheets as an ordinary workbook, for reports that add charts to it.
"""

from __future__ import annotations

import contextlib
import json
import math
from pathlib import Path
from typing import Any, Iterator

import openpyxl
import pandas as pd

from brakecalc.errors import InputFileError
from brakecalc.fileio.excel import (append_row, atomic_open, atomic_save_workbook,
                                    refuse_overwrite, safe_cell_text)
from brakecalc.fileio.params_io import add_parameter_sheet
from brakecalc.jsonable import clean
from brakecalc.params import BrakeSystem

OUTPUT_SUFFIXES = (".xlsx", ".json", ".csv")


def flatten(summary: dict, prefix: str = "") -> list[tuple[str, Any]]:
    """Nested summary dict → ``[("knee_point.pressure_bar", 118.0), ...]``."""
    items: list[tuple[str, Any]] = []
    for key, value in summary.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            items.extend(flatten(value, name + "."))
        else:
            items.append((name, clean(value)))
    return items


#: Unit tokens of the canonical key names, and how the summary sheet writes them.
UNIT_TOKENS: dict[str, str] = {
    "N": "N", "bar": "bar", "mm": "mm", "mm2": "mm²", "mm3": "mm³", "cm3": "cm³", "m": "m",
    "mps2": "m/s²", "s": "s", "J": "J", "Hz": "Hz", "percent": "%", "kg": "kg", "Pa": "Pa",
}


def _skip_condition(tokens: list[str], i: int) -> int:
    """Index after an ``at_<value>[_<unit>]`` condition starting at ``tokens[i] == "at"``."""
    i += 1
    while i < len(tokens) and tokens[i].isdigit():
        i += 1
    # the condition's unit: a unit token (at_10_bar) or one glued to the number (at_500N, 0_9g)
    if i < len(tokens) and (tokens[i] in UNIT_TOKENS or tokens[i][:1].isdigit()):
        i += 1
    return i


def unit_of(key: str) -> str:
    """The unit of the quantity a canonical key names: the unit tokens right after its name.

    Keys are ``<quantity>_<unit>[_at_<value>_<unit>]`` (``pedal_force_N_at_0_9g``,
    ``travel_mm_at_10_bar``) or ``<quantity>_at_<value>_<unit>_<unit>``
    (``travel_at_10_bar_mm``); a unit may be a quotient (``N_per_bar`` → N/bar) or a product
    (``bar_N`` → bar·N). A condition ``at_...`` names where the quantity is taken, never its
    unit. Only the last dotted part of a nested key counts.

    Examples
    --------
    >>> [unit_of(k) for k in ("knee_point.pressure_bar", "brake_gain_front_N_per_bar", "mode")]
    ['bar', 'N/bar', '-']
    >>> [unit_of(k) for k in ("travel_mm_at_10_bar", "hysteresis_area_bar_N",
    ...                       "pedal_force_N_at_0_9g", "deceleration_mps2_at_500N")]
    ['mm', 'bar·N', 'N', 'm/s²']
    """
    tokens = key.rsplit(".", 1)[-1].split("_")
    i = 0
    while i < len(tokens):
        if tokens[i] == "at":
            i = _skip_condition(tokens, i)
            continue
        if tokens[i] in UNIT_TOKENS:
            unit = UNIT_TOKENS[tokens[i]]
            i += 1
            while i < len(tokens):
                if tokens[i] == "per" and i + 1 < len(tokens) and tokens[i + 1] in UNIT_TOKENS:
                    unit += "/" + UNIT_TOKENS[tokens[i + 1]]
                    i += 2
                elif tokens[i] in UNIT_TOKENS:
                    unit += "·" + UNIT_TOKENS[tokens[i]]
                    i += 1
                else:
                    break
            return unit
        i += 1
    return "-"


#: rows of a table converted to cell values (or JSON numbers, or CSV lines) at a time
CHUNK_ROWS = 10_000


class TableColumns:
    """A table a JSON document carries as ``{column: [values, ...]}``.

    Put in a document given to :func:`write_tables`, it is written column by column in chunks
    of :data:`CHUNK_ROWS` values, never as Python lists of the whole table; the text is the
    one ``json.dumps`` gives for ``{c: clean(frame[c].tolist()) for c in frame.columns}``.
    """

    def __init__(self, frame: pd.DataFrame):
        self.frame = frame

    def to_dict(self) -> dict:
        """The columns as lists (what the document holds, in memory all at once)."""
        return {str(c): clean(self.frame[c].tolist()) for c in self.frame.columns}


def _frame_rows(frame: pd.DataFrame) -> Iterator[list]:
    for start in range(0, len(frame), CHUNK_ROWS):
        for row in frame.iloc[start:start + CHUNK_ROWS].itertuples(index=False, name=None):
            yield [clean(v) for v in row]


def _append(ws, values: list) -> None:
    """A row of cell values: text through append_row (stored as text), numbers as they are."""
    if any(isinstance(v, str) for v in values):
        append_row(ws, values)
    else:
        ws.append(values)


def _sheets(tables: dict[str, pd.DataFrame], summary: dict | None):
    """(title, column widths, frozen cell, number of rows, rows) of each table sheet."""
    if summary is not None:
        items = flatten(summary)
        rows = [["key", "value", "unit"]] + [[key, value, unit_of(key)] for key, value in items]
        yield "summary", {"A": 40, "B": 22}, None, len(rows), iter(rows)
    for name, frame in tables.items():
        header = [[str(c) for c in frame.columns]]
        yield (name[:31], {}, "A2", len(frame) + 1,
               (row for part in (header, _frame_rows(frame)) for row in part))


def _fill(wb: openpyxl.Workbook, tables, summary, params) -> None:
    """Add the sheets to a workbook, normal or write-only (widths and panes before the rows,
    as a write-only sheet needs them)."""
    from openpyxl.utils import get_column_letter

    for title, widths, freeze, n_rows, rows in _sheets(tables, summary):
        ws = wb.create_sheet(title)
        for column, width in widths.items():
            ws.column_dimensions[column].width = width
        if freeze:
            ws.freeze_panes = freeze
        first = next(rows, None)
        if wb.write_only and first is not None:
            # declare the size (a write-only sheet has no <dimension>; a reader would scan)
            ref = f"A1:{get_column_letter(max(len(first), 1))}{n_rows}"
            ws.calculate_dimension = lambda ref=ref: ref
        for values in ([first] if first is not None else []):
            _append(ws, values)
        for values in rows:
            _append(ws, values)
    if params is not None:
        add_parameter_sheet(wb, params)


def build_workbook(tables: dict[str, pd.DataFrame], summary: dict | None = None,
                   params: BrakeSystem | None = None) -> openpyxl.Workbook:
    """A workbook with a summary sheet (key, value, unit), one sheet per table, parameters."""
    wb = openpyxl.Workbook()
    wb.remove(wb.active)
    _fill(wb, tables, summary, params)
    return wb


@contextlib.contextmanager
def _discarded_on_failure(wb):
    """Remove a write-only workbook's sheet files (openpyxl keeps them in the system's
    temporary folder until saved) when writing fails part way."""
    try:
        yield
    except BaseException:
        for ws in wb.worksheets:
            writer = getattr(ws, "_writer", None)
            if writer is None:
                continue
            with contextlib.suppress(Exception):  # finish the sheet's file, so as to remove it
                if not ws.closed:
                    ws.close()
            with contextlib.suppress(Exception):
                writer.cleanup()
        raise


def _stream_workbook(path, tables, summary, params, refuse_overwrite_of) -> Path:
    refuse_overwrite(path, refuse_overwrite_of)  # before the rows are written, not after
    wb = openpyxl.Workbook(write_only=True)
    with _discarded_on_failure(wb):
        _fill(wb, tables, summary, params)
        return atomic_save_workbook(wb, path, refuse_overwrite_of=refuse_overwrite_of)


def _json_key(key: Any) -> str:
    if isinstance(key, str):
        return json.dumps(key, ensure_ascii=False)
    return json.dumps({key: 0}, ensure_ascii=False)[1:-4]  # as json.dumps turns keys to text


def _json_number(value: Any) -> str:
    """A cleaned scalar as json.dumps writes it (float and int reprs are JSON's)."""
    if value is None:
        return "null"
    if type(value) is float:
        return repr(value) if math.isfinite(value) else "null"
    if type(value) is int:
        return repr(value)
    return json.dumps(value, ensure_ascii=False)


def _json_column(values, level: int) -> Iterator[str]:
    """A column as a JSON list, as ``json.dumps(clean(values.tolist()), indent=2)`` nests it."""
    if not len(values):
        yield "[]"
        return
    pad = "\n" + "  " * (level + 1)
    yield "["
    for start in range(0, len(values), CHUNK_ROWS):
        part = values[start:start + CHUNK_ROWS]
        part = part.tolist() if hasattr(part, "tolist") else list(part)
        yield ("," if start else "") + pad + ("," + pad).join(map(_json_number, clean(part)))
    yield "\n" + "  " * level + "]"


def _json_pieces(value: Any, level: int = 0) -> Iterator[str]:
    """The text of ``json.dumps(value, indent=2, ensure_ascii=False)``, in pieces."""
    pad = "\n" + "  " * (level + 1)
    if isinstance(value, TableColumns):
        frame = value.frame
        if not len(frame.columns):
            yield "{}"
            return
        for k, column in enumerate(frame.columns):
            yield ("{" if k == 0 else ",") + pad + _json_key(str(column)) + ": "
            yield from _json_column(frame[column].to_numpy(), level + 1)
        yield "\n" + "  " * level + "}"
    elif isinstance(value, dict):
        if not value:
            yield "{}"
            return
        for k, (key, item) in enumerate(value.items()):
            yield ("{" if k == 0 else ",") + pad + _json_key(key) + ": "
            yield from _json_pieces(item, level + 1)
        yield "\n" + "  " * level + "}"
    elif isinstance(value, (list, tuple)):
        if not value:
            yield "[]"
            return
        for k, item in enumerate(value):
            yield ("[" if k == 0 else ",") + pad
            yield from _json_pieces(item, level + 1)
        yield "\n" + "  " * level + "]"
    else:
        yield json.dumps(value, ensure_ascii=False)


def write_json(path, document: Any, refuse_overwrite_of=None) -> Path:
    """Write a JSON document (indented by 2) atomically, piece by piece; tables it carries as
    :class:`TableColumns` are written in chunks."""
    with atomic_open(path, "w", refuse_overwrite_of, encoding="utf-8", newline="") as fh:
        for piece in _json_pieces(document):
            fh.write(piece)
        fh.write("\n")
    return Path(path)


def write_csv(path, frame: pd.DataFrame, refuse_overwrite_of=None) -> Path:
    """Write a table as CSV atomically, in chunks of rows; text cells that a spreadsheet would
    run as formulas are neutralised (:func:`~brakecalc.fileio.excel.safe_cell_text`)."""
    text = [c for c in frame.columns if frame[c].dtype == object or pd.api.types.is_string_dtype(frame[c])]
    with atomic_open(path, "w", refuse_overwrite_of, encoding="utf-8", newline="") as fh:
        for start in range(0, max(len(frame), 1), CHUNK_ROWS):
            part = frame.iloc[start:start + CHUNK_ROWS]
            if text:
                part = part.copy()
                for c in text:
                    part[c] = part[c].map(safe_cell_text)
            part.to_csv(fh, index=False, header=start == 0)
    return Path(path)


def write_tables(path, tables: dict[str, pd.DataFrame], summary: dict | None = None,
                 params: BrakeSystem | None = None, document: dict | None = None,
                 csv_table: str | None = None, refuse_overwrite_of=None) -> Path:
    """Write results to ``.xlsx`` (all tables), ``.json`` (``document``) or ``.csv`` (one table).

    Each is streamed (see the module doc), written to a temporary file and moved into place.

    Parameters
    ----------
    path : str or os.PathLike
        Output file; its suffix picks the format.
    tables : dict
        Sheet name → table, for the workbook.
    summary : dict, optional
        Key figures for the workbook's summary sheet.
    params : BrakeSystem, optional
        Parameter set, written as the workbook's ``parameters`` sheet.
    document : dict, optional
        The JSON document (default: summary and tables as records); a table in it as
        :class:`TableColumns` is written column by column.
    csv_table : str, optional
        Which table a ``.csv`` gets (default: the first).
    refuse_overwrite_of : path or list of paths, optional
        Input files that must not be overwritten.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".xlsx":
        return _stream_workbook(path, tables, summary, params, refuse_overwrite_of)
    if suffix == ".json":
        if document is None:
            document = {"summary": clean(summary or {}),
                        **{k: clean(v.to_dict(orient="records")) for k, v in tables.items()}}
        return write_json(path, document, refuse_overwrite_of)
    if suffix == ".csv":
        return write_csv(path, tables[csv_table or next(iter(tables))], refuse_overwrite_of)
    raise InputFileError(f"cannot write results to {str(path)!r}: use one of "
                         f"{', '.join(OUTPUT_SUFFIXES)}")
