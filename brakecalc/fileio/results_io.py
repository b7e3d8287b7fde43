"""Writing results: workbooks of named tables, CSV and JSON, always atomically.

Every results workbook also carries the parameter sheet of the set that made it, so that it
can be given back as ``--params`` and reproduce itself.
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import openpyxl
import pandas as pd

from brakecalc.errors import InputFileError
from brakecalc.fileio.excel import (append_row, atomic_save_workbook, atomic_write_text,
                                    safe_cell_text)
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


# Longest first: "_N_per_bar" must win over "_bar".
SUFFIX_UNITS: tuple[tuple[str, str], ...] = (
    ("_N_per_bar", "N/bar"), ("_mm3_per_bar", "mm³/bar"), ("_mps2", "m/s²"), ("_bar", "bar"),
    ("_mm2", "mm²"), ("_mm", "mm"), ("_cm3", "cm³"), ("_N", "N"), ("_s", "s"),
    ("_percent", "%"), ("_J", "J"), ("_Hz", "Hz"),
)


def unit_of(key: str) -> str:
    """The unit a canonical key carries in its suffix.

    Examples
    --------
    >>> unit_of("knee_point.pressure_bar"), unit_of("brake_gain_front_N_per_bar"), unit_of("mode")
    ('bar', 'N/bar', '-')
    """
    return next((unit for suffix, unit in SUFFIX_UNITS if key.endswith(suffix)), "-")


def _write_frame(ws, frame: pd.DataFrame) -> None:
    append_row(ws, [str(c) for c in frame.columns])
    for row in frame.itertuples(index=False):
        append_row(ws, [clean(v) for v in row])
    ws.freeze_panes = "A2"


def build_workbook(tables: dict[str, pd.DataFrame], summary: dict | None = None,
                   params: BrakeSystem | None = None) -> openpyxl.Workbook:
    """A workbook with a summary sheet (key, value, unit), one sheet per table, parameters."""
    wb = openpyxl.Workbook()
    wb.remove(wb.active)
    if summary is not None:
        ws = wb.create_sheet("summary")
        append_row(ws, ["key", "value", "unit"])
        for key, value in flatten(summary):
            append_row(ws, [key, value, unit_of(key)])
        ws.column_dimensions["A"].width = 40
        ws.column_dimensions["B"].width = 22
    for name, frame in tables.items():
        _write_frame(wb.create_sheet(name[:31]), frame)
    if params is not None:
        add_parameter_sheet(wb, params)
    return wb


def write_tables(path, tables: dict[str, pd.DataFrame], summary: dict | None = None,
                 params: BrakeSystem | None = None, document: dict | None = None,
                 csv_table: str | None = None, refuse_overwrite_of=None) -> Path:
    """Write results to ``.xlsx`` (all tables), ``.json`` (``document``) or ``.csv`` (one table).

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
        The JSON document (default: summary and tables as records).
    csv_table : str, optional
        Which table a ``.csv`` gets (default: the first).
    refuse_overwrite_of : path or list of paths, optional
        Input files that must not be overwritten.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".xlsx":
        return atomic_save_workbook(build_workbook(tables, summary, params), path,
                                    refuse_overwrite_of=refuse_overwrite_of)
    if suffix == ".json":
        if document is None:
            document = {"summary": clean(summary or {}),
                        **{k: clean(v.to_dict(orient="records")) for k, v in tables.items()}}
        text = json.dumps(document, indent=2, ensure_ascii=False) + "\n"
        return atomic_write_text(path, text, refuse_overwrite_of=refuse_overwrite_of)
    if suffix == ".csv":
        frame = tables[csv_table or next(iter(tables))]
        buffer = io.StringIO()
        frame.map(safe_cell_text).to_csv(buffer, index=False)
        return atomic_write_text(path, buffer.getvalue(), refuse_overwrite_of=refuse_overwrite_of)
    raise InputFileError(f"cannot write results to {str(path)!r}: use one of "
                         f"{', '.join(OUTPUT_SUFFIXES)}")
