"""Parameter workbooks and JSON files: read, validate, write.

The parameter workbook has a sheet ``parameters`` with one row per parameter: group, name,
value, unit, allowed range, description, source. A value may be written in another unit of
the same kind (inches for a bore, psi for a pressure); it is converted to the field's unit,
or refused with a message naming the cell. Rows may be left out (the default stands) but not
repeated; an unknown name is refused with the closest known names. The results workbook of
``brakecalc calc`` carries the same sheet, so it can be read back as a parameter file.

JSON files hold ``{"format": "brakecalc-parameters/1", "name": ..., "parameters": {group:
{field: {"value": v, "unit": u}}}}``; a bare number stands for the field's own unit. Another
``brakecalc-parameters/`` version is refused. A results JSON (``brakecalc calc --out
results.json``, ``simulate --out run.json``) is read through the parameter document it carries
as its ``parameters`` member.

Both are read as untrusted input (the app reads uploads): only regular files of at most
:data:`MAX_FILE_BYTES`, a sheet of at most :data:`MAX_SHEET_ROWS` rows whatever size it
declares, JSON without repeated keys, nested at most :data:`MAX_JSON_DEPTH` deep and with
numbers a float can hold; a number written as text is read by
:func:`brakecalc.units.number_from_text`. A message lists the first :data:`MAX_REPORTED`
problems in full and counts the rest.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import openpyxl

from brakecalc import units
from brakecalc.errors import InputFileError, ParameterError, UnitError, shown
from brakecalc.fileio.excel import (MB, append_row, atomic_save_workbook, atomic_write_text,
                                    cell_ref, open_regular_file, open_workbook_readonly,
                                    require_regular_file, sheet_rows)
from brakecalc.params import (GROUPS, BrakeSystem, FieldSpec, field_specs,
                              unknown_parameter_message, validate)

SHEET = "parameters"
HEADER = ("group", "name", "value", "unit", "allowed_min", "allowed_max", "description", "source",
          "tolerance")
#: The sheet of a calibrated parameter file that holds the sensor terms
SENSOR_SHEET = "sensors"
JSON_FORMAT = "brakecalc-parameters/1"
PARAMETERS_FORMAT_PREFIX = "brakecalc-parameters/"
SET_NAME = "name"  # the row (group left empty) that holds the parameter set's name

MAX_FILE_BYTES = 50 * MB
"""Largest parameter file read (a parameter set is about 30 KB; a results file carries more)."""
MAX_SHEET_ROWS = 100_000
"""Rows read of a parameter sheet (one row per parameter, about 160); a longer one is refused."""
MAX_JSON_DEPTH = 32
"""Deepest nesting of a JSON parameter file (a parameter document is 4 deep)."""
MAX_NUMBER_DIGITS = 308
"""Most digits of a JSON integer: more cannot be a float (1.8e308 is the largest)."""
MAX_REPORTED = 20
"""Problems a message lists in full; the rest are counted."""


# ------------------------------------------------------------------------------- writing

def _tolerance_shares(tolerances) -> dict[str, float]:
    """Path → tolerance share, from a tolerance table or a plain mapping (None: the defaults)."""
    from brakecalc.tolerances import TOLERANCES

    table = TOLERANCES if tolerances is None else tolerances
    return {p: float(getattr(t, "share", t)) for p, t in table.items()}


def parameter_rows(params: BrakeSystem, tolerances=None) -> list[tuple]:
    """Rows of the parameter sheet, header first: one per field, the set name first; the
    ``tolerance`` column holds the share of the nominal value a calibration fits within
    (default :data:`brakecalc.tolerances.TOLERANCES`)."""
    shares = _tolerance_shares(tolerances)
    rows: list[tuple] = [HEADER, ("", SET_NAME, params.name, "-", None, None,
                                  "Name of this parameter set", "", None)]
    for path, spec in field_specs().items():
        value = params.get(path)
        allowed_min = spec.ge if spec.kind not in ("bool", "choice") else None
        allowed_max = spec.le if spec.kind not in ("bool", "choice") else None
        if spec.kind == "choice":
            allowed_min = " | ".join(spec.choices)
        rows.append((spec.group, spec.name, value, spec.unit, allowed_min, allowed_max,
                     spec.description, spec.source, shares.get(path)))
    return rows


def add_parameter_sheet(wb: openpyxl.Workbook, params: BrakeSystem, title: str = SHEET,
                        tolerances=None) -> None:
    """Add the parameter sheet to a workbook, normal or write-only (also used by the results
    workbook)."""
    ws = wb.create_sheet(title)
    # panes and widths first: a write-only sheet (a streamed results workbook) needs them so
    ws.freeze_panes = "A2"
    for column, width in zip("ABCDEFGHI", (16, 28, 14, 12, 12, 12, 60, 70, 11)):
        ws.column_dimensions[column].width = width
    rows = parameter_rows(params, tolerances)
    if getattr(wb, "write_only", False):
        ref = f"A1:I{len(rows)}"  # a write-only sheet declares no size unless told
        ws.calculate_dimension = lambda: ref
    for row in rows:
        append_row(ws, row)


def write_params_workbook(params: BrakeSystem, path, refuse_overwrite_of=None,
                          tolerances=None, sensors: list[dict] | None = None) -> Path:
    """Write a parameter workbook atomically.

    Parameters
    ----------
    params : BrakeSystem
        The parameter set to write.
    path : str or os.PathLike
        Destination ``.xlsx``.
    refuse_overwrite_of : path or list of paths, optional
        Input files that must not be overwritten.
    tolerances : dict, optional
        Path → tolerance (share or :class:`~brakecalc.tolerances.Tolerance`) for the
        ``tolerance`` column; default the built-in table.
    sensors : list of dict, optional
        Sensor terms of a calibration, one row per channel, for the ``sensors`` sheet.
    """
    wb = openpyxl.Workbook()
    wb.remove(wb.active)
    add_parameter_sheet(wb, params, tolerances=tolerances)
    if sensors:
        ws = wb.create_sheet(SENSOR_SHEET)
        header = list(sensors[0])
        ws.append(header)
        for row in sensors:
            ws.append([row.get(h) for h in header])
    return atomic_save_workbook(wb, path, refuse_overwrite_of=refuse_overwrite_of)


def params_to_json_dict(params: BrakeSystem, tolerances=None) -> dict:
    """The JSON document of a parameter set, every value with its unit (and its tolerance
    where it has one)."""
    shares = _tolerance_shares(tolerances)
    groups: dict[str, dict] = {}
    for path, spec in field_specs().items():
        item = {"value": params.get(path), "unit": spec.unit}
        if path in shares:
            item["tolerance"] = shares[path]
        groups.setdefault(spec.group, {})[spec.name] = item
    return {"format": JSON_FORMAT, "name": params.name, "parameters": groups}


def write_params_json(params: BrakeSystem, path, refuse_overwrite_of=None, tolerances=None,
                      sensors: dict | None = None) -> Path:
    """Write a parameter set as JSON, atomically (with a calibration's ``sensors``)."""
    doc = params_to_json_dict(params, tolerances)
    if sensors:
        doc["sensors"] = sensors
    text = json.dumps(doc, indent=2, ensure_ascii=False) + "\n"
    return atomic_write_text(path, text, refuse_overwrite_of=refuse_overwrite_of)


def write_params(params: BrakeSystem, path, refuse_overwrite_of=None, tolerances=None) -> Path:
    """Write a parameter set to ``.xlsx`` or ``.json`` by the file's suffix."""
    suffix = Path(path).suffix.lower()
    if suffix == ".xlsx":
        return write_params_workbook(params, path, refuse_overwrite_of, tolerances)
    if suffix == ".json":
        return write_params_json(params, path, refuse_overwrite_of, tolerances)
    raise InputFileError(f"cannot write parameters to {str(path)!r}: use a .xlsx or .json file")


# ------------------------------------------------------------------------------- reading

class Formula(str):
    """A workbook cell holding a formula whose result was never saved (its text)."""


def coerce_value(spec: FieldSpec, value: Any, unit: Any, where: str) -> Any:
    """A raw cell or JSON value in ``unit`` → the field's type in its own unit.

    Raises ParameterError naming ``where`` (a cell or JSON path) for text in a numeric field,
    an unknown unit or one of another kind, and for a formula without a saved result.
    """
    if isinstance(value, Formula):
        raise ParameterError(
            f"{spec.path} at {where} holds the formula {shown(str(value))}, whose result was never "
            "saved (the file was written by a program, not saved by Excel); write the value "
            f"itself there, or open and save the file in Excel; allowed: {spec.allowed}")
    if spec.kind == "bool":
        if isinstance(value, bool):
            return value
        if isinstance(value, (int, float)) and value in (0, 1):
            return bool(value)
        text = str(value).strip().lower()
        if text in ("true", "yes", "on", "1"):
            return True
        if text in ("false", "no", "off", "0"):
            return False
        raise ParameterError(f"{spec.path} at {where} = {shown(value)} is not true/false "
                             f"({spec.description}); allowed: true or false")
    if spec.kind == "choice":
        return value.strip() if isinstance(value, str) else value
    if value is None or (isinstance(value, str) and not value.strip()):
        if spec.kind == "optional_float":
            return None
        raise ParameterError(f"{spec.path} at {where} is empty; allowed: {spec.allowed} "
                             "(delete the row to keep the default)")
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ParameterError(f"{spec.path} at {where} = {shown(value)} is not a number "
                             f"({spec.description}); allowed: {spec.allowed}")
    if isinstance(value, str):
        try:
            value = units.number_from_text(value)
        except ValueError as exc:
            raise ParameterError(f"{spec.path} at {where}: {exc} ({spec.description}); "
                                 f"allowed: {spec.allowed}") from None
    try:
        number = float(value)
    except OverflowError:
        number = math.inf
    if not math.isfinite(number):
        raise ParameterError(f"{spec.path} at {where} = {shown(value, 30)} is not a finite "
                             f"number ({spec.description}); allowed: {spec.allowed}")
    unit_text = "" if unit is None else str(unit).strip()
    if unit_text and unit_text != spec.unit and not (spec.unit == "-" and unit_text in ("", "-")):
        try:
            number = units.convert(number, unit_text, spec.unit)
        except UnitError as exc:
            raise ParameterError(f"{spec.path} at {where}: unit {shown(unit_text)} cannot be "
                                 f"used for this parameter ({_cut(exc)}); its unit is "
                                 f"{spec.unit}") from None
        if not math.isfinite(number):
            raise ParameterError(f"{spec.path} at {where} = {shown(value, 30)} {unit_text} is "
                                 f"too large ({spec.description}); allowed: {spec.allowed}")
    if spec.kind == "int":
        if number != int(number):
            raise ParameterError(f"{spec.path} at {where} = {shown(value, 30)} must be a whole "
                                 f"number; allowed: {spec.allowed}")
        return int(number)
    return number


def _cut(exc, limit=300):
    """An exception's message for another message, cut to `limit` characters."""
    text = str(exc)
    return text if len(text) <= limit else text[:limit - 1] + "…"


@dataclass
class Entry:
    """One parameter as read from a file, with where its name and value are."""

    path: str
    value: Any
    unit: Any
    where: str  # the value's cell or JSON path
    name_where: str = ""  # the name's cell (a misspelt name is pointed at there)
    problem: str | None = None  # something wrong found while reading, reported as is


def _collect(entries: list[Entry], source: str) -> BrakeSystem:
    """Validate the entries over the defaults; every problem of every entry is reported."""
    specs = field_specs()
    data: dict[str, Any] = {}
    name = None
    seen: dict[str, str] = {}
    order: dict[str, int] = {}
    # (entry position, what kind of problem, the message or a function making it): making
    # a message can be slow (the close matches of an unknown name), so only the first few are
    problems: list[tuple[int, str, Any]] = []
    for k, e in enumerate(entries):
        if e.problem is not None:
            problems.append((k, "structure", e.problem))
            continue
        if e.path in seen:
            problems.append((k, "repeated", f"{e.path} is given twice, at {seen[e.path]} and "
                                            f"{e.where}; keep one"))
            continue
        seen[e.path], order[e.path] = e.where, k
        if e.path == SET_NAME:
            if e.value is None or isinstance(e.value, str):
                name = e.value or ""
            elif isinstance(e.value, (int, float)) and not isinstance(e.value, bool):
                name = str(e.value)
            else:
                problems.append((k, "name", f"the name of the parameter set at {e.where} = "
                                            f"{shown(e.value)} must be a text"))
            continue
        spec = specs.get(e.path)
        if spec is None:
            problems.append((k, "unknown", lambda e=e: (
                f"{unknown_parameter_message(e.path)} (at {e.name_where or e.where})")))
            continue
        try:
            data.setdefault(spec.group, {})[spec.name] = coerce_value(spec, e.value, e.unit,
                                                                      e.where)
        except ParameterError as exc:
            problems.append((k, "value", str(exc)))
    if name:
        data["name"] = name
    # the range and cross-field rules of the values that were read, reported with the rest
    params, invalid = validate(data, locations=seen)
    problems += [(order.get(path, len(entries)), "value", message) for path, message in invalid]
    if problems:
        raise ParameterError(_join(source, sorted(problems, key=lambda x: x[0])))
    return params


_PROBLEM_KINDS = {"unknown": "unknown parameter names", "value": "values not allowed",
                  "repeated": "repeated parameters", "structure": "malformed entries",
                  "name": "bad set names"}


def _join(source: str, problems: list[tuple[int, str, Any]]) -> str:
    """One message for the problems (in file order): the first MAX_REPORTED, then a count."""
    shown_ = [text() if callable(text) else text for _, _, text in problems[:MAX_REPORTED]]
    if len(problems) == 1:
        return f"{source}: {shown_[0]}"
    rest = problems[MAX_REPORTED:]
    head = (f"{source}: {len(problems)} parameter problems"
            + (f"; the first {MAX_REPORTED}" if rest else "") + ":\n  - ")
    text = head + "\n  - ".join(shown_)
    if rest:
        counts: dict[str, int] = {}
        for _, kind, _ in rest:
            counts[kind] = counts.get(kind, 0) + 1
        text += (f"\n  ... and {len(rest)} more ("
                 + ", ".join(f"{n} {_PROBLEM_KINDS[kind]}" for kind, n in counts.items())
                 + "); mend these and read the file again")
    return text


def read_params_workbook(path, sheet: str = SHEET) -> BrakeSystem:
    """Read a parameter workbook (or a results workbook, which has the same sheet)."""
    wb = open_workbook_readonly(path, max_file_bytes=MAX_FILE_BYTES)
    try:
        if sheet not in wb.sheetnames:
            raise InputFileError(f"{path}: no sheet {sheet!r} (sheets: {', '.join(wb.sheetnames)}); "
                                 "a parameter workbook has a 'parameters' sheet with columns "
                                 + ", ".join(HEADER))
        rows = [row for _, row in sheet_rows(wb[sheet], path, MAX_SHEET_ROWS,
                                             max_col=len(HEADER) + 4, hint=_TOO_LONG)]
    finally:
        wb.close()
    header_row = None
    for i, row in enumerate(rows[:20]):
        cells = [str(c).strip().lower() if c is not None else "" for c in row]
        if "name" in cells and "value" in cells:
            header_row = i
            break
    if header_row is None:
        raise InputFileError(f"{path}: sheet {sheet!r} has no header row with 'group', 'name', "
                             "'value' and 'unit' columns in its first 20 rows")
    cells = [str(c).strip().lower() if c is not None else "" for c in rows[header_row]]
    col = {h: cells.index(h) for h in ("group", "name", "value", "unit") if h in cells}
    entries = []
    empty_rows = []  # sheet rows whose value cell reads empty: perhaps an unsaved formula
    for r, row in enumerate(rows[header_row + 1:], start=header_row + 2):
        get = (lambda key: row[col[key]] if key in col and col[key] < len(row) else None)
        group, name = get("group"), get("name")
        if (group is None or str(group).strip() == "") and (name is None or str(name).strip() == ""):
            continue
        group_text = "" if group is None else str(group).strip()
        name_text = "" if name is None else str(name).strip()
        param_path = f"{group_text}.{name_text}" if group_text else name_text
        if get("value") is None:
            empty_rows.append((r, len(entries)))
        # a wrong name is pointed at where it is wrong: the group cell, else the name cell
        name_col = col["group"] if group_text and group_text not in GROUPS else col["name"]
        entries.append(Entry(param_path, get("value"), get("unit"),
                             cell_ref(sheet, r, col["value"] + 1),
                             cell_ref(sheet, r, name_col + 1)))
    if empty_rows:
        formulas = _unsaved_formulas(path, sheet, [r for r, _ in empty_rows], col["value"])
        for r, k in empty_rows:
            if r in formulas:
                entries[k].value = Formula(formulas[r])
    return _collect(entries, str(path))


_TOO_LONG = ("A parameter sheet has one row per parameter (about 160): delete the rows below "
             "the parameters (a stray cell far down is enough)")


def _unsaved_formulas(path, sheet: str, rows: list[int], column: int) -> dict[int, str]:
    """Formulas in ``column`` (0-based) of the given rows, which read empty as values.

    The workbook is read with cached values; a formula that no spreadsheet program has
    calculated and saved has none, so its text is read here to say so instead of "empty".
    """
    wanted, last = set(rows), max(rows)
    wb = open_workbook_readonly(path, data_only=False, max_file_bytes=MAX_FILE_BYTES)
    try:
        found = {}
        for r, row in sheet_rows(wb[sheet], path, MAX_SHEET_ROWS, max_col=column + 1,
                                 hint=_TOO_LONG):
            value = row[column] if column < len(row) else None
            if r in wanted and isinstance(value, str) and value.startswith("="):
                found[r] = value
            if r >= last:
                break
        return found
    finally:
        wb.close()


def _is_parameter_document(value: Any) -> bool:
    """A parameter document carried inside another (results) document."""
    return isinstance(value, dict) and ("format" in value or "parameters" in value)


def _parameter_document(doc: dict, path, prefix: str = "") -> dict:
    """The parameter document of ``doc``: itself, or the one a results document carries.

    Results documents (``brakecalc calc --out results.json``, ``simulate --out run.json``)
    carry the parameter document that made them as their ``parameters`` member.
    """
    fmt = doc.get("format")
    if fmt is not None and not isinstance(fmt, str):
        raise InputFileError(f"{path}: {prefix}'format' must be a text such as "
                             f"{JSON_FORMAT!r}, not {fmt!r}")
    if fmt is not None and fmt.startswith(PARAMETERS_FORMAT_PREFIX):
        if fmt != JSON_FORMAT:
            raise InputFileError(
                f"{path}: {prefix}format {fmt!r} is not supported (written by another version "
                f"of brakecalc?); this version reads parameter files of format {JSON_FORMAT!r}, "
                "and results documents that carry one (brakecalc calc or simulate --out .json)")
        return doc
    if _is_parameter_document(doc.get("parameters")):
        return _parameter_document(doc["parameters"], path, prefix + "parameters.")
    if fmt is None:  # a bare parameter document
        return doc
    raise InputFileError(
        f"{path}: a {fmt!r} document without a parameter document in 'parameters' is not a "
        f"parameter file; give a {JSON_FORMAT!r} file (brakecalc params --out params.json) or "
        "the results of brakecalc calc --out results.json")


class _JSONObject(dict):
    """A JSON object as read, remembering the keys it was given more than once."""

    repeated: tuple[str, ...] = ()


def _json_object(pairs: list[tuple[str, Any]]) -> _JSONObject:
    obj = _JSONObject()
    repeated = []
    for key, value in pairs:
        if key in obj and key not in repeated:
            repeated.append(key)
        obj[key] = value
    if repeated:
        obj.repeated = tuple(repeated)
    return obj


class _HugeNumber(Exception):
    def __init__(self, digits: str):
        super().__init__(digits)
        self.digits = digits


def _json_int(digits: str) -> int:
    if len(digits.lstrip("-")) > MAX_NUMBER_DIGITS:
        raise _HugeNumber(digits)
    return int(digits)


def _line_column(text: str, index: int) -> str:
    line = text.count("\n", 0, index) + 1
    return f"line {line}, column {index - (text.rfind(chr(10), 0, index) + 1) + 1}"


def load_json_document(path, what: str = "a parameter file") -> Any:
    """Parse a JSON file as untrusted input: a regular file of at most MAX_FILE_BYTES, numbers
    a float can hold, no key repeated in an object, nested at most MAX_JSON_DEPTH deep.

    Raises InputFileError naming the file and where in it (line and column, or the path of
    keys) for anything else.
    """
    with open_regular_file(path) as fh:
        raw = fh.read(MAX_FILE_BYTES + 1)
    if len(raw) > MAX_FILE_BYTES:
        raise InputFileError(f"{path}: the file is larger than the {MAX_FILE_BYTES // MB} MB "
                             f"allowed for {what}")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise InputFileError(f"{path}: not a text (JSON) file") from None
    try:
        doc = json.loads(text, object_pairs_hook=_json_object, parse_int=_json_int)
    except json.JSONDecodeError as exc:
        raise InputFileError(f"{path}: not valid JSON (line {exc.lineno}, column {exc.colno}: "
                             f"{exc.msg})") from None
    except _HugeNumber as exc:
        where = _line_column(text, max(text.find(exc.digits), 0))
        raise InputFileError(
            f"{path}: {where}: a number of {len(exc.digits.lstrip('-'))} digits; a value must "
            f"be a number a float can hold (at most {MAX_NUMBER_DIGITS} digits)") from None
    except RecursionError:
        raise InputFileError(f"{path}: the JSON is nested far too deeply (more than "
                             f"{MAX_JSON_DEPTH} levels are not allowed in {what})") from None
    _check_structure(doc, path, what)
    return doc


def _check_structure(doc: Any, path, what: str) -> None:
    """Refuse a repeated key or nesting deeper than MAX_JSON_DEPTH, naming where (iteratively:
    the check must not itself run out of stack)."""
    stack = [(doc, "", 1)]
    while stack:
        node, where, depth = stack.pop()
        if depth > MAX_JSON_DEPTH:
            raise InputFileError(f"{path}: {where or 'the document'} is nested {depth} levels "
                                 f"deep; at most {MAX_JSON_DEPTH} are allowed in {what}")
        if isinstance(node, dict):
            for key in getattr(node, "repeated", ()):
                place = f"{where}: " if where else "at the top level: "
                raise InputFileError(
                    f"{path}: {place}the key {shown(key)} is given more than once in the same "
                    "object (JSON keeps only the last and drops the others); keep one")
            stack.extend((value, f"{where}.{key}" if where else str(key), depth + 1)
                         for key, value in node.items() if isinstance(value, (dict, list)))
        else:
            stack.extend((value, f"{where}[{i}]", depth + 1)
                         for i, value in enumerate(node) if isinstance(value, (dict, list)))


def read_params_json(path) -> BrakeSystem:
    """Read a parameter JSON file, or the parameters of a results JSON (see the module doc)."""
    doc = load_json_document(path)
    if not isinstance(doc, dict):
        raise InputFileError(f"{path}: a parameter file holds a JSON object, not a {type(doc).__name__}")
    doc = _parameter_document(doc, path)
    groups = doc.get("parameters", {k: v for k, v in doc.items() if k not in ("format", "name")})
    if not isinstance(groups, dict):
        raise InputFileError(f"{path}: 'parameters' must be an object of groups")
    entries: list[Entry] = []
    if "name" in doc:
        entries.append(Entry(SET_NAME, doc["name"], None, "name"))
    for group, fields in groups.items():
        group = _key(group)
        group_where = f"parameters.{group}"
        if not isinstance(fields, dict):
            if group in GROUPS:
                entries.append(Entry(str(group), fields, None, group_where, problem=(
                    f"{group_where} must be an object of the group's parameters, e.g. "
                    f"{json.dumps(_example(group), ensure_ascii=False)}, "
                    f"not {_json_kind(fields)}")))
            else:  # a flat "group.field": value, or an unknown name
                entries.append(Entry(str(group), fields, None, group_where))
            continue
        for name, item in fields.items():
            name = _key(name)
            where = f"parameters.{group}.{name}"
            if not isinstance(item, dict):
                entries.append(Entry(f"{group}.{name}", item, None, where))
                continue
            unknown = [key for key in item if key not in ("value", "unit", "tolerance")]
            if unknown or "value" not in item:
                problem = (f"{where}: unknown key {', '.join(shown(k) for k in unknown[:5])}"
                           + (f" and {len(unknown) - 5} more" if len(unknown) > 5 else "")
                           if unknown else f"{where} has no 'value'")
                spec = field_specs().get(f"{group}.{name}")
                example = (json.dumps({"value": default_value(spec), "unit": spec.unit},
                                      ensure_ascii=False)
                           if spec else '{"value": v, "unit": u}')
                entries.append(Entry(f"{group}.{name}", None, None, where, problem=(
                    f"{problem}; expected 'value' and, optionally, 'unit' and 'tolerance' "
                    f"({example}), or a bare number in the parameter's own unit")))
                continue
            entries.append(Entry(f"{group}.{name}", item["value"], item.get("unit"), where))
    return _collect(entries, str(path))


def _key(key: str, limit: int = 80) -> str:
    """A JSON key as a name in paths and messages: no parameter name is longer than `limit`,
    so a longer key is shortened (it is unknown either way)."""
    return key if len(key) <= limit else f"{key[:limit - 1]}…"


def default_value(spec: FieldSpec) -> Any:
    """The default of a parameter (for examples in messages)."""
    return BrakeSystem().get(spec.path)


def _example(group: str) -> dict:
    """A one-parameter example of a group in JSON: its first numeric field."""
    spec = next((s for s in field_specs().values() if s.group == group and s.kind == "float"),
                next(s for s in field_specs().values() if s.group == group))
    return {spec.name: {"value": default_value(spec), "unit": spec.unit}}


def _json_kind(value: Any) -> str:
    return {list: "a list", str: "a text", bool: "true/false", type(None): "null"}.get(
        type(value), "a number" if isinstance(value, (int, float)) else type(value).__name__)


def _share(value: Any, where: str) -> float | None:
    """A tolerance as written: a share (0.005), or a text with a per-cent sign ("0.5 %")."""
    if value is None or (isinstance(value, str) and not value.strip()):
        return None
    if isinstance(value, bool):
        raise InputFileError(f"{where}: a tolerance is a share such as 0.005 or a text such as "
                             f"'0.5 %', not {value!r}")
    if isinstance(value, (int, float)):
        return float(value)
    text = str(value).strip()
    percent = text.endswith("%")
    try:
        number = units.number_from_text(text.rstrip("%").strip())
    except (UnitError, ValueError):
        raise InputFileError(f"{where}: a tolerance is a share such as 0.005 or a text such as "
                             f"'0.5 %', not {shown(value)}") from None
    return float(number) / 100.0 if percent else float(number)


def read_tolerances(path, sheet: str = SHEET) -> dict[str, float]:
    """The tolerances a parameter file gives: path → share of the nominal value.

    The ``tolerance`` column of the workbook's parameter sheet (a share, 0.005, or a text with
    a per-cent sign, "0.5 %"), or the ``tolerance`` key of a JSON parameter's item; an empty
    cell or a missing key gives none (the default stands,
    :func:`brakecalc.tolerances.tolerances_for`). A file without the column gives ``{}``.
    """
    path = Path(path)
    out: dict[str, float] = {}
    if path.suffix.lower() == ".json":
        doc = load_json_document(path)
        if not isinstance(doc, dict):
            return out
        doc = _parameter_document(doc, path)
        groups = doc.get("parameters", {})
        for group, fields in (groups.items() if isinstance(groups, dict) else ()):
            for name, item in (fields.items() if isinstance(fields, dict) else ()):
                if isinstance(item, dict) and "tolerance" in item:
                    share = _share(item["tolerance"], f"{path}: parameters.{group}.{name}"
                                                      ".tolerance")
                    if share is not None:
                        out[f"{group}.{name}"] = share
        return out
    wb = open_workbook_readonly(path, max_file_bytes=MAX_FILE_BYTES)
    try:
        if sheet not in wb.sheetnames:
            return out
        rows = [row for _, row in sheet_rows(wb[sheet], path, MAX_SHEET_ROWS,
                                             max_col=len(HEADER) + 4, hint=_TOO_LONG)]
    finally:
        wb.close()
    for i, row in enumerate(rows[:20]):
        cells = [str(c).strip().lower() if c is not None else "" for c in row]
        if "name" in cells and "value" in cells:
            if "tolerance" not in cells:
                return out
            col = {h: cells.index(h) for h in ("group", "name", "tolerance") if h in cells}
            for r, data in enumerate(rows[i + 1:], start=i + 2):
                get = (lambda key: data[col[key]] if key in col and col[key] < len(data)
                       else None)
                group, name = get("group"), get("name")
                if group is None or name is None or not str(group).strip():
                    continue
                share = _share(get("tolerance"), f"{path}: "
                               f"{cell_ref(sheet, r, col['tolerance'] + 1)}")
                if share is not None:
                    out[f"{str(group).strip()}.{str(name).strip()}"] = share
            return out
    return out


def read_params(path) -> BrakeSystem:
    """Read a parameter set from ``.xlsx`` or ``.json`` (by suffix)."""
    path = Path(path)
    if not path.exists():
        raise InputFileError(f"parameter file {str(path)!r} does not exist")
    require_regular_file(path)
    suffix = path.suffix.lower()
    if suffix in (".xlsx", ".xlsm"):
        return read_params_workbook(path)
    if suffix == ".json":
        return read_params_json(path)
    raise InputFileError(f"{path}: parameter files are .xlsx workbooks or .json files, "
                         f"not {suffix or 'files without a suffix'}")


def finite_or_none(value: Any) -> Any:
    """JSON-safe number: NaN and infinities become None."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
