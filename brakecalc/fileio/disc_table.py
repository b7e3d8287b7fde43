"""Read a reaction disc's force-deformation table (Excel or CSV) for ``brakecalc disc-law``.

The table has a header row naming a force column and a deformation column, each with its
unit in brackets (``force [N]``, ``bulge [mm]``; ``kN``, ``lbf``, ``m``, ``in`` are converted),
then one row per point: the output force on the disc and the rubber's bulge towards the
plunger under it (an FEA or a bench measurement). In a workbook the sheet ``reaction_disc`` is
read if there is one, else the first visible sheet. Cells that are not numbers, a missing
column or unit, fewer than two points, and forces or bulges that fall are refused with the
cell named.

Example
-------
>>> import pathlib, tempfile
>>> path = pathlib.Path(tempfile.mkdtemp()) / "disc.csv"
>>> _ = path.write_text("force [kN],bulge [mm]\\n0,0\\n1,0.8\\n4,2.4\\n")
>>> read_disc_table(path)
([0.0, 1000.0, 4000.0], [0.0, 0.8, 2.4])
"""

from __future__ import annotations

import csv
import io
import math
import re
from pathlib import Path

from brakecalc import units
from brakecalc.errors import InputFileError, UnitError
from brakecalc.fileio.excel import (MB, open_regular_file, open_workbook_readonly, sheet_rows,
                                    workbook_errors)

__all__ = ["read_disc_table", "SHEET", "MAX_POINTS"]

SHEET = "reaction_disc"
#: most points read [-]; a table is a few dozen
MAX_POINTS = 10_000
MAX_FILE_BYTES = 10 * MB
_HEADER = re.compile(r"^\s*(?P<name>[^\[]*?)\s*\[(?P<unit>[^\]]+)\]\s*$")
_FORCE_WORDS = ("force", "load")
_BULGE_WORDS = ("bulge", "deformation", "displacement", "extrusion", "deflection")


def _rows(path: Path) -> tuple[str, list[tuple[int, tuple]]]:
    if path.suffix.lower() == ".xlsx":
        wb = open_workbook_readonly(path, max_file_bytes=MAX_FILE_BYTES)
        try:
            names = wb.sheetnames
            visible = [n for n in names if wb[n].sheet_state == "visible"] or names
            title = SHEET if SHEET in names else visible[0]
            rows = list(sheet_rows(wb[title], path, MAX_POINTS + 1, max_col=20))
        finally:
            wb.close()
        return f"{path.name}, sheet {title!r}", rows
    if path.suffix.lower() not in (".csv", ".txt"):
        raise InputFileError(f"{path}: a reaction-disc table is an .xlsx, .csv or .txt file")
    with open_regular_file(path, "rb") as fh:
        data = fh.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:
        raise InputFileError(f"{path}: larger than {MAX_FILE_BYTES // MB} MB; a reaction-disc "
                             "table has a few dozen rows")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputFileError(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    dialect = csv.Sniffer().sniff(text.splitlines()[0] if text else ",", delimiters=",;\t")
    try:
        rows = [(i + 1, tuple(r)) for i, r in enumerate(csv.reader(io.StringIO(text), dialect))]
    except csv.Error as exc:
        raise InputFileError(f"{path}: not a readable CSV table ({exc})") from None
    return path.name, rows


def _column(header: tuple, words: tuple[str, ...], what: str, where: str) -> tuple[int, str]:
    for i, cell in enumerate(header):
        m = _HEADER.match(str(cell or ""))
        if m and any(w in m.group("name").lower() for w in words):
            return i, m.group("unit").strip()
    raise InputFileError(
        f"{where}: no {what} column with its unit, e.g. '{words[0]} [{'N' if what == 'force' else 'mm'}]'"
        f" (the header row is {[c for c in header if c not in (None, '')]})")


def read_disc_table(path) -> tuple[list[float], list[float]]:
    """Force [N] and bulge [mm] of a reaction disc's table file (see the module docstring)."""
    path = Path(path)
    where, rows = _rows(path)
    rows = [(n, r) for n, r in rows if any(c not in (None, "") for c in r)]
    if not rows:
        raise InputFileError(f"{where}: empty")
    header_row, header = rows[0]
    i_f, unit_f = _column(header, _FORCE_WORDS, "force", where)
    i_b, unit_b = _column(header, _BULGE_WORDS, "deformation", where)
    if len(rows) - 1 > MAX_POINTS:
        raise InputFileError(f"{where}: more than {MAX_POINTS} points")
    F, b = [], []
    for number, row in rows[1:]:
        for i, unit, target, out in ((i_f, unit_f, "N", F), (i_b, unit_b, "mm", b)):
            cell = row[i] if i < len(row) else None
            place = f"{where}, row {number}, column {i + 1}"
            try:
                value = units.number_from_text(cell) if isinstance(cell, str) else float(cell)
            except (TypeError, ValueError):
                raise InputFileError(f"{place}: {cell!r} is not a number") from None
            try:
                value = units.convert(value, unit, target)
            except UnitError as exc:
                raise InputFileError(f"{where}: unit {unit!r} of the header row ({exc})") from None
            if not math.isfinite(value) or value < 0:
                raise InputFileError(f"{place}: {cell!r} must be a finite number ≥ 0")
            out.append(float(value))
    if len(F) < 2:
        raise InputFileError(f"{where}: needs at least two points, has {len(F)}")
    for k in range(1, len(F)):
        if F[k] <= F[k - 1] or b[k] < b[k - 1]:
            raise InputFileError(f"{where}, row {rows[k + 1][0]}: the force must rise from row "
                                 "to row and the bulge must not fall")
    return F, b
