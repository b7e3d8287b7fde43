"""The validation suite as data: read and check ``thesis_results.csv`` into :class:`Row` s.

:func:`load_suite` reads the CSV (UTF-8, one header row), checks every row (its JSON cells,
parameter paths, configuration, measure, unit, band, trend, flags) and returns a
:class:`Suite`; every problem of the file is reported at once as a :class:`SuiteError` naming
the file, the line and id of the row, and the column. The columns are documented in
``docs/validation/thesis_studies.md`` and in :data:`COLUMNS`.
"""

from __future__ import annotations

import csv
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from brakecalc.configs import CONFIGS
from brakecalc.errors import BrakecalcError, InputFileError
from brakecalc.params import PRESETS, BrakeSystem, field_specs, preset
from brakecalc.validation.measures import Measure, MeasureError, parse_measure

SUITE_PATH = Path(__file__).with_name("thesis_results.csv")

#: column → what it holds
COLUMNS: dict[str, str] = {
    "id": "short stable slug of the row",
    "study": "slug grouping the rows of one study",
    "section": "thesis section",
    "figure": "figure or table, or empty",
    "line": "line number in the thesis text",
    "source": "measured, amesim, spreadsheet, fea or statement",
    "model": "static, dynamic or both: the brakecalc model that should reproduce it",
    "config": "a configuration of brakecalc.configs, or one of PROPOSED_CONFIGS",
    "drive": "JSON: force_ramp, travel_ramp or dead_weights (empty for component rows)",
    "changes": "JSON object: parameter path → value in the parameter's own unit; \"preset\": a named preset to start from (default thesis_car)",
    "measure": "what is read (brakecalc.validation.measures grammar)",
    "value": "the thesis's number (empty: a trend-only row)",
    "unit": "unit of value, the measure's unit",
    "band": "pass band: ±10 % (default), ±a unit, or a bound >= x, <= x, > x, < x",
    "trend": "+ or -: expected sign of the change against baseline_id",
    "baseline_id": "the row a trend is taken against",
    "expressible": "yes or no: can brakecalc express the row today",
    "missing": "what the model lacks to express it",
    "flag": "empty, or contradiction, unreliable, read_from_figure (| between several)",
    "notes": "the reason for a flag, choices, conversions",
}
SOURCES = ("measured", "amesim", "spreadsheet", "fea", "statement")
MODELS = ("static", "dynamic", "both")
FLAGS = ("contradiction", "unreliable", "read_from_figure")
#: configurations the suite proposes besides brakecalc.configs.CONFIGS; ``runner``: the
#: runner evaluates rows in it today (from the parameter set alone)
PROPOSED_CONFIGS: dict[str, dict[str, Any]] = {
    "component": {"runner": True, "description":
                  "a component on its own (compression machine, FEA, parameter table): "
                  "evaluated from the parameter set alone"},
    "pedal_only": {"runner": True, "description":
                   "the pedal test rig (thesis 4.3): the pedal pressing on a load cell, no "
                   "master cylinder; pushrod force = ratio × (pedal force − spring preload)"},
}
DRIVE_KEYS = {
    "force_ramp": ({"peak_N", "rate_N_per_s"}, {"release_rate_N_per_s"}),
    "travel_ramp": ({"peak_mm", "speed_mm_per_s"}, {"release_speed_mm_per_s"}),
}
DRIVE_COMMON = {"hold_s", "rest_s"}
DEAD_WEIGHT_KEYS = {"dead_weights", "settle_s", "step_s"}
#: a strict bound (> x, < x) must be passed by more than this share of max(1, |x|) [-]
BOUND_MARGIN = 1e-6
_SLUG = re.compile(r"^[a-z0-9][A-Za-z0-9_]*$")
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_BAND_REL = re.compile(rf"^±\s*({_NUMBER})\s*%$")
_BAND_ABS = re.compile(rf"^±\s*({_NUMBER})\s*(\S+)$")
_BAND_BOUND = re.compile(rf"^(>=|<=|>|<)\s*({_NUMBER})$")


class SuiteError(InputFileError):
    """A suite file, or rows of it, that cannot be read as a validation suite."""


@dataclass(frozen=True)
class Band:
    """A pass band: ``relative`` (share of the value), ``absolute`` (in the row's unit) or a
    ``bound`` (``op`` and ``limit``)."""

    kind: str
    size: float = 0.0
    op: str = ""
    text: str = ""

    def contains(self, model: float, value: float | None) -> bool | None:
        """Whether the model value is within the band (None if it cannot be said)."""
        if model is None or not math.isfinite(model):
            return None
        if self.kind == "bound":
            # a strict bound needs a margin above round-off: 0 is not "> 0"
            eps = BOUND_MARGIN * max(1.0, abs(self.size))
            return {">=": model >= self.size, "<=": model <= self.size,
                    ">": model > self.size + eps, "<": model < self.size - eps}[self.op]
        if value is None:
            return None
        if self.kind == "relative":
            return abs(model - value) <= self.size * abs(value)
        return abs(model - value) <= self.size

    def half_width(self, value: float | None) -> float | None:
        """Half the band's width around ``value`` in the row's unit (None for a bound)."""
        if self.kind == "bound" or value is None:
            return None
        return self.size * abs(value) if self.kind == "relative" else self.size


DEFAULT_BAND = Band("relative", 0.10, text="±10 %")


@dataclass(frozen=True)
class Row:
    """One quantitative thesis result, checked (see :data:`COLUMNS`)."""

    id: str
    study: str
    section: str
    figure: str
    line: int
    source: str
    model: str
    config: str
    drive: dict | None
    changes: dict
    measure: Measure
    value: float | None
    unit: str
    band: Band
    trend: str
    baseline_id: str
    expressible: bool
    missing: str
    flags: tuple[str, ...]
    notes: str
    line_in_file: int

    @property
    def flag(self) -> str:
        return "|".join(self.flags)


@dataclass(frozen=True)
class Suite:
    """The rows of a suite file, in file order."""

    rows: tuple[Row, ...]
    path: Path

    def __iter__(self):
        return iter(self.rows)

    def __len__(self):
        return len(self.rows)

    def by_id(self) -> dict[str, Row]:
        return {r.id: r for r in self.rows}

    def studies(self) -> list[str]:
        return list(dict.fromkeys(r.study for r in self.rows))


#: Largest suite file read [bytes]
MAX_SUITE_BYTES = 10 * 10**6


def _cells(path: Path, lines: list[str]):
    """The cells of each line after the header, a csv.Error (an over-long field) refused with
    its line."""
    reader = csv.reader(lines)
    while True:
        try:
            yield next(reader)
        except StopIteration:
            return
        except csv.Error as exc:
            raise SuiteError(f"{path}, line {reader.line_num + 1}: not readable as CSV "
                             f"({exc})") from None


def load_suite(path: str | Path | None = None) -> Suite:
    """Read and check a suite CSV (default: the thesis suite next to this module).

    Raises
    ------
    SuiteError
        Every problem of the file: file, line, row id and column of each.
    """
    from brakecalc.errors import InputFileError
    from brakecalc.fileio.excel import open_regular_file

    path = Path(path) if path is not None else SUITE_PATH
    try:
        with open_regular_file(path, "rb") as f:  # a pipe or a folder is refused, not read
            text = f.read(MAX_SUITE_BYTES + 1).decode("utf-8")
    except InputFileError as exc:
        raise SuiteError(str(exc)) from None
    except UnicodeDecodeError as exc:
        raise SuiteError(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    if len(text) > MAX_SUITE_BYTES:
        raise SuiteError(f"{path}: larger than {MAX_SUITE_BYTES // 10**6} MB; a suite is a "
                         "table of a few hundred rows")
    lines = text.splitlines()
    try:
        header = next(csv.reader(lines[:1]))
    except StopIteration:
        raise SuiteError(f"{path}: empty file; the first line must be the header "
                         f"{','.join(COLUMNS)}") from None
    reader = _cells(path, lines[1:])
    header = [h.strip() for h in header]
    missing = [c for c in COLUMNS if c not in header]
    extra = [c for c in header if c not in COLUMNS]
    if missing or extra:
        raise SuiteError(f"{path}, line 1 (header): " + "; ".join(
            ([f"missing column(s) {', '.join(missing)}"] if missing else [])
            + ([f"unknown column(s) {', '.join(extra)}"] if extra else []))
            + f"; the columns are {','.join(COLUMNS)}")
    problems: list[str] = []
    rows: list[Row] = []
    for number, cells in enumerate(reader, start=2):
        if not any(c.strip() for c in cells):
            continue
        if len(cells) != len(header):
            problems.append(f"{path}, line {number}: {len(cells)} cells, the header has "
                            f"{len(header)} (a comma inside a cell needs the cell in quotes)")
            continue
        raw = {h: c.strip() for h, c in zip(header, cells)}
        row, errors = _check_row(raw, number)
        where = f"{path}, line {number} (id {raw['id'] or '?'})"
        problems += [f"{where}, column {column!r}: {message}" for column, message in errors]
        if row is not None:
            rows.append(row)
    problems += _check_links(rows, path)
    if problems:
        raise SuiteError(f"{len(problems)} problem(s) in the validation suite:\n  - "
                         + "\n  - ".join(problems))
    return Suite(tuple(rows), path)


def _check_row(raw: dict[str, str], number: int) -> tuple[Row | None, list[tuple[str, str]]]:
    errors: list[tuple[str, str]] = []

    def bad(column, message):
        errors.append((column, message))

    for column in ("id", "study"):
        if not _SLUG.match(raw[column]):
            bad(column, f"{raw[column]!r} is not a slug (letters, digits and _, starting lower-case)")
    for column, allowed in (("source", SOURCES), ("model", MODELS)):
        if raw[column] not in allowed:
            bad(column, f"{raw[column]!r} is not one of {', '.join(allowed)}")
    try:
        line = int(raw["line"])
        if line < 1:
            raise ValueError
    except ValueError:
        bad("line", f"{raw['line']!r} is not a line number of the thesis text")
        line = 0
    expressible = raw["expressible"]
    if expressible not in ("yes", "no"):
        bad("expressible", f"{expressible!r} is not yes or no")
    expressible = expressible == "yes"
    if not expressible and not raw["missing"]:
        bad("missing", "a row the model cannot express says what it lacks")
    config = raw["config"]
    if config not in CONFIGS and config not in PROPOSED_CONFIGS:
        bad("config", f"unknown configuration {config!r}; known: {', '.join(CONFIGS)}, and "
                      f"proposed: {', '.join(PROPOSED_CONFIGS)}")
    drive = _check_drive(raw["drive"], config, bad)
    changes = _check_changes(raw["changes"], expressible, bad)
    measure = None
    try:
        measure = parse_measure(raw["measure"])
    except MeasureError as exc:
        bad("measure", str(exc))
    if measure is not None:
        if raw["unit"] != measure.unit:
            bad("unit", f"{raw['unit']!r} is not the unit of the measure, {measure.unit!r}")
        if expressible and not measure.implemented:
            bad("measure", f"{measure.quantity} has no implementation: the row needs "
                           "expressible = no")
        if expressible and measure.needs == "record" and config in PROPOSED_CONFIGS \
                and config != "pedal_only":
            bad("config", f"{measure.text!r} reads a run, which configuration {config!r} "
                          "does not have")
        if expressible and not raw["drive"] and measure.needs != "params":
            bad("drive", f"{measure.text!r} reads a run: the row needs a drive")
    if raw["model"] in ("static", "both") and config in CONFIGS and expressible \
            and CONFIGS[config].static_mode is None:
        bad("model", f"the static model cannot represent configuration {config!r}; use "
                     "'dynamic'")
    if raw["model"] in ("dynamic", "both") and config in PROPOSED_CONFIGS and expressible:
        bad("model", f"configuration {config!r} is evaluated without a run: use 'static'")
    value = None
    if raw["value"]:
        try:
            value = float(raw["value"])
        except ValueError:
            bad("value", f"{raw['value']!r} is not a number")
    band = _check_band(raw["band"], raw["unit"], bad)
    if value is None and not raw["trend"] and band.kind != "bound":
        bad("value", "empty: a row without a value needs a trend or a bound band")
    if raw["trend"] not in ("", "+", "-"):
        bad("trend", f"{raw['trend']!r} is not +, - or empty")
    if bool(raw["trend"]) != bool(raw["baseline_id"]):
        bad("baseline_id", "a trend needs a baseline_id and a baseline_id needs a trend")
    flags = tuple(f for f in raw["flag"].split("|") if f) if raw["flag"] else ()
    for f in flags:
        if f not in FLAGS:
            bad("flag", f"{f!r} is not one of {', '.join(FLAGS)}")
    if flags and not raw["notes"]:
        bad("notes", "a flagged row gives the reason in its notes")
    if errors:
        return None, errors
    return Row(raw["id"], raw["study"], raw["section"], raw["figure"], line, raw["source"],
               raw["model"], config, drive, changes, measure, value, raw["unit"], band,
               raw["trend"], raw["baseline_id"], expressible, raw["missing"], flags,
               raw["notes"], number), errors


def _check_drive(text: str, config: str, bad) -> dict | None:
    if not text:
        return None
    try:
        drive = json.loads(text)
    except json.JSONDecodeError as exc:
        bad("drive", f"not JSON ({exc.msg} at character {exc.pos})")
        return None
    if not isinstance(drive, dict):
        bad("drive", "must be a JSON object")
        return None
    kinds = [k for k in ("force_ramp", "travel_ramp", "dead_weights") if k in drive]
    if len(kinds) != 1:
        bad("drive", "needs exactly one of force_ramp, travel_ramp or dead_weights")
        return None
    kind = kinds[0]
    if kind == "dead_weights":
        unknown = set(drive) - DEAD_WEIGHT_KEYS
        weights = drive["dead_weights"]
        if not (isinstance(weights, list) and weights
                and all(isinstance(w, (int, float)) and w > 0 for w in weights)):
            bad("drive", "dead_weights must be a list of positive pedal forces [N]")
    else:
        unknown = set(drive) - {kind} - DRIVE_COMMON
        spec = drive[kind]
        required, optional = DRIVE_KEYS[kind]
        if not isinstance(spec, dict):
            bad("drive", f"{kind} must be an object with {', '.join(sorted(required))}")
            return None
        lacking = required - set(spec)
        unknown |= set(spec) - required - optional
        if lacking:
            bad("drive", f"{kind} lacks {', '.join(sorted(lacking))}")
        for key, v in spec.items():
            if not isinstance(v, (int, float)) or v <= 0:
                bad("drive", f"{kind}.{key} must be a positive number, not {v!r}")
    for key in ("hold_s", "rest_s", "settle_s", "step_s"):
        if key in drive and (not isinstance(drive[key], (int, float)) or drive[key] < 0):
            bad("drive", f"{key} must be a number ≥ 0, not {drive[key]!r}")
    if unknown:
        bad("drive", f"unknown key(s) {', '.join(sorted(unknown))}")
    return drive


def parameter_set(changes: dict) -> BrakeSystem:
    """A row's parameter set: the preset its changes name (key ``preset``; the thesis car by
    default) with the other changes applied."""
    rest = {k: v for k, v in changes.items() if k != "preset"}
    return preset(changes.get("preset", "thesis_car")).with_values(rest)


def _check_changes(text: str, expressible: bool, bad) -> dict:
    if not text:
        return {}
    try:
        changes = json.loads(text)
    except json.JSONDecodeError as exc:
        bad("changes", f"not JSON ({exc.msg} at character {exc.pos})")
        return {}
    if not isinstance(changes, dict):
        bad("changes", "must be a JSON object of parameter path → value")
        return {}
    specs = field_specs()
    name = changes.get("preset", "thesis_car")
    if name not in PRESETS:
        bad("changes", f"unknown preset {name!r}; available: {', '.join(PRESETS)}")
        return changes
    unknown = [k for k in changes if k not in specs and k != "preset"]
    if unknown and expressible:
        bad("changes", f"unknown parameter path(s) {', '.join(unknown)}: a change that needs a "
                       "parameter brakecalc does not have yet belongs in a row with "
                       "expressible = no")
    if expressible and not unknown:
        try:
            parameter_set(changes)
        except BrakecalcError as exc:
            bad("changes", str(exc))
    return changes


def parse_band(text: str, unit: str) -> Band:
    """A band text of the suite (``±10 %``, ``±1.2 mm``, ``>= 210``) as a :class:`Band`.

    >>> parse_band("±1.2 mm", "mm").half_width(2.0), parse_band("±10 %", "bar").half_width(70.0)
    (1.2, 7.0)
    """
    problems: list[str] = []
    band = _check_band(text, unit, lambda column, message: problems.append(message))
    if problems:
        raise SuiteError(f"band {text!r}: {'; '.join(problems)}")
    return band


def _check_band(text: str, unit: str, bad) -> Band:
    if not text:
        return DEFAULT_BAND
    if m := _BAND_REL.match(text):
        return Band("relative", float(m.group(1)) / 100.0, text=text)
    if m := _BAND_BOUND.match(text):
        return Band("bound", float(m.group(2)), m.group(1), text=text)
    if m := _BAND_ABS.match(text):
        if m.group(2) != unit:
            bad("band", f"{text!r}: the band's unit {m.group(2)!r} is not the row's {unit!r}")
        return Band("absolute", float(m.group(1)), text=text)
    bad("band", f"{text!r} is not ±x %, ±x {unit} or a bound >= x, <= x, > x, < x")
    return DEFAULT_BAND


def _check_links(rows: list[Row], path: Path) -> list[str]:
    problems = []
    seen: dict[str, Row] = {}
    for r in rows:
        if r.id in seen:
            problems.append(f"{path}, line {r.line_in_file} (id {r.id}), column 'id': repeats "
                            f"the id of line {seen[r.id].line_in_file}")
        seen[r.id] = r
    for r in rows:
        if not r.baseline_id:
            continue
        base = seen.get(r.baseline_id)
        where = f"{path}, line {r.line_in_file} (id {r.id}), column 'baseline_id'"
        if base is None:
            problems.append(f"{where}: no row has the id {r.baseline_id!r}")
        elif base.study != r.study:
            problems.append(f"{where}: the baseline {r.baseline_id!r} belongs to study "
                            f"{base.study!r}, not {r.study!r}")
        elif base.measure.quantity != r.measure.quantity or base.unit != r.unit:
            problems.append(f"{where}: the baseline {r.baseline_id!r} reads "
                            f"{base.measure.text!r}, not the same quantity as {r.measure.text!r}")
    return problems
