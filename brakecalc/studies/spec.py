"""A design study's specification: read it from JSON or a workbook and validate it.

A spec (``"format": "brakecalc-study/1"``) says what to vary, how to sample it, which model to
run and what to read from each run::

    {"format": "brakecalc-study/1", "kind": "monte_carlo", "model": "static",
     "parameters": {"master_cylinder.bore": {"distribution": "normal", "tolerance": 0.02},
                    "booster.boost_ratio": {"min": 5.5, "max": 7.5}},
     "samples": 1000, "seed": 1, "outputs": ["pedal_force_N_at_0_9g"]}

:func:`parse_spec` checks every entry against the parameter set and says what, where and
what is allowed; :func:`read_spec` reads a ``.json`` file or an ``.xlsx`` workbook (sheet
``study``: key / value rows; sheet ``parameters``: one row per varied path). The fields of
each kind and their meaning are in the README (``brakecalc study``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from brakecalc.errors import InputFileError, ParameterError, shown
from brakecalc.params import field_specs, unknown_parameter_message

FORMAT = "brakecalc-study/1"
KINDS = ("sweep", "monte_carlo", "sensitivity", "lhs")
#: other names a spec may use for a kind
KIND_ALIASES = {"grid": "sweep"}
MODELS = ("static", "dynamic")
DISTRIBUTIONS = ("normal", "uniform")
#: most runs one study may ask for (a full grid multiplies quickly)
MAX_RUNS = 10_000_000
#: points of a {"min", "max"} range without "n", in a sweep or sensitivity study
DEFAULT_RANGE_POINTS = 5
#: a normal distribution's tolerance is this many standard deviations (a ±3σ band)
TOLERANCE_SIGMAS = 3.0
SPEC_KEYS = ("format", "name", "description", "kind", "model", "config", "mode", "drive",
             "changes", "parameters", "samples", "seed", "outputs")
NUMERIC_KINDS = ("float", "int", "optional_float")


@dataclass(frozen=True)
class ParameterRange:
    """How one parameter (``group.field``, engineering unit) is varied.

    Exactly one of: ``values`` (a list), ``low``/``high`` (with ``n`` points for a sweep), or
    ``distribution`` with ``tolerance`` (share of the nominal value: ±tolerance for uniform,
    ±3σ for normal).
    """

    path: str
    values: tuple[float, ...] | None = None
    low: float | None = None
    high: float | None = None
    n: int | None = None
    distribution: str | None = None
    tolerance: float | None = None

    @property
    def unit(self) -> str:
        return field_specs()[self.path].unit

    def to_dict(self) -> dict:
        if self.values is not None:
            return {"values": list(self.values)}
        if self.distribution is not None:
            return {"distribution": self.distribution, "tolerance": self.tolerance}
        out = {"min": self.low, "max": self.high}
        return out if self.n is None else {**out, "n": self.n}


@dataclass(frozen=True)
class StudySpec:
    """A validated study specification (see the module doc)."""

    kind: str
    model: str
    parameters: tuple[ParameterRange, ...]
    outputs: tuple[str, ...]
    samples: int | None = None
    seed: int = 0
    config: str = "full"
    mode: str = "normal"
    drive: dict | None = None
    name: str = "study"
    #: fixed changes of the nominal set before anything is varied (path → value)
    changes: dict = field(default_factory=dict)
    description: str = ""
    where: str = field(default="", compare=False)

    @property
    def paths(self) -> tuple[str, ...]:
        return tuple(p.path for p in self.parameters)

    def to_dict(self) -> dict:
        """The spec as the JSON document it can be read back from."""
        doc = {"format": FORMAT, "name": self.name, "kind": self.kind, "model": self.model,
               "changes": dict(self.changes),
               "parameters": {p.path: p.to_dict() for p in self.parameters},
               "seed": self.seed, "outputs": list(self.outputs)}
        if self.samples is not None:
            doc["samples"] = self.samples
        if self.description:
            doc["description"] = self.description
        if self.model == "dynamic":
            doc["config"], doc["drive"] = self.config, self.drive
        elif self.mode != "normal":
            doc["mode"] = self.mode
        return doc


def _fail(where: str, message: str) -> ParameterError:
    return ParameterError(f"{where}: {message}" if where else message)


def _number(value: Any, what: str, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise _fail(where, f"{what} must be a finite number, not {shown(value)}")
    return float(value)


def _integer(value: Any, what: str, where: str, low: int, high: int) -> int:
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise _fail(where, f"{what} must be a whole number from {low} to {high}, "
                           f"not {shown(value)}")
    return value


def _in_range(path: str, value: float, what: str, where: str) -> None:
    spec = field_specs()[path]
    if (spec.ge is not None and value < spec.ge) or (spec.le is not None and value > spec.le):
        raise _fail(where, f"parameters.{path}: {what} {value:g} {spec.unit} is outside the "
                           f"allowed range {spec.allowed}")
    if spec.kind == "int" and not float(value).is_integer():
        raise _fail(where, f"parameters.{path}: {what} {value:g} must be a whole number")


def parse_range(path: str, entry: Any, kind: str, where: str = "") -> ParameterRange:
    """One ``parameters.<path>`` entry, validated against the parameter's field."""
    specs = field_specs()
    if path not in specs:
        raise _fail(where, f"parameters: {unknown_parameter_message(path)}")
    if specs[path].kind not in NUMERIC_KINDS:
        raise _fail(where, f"parameters.{path} is not a number (it is a {specs[path].kind} "
                           f"field); a study varies numeric parameters only")
    here = f"parameters.{path}"
    if not isinstance(entry, dict):
        raise _fail(where, f"{here} must be an object such as {{\"values\": [...]}}, "
                           f"{{\"min\": .., \"max\": .., \"n\": ..}} or {{\"distribution\": "
                           f"\"normal\", \"tolerance\": 0.02}}, not {shown(entry)}")
    unknown = sorted(set(entry) - {"values", "min", "max", "n", "distribution", "tolerance"})
    if unknown:
        raise _fail(where, f"{here}: unknown key {unknown[0]!r}; allowed: values, min, max, n, "
                           f"distribution, tolerance")
    forms = [f for f, keys in (("values", ("values",)), ("range", ("min", "max", "n")),
                               ("distribution", ("distribution", "tolerance")))
             if any(k in entry for k in keys)]
    if len(forms) != 1:
        raise _fail(where, f"{here} needs exactly one of 'values', 'min'/'max' or "
                           f"'distribution'{'' if not forms else ', not ' + ' and '.join(forms)}")
    if forms[0] == "values":
        values = entry["values"]
        if not isinstance(values, list) or not values:
            raise _fail(where, f"{here}.values must be a non-empty list of numbers")
        numbers = tuple(_number(v, f"{here}.values[{i}]", where) for i, v in enumerate(values))
        for v in numbers:
            _in_range(path, v, "value", where)
        return ParameterRange(path, values=numbers)
    if forms[0] == "range":
        if "min" not in entry or "max" not in entry:
            raise _fail(where, f"{here} needs both 'min' and 'max'")
        low, high = (_number(entry[k], f"{here}.{k}", where) for k in ("min", "max"))
        if not low < high:
            raise _fail(where, f"{here}: min ({low:g}) must be below max ({high:g})")
        _in_range(path, low, "min", where)
        _in_range(path, high, "max", where)
        n = entry.get("n")
        if n is not None:
            n = _integer(n, f"{here}.n", where, 2, 10_000)
        elif kind in ("monte_carlo", "lhs"):
            n = None  # sampled uniformly between min and max
        else:
            n = DEFAULT_RANGE_POINTS
        return ParameterRange(path, low=low, high=high, n=n)
    distribution = entry.get("distribution", "uniform")
    if distribution not in DISTRIBUTIONS:
        raise _fail(where, f"{here}.distribution must be one of {', '.join(DISTRIBUTIONS)}, "
                           f"not {shown(distribution)}")
    if kind == "sweep":
        raise _fail(where, f"{here}: a sweep needs 'values' or 'min'/'max'/'n', not a "
                           f"distribution (use kind monte_carlo or lhs to sample one)")
    tolerance = entry.get("tolerance")
    if tolerance is None:
        tolerance = default_tolerance(path)
        if tolerance is None:
            raise _fail(where, f"{here}: no tolerance is known for this parameter; give "
                               f"'tolerance' as a share of the nominal value (0.05 = ±5 %)")
    tolerance = _number(tolerance, f"{here}.tolerance", where)
    if not 0 < tolerance < 1:
        raise _fail(where, f"{here}.tolerance must be a share between 0 and 1 "
                           f"(0.05 = ±5 %), not {tolerance:g}")
    return ParameterRange(path, distribution=distribution, tolerance=tolerance)


def default_tolerance(path: str) -> float | None:
    """The tolerance a calibration allows a parameter, as a share of its value, where one is
    set: the refit band of the diagnosis catalogue (``brakecalc.effects`` base parameters)."""
    from brakecalc.effects import CATALOGUE

    bands = [b.rel_bound for e in CATALOGUE.values() for b in e.base if b.path == path]
    return min(bands) if bands else None


def parse_spec(doc: Any, where: str = "") -> StudySpec:
    """Validate a spec document (a dict, as JSON gives it) into a :class:`StudySpec`."""
    from brakecalc.configs import CONFIGS
    from brakecalc.static import MODES

    if not isinstance(doc, dict):
        raise _fail(where, "a study spec must be a JSON object")
    if doc.get("format") != FORMAT:
        raise _fail(where, f"'format' must be {FORMAT!r}, not {shown(doc.get('format'))}")
    unknown = sorted(set(doc) - set(SPEC_KEYS))
    if unknown:
        raise _fail(where, f"unknown key {unknown[0]!r}; allowed: {', '.join(SPEC_KEYS)}")
    kind = KIND_ALIASES.get(doc.get("kind"), doc.get("kind"))
    if kind not in KINDS:
        raise _fail(where, f"'kind' must be one of {', '.join(KINDS)} (or 'grid' for sweep), "
                           f"not {shown(doc.get('kind'))}")
    model = doc.get("model", "static")
    if model not in MODELS:
        raise _fail(where, f"'model' must be one of {', '.join(MODELS)}, not {shown(model)}")
    params = doc.get("parameters")
    if not isinstance(params, dict) or not params:
        raise _fail(where, "'parameters' must be an object with at least one parameter path, "
                           "e.g. {\"master_cylinder.bore\": {\"values\": [19.05, 20.64, 22.22]}}")
    ranges = tuple(parse_range(str(path), entry, kind, where) for path, entry in params.items())
    samples = doc.get("samples")
    if kind in ("monte_carlo", "lhs"):
        if samples is None:
            raise _fail(where, f"a {kind} study needs 'samples' (the number of runs)")
        samples = _integer(samples, "'samples'", where, 1, MAX_RUNS)
    elif samples is not None:
        raise _fail(where, f"'samples' belongs to monte_carlo and lhs studies; a {kind} study's "
                           f"runs follow from its parameter values")
    seed = _integer(doc.get("seed", 0), "'seed'", where, 0, 2 ** 63 - 1)
    from brakecalc.studies.outputs import check_outputs, default_outputs

    outputs = doc.get("outputs")
    if outputs is None:
        outputs = default_outputs(model)
    if isinstance(outputs, str):
        outputs = [outputs]
    if not isinstance(outputs, list) or not outputs or not all(isinstance(o, str) for o in outputs):
        raise _fail(where, "'outputs' must be a non-empty list of output names")
    check_outputs(model, outputs, where)
    config, mode, drive = "full", "normal", None
    if model == "dynamic":
        config = doc.get("config", "full")
        if config not in CONFIGS:
            raise _fail(where, f"'config' must be one of {', '.join(CONFIGS)}, not {shown(config)}")
        drive = doc.get("drive")
        parse_drive(drive, where)
        if "mode" in doc:
            raise _fail(where, "'mode' belongs to static studies; a dynamic study's degraded "
                               "modes are configurations (booster_failed, circuit_failed)")
    else:
        mode = doc.get("mode", "normal")
        if mode not in MODES:
            raise _fail(where, f"'mode' must be one of {', '.join(MODES)}, not {shown(mode)}")
        for key in ("config", "drive"):
            if key in doc:
                raise _fail(where, f"'{key}' belongs to dynamic studies (\"model\": \"dynamic\")")
    name, description = doc.get("name", "study"), doc.get("description", "")
    for key, text in (("name", name), ("description", description)):
        if not isinstance(text, str):
            raise _fail(where, f"'{key}' must be text, not {shown(text)}")
    changes = doc.get("changes", {})
    if not isinstance(changes, dict):
        raise _fail(where, "'changes' must be an object of parameter path → value, e.g. "
                           "{\"master_cylinder.type\": \"standard_tandem\"}")
    for path in changes:
        if path not in field_specs():
            raise _fail(where, f"changes: {unknown_parameter_message(path)}")
        if path in params:
            raise _fail(where, f"changes.{path}: the parameter is also varied; give it in "
                               f"one place")
    spec = StudySpec(kind, model, ranges, tuple(dict.fromkeys(outputs)), samples, seed, config,
                     mode, drive, name, dict(changes), description, where)
    from brakecalc.studies.sampling import run_count

    n = run_count(spec)
    if n > MAX_RUNS:
        raise _fail(where, f"the study asks for {n:,} runs; at most {MAX_RUNS:,} are allowed "
                           f"(use fewer values, or kind lhs / monte_carlo with 'samples')")
    return spec


DRIVE_FORMS = ('{"force_ramp": {"peak_N": 150, "rate_N_per_s": 100}, "hold_s": 0.5} or '
               '{"travel_ramp": {"peak_mm": 40, "speed_mm_per_s": 50}, "hold_s": 1}')


def parse_drive(drive: Any, where: str = ""):
    """The dynamic model's drive of a spec's ``drive`` entry (a force or travel ramp)."""
    from brakecalc.dynamic import inputs

    if not isinstance(drive, dict):
        raise _fail(where, f"a dynamic study needs 'drive', e.g. {DRIVE_FORMS}")
    unknown = sorted(set(drive) - {"force_ramp", "travel_ramp", "hold_s", "rest_s"})
    ramps = [k for k in ("force_ramp", "travel_ramp") if k in drive]
    if unknown or len(ramps) != 1:
        raise _fail(where, f"'drive' needs exactly one of force_ramp, travel_ramp (with hold_s, "
                           f"rest_s), e.g. {DRIVE_FORMS}")
    hold = _number(drive.get("hold_s", 1.0), "drive.hold_s", where)
    rest = _number(drive.get("rest_s", 0.5), "drive.rest_s", where)
    ramp = drive[ramps[0]]
    keys = {"force_ramp": ("peak_N", "rate_N_per_s", "release_rate_N_per_s"),
            "travel_ramp": ("peak_mm", "speed_mm_per_s", "release_speed_mm_per_s")}[ramps[0]]
    if not isinstance(ramp, dict) or set(ramp) - set(keys) or not set(keys[:2]) <= set(ramp):
        raise _fail(where, f"drive.{ramps[0]} needs {keys[0]} and {keys[1]} (optional "
                           f"{keys[2]}), e.g. {DRIVE_FORMS}")
    values = [None if ramp.get(k) is None else _number(ramp[k], f"drive.{ramps[0]}.{k}", where)
              for k in keys]
    make = inputs.force_ramp if ramps[0] == "force_ramp" else inputs.travel_ramp
    try:
        return make(values[0], values[1], hold, values[2], rest)
    except ParameterError as exc:
        raise _fail(where, f"drive: {exc}") from None


def nominal_params(spec: StudySpec, params):
    """The nominal parameter set of a study: ``params`` with the spec's ``changes``."""
    if not spec.changes:
        return params
    try:
        return params.with_values(spec.changes)
    except ParameterError as exc:
        raise _fail(spec.where, f"changes: {exc}") from None


def read_spec(path) -> StudySpec:
    """Read and validate a study spec from a ``.json`` file or an ``.xlsx`` workbook."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".json":
        from brakecalc.fileio.params_io import load_json_document

        return parse_spec(load_json_document(path, "a study spec"), str(path))
    if suffix == ".xlsx":
        return parse_spec(_workbook_document(path), str(path))
    raise InputFileError(f"cannot read a study spec from {str(path)!r}: use a .json file or an "
                         f".xlsx workbook")


#: columns of a spec workbook's ``parameters`` sheet
SHEET_COLUMNS = ("path", "values", "min", "max", "n", "distribution", "tolerance")


def _workbook_document(path: Path) -> dict:
    """A spec workbook as the JSON document it stands for.

    Sheet ``study``: rows of key (column A) and value (column B); ``outputs`` is a comma-
    separated list, ``drive`` a JSON object. Sheet ``parameters``: a header row with
    :data:`SHEET_COLUMNS`, then one row per parameter; ``values`` is comma-separated.
    """
    from brakecalc.fileio.excel import cell_ref, open_workbook_readonly, sheet_rows

    wb = open_workbook_readonly(path)
    try:
        for sheet in ("study", "parameters"):
            if sheet not in wb.sheetnames:
                raise InputFileError(f"{path}: a study workbook needs the sheets 'study' and "
                                     f"'parameters'; sheet {sheet!r} is missing")
        doc: dict[str, Any] = {}
        for i, row in sheet_rows(wb["study"], path, max_col=2):
            if not row or row[0] in (None, ""):
                continue
            key, value = str(row[0]).strip(), row[1] if len(row) > 1 else None
            where = cell_ref("study", i, 2)
            if key == "outputs" and isinstance(value, str):
                value = [v.strip() for v in value.split(",") if v.strip()]
            elif key == "drive" and isinstance(value, str):
                try:
                    value = json.loads(value)
                except json.JSONDecodeError as exc:
                    raise InputFileError(f"{path}: {where}: drive is not a JSON object "
                                         f"({exc.msg})") from None
            doc[key] = value
        rows = [row for _, row in sheet_rows(wb["parameters"], path,
                                              max_col=len(SHEET_COLUMNS))]
    finally:
        wb.close()
    if not rows or [str(c).strip() if c is not None else "" for c in rows[0][:1]] != ["path"]:
        raise InputFileError(f"{path}: sheet 'parameters' must start with the header row "
                             f"{', '.join(SHEET_COLUMNS)}")
    header = [str(c).strip() if c is not None else "" for c in rows[0]]
    parameters: dict[str, dict] = {}
    for i, row in enumerate(rows[1:], start=2):
        cells = dict(zip(header, row))
        if cells.get("path") in (None, ""):
            continue
        entry: dict[str, Any] = {}
        for key in SHEET_COLUMNS[1:]:
            value = cells.get(key)
            if value in (None, ""):
                continue
            if key == "values" and isinstance(value, str):
                try:
                    value = [float(v) for v in value.split(",") if v.strip()]
                except ValueError:
                    raise InputFileError(f"{path}: parameters!row {i}: values must be numbers "
                                         f"separated by commas, not {shown(value)}") from None
            elif key == "values":
                value = [value]
            entry[key] = value
        parameters[str(cells["path"]).strip()] = entry
    doc["parameters"] = parameters
    return doc
