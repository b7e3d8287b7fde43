"""Calibration: the base parameters and the sensor terms of a real rig record, fitted.

A real record is not the model at its nominal values: the car is a few per cent off its
drawings (within the tolerances of :mod:`brakecalc.tolerances`), each sensor has a zero
offset, a gain error and a delay. :func:`calibrate` drives the dynamic model with the record's
input, and fits, with bounded :func:`scipy.optimize.least_squares` on the full simulation,

* the free base parameters, each with its tolerance as a prior (the tolerance is 2 σ of it)
  and bounded at :data:`SPAN` tolerances, so that a parameter the record pins down can end
  outside its tolerance (a finding), and one it cannot stays near its design value;
* per compared channel: a zero offset (its start from the record's rest at the beginning, where
  there is one), a gain (±5 % as a prior) and a delay against the driving channel.

The driving channel's own offset is read from its rest and taken out before the model is
driven (its gain is the reference, 1). Standard errors come from the Jacobian; terms the record
cannot separate (|correlation| ≥ :data:`GROUP_CORRELATION`) are reported as groups.

Usage::

    from brakecalc.calibrate import calibrate
    result = calibrate(read_rig_data("rig.xlsx"), default())
    result.verdict; result.to_dict()        # `brakecalc calibrate --json`
    result.params; result.corrected(rig)    # the calibrated model and the record it explains

The method and its figures are in ``docs/design/calibration.md``.
"""

from __future__ import annotations

import math
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from brakecalc.channels import CHANNELS
from brakecalc.errors import BrakecalcError, ParameterError, SolverError
from brakecalc.jsonable import clean
from brakecalc.params import BrakeSystem, field_specs
from brakecalc.tolerances import SENSOR_GAIN_TOLERANCE, Tolerance, free_paths, tolerances_for

__all__ = ["calibrate", "calibration_text", "CalibrationResult", "SensorTerms", "CalibratedParameter",
           "rest_rows", "JSON_FORMAT", "SPAN", "GROUP_CORRELATION", "DELAY_MAX_S"]

JSON_FORMAT = "brakecalc-calibrate/1"
#: A base parameter is fitted within this many tolerances of its nominal value [-]
SPAN = 3.0
#: The tolerance is taken as this many standard deviations of the prior [-]
PRIOR_SIGMAS = 2.0
#: Terms whose estimates correlate at least this much cannot be told apart [-]
GROUP_CORRELATION = 0.95
#: Largest delay of a channel against the driving channel [s]
DELAY_MAX_S = 0.05
#: Scale of the delay in the fit [s]
DELAY_SCALE_S = 0.01
#: Forward-difference step of a base parameter, in tolerances [-] (the full model's χ² is
#: smooth only above the grain of its 1 ms step)
DIFF_STEP = 0.1
#: Forward-difference step of a sensor term, in its fit scale [-]
SENSOR_DIFF_STEP = 1e-3
#: Largest number of least-squares function evaluations [-]
MAX_NFEV = 30
#: Least-squares termination: relative change of the cost, and of the scaled terms [-]; the
#: cost is about n/2 at the noise, so 1e-4 of it is far below one unit of χ²
FTOL = 1e-4
XTOL = 1e-4
#: A delay shorter than this share of the sample interval is not reported as a finding (the
#: model's 1 ms step and the interpolation leave a fraction of a sample) [-]
DELAY_RESOLUTION = 0.25
#: Fewest leading samples at rest that give a channel's offset [-]
MIN_REST_ROWS = 10
#: The input is at rest while it stays within this many noise σ of its first value [-]
REST_SIGMAS = 5.0
#: An offset or delay is reported as a finding beyond this many standard errors of zero [-]
FINDING_SIGMAS = 3.0
#: Where the start scan puts one base parameter, in tolerances from its nominal value [-]
#: (clipped at the fit's bounds)
SCAN_POINTS = (-2.5, -1.5, -0.75, 0.75, 1.5, 2.5)
#: Model runs a calibration keeps, by base values [-] (more than the start scan makes)
CACHE_RUNS = 64


def rest_rows(x: np.ndarray, sigma: float) -> int:
    """How many leading samples of the driving channel are at rest [-].

    The input stays within :data:`REST_SIGMAS` noise σ (and 1 % of its range) of its median
    over the first samples; 0 when fewer than :data:`MIN_REST_ROWS` do.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> x = np.r_[np.zeros(50), np.linspace(0, 60, 100)] + rng.normal(0, 0.05, 150) + 0.4
    >>> 48 <= rest_rows(x, 0.05) <= 52
    True
    """
    x = np.asarray(x, float)
    if x.size < MIN_REST_ROWS:
        return 0
    level = float(np.median(x[:MIN_REST_ROWS]))
    span = float(np.nanmax(x) - np.nanmin(x))
    band = max(REST_SIGMAS * sigma, 0.01 * span)
    moved = np.flatnonzero(np.abs(x - level) > band)
    n = int(moved[0]) if moved.size else x.size
    return n if n >= MIN_REST_ROWS else 0


@dataclass(frozen=True)
class SensorTerms:
    """One channel's sensor: reads ``gain × true(t - delay) + offset``."""

    channel: str
    offset: float  # [channel unit]
    offset_stderr: float | None
    gain: float = 1.0  # [-]
    gain_stderr: float | None = None
    delay_s: float = 0.0  # [s], positive: the channel lags the driving channel
    delay_stderr: float | None = None
    from_rest: bool = False  # the offset was started from the record's rest
    driving: bool = False  # the channel the model is driven with (gain and delay reference)

    def true_values(self, t: np.ndarray, measured: np.ndarray) -> np.ndarray:
        """The quantity the sensor measured, from its reading [channel unit]."""
        values = (np.asarray(measured, float) - self.offset) / self.gain
        if self.delay_s == 0.0:
            return values
        return np.interp(t + self.delay_s, t, values)

    def to_dict(self) -> dict:
        return {"offset": {"value": clean(self.offset), "unit": CHANNELS[self.channel].unit,
                           "stderr": clean(self.offset_stderr), "from_rest": self.from_rest},
                "gain": {"value": clean(self.gain), "stderr": clean(self.gain_stderr)},
                "delay_s": clean(self.delay_s), "delay_stderr_s": clean(self.delay_stderr),
                "driving": self.driving}


@dataclass(frozen=True)
class CalibratedParameter:
    """One calibrated base parameter, in its engineering unit."""

    path: str
    value: float
    nominal: float
    unit: str
    stderr: float | None
    tolerance: float  # share of the nominal value [-]
    source: str
    group: int | None = None  # index into CalibrationResult.groups when not separable

    @property
    def deviation(self) -> float:
        """(value - nominal) / nominal [-]."""
        return (self.value - self.nominal) / self.nominal

    @property
    def within_tolerance(self) -> bool:
        return abs(self.value - self.nominal) <= self.tolerance * abs(self.nominal) * (1 + 1e-9)

    def to_dict(self) -> dict:
        return {"value": clean(self.value), "nominal": clean(self.nominal), "unit": self.unit,
                "stderr": clean(self.stderr), "tolerance": clean(self.tolerance),
                "within_tolerance": self.within_tolerance, "deviation": clean(self.deviation),
                "separable": self.group is None, "source": self.source}


@dataclass
class CalibrationResult:
    """What a calibration found: the base parameters, the sensors, the errors, the verdict."""

    config: str
    input_channel: str
    record: object  # the Record the fit ran on
    nominal_params: BrakeSystem
    params: BrakeSystem  # the calibrated set
    parameters: dict[str, CalibratedParameter]
    sensors: dict[str, SensorTerms]
    groups: list[dict]
    initial_error: object  # ErrorBlock
    final_error: object
    noise: dict[str, float]
    initial_prediction: pd.DataFrame
    final_prediction: pd.DataFrame  # as the sensors would read it
    tolerances: dict[str, Tolerance]
    n_evaluations: int = 0
    wall_time_s: float = 0.0
    notes: list[str] = field(default_factory=list)
    verdict: str = ""

    def corrected(self, rig):
        """The record with the sensor terms taken out: what the calibrated model explains.

        Every channel with sensor terms is ``(reading - offset) / gain``, shifted back by its
        delay; the rest of the record and its metadata are kept.
        """
        from brakecalc.fileio.rigdata import RigData

        data = rig.data.copy()
        t = data["time_s"].to_numpy(float)
        for c, s in self.sensors.items():
            if c in data.columns:
                values = data[c].to_numpy(float)
                ok = np.isfinite(values)
                out = values.copy()
                out[ok] = s.true_values(t[ok], values[ok])
                data[c] = out
        return RigData(data=data, meta=dict(getattr(rig, "meta", {}) or {}))

    def findings(self) -> list[str]:
        """The base parameters outside their tolerance, in words (with the terms they cannot be
        separated from)."""
        out = []
        for p in self.parameters.values():
            if p.within_tolerance:
                continue
            word = "above" if p.deviation > 0 else "below"
            text = (f"{_title(p.path)} {abs(p.deviation):.1%} {word} its design value "
                    f"({p.nominal:.4g} → {p.value:.4g} {p.unit}, tolerance ±{p.tolerance:.1%})")
            if p.group is not None:
                others = [m for m in self.groups[p.group]["members"] if m != p.path]
                text += (f", not separable from {', '.join(others)} by this record: the "
                         "combination is what is off")
            out.append(text)
        return out

    def to_dict(self) -> dict:
        """The JSON document of ``brakecalc calibrate --json`` (README)."""
        return {"format": JSON_FORMAT, "config": self.config,
                "input_channel": self.input_channel, "n_samples": len(self.record.time),
                "noise": {c: {"value": clean(v), "unit": CHANNELS[c].unit}
                          for c, v in self.noise.items()},
                "initial_error": self.initial_error.to_dict(),
                "final_error": self.final_error.to_dict(),
                "parameters": {p: v.to_dict() for p, v in self.parameters.items()},
                "sensors": {c: s.to_dict() for c, s in self.sensors.items()},
                "groups": clean(self.groups), "findings": self.findings(),
                "verdict": self.verdict, "n_evaluations": self.n_evaluations,
                "wall_time_s": clean(self.wall_time_s), "notes": list(self.notes)}

    def summary(self) -> dict:
        return {"verdict": self.verdict, "config": self.config,
                "initial_score": self.initial_error.score, "final_score": self.final_error.score,
                "n_evaluations": self.n_evaluations, "wall_time_s": self.wall_time_s}

    def parameters_frame(self) -> pd.DataFrame:
        """One row per calibrated base parameter."""
        return pd.DataFrame([{"parameter": p.path, **{k: v for k, v in p.to_dict().items()}}
                             for p in self.parameters.values()])

    def write(self, path, refuse_overwrite_of=None):
        """Write the calibrated parameter set (``.xlsx`` or ``.json``), readable with
        ``--params``: the calibrated values, the tolerances used in the ``tolerance``
        column / key, and the sensor terms in their own sheet / key (``sensors``)."""
        from pathlib import Path

        from brakecalc.errors import InputFileError
        from brakecalc.fileio.params_io import write_params_json, write_params_workbook

        suffix = Path(path).suffix.lower()
        if suffix == ".xlsx":
            rows = self.sensors_frame().to_dict("records")
            return write_params_workbook(self.params, path, refuse_overwrite_of,
                                         tolerances=self.tolerances, sensors=rows)
        if suffix == ".json":
            return write_params_json(self.params, path, refuse_overwrite_of,
                                     tolerances=self.tolerances,
                                     sensors={c: clean(s.to_dict())
                                              for c, s in self.sensors.items()})
        raise InputFileError(f"the calibrated parameter file is .xlsx or .json, not "
                             f"{Path(path).name!r}")

    def sensors_frame(self) -> pd.DataFrame:
        """One row per channel: offset, gain, delay, each with its standard error."""
        return pd.DataFrame([{"channel": c, "offset": s.offset, "offset_unit":
                              CHANNELS[c].unit, "offset_stderr": s.offset_stderr,
                              "gain": s.gain, "gain_stderr": s.gain_stderr,
                              "delay_s": s.delay_s, "delay_stderr_s": s.delay_stderr,
                              "from_rest": s.from_rest, "driving": s.driving}
                             for c, s in self.sensors.items()])


def _title(path: str) -> str:
    """A parameter as the verdict names it: its field name in words, and its path."""
    return f"{path.split('.')[-1].replace('_', ' ')} ({path})"


# ----------------------------------------------------------------------------- the fit

@dataclass(frozen=True)
class _Layout:
    """The fit vector: base parameters, then per channel offset, gain, delay (scaled)."""

    base: tuple[str, ...]
    nominal: np.ndarray  # [parameter unit]
    share: np.ndarray  # tolerance shares [-]
    channels: tuple[str, ...]
    offset_scale: np.ndarray  # [channel unit] per fit unit

    @property
    def k(self) -> int:
        return len(self.base) + 3 * len(self.channels)

    def names(self) -> list[str]:
        return list(self.base) + [f"{c}.{term}" for term in ("offset", "gain", "delay")
                                  for c in self.channels]

    def split(self, u: np.ndarray):
        kb, nc = len(self.base), len(self.channels)
        values = self.nominal * (1.0 + self.share * u[:kb])
        offsets = u[kb:kb + nc] * self.offset_scale
        gains = 1.0 + SENSOR_GAIN_TOLERANCE * u[kb + nc:kb + 2 * nc]
        delays = DELAY_SCALE_S * u[kb + 2 * nc:]
        return values, offsets, gains, delays

    def scale(self) -> np.ndarray:
        """Physical units per fit unit, term by term."""
        nc = len(self.channels)
        return np.r_[self.nominal * self.share, self.offset_scale,
                     np.full(nc, SENSOR_GAIN_TOLERANCE), np.full(nc, DELAY_SCALE_S)]


class _Problem:
    """The residual of a calibration and its Jacobian; model runs cached by base values."""

    def __init__(self, record, params: BrakeSystem, config: str, layout: _Layout, workers: int):
        from brakecalc.diagnose.evaluation import Evaluator

        self.record = record
        self.params = params
        self.layout = layout
        self.ev = Evaluator(record, config)
        self.workers = workers
        self._cache: dict[tuple, dict | None] = {}
        self._lock = threading.Lock()

    def params_at(self, values: np.ndarray) -> BrakeSystem:
        if not self.layout.base:
            return self.params
        return self.params.with_values({p: float(v) for p, v in zip(self.layout.base, values)})

    def model(self, values: np.ndarray) -> dict | None:
        """The model's channels at the record's samples (None where it fails)."""
        key = tuple(np.round(values, 12))
        with self._lock:
            if key in self._cache:
                return self._cache[key]
        # outside the lock: the Jacobian's threads simulate in parallel (a key two threads
        # ask for at once is simulated twice, with the same answer)
        try:
            prediction = self.ev.full(self.params_at(values))
        except (SolverError, ParameterError):
            prediction = None
        with self._lock:
            self._cache[key] = prediction
            while len(self._cache) > CACHE_RUNS:
                self._cache.pop(next(iter(self._cache)))
        return prediction

    def map(self, fn, items) -> list:
        """``[fn(x) for x in items]``, in :attr:`workers` threads where there are several
        items (each runs the model, and the kernels release the GIL)."""
        items = list(items)
        if self.workers > 1 and len(items) > 1:
            with ThreadPoolExecutor(max_workers=self.workers,
                                    thread_name_prefix="brakecalc-calibrate") as pool:
                return list(pool.map(fn, items))
        return [fn(x) for x in items]

    def readings(self, prediction: dict, offsets, gains, delays) -> dict:
        """What the sensors would read of a model prediction."""
        t = self.record.time
        out = {}
        for c, o, g, d in zip(self.layout.channels, offsets, gains, delays):
            p = prediction[c]
            shifted = p if d == 0.0 else np.interp(t - d, t, p)
            out[c] = g * shifted + o
        return out

    def data_residual(self, u: np.ndarray) -> np.ndarray:
        values, offsets, gains, delays = self.layout.split(u)
        prediction = self.model(values)
        if prediction is None:
            return np.full(self.record.n, 1e3)
        return self.ev.residual(self.readings(prediction, offsets, gains, delays))

    def prior(self, u: np.ndarray) -> np.ndarray:
        kb, nc = len(self.layout.base), len(self.layout.channels)
        return PRIOR_SIGMAS * np.r_[u[:kb], u[kb + nc:kb + 2 * nc]]

    def residual(self, u: np.ndarray) -> np.ndarray:
        return np.r_[self.data_residual(u), self.prior(u)]

    def data_jacobian(self, u: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Forward differences: base parameters by model runs (in threads), sensor terms on
        the cached model run."""
        kb = len(self.layout.base)
        r0 = self.data_residual(u)
        steps = np.where(np.arange(len(u)) < kb, DIFF_STEP, SENSOR_DIFF_STEP)
        steps = np.where(u + steps > hi, -steps, steps)

        def column(i: int) -> np.ndarray:
            v = u.copy()
            v[i] += steps[i]
            return (self.data_residual(v) - r0) / steps[i]

        base_cols = self.map(column, range(kb))
        sensor_cols = [column(i) for i in range(kb, len(u))]
        return np.column_stack(base_cols + sensor_cols)

    def jacobian_fn(self, hi: np.ndarray):
        kb, nc = len(self.layout.base), len(self.layout.channels)
        prior = np.zeros((kb + nc, self.layout.k))
        for j in range(kb):
            prior[j, j] = PRIOR_SIGMAS
        for j in range(nc):
            prior[kb + j, kb + nc + j] = PRIOR_SIGMAS

        def jac(u: np.ndarray) -> np.ndarray:
            return np.vstack([self.data_jacobian(u, hi), prior])

        return jac, prior


def _sensor_fit(problem: _Problem, prediction: dict, u: np.ndarray, lo: np.ndarray,
                hi: np.ndarray) -> tuple[float, np.ndarray]:
    """The cost of a model prediction with each channel's offset and gain at their best for
    it (delays kept, the gain's prior included), and the fit vector with those terms.

    Per channel the reading ``g p + o`` is linear in (g, o): the minimum of
    ``Σ ((g p + o - y) / σ)² + (2 (g - 1) / tol)²`` is a 2 × 2 linear solve (σ per sample
    under a force drive: :meth:`~brakecalc.diagnose.record.Record.scale`).
    """
    layout, rec = problem.layout, problem.record
    kb, nc = len(layout.base), len(layout.channels)
    v = u.copy()
    _, _, _, delays = layout.split(u)
    t = rec.time
    w = (PRIOR_SIGMAS / SENSOR_GAIN_TOLERANCE) ** 2  # the gain's prior, per unit² of g
    for j, (c, d) in enumerate(zip(layout.channels, delays)):
        p = prediction[c] if d == 0.0 else np.interp(t - d, t, prediction[c])
        y = rec.y[c]
        s = np.broadcast_to(rec.scale(c), y.shape)
        ok = np.isfinite(p) & np.isfinite(y)
        if not ok.any():
            continue  # nothing to fit: the channel keeps its terms
        q = 1.0 / s[ok]  # the offset's column, per sample
        p, y = p[ok] * q, y[ok] * q
        a = np.array([[p @ p + w, p @ q], [p @ q, q @ q]])
        b = np.array([p @ y + w, q @ y])
        try:
            g, o = np.linalg.solve(a, b)
        except np.linalg.LinAlgError:
            g, o = 1.0, float(np.sum((y - p) * q) / (q @ q))
        ig, io = kb + nc + j, kb + j
        v[ig] = np.clip((g - 1.0) / SENSOR_GAIN_TOLERANCE, lo[ig], hi[ig])
        v[io] = np.clip(o / layout.offset_scale[j], lo[io], hi[io])
    r = problem.residual(v)
    return float(r @ r), v


def _scan_start(problem: _Problem, u0: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The start of the local fit: the best of the nominal point and of a scan that moves one
    base parameter at a time to each of :data:`SCAN_POINTS`, each with the sensor offsets and
    gains at their best for it (:func:`_sensor_fit`).

    The calibration's χ² has more than one minimum: the boost ratio, the force sensor's gain
    and offset and the threshold force trade off, and a local fit from the design values can
    end at a worse one (a boost ratio 14 % low came back 7 % low, χ² 30 % above the noise,
    where the truth is at the noise). One model run per scan point, in threads
    (:meth:`_Problem.map`).
    """
    layout = problem.layout
    kb = len(layout.base)
    trials = [u0]
    for i in range(kb):
        for s in SCAN_POINTS:
            v = u0.copy()
            v[i] = float(np.clip(s, lo[i], hi[i]))
            if v[i] != u0[i] and not any(np.array_equal(v, w) for w in trials):
                trials.append(v)

    def cost(v: np.ndarray) -> tuple[float, np.ndarray]:
        values = layout.split(v)[0]
        prediction = problem.model(values)
        if prediction is None:
            return math.inf, v
        return _sensor_fit(problem, prediction, v, lo, hi)

    scored = problem.map(cost, trials)
    best = min(range(len(scored)), key=lambda k: scored[k][0])
    return scored[best][1]


def _bounds(layout: _Layout, record, span: float) -> tuple[np.ndarray, np.ndarray]:
    specs = field_specs()
    lo, hi = [], []
    for path, nominal, share in zip(layout.base, layout.nominal, layout.share):
        spec = specs[path]
        a = nominal * (1 - span * share)
        b = nominal * (1 + span * share)
        if spec.ge is not None:
            a = max(a, spec.ge)
        if spec.le is not None:
            b = min(b, spec.le)
        lo.append((a / nominal - 1) / share)
        hi.append((b / nominal - 1) / share)
    for c, scale in zip(layout.channels, layout.offset_scale):
        y = record.y[c]
        span = float(np.nanpercentile(y, 99) - np.nanpercentile(y, 1)) or 1.0
        lo.append(-0.2 * span / scale)
        hi.append(0.2 * span / scale)
    nc = len(layout.channels)
    lo += [-span] * nc + [-DELAY_MAX_S / DELAY_SCALE_S] * nc
    hi += [span] * nc + [DELAY_MAX_S / DELAY_SCALE_S] * nc
    return np.array(lo, float), np.array(hi, float)


def _groups(corr: np.ndarray, names: list[str]) -> list[list[int]]:
    """Connected sets of terms whose |correlation| is at least :data:`GROUP_CORRELATION`."""
    k = len(names)
    seen, out = set(), []
    for i in range(k):
        if i in seen:
            continue
        stack, members = [i], []
        while stack:
            j = stack.pop()
            if j in seen:
                continue
            seen.add(j)
            members.append(j)
            stack += [m for m in range(k) if m not in seen and abs(corr[j, m]) >= GROUP_CORRELATION]
        if len(members) > 1:
            out.append(sorted(members))
    return out


def _checked_free(params: BrakeSystem, table: dict[str, Tolerance], free) -> list[str]:
    paths = free_paths(table, free)
    specs = field_specs()
    for path in paths:
        value = params.get(path)
        if specs[path].kind != "float" or value is None or not math.isfinite(value) or value == 0:
            raise ParameterError(
                f"{path} = {value!r} cannot be calibrated: a tolerance is a share of the "
                "nominal value, so the nominal value must be a number other than 0")
    return paths


def calibrate(rig, params: BrakeSystem, config: str | None = None, free=None,
              tolerances: dict | None = None, workers: int | None = None,
              progress=None, span: float = SPAN, sensors: str = "fit",
              drive: str | None = None) -> CalibrationResult:
    """Fit the base parameters (within their tolerances) and the sensor terms to a record.

    Parameters
    ----------
    rig : RigData
        Measured record in canonical channels (``read_rig_data``), driven by its pedal travel
        when it has one, else its pedal force
    params : BrakeSystem
        The model at its design values
    config : str, optional
        Configuration (:data:`brakecalc.configs.CONFIGS`); None: the record's, else ``full``
    free : str or list of str, optional
        Base parameters to fit (``--free``); default every ``default_free`` entry of the
        tolerance table
    tolerances : dict, optional
        Path → tolerance share overriding the defaults (a parameter file's ``tolerance``
        column: :func:`brakecalc.fileio.params_io.read_tolerances`)
    workers : int, optional
        Threads for the Jacobian's model runs [-] (default: the cores, at most 4)
    progress : callable, optional
        Called with ``{"stage", "message"}`` at each stage
    span : float
        Fit band of each base parameter and sensor gain, in tolerances [-] (default
        :data:`SPAN`; 1: strictly within tolerance, as before an effect search, where a
        missing effect must not be absorbed by the base parameters)
    sensors : str
        ``"fit"``: offset, gain and delay of every compared channel fitted; ``"rest"``: only
        the offsets, each read from the record's rest at the start, and no base parameter
        (what a record says without any fit, as before an effect search)

    drive : str, optional
        ``"travel"`` or ``"force"``: the channel the model is driven with; default the
        travel, and the force where the model cannot follow the travel (with a note)

    Returns
    -------
    CalibrationResult

    Raises
    ------
    BrakecalcError
        The record cannot drive the model, a free parameter has no tolerance or a zero
        nominal value, a channel is too noisy.
    """
    from brakecalc.compare import record_context
    from brakecalc.configs import get_config
    from brakecalc.diagnose.evaluation import default_workers
    from brakecalc.diagnose.record import driven_record
    from brakecalc.diagnose.result import ErrorBlock
    from brakecalc.diagnose.search import estimate_noise
    from brakecalc.fileio.rigdata import RigData
    from brakecalc.signals import noise_sigma

    say = progress or (lambda info: None)
    t_start = time.perf_counter()
    config, notes = record_context(rig, params, config)
    config = get_config(config).name
    table = tolerances_for(tolerances)
    if sensors not in ("fit", "rest"):
        raise ParameterError(f"sensors is 'fit' or 'rest', not {sensors!r}")
    base = _checked_free(params, table, free) if sensors == "fit" else []
    workers = workers or default_workers()

    # the driving channel (the travel, or the force where the model cannot follow the
    # travel): its offset from its rest, taken out before the model is driven
    data = rig.data
    probe, _, drive_notes = driven_record(rig, params, config, drive)
    notes += drive_notes
    drive_channel = probe.input_channel
    drive = "travel" if drive_channel == "pedal_travel_mm" else "force"
    x = data[drive_channel].to_numpy(float)
    finite = x[np.isfinite(x)]
    x_sigma = noise_sigma(finite) if finite.size else 0.0
    n_rest = rest_rows(finite, x_sigma)
    if n_rest:
        rest = finite[:n_rest]
        x_offset = float(np.median(rest))
        x_offset_err = float(1.2533 * np.std(rest) / math.sqrt(n_rest))
    else:
        x_offset, x_offset_err = 0.0, None
        notes.append(f"the record does not start at rest: the offset of its {drive_channel} "
                     "(the driving channel) is taken as 0")
    driving = SensorTerms(drive_channel, x_offset, x_offset_err, from_rest=bool(n_rest),
                          driving=True)
    shifted = RigData(data=data.assign(**{drive_channel: x - x_offset}),
                      meta=dict(getattr(rig, "meta", {}) or {}))
    say({"stage": "start", "message": f"simulating the model driven by the record's "
                                      f"{drive_channel}"})
    record, first, _ = driven_record(shifted, params, config, drive)
    estimate_noise(record, first)
    channels = record.channels
    rest_idx = np.arange(len(record.time)) < n_rest
    start_offsets = []
    for c in channels:
        if n_rest:
            d = (record.y[c] - first[c])[rest_idx]
            start_offsets.append(float(np.nanmedian(d)) if np.isfinite(d).any() else 0.0)
        else:
            start_offsets.append(0.0)
    layout = _Layout(tuple(base), np.array([params.get(p) for p in base], float),
                     np.array([table[p].share for p in base], float), channels,
                     np.array([record.sigma[c] for c in channels], float))
    problem = _Problem(record, params, config, layout, workers)
    if not (isinstance(span, (int, float)) and math.isfinite(span) and span > 0):
        raise ParameterError(f"span is a number of tolerances > 0, not {span!r}")
    lo, hi = _bounds(layout, record, float(span))
    u0 = np.zeros(layout.k)
    kb, nc = len(base), len(channels)
    u0[kb:kb + nc] = np.clip(np.array(start_offsets) / layout.offset_scale, lo[kb:kb + nc] * 0.99,
                             hi[kb:kb + nc] * 0.99)
    initial_error = ErrorBlock.of(record, first)
    if sensors == "rest":
        return _rest_only(record, params, config, table, first, u0, layout, driving, n_rest,
                          initial_error, notes, t_start, problem)
    if kb:
        say({"stage": "scan", "message": f"scanning {kb} base parameters for the start"})
        u0 = _scan_start(problem, u0, lo, hi)
    jac, prior_rows = problem.jacobian_fn(hi)
    say({"stage": "fit", "message": f"fitting {kb} base parameters and the sensors of "
                                    f"{len(channels)} channels"})
    from scipy.optimize import least_squares

    sol = least_squares(problem.residual, u0, jac=jac, bounds=(lo, hi), x_scale=1.0,
                        method="trf", ftol=FTOL, xtol=XTOL, max_nfev=MAX_NFEV)
    u = sol.x
    values, offsets, gains, delays = layout.split(u)
    prediction = problem.model(values)
    if prediction is None:  # cannot happen at a point the fit accepted, unless at u0
        raise BrakecalcError("the calibrated model cannot be simulated with this record's input")
    readings = problem.readings(prediction, offsets, gains, delays)

    # standard errors and groups
    from brakecalc.diagnose.scoring import n_eff

    J = np.asarray(sol.jac, float)[:record.n]
    r = problem.data_residual(u)
    chi2 = float(r @ r)
    s2 = max(chi2 / max(record.n - layout.k, 1), 1.0) * record.n / n_eff(r, nc)
    info_data = J.T @ J
    cov = np.linalg.pinv(info_data / s2 + prior_rows.T @ prior_rows)
    scale = layout.scale()
    err = np.sqrt(np.clip(np.diag(cov), 0.0, None)) * scale
    cov_data = np.linalg.pinv(info_data)
    d = np.sqrt(np.clip(np.diag(cov_data), 1e-300, None))
    corr = cov_data / np.outer(d, d)
    names = layout.names()
    groups = []
    member_of = {}
    for gi, members in enumerate(_groups(corr, names)):
        sub = corr[np.ix_(members, members)]
        off_diag = np.abs(sub[~np.eye(len(members), dtype=bool)])
        groups.append({"members": [names[m] for m in members],
                       "correlation": float(off_diag.max())})
        for m in members:
            member_of[names[m]] = gi
    specs = field_specs()
    parameters = {p: CalibratedParameter(p, float(v), float(nom), specs[p].unit, float(e),
                                         table[p].share, table[p].source, member_of.get(p))
                  for p, v, nom, e in zip(base, values, layout.nominal, err[:kb])}
    sensors = {drive_channel: driving}
    for j, c in enumerate(channels):
        sensors[c] = SensorTerms(c, float(offsets[j]), float(err[kb + j]), float(gains[j]),
                                 float(err[kb + nc + j]), float(delays[j]),
                                 float(err[kb + 2 * nc + j]), from_rest=bool(n_rest))
    result = _result(record, params, config, table, first, readings, initial_error, problem,
                     t_start, notes, fitted=problem.params_at(values), parameters=parameters,
                     sensors=sensors, groups=groups)
    say({"stage": "done", "message": result.verdict})
    return result


def _result(record, params, config, table, first, readings, initial_error, problem, t_start,
            notes, *, fitted, parameters, sensors, groups) -> CalibrationResult:
    """The CalibrationResult of a calibration, its verdict included: the model before
    (``first``) and the readings of the calibrated one (``readings``) at the record's times."""
    from brakecalc.diagnose.result import ErrorBlock

    result = CalibrationResult(
        config=config, input_channel=record.input_channel, record=record,
        nominal_params=params, params=fitted, parameters=parameters, sensors=sensors,
        groups=groups, initial_error=initial_error,
        final_error=ErrorBlock.of(record, readings), noise=dict(record.sigma),
        initial_prediction=pd.DataFrame({"time_s": record.time, **first}),
        final_prediction=pd.DataFrame({"time_s": record.time, **readings}),
        tolerances=table, n_evaluations=problem.ev.n_evaluations + 1,
        wall_time_s=time.perf_counter() - t_start, notes=notes)
    result.verdict = calibration_verdict(result)
    return result


def _rest_only(record, params, config, table, first, u0, layout, driving, n_rest,
               initial_error, notes, t_start, problem) -> CalibrationResult:
    """The calibration that takes each channel's offset from the record's rest, fits nothing."""
    _, offsets, gains, delays = layout.split(u0)
    readings = problem.readings(first, offsets, gains, delays)
    sensors = {driving.channel: driving}
    for j, c in enumerate(layout.channels):
        err = record.sigma[c] / math.sqrt(n_rest) if n_rest else None
        sensors[c] = SensorTerms(c, float(offsets[j]), err, from_rest=bool(n_rest))
    if not n_rest:
        notes.append("the record does not start at rest: no sensor offset was read")
    return _result(record, params, config, table, first, readings, initial_error, problem,
                   t_start, notes, fitted=params, parameters={}, sensors=sensors, groups=[])


def calibration_text(res: CalibrationResult) -> str:
    """The readable report of a calibration (plain text, one line per fact)."""
    def num(v, digits=4):
        return "—" if v is None or v != v else f"{v:.{digits}g}"

    lines = [f"brakecalc calibration: {len(res.record.time)} samples, driven by "
             f"{res.input_channel}, configuration {res.config!r}",
             "  noise estimate: " + ", ".join(f"{c} {num(v, 3)} {CHANNELS[c].unit}"
                                              for c, v in res.noise.items()),
             "", "Base parameters (value ± standard error; nominal, tolerance):"]
    for p in res.parameters.values():
        flag = "" if p.within_tolerance else "  OUTSIDE TOLERANCE"
        if p.group is not None:
            flag += f"  (not separable: group {p.group + 1})"
        lines.append(f"  {p.path:<42} {num(p.value)} ± {num(p.stderr, 2)} {p.unit}; "
                     f"nominal {num(p.nominal)}, {p.deviation:+.2%} (±{p.tolerance:.1%}){flag}")
    lines += ["", "Sensors (reading = gain × true(t - delay) + offset):"]
    for c, t in res.sensors.items():
        unit = CHANNELS[c].unit
        if t.driving:
            lines.append(f"  {c:<24} offset {num(t.offset, 3)} ± {num(t.offset_stderr, 2)} "
                         f"{unit} (driving channel: gain and delay are the reference)")
            continue
        lines.append(f"  {c:<24} offset {num(t.offset, 3)} ± {num(t.offset_stderr, 2)} {unit}, "
                     f"gain {t.gain:.4f} ± {num(t.gain_stderr, 2)}, delay "
                     f"{t.delay_s * 1e3:.2f} ± {num((t.delay_stderr or 0) * 1e3, 2)} ms")
    for i, g in enumerate(res.groups, start=1):
        lines.append(f"  group {i} (not separable, correlation {g['correlation']:.3f}): "
                     + ", ".join(g["members"]))
    lines += [f"  note: {note}" for note in res.notes]
    lines += ["", f"  score {num(res.initial_error.score, 3)} → {num(res.final_error.score, 3)}",
              "", f"Verdict: {res.verdict}",
              f"({res.n_evaluations} model evaluations, {res.wall_time_s:.1f} s)"]
    return "\n".join(lines)


def calibration_verdict(res: CalibrationResult) -> str:
    """What the calibration found, in a few sentences."""
    from brakecalc.diagnose.scoring import AT_NOISE, NEAR_NOISE

    s0, s1 = res.initial_error.score, res.final_error.score
    k, nc = len(res.parameters), len(res.sensors) - 1
    parts = [f"Calibrated {k} base parameter{'s' if k != 1 else ''} and the sensors of {nc} "
             f"channel{'s' if nc != 1 else ''} (score {s0:.2f} → {s1:.2f})." if res.parameters
             else f"Sensor offsets read from the record's rest (score {s0:.2f} → {s1:.2f})."]
    findings = res.findings()
    if findings:
        parts.append("Outside tolerance: " + "; ".join(findings) + ".")
    moved = [f"{p.path} {p.deviation:+.1%}" for p in res.parameters.values()
             if p.within_tolerance and p.group is None and p.stderr
             and abs(p.value - p.nominal) > FINDING_SIGMAS * p.stderr]
    if moved:
        parts.append("Within tolerance: " + ", ".join(moved) + ".")
    for g in res.groups:
        base = [m for m in g["members"] if m in res.parameters]
        if base:
            parts.append(f"Not separable by this record: {', '.join(g['members'])} "
                         f"(correlation {g['correlation']:.2f}); only their combination is "
                         "calibrated.")
    sensed = []
    for c, s in res.sensors.items():
        unit = CHANNELS[c].unit
        if s.offset_stderr and abs(s.offset) > FINDING_SIGMAS * s.offset_stderr:
            sensed.append(f"{c} offset {s.offset:+.3g} {unit}")
        if not s.driving and s.gain_stderr and abs(s.gain - 1) > FINDING_SIGMAS * s.gain_stderr:
            sensed.append(f"{c} gain {s.gain:.3f}")
        if (not s.driving and s.delay_stderr
                and abs(s.delay_s) > max(FINDING_SIGMAS * s.delay_stderr,
                                         DELAY_RESOLUTION / res.record.rate_hz)):
            sensed.append(f"{c} delay {s.delay_s * 1e3:+.1f} ms")
    if sensed:
        parts.append("Sensors: " + ", ".join(sensed) + ".")
    if s1 <= AT_NOISE:
        parts.append("The calibrated model fits the record within noise.")
    elif s1 <= NEAR_NOISE:
        parts.append(f"The rest is close to the noise (score {s1:.2f}).")
    else:
        parts.append(f"A residual above noise remains (score {s1:.2f}): an effect the model "
                     "lacks or has too much of; run brakecalc diagnose.")
    return " ".join(parts)

