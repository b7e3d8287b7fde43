"""Run the validation suite: each expressible row through the model it names.

For each row :func:`run` builds the parameter set (:func:`~brakecalc.validation.suite.parameter_set`: a preset, the thesis car unless the changes name another, with the changes; the
effects as the default set has them), runs the model the row names on its configuration and
drive — the dynamic model through :func:`brakecalc.dynamic.simulate`, the static one through
:class:`brakecalc.static.StaticModel` (its characteristic as an apply-only record), a
component row from the parameter set alone — reads the row's measure and compares it with the
thesis's value, band and trend. Runs are shared by the rows that need the same one, and run on
the local cores (threads: the dynamic model's compiled kernels release the GIL).
:mod:`brakecalc.validation.counts` makes the result's tables and counts.

>>> from brakecalc.validation import run
>>> result = run(ids=["pad_stiffness_front"])        # doctest: +SKIP
>>> result.to_frame()[["id", "value", "model_value", "deviation_percent"]]  # doctest: +SKIP
"""

from __future__ import annotations

import json
import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from typing import Callable, Iterable

import numpy as np
import pandas as pd

from brakecalc import static
from brakecalc.configs import CONFIGS
from brakecalc.dynamic import inputs, simulate
from brakecalc.errors import BrakecalcError
from brakecalc.jsonable import clean
from brakecalc.params import BrakeSystem
from brakecalc.validation.measures import Record
from brakecalc.validation.suite import (SOURCES, Row, Suite, SuiteError, load_suite,
                                      parameter_set)

JSON_FORMAT = "brakecalc-validate/1"
#: points of the static characteristic a static row reads [-]
STATIC_POINTS = 2001
#: pedal force range of the static characteristic for a travel-controlled drive [N]
STATIC_FORCE_MAX_N = 1500.0
#: dead weights: each is put on over this time [s] and left to settle this long [s]
DEAD_WEIGHT_STEP_S = 1.0
DEAD_WEIGHT_SETTLE_S = 5.0
#: a model change below this share of the baseline's value counts as no change (trend 0)
TREND_NO_CHANGE = 1e-3
#: most threads running the suite's simulations when the caller does not say [-]
MAX_DEFAULT_WORKERS = 8


def default_workers() -> int:
    """The local cores (at most :data:`MAX_DEFAULT_WORKERS`): the runs are independent
    simulations, and the dynamic model's compiled kernels release the GIL. One without numba,
    whose pure-Python kernels hold it."""
    from brakecalc.dynamic._kernels import HAVE_NUMBA

    if not HAVE_NUMBA:
        return 1
    return max(1, min(os.cpu_count() or 1, MAX_DEFAULT_WORKERS))


def make_drive(spec: dict) -> inputs.Drive:
    """The dynamic model's drive for a row's ``drive`` JSON (pedal side)."""
    hold, rest = spec.get("hold_s", 1.0), spec.get("rest_s", 0.5)
    if "force_ramp" in spec:
        f = spec["force_ramp"]
        return inputs.force_ramp(f["peak_N"], f["rate_N_per_s"], hold,
                                 f.get("release_rate_N_per_s"), rest)
    if "travel_ramp" in spec:
        t = spec["travel_ramp"]
        return inputs.travel_ramp(t["peak_mm"], t["speed_mm_per_s"], hold,
                                  t.get("release_speed_mm_per_s"), rest)
    weights = list(spec["dead_weights"])
    step, settle = spec.get("step_s", DEAD_WEIGHT_STEP_S), spec.get("settle_s",
                                                                     DEAD_WEIGHT_SETTLE_S)
    levels = weights + weights[-2::-1] + [0.0]  # on one by one, then off again
    times, forces, t = [0.0], [0.0], 0.0
    for level in levels:
        t += step
        times.append(t)
        forces.append(level)
        t += settle
        times.append(t)
        forces.append(level)
    return inputs.from_table(times, forces, "force",
                             f"dead weights {', '.join(f'{w:g}' for w in weights)} N")


def drive_peak_force(spec: dict) -> float | None:
    """The largest pedal force a force drive asks for [N] (None for a travel drive)."""
    if "force_ramp" in spec:
        return float(spec["force_ramp"]["peak_N"])
    if "dead_weights" in spec:
        return float(max(spec["dead_weights"]))
    return None


def dynamic_record(params: BrakeSystem, config: str, spec: dict) -> Record:
    """A dynamic-model run as a record."""
    drive = make_drive(spec)
    frame = simulate(params, config, drive).to_frame()
    return Record(frame, "pedal_travel_mm" if drive.kind == "travel" else "pedal_force_N")


def static_record(params: BrakeSystem, config: str, spec: dict | None) -> Record:
    """The static characteristic in the configuration's static mode as an apply-only record.

    The static model has one line pressure: every pressure channel carries it. A travel drive
    cuts the characteristic at its peak travel.
    """
    model = static.StaticModel(params, CONFIGS[config].static_mode)
    peak = drive_peak_force(spec or {}) or STATIC_FORCE_MAX_N
    F = np.linspace(0.0, peak, STATIC_POINTS)
    p = model.pressure(F)
    S = model.travel(p)
    F_in = np.maximum(model.L_p * (F - static.spring_force(model.F_ps0, model.k_ps, S)), 0.0)
    frame = pd.DataFrame({"time_s": np.linspace(0.0, 1.0, STATIC_POINTS),
                          "pedal_force_N": F, "pedal_travel_mm": S * 1e3,
                          "pushrod_force_N": F_in,
                          **{c: p / static.BAR for c in ("pressure_primary_bar",
                                                         "pressure_secondary_bar",
                                                         "pressure_front_bar",
                                                         "pressure_rear_bar")},
                          "deceleration_mps2": model.deceleration(p)})
    if spec and "travel_ramp" in spec:
        frame = frame[frame["pedal_travel_mm"] <= spec["travel_ramp"]["peak_mm"]]
    return Record(frame.reset_index(drop=True), "pedal_force_N")


def pedal_record(params: BrakeSystem, spec: dict) -> Record:
    """The pedal test rig (thesis 4.3): the pedal on a load cell, so it barely moves and its
    return spring holds its preload: pushrod force = L_p (F − F_ps0)."""
    drive = make_drive(spec)
    F = drive.value
    F_in = np.maximum(params.pedal.effective_ratio * (F - params.pedal.return_spring_preload), 0)
    frame = pd.DataFrame({"time_s": drive.time, "pedal_force_N": F, "pushrod_force_N": F_in,
                          "pedal_travel_mm": np.zeros_like(F)})
    return Record(frame, "pedal_force_N")


@dataclass
class RowResult:
    """One suite row with what the model gives for it."""

    id: str
    study: str
    source: str
    model: str
    config: str
    measure: str
    value: float | None
    unit: str
    band: str
    expressible: bool
    flag: str
    trend: str
    baseline_id: str
    static_value: float | None = None
    dynamic_value: float | None = None
    model_value: float | None = None
    deviation_percent: float | None = None
    within_band: bool | None = None
    static_within_band: bool | None = None
    trend_model: str = ""
    trend_right: bool | None = None
    status: str = ""  # "evaluated", "not expressible", "not reached", "run failed: ..."
    missing: str = ""
    section: str = ""
    figure: str = ""
    #: the parameter changes the row's study made: path → value in the parameter's unit
    changes: dict = field(default_factory=dict)


@dataclass
class ValidationResult:
    """The suite's rows with the model's values: :meth:`to_frame`, :meth:`summary`."""

    rows: list[RowResult]
    notes: list[str] = field(default_factory=list)
    #: (row id, "static" or "dynamic") → the record the row's value was read from
    records: dict[tuple[str, str], Record] = field(default_factory=dict, repr=False)
    #: wall-clock time of :func:`run` [s]
    wall_time_s: float | None = None

    def to_frame(self) -> pd.DataFrame:
        """One row per suite row: thesis value, model value(s), deviation, band, trend."""
        return pd.DataFrame([asdict(r) for r in self.rows])

    def summary(self) -> dict:
        """Counts: rows by source, expressible or not, within band (by source, and measured
        within ±10 %), trends right and wrong."""
        rows = self.rows
        n_src = {s: sum(r.source == s for r in rows) for s in SOURCES}
        expressible = [r for r in rows if r.expressible]
        evaluated = [r for r in expressible if r.model_value is not None]

        def within_10(selection):
            valued = [r for r in selection if r.value not in (None, 0.0)]
            with_value = [r for r in valued if r.model_value is not None]
            k = sum(abs(r.deviation_percent) <= 10.0 for r in with_value)
            return {"n": len(with_value), "within": k,
                    "share": round(k / len(with_value), 3) if with_value else None,
                    "not_evaluated": len(valued) - len(with_value)}

        measured = [r for r in rows if r.source == "measured"]
        banded = {}
        for s in SOURCES:
            sel = [r for r in rows if r.source == s and r.within_band is not None]
            banded[s] = {"n": len(sel), "within": sum(r.within_band for r in sel)}
        trends = [r for r in rows if r.trend]
        trend_counts = {"right": sum(r.trend_right is True for r in trends),
                        "wrong": sum(r.trend_right is False for r in trends),
                        "not_evaluated": sum(r.trend_right is None for r in trends)}
        trend_wrong_by_source = {s: sum(r.trend_right is False for r in trends if r.source == s)
                                 for s in SOURCES}
        studies = list(dict.fromkeys(r.study for r in rows))
        dark = [s for s in studies if not any(r.expressible for r in rows if r.study == s)]
        both = [r for r in rows if r.model == "both" and r.static_within_band is not None]
        flagged = {}
        for r in rows:
            for f in filter(None, r.flag.split("|")):
                flagged[f] = flagged.get(f, 0) + 1
        return {
            "rows": len(rows),
            "rows_by_source": n_src,
            "studies": len(studies),
            "expressible": {"yes": len(expressible), "no": len(rows) - len(expressible)},
            "expressible_by_source": {s: sum(r.expressible for r in rows if r.source == s)
                                      for s in SOURCES},
            "studies_not_expressible": dark,
            "evaluated": len(evaluated),
            "not_reached_or_failed": len(expressible) - len(evaluated),
            "measured_within_10_percent": within_10(measured),
            "measured_within_10_percent_unflagged": within_10([r for r in measured
                                                               if not r.flag]),
            "within_band_by_source": banded,
            "static_within_band_of_both_rows": {"n": len(both),
                                                "within": sum(r.static_within_band
                                                              for r in both)},
            "trends": trend_counts,
            "trends_wrong_by_source": trend_wrong_by_source,
            "flagged": flagged,
        }

    def to_dict(self) -> dict:
        """JSON-ready: summary and rows."""
        from brakecalc.validation import counts

        return {"format": JSON_FORMAT, "summary": clean(self.summary()),
                "by_kind": clean(counts.kind_table(self).to_dict(orient="records")),
                "by_chapter": clean(counts.chapter_table(self).to_dict(orient="records")),
                "trend_changes": clean(counts.change_table(self).to_dict(orient="records")),
                "study_changes": clean(counts.study_change_table(self).to_dict(
                    orient="records")),
                "rows": [{**clean(asdict(r)), "verdict": counts.verdict(r)} for r in self.rows],
                "wall_time_s": clean(self.wall_time_s), "notes": self.notes}


def _key(*parts) -> str:
    return json.dumps(parts, sort_keys=True)


class _Runs:
    """Parameter sets and runs, each built once and shared by the rows that need it."""

    def __init__(self):
        self.params: dict[str, BrakeSystem] = {}
        self.records: dict[str, Record | Exception] = {}

    def param_set(self, changes: dict) -> BrakeSystem:
        key = _key(changes)
        if key not in self.params:
            self.params[key] = parameter_set(changes)
        return self.params[key]

    @staticmethod
    def key(kind: str, row: Row) -> str:
        # the pedal rig has one record whatever model a row names
        kind = "pedal" if row.config == "pedal_only" else kind
        return _key(kind, row.config, row.drive, row.changes)

    def _make(self, kind: str, row: Row, params: BrakeSystem) -> Record | Exception:
        try:
            if row.config == "pedal_only":
                return pedal_record(params, row.drive)
            if kind == "dynamic":
                return dynamic_record(params, row.config, row.drive)
            return static_record(params, row.config, row.drive)
        except BrakecalcError as exc:
            return exc

    def prefetch(self, jobs: list[tuple[str, Row]], workers: int,
                 done: Callable[[str], None] | None = None) -> None:
        """Make the records of ``(kind, row)`` jobs not made yet, on ``workers`` threads.

        A dynamic run goes first and alone, so that the dynamic model's kernels are loaded (or
        compiled) once before the threads share them. A fault in a run stops the others not
        yet started and is raised.
        """
        todo = {}
        for kind, row in jobs:
            key = self.key(kind, row)
            if key not in self.records and key not in todo:
                todo[key] = ("pedal" if row.config == "pedal_only" else kind, row,
                             self.param_set(row.changes))
        # a dynamic run first (sorted is stable), so that it is the one that goes alone
        items = sorted(todo.items(), key=lambda item: item[1][0] != "dynamic")

        def make(item):
            key, (kind, row, params) = item
            return key, kind, row, self._make(kind, row, params)

        def keep(made) -> None:
            for key, kind, row, record in made:
                self.records[key] = record
                if done:
                    done(f"{kind} run in {row.config} for {row.id}")

        keep(map(make, items[:1]))
        if workers <= 1:
            keep(map(make, items[1:]))
            return
        pool = ThreadPoolExecutor(max_workers=workers)
        try:
            keep(pool.map(make, items[1:]))
        except BaseException:  # Ctrl-C, a fault: the runs not started are not waited for
            pool.shutdown(wait=True, cancel_futures=True)
            raise
        pool.shutdown()

    def record(self, kind: str, row: Row, params: BrakeSystem) -> Record:
        key = self.key(kind, row)
        if key not in self.records:
            self.records[key] = self._make(kind, row, params)
        found = self.records[key]
        if isinstance(found, Exception):
            raise found
        return found


def _kinds(row: Row) -> list[str]:
    """The models a row names: ``static``, ``dynamic`` or both."""
    return ["static", "dynamic"] if row.model == "both" else [row.model]


def _evaluate(row: Row, kind: str, runs: _Runs, kept: dict) -> float | None:
    params = runs.param_set(row.changes)
    if row.measure.needs == "params":
        return row.measure.evaluate(params=params)
    record = runs.record(kind, row, params)
    kept[(row.id, kind)] = record
    return row.measure.evaluate(record, params)


def run(suite: Suite | None = None, ids: Iterable[str] | None = None,
        studies: Iterable[str] | None = None,
        progress: Callable[[int, int, str], None] | None = None,
        sources: Iterable[str] | None = None, workers: int | None = None) -> ValidationResult:
    """Evaluate the suite (default: the thesis suite) against the models.

    Parameters
    ----------
    suite : Suite, optional
        From :func:`brakecalc.validation.load_suite`.
    ids, studies, sources : iterable of str, optional
        Only these rows, the rows of these studies, the rows of these kinds (``measured``,
        ``amesim``, ...); a trend's baseline is run with it.
    progress : callable, optional
        ``progress(done, total, row_id)`` after each simulation and each row.
    workers : int, optional
        Threads running the simulations (default :func:`default_workers`); the result does
        not depend on it.

    Returns
    -------
    ValidationResult
    """
    import time

    t0 = time.perf_counter()
    suite = suite or load_suite()
    by_id = suite.by_id()
    ids = None if ids is None else set(ids)
    studies = None if studies is None else set(studies)
    sources = None if sources is None else set(sources)
    unknown = sorted(sources - set(SOURCES)) if sources else []
    if unknown:
        raise SuiteError(f"unknown kind(s) {', '.join(unknown)}: the kinds are "
                         f"{', '.join(SOURCES)}")
    unknown = sorted(studies - set(suite.studies())) if studies else []
    if unknown:
        raise SuiteError(f"unknown study(ies) {', '.join(unknown)}: the studies are "
                         f"{', '.join(suite.studies())}")
    unknown = sorted(ids - set(by_id)) if ids else []
    if unknown:
        raise SuiteError(f"unknown row id(s) {', '.join(unknown)}")
    wanted = {r.id for r in suite if (ids is None or r.id in ids)
              and (studies is None or r.study in studies)
              and (sources is None or r.source in sources)}
    frontier = set(wanted)
    while frontier:  # the baselines the chosen trends are taken against, transitively
        frontier = {by_id[i].baseline_id for i in frontier if by_id[i].baseline_id} - wanted
        wanted |= frontier
    chosen = [r for r in suite if r.id in wanted]
    runs = _Runs()
    jobs = [(kind, row) for row in chosen if row.expressible and row.measure.needs != "params"
            for kind in _kinds(row)]
    n_runs = len({runs.key(kind, row) for kind, row in jobs})
    total = n_runs + len(chosen)
    count = [0]

    def tick(label: str) -> None:
        count[0] += 1
        if progress:
            progress(count[0], total, label)

    runs.prefetch(jobs, default_workers() if workers is None else workers, tick)
    results: dict[str, RowResult] = {}
    kept: dict[tuple[str, str], Record] = {}
    for row in chosen:
        results[row.id] = _row_result(row, runs, kept)
        tick(row.id)
    for row in chosen:
        if row.trend and row.baseline_id in results:
            _judge_trend(results[row.id], results[row.baseline_id])
    return ValidationResult([results[r.id] for r in chosen], records=kept,
                            wall_time_s=time.perf_counter() - t0)


def _blank(row: Row, status: str) -> RowResult:
    return RowResult(row.id, row.study, row.source, row.model, row.config, row.measure.text,
                     row.value, row.unit, row.band.text, row.expressible, row.flag, row.trend,
                     row.baseline_id, missing=row.missing, section=row.section,
                     figure=row.figure, status=status, changes=dict(row.changes))


def unevaluated(suite: Suite | None = None) -> ValidationResult:
    """The suite's rows with the thesis's values and no model values (status ``not run``, or
    ``not expressible``): what a page shows before the suite has run."""
    suite = suite or load_suite()
    return ValidationResult([_blank(r, "not run" if r.expressible else "not expressible")
                             for r in suite])


def _row_result(row: Row, runs: _Runs, kept: dict) -> RowResult:
    out = _blank(row, "")
    if not row.expressible:
        out.status = "not expressible"
        return out
    kinds = _kinds(row)
    # a row read from the parameter set alone (or the pedal rig) has one value for every model
    once = row.measure.needs == "params" or row.config == "pedal_only"
    problems = []
    for kind in kinds:
        try:
            value = _evaluate(row, "static" if once else kind, runs, kept)
        except BrakecalcError as exc:
            problems.append(f"{kind} run failed: {exc}")
            continue
        if value is None or not math.isfinite(value):
            problems.append(f"{kind}: not reached")
            continue
        setattr(out, f"{kind}_value", float(value))
    out.model_value = out.dynamic_value if "dynamic" in kinds else out.static_value
    if out.model_value is not None:
        if row.value not in (None, 0.0):
            out.deviation_percent = 100.0 * (out.model_value - row.value) / abs(row.value)
        out.within_band = row.band.contains(out.model_value, row.value)
    if row.model == "both" and out.static_value is not None:
        out.static_within_band = row.band.contains(out.static_value, row.value)
    out.status = "evaluated" if out.model_value is not None else "; ".join(problems)
    if problems and out.model_value is not None:
        out.status += " (" + "; ".join(problems) + ")"
    return out


def _judge_trend(row: RowResult, base: RowResult) -> None:
    if row.model_value is None or base.model_value is None:
        return
    delta = row.model_value - base.model_value
    scale = max(abs(base.model_value), abs(row.model_value), 1e-12)
    row.trend_model = "0" if abs(delta) <= TREND_NO_CHANGE * scale else (
        "+" if delta > 0 else "-")
    row.trend_right = row.trend_model == row.trend
