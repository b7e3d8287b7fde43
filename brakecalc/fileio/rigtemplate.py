"""The rig-data template workbook, and writing canonical rig data to .xlsx or .csv.

The template's content is data (:func:`template_sheets`), generated from the channel table and
the unit table, so it cannot drift from what :func:`~brakecalc.fileio.rigdata.read_rig_data`
accepts. ``python -m brakecalc.fileio.rigtemplate [path]`` writes it (by default to
``templates/rig_data_template.xlsx``).
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from brakecalc.channels import ALL_CHANNELS, CHANNELS, EXAMPLE_HEADERS
from brakecalc.errors import ParameterError
from brakecalc.fileio.excel import (
    append_row,
    atomic_open,
    atomic_save_workbook,
    refuse_overwrite,
    write_cell,
)
from brakecalc.units import allowed_units

__all__ = [
    "METADATA_KEYS",
    "DEFAULT_TEMPLATE_PATH",
    "template_sheets",
    "write_rig_data_template",
    "write_rig_data",
    "main",
]

DEFAULT_TEMPLATE_PATH = Path("templates") / "rig_data_template.xlsx"
CSV_CHUNK_ROWS = 10_000  # rows of a CSV formatted at a time

METADATA_KEYS: tuple[tuple[str, str], ...] = (
    ("rig_configuration", "Which set-up was measured, by its configuration name: mc_only, mc_front, "
                          "mc_rear, mc_front_rear, no_booster, full, booster_failed or "
                          "circuit_failed; brakecalc compare, diagnose and simulate --input "
                          "(and the app's configuration choice) take it as the default, "
                          "--config overrides it"),
    ("vacuum_bar", "Booster vacuum, as depression below atmospheric pressure [bar]; 0 for no "
                   "vacuum. A value other than the parameter set's booster.vacuum is noted in "
                   "the comparison (the parameter set is not changed)"),
    ("fluid_temperature_C", "Brake fluid temperature during the test [°C]"),
    ("date", "Date of the test, e.g. 2026-03-14"),
    ("operator", "Who ran the test"),
    ("notes", "Anything else worth knowing (sensor positions, filters applied, anomalies)"),
)
"""Keys of the metadata sheet and what each means."""


def _instructions():
    rows = [
        ["brakecalc rig data template"],
        [],
        ["How to fill in this workbook"],
        ["1. Put one sample per row in the 'data' sheet, below the header row; do not rename the sheets."],
        ["2. Keep the headers as they are, or use your rig's own headers: the names and units below "
         "are recognised, with the unit in (...) or [...] or as a last word, e.g. 'Line pressure [psi]'."],
        ["3. A header without a unit is read in the channel's unit; a row of units right below the "
         "header is also accepted. Values are converted to the units of this template."],
        ["4. Title rows above the header row are allowed (the header must be within the first 30 rows)."],
        ["5. time_s and at least one pressure are required; time must increase from row to row. "
         "Delete the columns you did not measure, or leave them empty."],
        ["6. Other columns (comments, temperatures, ...) are ignored and listed in the import report."],
        ["7. Blank rows are skipped. A cell with text in a numeric column is an error."],
        ["8. Describe the test in the 'metadata' sheet (key in column A, value in column B)."],
        [],
        ["channel", "unit", "units accepted", "description", "other headers recognised, e.g."],
    ]
    for name, chan in CHANNELS.items():
        rows.append([name, chan.unit, ", ".join(allowed_units(chan.kind)), chan.description,
                     ", ".join(EXAMPLE_HEADERS[name])])
    rows += [[], ["metadata key", "meaning"]]
    rows += [[key, meaning] for key, meaning in METADATA_KEYS]
    return rows


def template_sheets():
    """Cell values of the rig-data template, sheet by sheet.

    Returns
    -------
    dict of str to list of list
        Sheet title -> rows of cell values ("instructions", "data", "metadata").

    Examples
    --------
    >>> sheets = template_sheets()
    >>> list(sheets), sheets["data"][0][:2]
    (['instructions', 'data', 'metadata'], ['time_s', 'pedal_force_N'])
    """
    return {
        "instructions": _instructions(),
        "data": [list(CHANNELS)],
        "metadata": [["key", "value", "meaning"]] + [[k, None, m] for k, m in METADATA_KEYS],
    }


def write_rig_data_template(path=DEFAULT_TEMPLATE_PATH):
    """Write the rig-data template workbook.

    Parameters
    ----------
    path : str or os.PathLike
        Destination .xlsx [-]

    Returns
    -------
    pathlib.Path
    """
    import openpyxl
    from openpyxl.styles import Font

    wb = openpyxl.Workbook()
    wb.remove(wb.active)
    for title, rows in template_sheets().items():
        ws = wb.create_sheet(title)
        for r, row in enumerate(rows, start=1):
            for c, value in enumerate(row, start=1):
                write_cell(ws, r, c, value)
    wb["data"].freeze_panes = "A2"
    for title in ("instructions", "data", "metadata"):
        for cell in wb[title][1]:
            cell.font = Font(bold=True)
    wb["instructions"].column_dimensions["A"].width = 24
    wb["instructions"].column_dimensions["C"].width = 30
    wb["instructions"].column_dimensions["D"].width = 60
    for column in "ABCDEFGHI":
        wb["data"].column_dimensions[column].width = 22
    wb["metadata"].column_dimensions["A"].width = 22
    wb["metadata"].column_dimensions["B"].width = 30
    return atomic_save_workbook(wb, path)


def _frame_and_metadata(data, meta):
    """The DataFrame to write, its metadata key/values and the input file to protect."""
    source = None
    if hasattr(data, "data") and hasattr(data, "meta"):  # a RigData
        source = data.meta.get("file")
        if meta is None:
            meta = data.meta.get("metadata", {})
        data = data.data
    if not isinstance(data, pd.DataFrame):
        raise ParameterError(f"rig data to write must be a DataFrame or RigData, not {type(data).__name__}")
    unknown = [c for c in data.columns if c not in ALL_CHANNELS]
    if unknown:
        raise ParameterError(
            f"columns {unknown} are not canonical channels; allowed: {', '.join(ALL_CHANNELS)}")
    if "time_s" not in data.columns or not any(CHANNELS[c].kind == "pressure"
                                               for c in data.columns if c in CHANNELS):
        raise ParameterError("rig data to write needs a time_s column and at least one pressure column")
    order = [name for name in ALL_CHANNELS if name in data.columns]
    return data[order].astype(np.float64), dict(meta or {}), source


def _plain(value):
    """A metadata value as a cell value: numbers and text stay, anything else becomes JSON."""
    if value is None or isinstance(value, (str, int, float, bool)):
        return value
    return json.dumps(value, default=str)


def _write_xlsx(frame, metadata, path, refuse):
    import openpyxl

    from openpyxl.utils import get_column_letter

    wb = openpyxl.Workbook(write_only=True)
    ws = wb.create_sheet("data")
    # A write-only sheet has no <dimension>, and without one openpyxl's reader parses the whole
    # sheet once more just to look for it; declare the size we know (read at the first append).
    ref = f"A1:{get_column_letter(len(frame.columns))}{len(frame) + 1}"
    ws.calculate_dimension = lambda: ref
    append_row(ws, list(frame.columns))
    for row in frame.itertuples(index=False, name=None):
        ws.append([None if math.isnan(v) else v for v in row])
    ws_meta = wb.create_sheet("metadata")
    append_row(ws_meta, ["key", "value"])
    for key, value in metadata.items():
        append_row(ws_meta, [str(key), _plain(value)])
    return atomic_save_workbook(wb, path, refuse_overwrite_of=refuse)


def _write_csv(frame, metadata, path, refuse):
    lines = [f"# {key}: {' '.join(str(_plain(value)).split())}" for key, value in metadata.items()]
    with atomic_open(path, "w", refuse, encoding="utf-8", newline="") as fh:
        fh.write("\n".join(lines) + ("\n" if lines else ""))
        for start in range(0, max(len(frame), 1), CSV_CHUNK_ROWS):
            frame.iloc[start:start + CSV_CHUNK_ROWS].to_csv(
                fh, index=False, header=start == 0, lineterminator="\n")
    return Path(path)


def write_rig_data(data, path, meta=None, note=None, refuse_overwrite_of=None):
    """Write canonical rig data to .xlsx (sheets data and metadata) or .csv, atomically.

    ``read_rig_data(write_rig_data(x, path)).data`` equals ``x`` (columns in canonical order).

    Parameters
    ----------
    data : pandas.DataFrame or RigData
        Canonical columns in canonical units, with time_s and at least one pressure, and
        model states (:data:`brakecalc.channels.MODEL_STATES`) if any [-]
    path : str or os.PathLike
        Destination, ending in .xlsx or .csv [-]
    meta : dict, optional
        Key/values for the metadata sheet (in a CSV, '# key: value' lines above the header);
        by default those of a RigData's metadata [-]
    note : str, optional
        Added to the metadata under the key "note" [-]
    refuse_overwrite_of : path or list of paths, optional
        Input files that must not be overwritten; a RigData's own source file always is [-]

    Returns
    -------
    pathlib.Path
        `path`.

    Raises
    ------
    ParameterError
        Non-canonical columns, no time or pressure, or an output type other than .xlsx/.csv.
    InputFileError
        `path` is the input file the data came from.
    """
    frame, metadata, source = _frame_and_metadata(data, meta)
    if note is not None:
        metadata["note"] = note
    refuse = ([source] if source else []) + _as_list(refuse_overwrite_of)
    refuse_overwrite(path, refuse)
    suffix = Path(path).suffix.lower()
    if suffix == ".xlsx":
        return _write_xlsx(frame, metadata, path, refuse)
    if suffix == ".csv":
        return _write_csv(frame, metadata, path, refuse)
    raise ParameterError(f"rig data can be written to .xlsx or .csv, not {Path(path).name!r}")


def _as_list(paths):
    if paths is None:
        return []
    if isinstance(paths, (str, Path)):
        return [paths]
    return list(paths)


def main(argv=None):
    """Write the rig-data template: ``python -m brakecalc.fileio.rigtemplate [path]``.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments; the first, if any, is the destination [-]

    Returns
    -------
    int
        Exit status 0.
    """
    argv = sys.argv[1:] if argv is None else argv
    path = Path(argv[0]) if argv else DEFAULT_TEMPLATE_PATH
    path.parent.mkdir(parents=True, exist_ok=True)
    print(write_rig_data_template(path))
    return 0


if __name__ == "__main__":
    sys.exit(main())
