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
