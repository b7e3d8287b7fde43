"""Model against measurement: align, compute errors by region, extract features.

The comparison job of brakecalc. Measured rig data (a :class:`~brakecalc.fileio.rigdata.RigData`)
is set beside the predictions of the static model and of the dynamic model:

* the **static** model (:class:`~brakecalc.static.StaticModel`) is evaluated sample by sample at
  the measured pedal force (or, for a record without force, at the pressure whose static pedal
  travel equals the measured travel, by inverse interpolation); it has no memory, so its release
  branch retraces its apply branch;
* the **dynamic** model is driven by the record's own input channel over time: its pedal travel
  when it has one (a travel-controlled rig such as the brake robot), else its pedal force.

Every record is split into an apply branch, a hold and a release branch by its input, read
against the input's own sensor noise (:func:`split_branches`), and the apply branch into regions
of the pedal-feel curve (:data:`brakecalc.effects.REGIONS`):

``threshold_jump_in``
    the apply branch from just before the measured pressure leaves zero until it is 5 bar past
    the measured jump-in pressure (overlaps the pressure bands below);
``below_10_bar``, ``10_40_bar``, ``above_40_bar``
    the apply branch by measured pressure (these three partition it);
``hold``, ``release``
    the samples where the input stays at its peak (within its noise), and those where it falls.

Errors are predicted minus measured, in the channel's canonical unit. Features are extracted by
one function (:func:`extract_features`) from the measured record and from each prediction, so
that they are comparable by construction.

:func:`compare` is the orchestrator; it returns a :class:`ComparisonResult` that the CLI prints,
the app plots and :func:`write_report` writes as a workbook with native Excel charts.
"""

from __future__ import annotations

import io
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from brakecalc.channels import CHANNELS
from brakecalc.effects import REGIONS
from brakecalc.errors import BrakecalcError, ParameterError
from brakecalc.jsonable import clean, records
from brakecalc.params import BrakeSystem
from brakecalc.static import BAR, G, StaticModel, piston_area

__all__ = [
    "MODELS", "ALIGN_ON", "FEATURES", "SAMPLE_RIG_DATA",
    "ComparisonResult", "compare", "record_conditions", "record_context", "split_branches",
    "input_noise",
    "classify_regions", "predict_static",
    "predict_dynamic", "dynamic_available", "simulate_drive", "align", "error_metrics", "extract_features",
    "write_report", "report_workbook", "report_bytes", "sample_rig_frame",
    "write_sample_rig_data",
]

JSON_FORMAT = "brakecalc-compare/1"
MODELS: tuple[str, ...] = ("static", "dynamic")
ALIGN_ON: tuple[str, ...] = ("time", "pedal_force_N", "pedal_travel_mm")
PRESSURES: tuple[str, ...] = tuple(n for n, c in CHANNELS.items() if c.kind == "pressure")
INPUTS: tuple[str, ...] = ("pedal_force_N", "pedal_travel_mm")

#: Branches and hold (:func:`split_branches`): the input is smoothed by a centred running
#: median over HOLD_WINDOW samples [-]; the hold is where it stays within HOLD_BAND noise sigmas
#: of the smoothed input [-] of its plateau; apply and release turn on a motion of the smoothed
#: input larger than MOTION_SIGMAS times its noise [-]
HOLD_WINDOW = 11
HOLD_BAND = 4.0
MOTION_SIGMAS = 5.0
#: A record's vacuum_bar (metadata) that differs from booster.vacuum by more is noted [bar]
VACUUM_TOLERANCE_BAR = 0.02
#: Pressure at which the brake counts as applied (threshold force) [bar]
APPLIED_PRESSURE_BAR = 1.0
#: Force window after the threshold in which the jump-in pressure is taken [N]
JUMP_WINDOW_N = 3.0
#: Pressure band of the boost-line fit [bar]
BOOST_FIT_BAND_BAR = (20.0, 60.0)
#: The knee is where the curve falls this share below the boost line [-]
KNEE_DROP = 0.05
#: Points of the common grid when aligning on pedal force or travel, per branch [-]
GRID_POINTS = 200

SAMPLE_RIG_DATA = Path(__file__).parent / "data" / "sample_rig_data.xlsx"


# ----------------------------------------------------------------------------- branches


def input_noise(x) -> float:
    """Sensor noise of a record's input, from its high-pass residual.

    .. math:: \\sigma = \\frac{1.4826\\,\\mathrm{MAD}(\\Delta^2 x)}{\\sqrt{6}}

    The second difference of a ramp or a hold is zero, so only the noise is left in it (its
    variance is 6 σ² for white noise); the median absolute deviation ignores the few corners
    and spikes. A noiseless input gives (nearly) zero.

    Parameters
    ----------
    x : array
        The input channel in time order (pedal force [N] or travel [mm]); NaN is left out

    Returns
    -------
    float
        Standard deviation of the noise [unit of x]

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> x = np.r_[np.linspace(0, 300, 400), np.full(200, 300.0)] + rng.normal(0, 2.0, 600)
    >>> bool(abs(input_noise(x) - 2.0) < 0.2)  # noise of 2 N on a ramp and a hold
    True
    """
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if x.size < 3:
        return 0.0
    d2 = np.diff(x, 2)
    sigma = 1.4826 * float(np.median(np.abs(d2 - np.median(d2)))) / math.sqrt(6.0)
    return max(sigma, 1e-9 * float(np.ptp(x)))


def split_branches(x) -> np.ndarray:
    """Label each sample of a record ``apply``, ``hold`` or ``release`` by its input.

    Sensor noise must not decide the branches, so they are read from the input smoothed by a
    centred running median over ``w =`` :data:`HOLD_WINDOW` samples (a spike does not move
    it, a corner stays sharp), against the noise σ of the input (:func:`input_noise`):

    * the **hold** is the run of samples around the input's peak in which the smoothed input
      stays within :data:`HOLD_BAND` noise sigmas of the smoothed input (``σ √(π / 2w)``) of
      the plateau level (the median of the input over the run), for at least ``w`` samples;
      shorter, the peak is a reversal and there is no hold. The run goes on across an
      excursion of up to ``2 w`` samples that comes back to the plateau (noise), not across one
      that does not (a ramp), and its ends are the corners of a hinge fitted to the raw input;
    * **apply** before the hold and **release** after it, except where the smoothed input
      moves the other way by more than :data:`MOTION_SIGMAS` times the noise of that motion:
      a release before the peak (a partial release and re-apply), an apply after it.

    Parameters
    ----------
    x : array
        The input channel in time order (pedal force [N] or travel [mm]), evenly sampled

    Returns
    -------
    numpy.ndarray of str

    Notes
    -----
    A noiseless input holds exactly where it is flat. The band alone would end a hold where
    the ramp next to it leaves a few noise sigmas, later for a ramp that is flat against its
    noise (a load cell's 1 N on a 150 N/s ramp) than for a steep one (0.05 mm of travel at
    30 mm/s); the hinge puts both ends at the corner, so a record driven by force and the
    same record driven by travel get the same hold within a sample or two at each end
    (``tests/test_compare.py``). With the old rule (within 1 % of the range from the raw
    peak) a force-driven record with 1 N noise kept 2 of its 201 hold samples.

    Examples
    --------
    >>> split_branches([0, 1, 2, 3, 3, 2, 0]).tolist()
    ['apply', 'apply', 'apply', 'hold', 'hold', 'release', 'release']
    >>> split_branches([0, 1, 2, 3, 2, 1, 0]).tolist()  # a reversal, no hold
    ['apply', 'apply', 'apply', 'apply', 'release', 'release', 'release']
    """
    x = np.asarray(x, dtype=float)
    labels = np.full(x.shape, "apply", dtype=object)
    if x.size == 0 or not np.isfinite(x).any():
        return labels
    filled = pd.Series(x).ffill().bfill().to_numpy()
    n = filled.size
    w = max(1, min(HOLD_WINDOW, n // 4))
    smooth = pd.Series(filled).rolling(w, center=True, min_periods=1).median().to_numpy()
    sigma = input_noise(filled)
    sigma_smooth = sigma * math.sqrt(math.pi / (2 * w))  # noise of a running median of w
    band = HOLD_BAND * sigma_smooth
    peak = int(np.argmax(smooth))
    start, end = _plateau(filled, smooth, peak, band, w, sigma)
    if end - start + 1 < max(2, w):
        start, end = peak + 1, peak  # no hold: the peak ends the apply branch
    labels[start:end + 1] = "hold"
    labels[end + 1:] = "release"
    h = w // 2 if w > 1 else 1
    motion = smooth[np.minimum(np.arange(n) + h, n - 1)] - smooth[np.maximum(np.arange(n) - h, 0)]
    moving = np.abs(motion) > MOTION_SIGMAS * math.sqrt(2.0) * sigma_smooth
    before, after = np.arange(n) < start, np.arange(n) > end
    labels[before & moving & (motion < 0)] = "release"
    labels[after & moving & (motion > 0)] = "apply"
    return labels


def _plateau(x, smooth, peak, band, w, sigma) -> tuple[int, int]:
    """First and last sample of the hold around ``peak``.

    The run around ``peak`` where ``smooth`` stays within ``band`` of the plateau level, joined
    across excursions of at most ``2 w`` samples (the running median of noise leaves a band of
    a few sigmas now and then, and comes back; a ramp does not); the level is the median of
    ``x`` over the run, iterated from the peak value (the peak of a noisy input lies above its
    plateau). Each end is then placed at the corner between the plateau and the ramp next to
    it (:func:`_corner`), on the raw input: the band test alone ends the hold where the ramp
    leaves the band, which is later the flatter the ramp is against the noise.
    """
    level, run = smooth[peak], None
    for _ in range(5):
        near = np.flatnonzero(np.abs(smooth - level) <= band)
        if not abs(smooth[peak] - level) <= band:
            return peak, peak
        breaks = np.flatnonzero(np.diff(near) > 2 * w + 1)
        starts, ends = near[np.r_[0, breaks + 1]], near[np.r_[breaks, near.size - 1]]
        k = int(np.searchsorted(ends, peak))
        if (starts[k], ends[k]) == run:
            break
        run = (int(starts[k]), int(ends[k]))
        level = float(np.median(x[run[0]:run[1] + 1]))
    start, end = run
    outwards = np.arange(max(start, end - w), min(x.size, end + 3 * w + 1))
    end = int(outwards[_corner(x[outwards] - level, sigma)])
    inwards = np.arange(min(end, start + w), max(-1, start - 3 * w - 1), -1)
    start = int(inwards[_corner(x[inwards] - level, sigma)])
    return start, end


def _corner(d, sigma) -> int:
    """Last sample of a plateau followed by a ramp: the least-squares continuous hinge
    ``d = 0`` up to the corner ``c`` and ``m (i - c)`` after it, where ``d`` is the deviation
    from the plateau level from inside the plateau outwards [unit of x]. A hinge that does not
    beat the plateau alone by (5 σ)² is no corner: the plateau goes on to the last sample."""
    i = np.arange(d.size, dtype=float)
    inside = np.cumsum(d ** 2)
    best, best_sse = d.size - 1, inside[-1] - 25.0 * sigma ** 2
    for c in range(d.size - 1):
        k, after = i[c + 1:] - c, d[c + 1:]
        m = float(k @ after) / float(k @ k)
        sse = inside[c] + float(((after - m * k) ** 2).sum())
        if sse < best_sse:
            best, best_sse = c, sse
    return best


def _first_at_least(values, level) -> int | None:
    hits = np.flatnonzero(np.asarray(values, float) >= level)
    return int(hits[0]) if hits.size else None


def classify_regions(branch, p_ref, jump_in_bar=None) -> tuple[np.ndarray, np.ndarray]:
    """Pressure band of every sample, and whether it is in the threshold/jump-in window.

    Parameters
    ----------
    branch : array of str
        ``apply``, ``hold`` or ``release`` per sample, in order along the apply branch
    p_ref : array
        Measured reference pressure [bar]
    jump_in_bar : float, optional
        Measured jump-in pressure [bar]; the window ends 5 bar above it (5 bar without one)

    Returns
    -------
    band : numpy.ndarray of str
        ``below_10_bar``, ``10_40_bar``, ``above_40_bar`` on the apply branch, else the branch
    threshold_jump_in : numpy.ndarray of bool
    """
    branch = np.asarray(branch, dtype=object)
    p = np.asarray(p_ref, dtype=float)
    band = branch.copy()
    apply = branch == "apply"
    band[apply & (p < 10.0)] = "below_10_bar"
    band[apply & (p >= 10.0) & (p <= 40.0)] = "10_40_bar"
    band[apply & (p > 40.0)] = "above_40_bar"
    band[apply & ~np.isfinite(p)] = "below_10_bar"
    window = np.zeros(branch.shape, dtype=bool)
    idx = np.flatnonzero(apply)
    if idx.size:
        p_apply = np.nan_to_num(p[idx], nan=0.0)
        start = _first_at_least(p_apply, 0.5)
        if start is not None:
            end_level = (jump_in_bar or 0.0) + 5.0
            end = _first_at_least(p_apply[start:], end_level)
            end = idx.size - 1 if end is None else start + end
            lead = max(1, int(0.05 * idx.size))
            window[idx[max(0, start - lead):end + 1]] = True
    return band, window


def _reference_pressure(columns) -> str | None:
    return next((c for c in PRESSURES if c in columns), None)


# ----------------------------------------------------------------------------- predictions


def _static_mode(config: str) -> str | None:
    from brakecalc.configs import get_config

    return get_config(config).static_mode


def predict_static(data: pd.DataFrame, params: BrakeSystem, mode: str = "normal",
                   driven_by: str | None = None) -> pd.DataFrame:
    """Static-model prediction at every sample of a record, in canonical channels.

    Parameters
    ----------
    data : DataFrame
        The record: ``time_s`` (optional) and ``pedal_force_N`` and/or ``pedal_travel_mm``
    params : BrakeSystem
        Parameter set
    mode : str
        Static mode (``normal``, ``booster_failed``, ``primary_failed``, ``secondary_failed``)
    driven_by : str, optional
        ``pedal_force_N`` (default when present) or ``pedal_travel_mm``: the measured channel the
        static model is evaluated at

    Returns
    -------
    DataFrame
        ``time_s`` (if given), ``pedal_force_N`` [N], ``pushrod_force_N`` [N],
        ``pedal_travel_mm`` [mm], every pressure channel [bar], ``deceleration_mps2`` [m/s²].

    Notes
    -----
    Driven by travel, the static pressure is found by inverse interpolation of the static
    travel-pressure curve (pedal travel rises monotonically with pressure); travel inside the
    dead stroke and clearances gives zero pressure.
    """
    driven_by = driven_by or next((c for c in INPUTS if c in data.columns), None)
    if driven_by not in INPUTS or driven_by not in data.columns:
        raise ParameterError(
            "the record needs a pedal_force_N or pedal_travel_mm channel for the static model "
            f"(it has {', '.join(map(str, data.columns))})")
    model = StaticModel(params, mode)
    x = np.clip(data[driven_by].to_numpy(float), 0.0, None)
    if driven_by == "pedal_force_N":
        F = x
        p = model.pressure(F)
    else:
        p_grid = np.r_[0.0, np.geomspace(1e-3, 400.0, 2000)] * BAR
        s_grid = np.maximum.accumulate(model.travel(p_grid) * 1e3)
        # beyond the largest travel of the grid the pressure is held at the grid's end
        p = np.interp(x, s_grid, p_grid)
        p = np.where(x <= s_grid[1], 0.0, p)
        F = model.pedal_force_for(p)
    out = {} if "time_s" not in data.columns else {"time_s": data["time_s"].to_numpy(float)}
    p_bar = np.asarray(p, float) / BAR
    out.update({
        "pedal_force_N": np.asarray(F, float),
        "pushrod_force_N": np.asarray(F, float) * model.L_p,
        "pedal_travel_mm": np.asarray(model.travel(p), float) * 1e3 if driven_by == "pedal_force_N"
        else x,
    })
    for name in PRESSURES:
        out[name] = p_bar
    if mode == "secondary_failed":
        out["pressure_secondary_bar"] = np.zeros_like(p_bar)
    elif mode == "primary_failed":
        out["pressure_primary_bar"] = np.zeros_like(p_bar)
    out["deceleration_mps2"] = np.asarray(model.deceleration(p), float)
    return pd.DataFrame(out)


def dynamic_available() -> bool:
    """Whether the dynamic model (``brakecalc.dynamic.simulate``) is installed yet."""
    try:
        from brakecalc.dynamic import simulate  # noqa: F401
    except ImportError:
        return False
    return True


def predict_dynamic(data: pd.DataFrame, params: BrakeSystem, config: str = "full",
                    driven_by: str | None = None) -> pd.DataFrame:
    """Dynamic-model prediction driven by the record's own input, at the record's times.

    Parameters
    ----------
    data : DataFrame
        The record: ``time_s`` and ``pedal_travel_mm`` and/or ``pedal_force_N``
    params : BrakeSystem
        Parameter set
    config : str
        Rig or car configuration of :mod:`brakecalc.configs`
    driven_by : str, optional
        Input channel; default travel when present, else force

    Returns
    -------
    DataFrame
        Canonical channels interpolated onto the record's ``time_s``.

    Raises
    ------
    BrakecalcError
        The dynamic model is not available, or its solver failed.
    """
    # The one place that touches the dynamic model: everything else works on its frame.
    try:
        from brakecalc.dynamic import simulate
        from brakecalc.dynamic.inputs import from_frame
    except ImportError:
        raise BrakecalcError(
            "the dynamic model is not available in this version of brakecalc; "
            "compare with --model static") from None
    drive = from_frame(data, driven_by)
    frame = simulate(params, config, drive).to_frame()
    t = data["time_s"].to_numpy(float)
    t_sim = frame["time_s"].to_numpy(float)
    out = {"time_s": t}
    for name in CHANNELS:
        if name != "time_s" and name in frame.columns:
            out[name] = np.interp(t - t[0], t_sim - t_sim[0], frame[name].to_numpy(float),
                                  right=np.nan)
    return pd.DataFrame(out)


def simulate_drive(params: BrakeSystem, drive, config: str = "full", model: str = "dynamic",
                   rate_hz: float = 200.0) -> pd.DataFrame:
    """Run a drive profile (:mod:`brakecalc.dynamic.inputs`) through one model.

    Parameters
    ----------
    params : BrakeSystem
        Parameter set
    drive : Drive
        Pedal force or travel against time
    config : str
        Configuration (the static model takes its ``static_mode``)
    model : str
        ``dynamic`` or ``static`` (quasi-static: the static model at every sample, no
        hysteresis)
    rate_hz : float
        Sample rate of the result [Hz]

    Returns
    -------
    DataFrame
        Canonical channels against ``time_s``.
    """
    if model == "dynamic":
        from brakecalc.dynamic import simulate

        frame = simulate(params, config, drive, rate_hz=rate_hz).to_frame()
        return frame[[c for c in CHANNELS if c in frame.columns]]
    if model != "static":
        raise ParameterError(f"unknown model {model!r}; allowed: static, dynamic")
    mode = _static_mode(config)
    if mode is None:
        raise ParameterError(f"the static model cannot represent configuration {config!r}; "
                             "use the dynamic model")
    t = np.arange(int(math.floor(drive.duration * rate_hz + 1e-9)) + 1) / rate_hz
    value = drive.at(t)
    channel = "pedal_force_N" if drive.kind == "force" else "pedal_travel_mm"
    frame = pd.DataFrame({"time_s": t, channel: value if drive.kind == "force" else value * 1e3})
    return predict_static(frame, params, mode, channel)


# ----------------------------------------------------------------------------- alignment


def _branch_curve(x, y, grid):
    """``y`` of one branch at ``grid`` of its own independent variable ``x`` (NaN outside)."""
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 2:
        return np.full(grid.shape, np.nan)
    frame = pd.DataFrame({"x": x[ok], "y": y[ok]}).groupby("x", sort=True)["y"].mean()
    return np.interp(grid, frame.index.to_numpy(float), frame.to_numpy(float),
                     left=np.nan, right=np.nan)


def align(measured: pd.DataFrame, predictions: dict[str, pd.DataFrame], on: str = "time",
          input_channel: str | None = None) -> pd.DataFrame:
    """Measured and predicted channels side by side on one independent variable.

    Parameters
    ----------
    measured : DataFrame
        Measured record in canonical channels (time order)
    predictions : dict of str to DataFrame
        Model name → its prediction at the measured samples (same rows as ``measured``)
    on : str
        ``time`` (sample by sample), ``pedal_force_N`` or ``pedal_travel_mm`` (each source is
        interpolated at a common grid of that variable, apply and release branches separately)
    input_channel : str, optional
        Channel whose peak splits the branches; default travel when measured, else force

    Returns
    -------
    DataFrame
        ``time_s`` or the grid variable, ``branch``, ``region`` (pressure band, ``hold`` or
        ``release``), ``threshold_jump_in`` (bool) and ``measured_<channel>``,
        ``<model>_<channel>`` columns.
    """
    if on not in ALIGN_ON:
        raise ParameterError(f"cannot align on {on!r}; allowed: {', '.join(ALIGN_ON)}")
    input_channel = input_channel or next((c for c in reversed(INPUTS) if c in measured), None)
    if input_channel is None:
        raise ParameterError("the record has neither pedal_force_N nor pedal_travel_mm")
    branch = split_branches(measured[input_channel].to_numpy(float))
    sources = {"measured": measured, **predictions}
    if on == "time":
        out = {"time_s": measured["time_s"].to_numpy(float), "branch": branch}
        for source, frame in sources.items():
            for name in CHANNELS:
                if name != "time_s" and name in frame.columns:
                    out[f"{source}_{name}"] = frame[name].to_numpy(float)
        aligned = pd.DataFrame(out)
    else:
        if on not in measured.columns:
            raise ParameterError(f"cannot align on {on}: the record has no such channel")
        parts = []
        for part in ("apply", "release"):
            rows = branch == part
            if rows.sum() < 2:
                continue
            x_meas = measured[on].to_numpy(float)[rows]
            lo, hi = np.nanmin(x_meas), np.nanmax(x_meas)
            grid = np.linspace(lo, hi, GRID_POINTS)
            out = {on: grid if part == "apply" else grid[::-1], "branch": part}
            for source, frame in sources.items():
                if on not in frame.columns:
                    continue
                x = frame[on].to_numpy(float)[rows]
                for name in CHANNELS:
                    if name not in ("time_s", on) and name in frame.columns:
                        y = _branch_curve(x, frame[name].to_numpy(float)[rows], grid)
                        out[f"{source}_{name}"] = y if part == "apply" else y[::-1]
            parts.append(pd.DataFrame(out))
        aligned = pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(
            {on: [], "branch": []})
    ref = _reference_pressure([c.removeprefix("measured_") for c in aligned.columns
                               if c.startswith("measured_")])
    p_ref = aligned[f"measured_{ref}"].to_numpy(float) if ref else np.full(len(aligned), np.nan)
    feats = extract_features(_source_frame(aligned, "measured"), input_channel)
    band, window = classify_regions(aligned["branch"].to_numpy(object), p_ref,
                                    feats.get("jump_in_pressure_bar"))
    aligned.insert(2, "region", band)
    aligned.insert(3, "threshold_jump_in", window)
    return aligned


def _source_frame(aligned: pd.DataFrame, source: str) -> pd.DataFrame:
    """The canonical channels of one source out of an aligned table (with ``branch``)."""
    prefix = f"{source}_"
    cols = {c: c.removeprefix(prefix) for c in aligned.columns if c.startswith(prefix)}
    frame = aligned[list(cols)].rename(columns=cols)
    for shared in ("time_s", "pedal_force_N", "pedal_travel_mm"):
        if shared in aligned.columns and shared not in frame.columns:
            frame[shared] = aligned[shared].to_numpy()
    frame["branch"] = aligned["branch"].to_numpy()
    return frame


# ----------------------------------------------------------------------------- metrics


def error_metrics(error, unit: str = "") -> dict[str, Any]:
    """RMSE, largest absolute error and mean error (bias) of an error array.

    Parameters
    ----------
    error : array
        Predicted minus measured; NaN samples are left out [unit]
    unit : str
        Unit of the error, carried into the result

    Returns
    -------
    dict
        ``rmse``, ``max_error`` (largest absolute error), ``bias`` [unit], ``unit``, ``n``;
        the numbers are None without samples.

    Examples
    --------
    >>> error_metrics([2.0, -2.0, 2.0], "bar")
    {'rmse': 2.0, 'max_error': 2.0, 'bias': 0.6666666666666666, 'unit': 'bar', 'n': 3}
    """
    e = np.asarray(error, dtype=float)
    e = e[np.isfinite(e)]
    if e.size == 0:
        return {"rmse": None, "max_error": None, "bias": None, "unit": unit, "n": 0}
    return {"rmse": float(np.sqrt(np.mean(e ** 2))), "max_error": float(np.max(np.abs(e))),
            "bias": float(np.mean(e)), "unit": unit, "n": int(e.size)}


def _region_masks(aligned: pd.DataFrame) -> dict[str, np.ndarray]:
    masks = {"overall": np.ones(len(aligned), dtype=bool)}
    for region in REGIONS:
        if region == "threshold_jump_in":
            masks[region] = aligned["threshold_jump_in"].to_numpy(bool)
        else:
            masks[region] = (aligned["region"] == region).to_numpy(bool)
    return masks


def _metrics(aligned: pd.DataFrame, models, skip: dict[str, str]) -> dict:
    masks = _region_masks(aligned)
    metrics: dict[str, dict] = {}
    for model in models:
        metrics[model] = {}
        for name, chan in CHANNELS.items():
            m_col, p_col = f"measured_{name}", f"{model}_{name}"
            if name == skip.get(model) or m_col not in aligned or p_col not in aligned:
                continue
            err = aligned[p_col].to_numpy(float) - aligned[m_col].to_numpy(float)
            metrics[model][name] = {region: error_metrics(err[mask], chan.unit)
                                    for region, mask in masks.items()}
    return metrics


# ----------------------------------------------------------------------------- features

FEATURES: dict[str, tuple[str, str]] = {
    "threshold_force_N": ("N", f"pedal force where the pressure first reaches "
                               f"{APPLIED_PRESSURE_BAR:g} bar"),
    "jump_in_pressure_bar": ("bar", f"highest pressure within {JUMP_WINDOW_N:g} N of pedal force "
                                    "after the threshold"),
    "boost_slope_bar_per_N": ("bar/N", "slope of pressure against pedal force, fitted "
                                       f"{BOOST_FIT_BAND_BAR[0]:g}-{BOOST_FIT_BAND_BAR[1]:g} bar"),
    "boost_ratio": ("-", "boost ratio implied by that slope, the pedal ratio and the MC bore"),
    "knee_pedal_force_N": ("N", f"pedal force where the pressure falls {KNEE_DROP:.0%} below "
                                "the fitted boost line"),
    "knee_pressure_bar": ("bar", "pressure at the knee point"),
    "travel_at_10_bar_mm": ("mm", "pedal travel where the pressure first reaches 10 bar"),
    "travel_at_50_bar_mm": ("mm", "pedal travel where the pressure first reaches 50 bar"),
    "hysteresis_pressure_travel_bar_mm": ("bar·mm", "area of the pressure-travel loop"),
    "hysteresis_force_travel_J": ("J", "area of the pedal force-travel loop (energy lost)"),
    "pedal_force_at_0_3g_N": ("N", "pedal force where the deceleration first reaches 0.3 g"),
    "pedal_travel_at_0_3g_mm": ("mm", "pedal travel where the deceleration first reaches 0.3 g"),
    "pedal_force_at_0_5g_N": ("N", "pedal force where the deceleration first reaches 0.5 g"),
    "pedal_travel_at_0_5g_mm": ("mm", "pedal travel where the deceleration first reaches 0.5 g"),
}
"""Feature name → (unit, how it is extracted)."""


def _crossing(x, y, level):
    """``x`` where ``y`` first reaches ``level`` (linear between samples), or None."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    i = _first_at_least(y, level)
    if i is None:
        return None
    if i == 0 or y[i] == y[i - 1]:
        return float(x[i])
    return float(x[i - 1] + (level - y[i - 1]) * (x[i] - x[i - 1]) / (y[i] - y[i - 1]))


def _loop_area(x, y):
    """Area enclosed by a closed path (shoelace), absolute [x unit · y unit]."""
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = np.asarray(x, float)[ok], np.asarray(y, float)[ok]
    if x.size < 3:
        return None
    return float(abs(0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)))


def extract_features(frame: pd.DataFrame, input_channel: str | None = None,
                     params: BrakeSystem | None = None) -> dict[str, float | None]:
    """Pedal-feel features of one record or prediction (the same way for every source).

    Parameters
    ----------
    frame : DataFrame
        Canonical channels in time order (or along an aligned grid), optionally ``branch``
    input_channel : str, optional
        Channel whose peak splits the branches when ``branch`` is absent
    params : BrakeSystem, optional
        Gives the pedal ratio and MC bore that turn the boost slope into a boost ratio

    Returns
    -------
    dict
        Keys of :data:`FEATURES`; None where the record does not reach or hold the quantity.
    """
    feats: dict[str, float | None] = dict.fromkeys(FEATURES)
    if "branch" in frame.columns:
        branch = frame["branch"].to_numpy(object)
    else:
        channel = input_channel or next((c for c in reversed(INPUTS) if c in frame), None)
        branch = (split_branches(frame[channel].to_numpy(float)) if channel
                  else np.full(len(frame), "apply", dtype=object))
    apply = frame[branch == "apply"]
    p_name = _reference_pressure(frame.columns)
    has = {c: c in frame.columns and frame[c].notna().any() for c in CHANNELS}
    if p_name and has["pedal_force_N"] and len(apply) > 1:
        F, p = apply["pedal_force_N"].to_numpy(float), apply[p_name].to_numpy(float)
        F_th = _crossing(F, p, APPLIED_PRESSURE_BAR)
        feats["threshold_force_N"] = F_th
        if F_th is not None:
            window = (F >= F_th) & (F <= F_th + JUMP_WINDOW_N)
            if window.any():
                feats["jump_in_pressure_bar"] = float(np.nanmax(p[window]))
        lo, hi = BOOST_FIT_BAND_BAR
        band = np.isfinite(F) & np.isfinite(p) & (p >= lo) & (p <= hi)
        if band.sum() >= 3 and np.ptp(F[band]) > 0:
            slope, intercept = np.polyfit(F[band], p[band], 1)
            feats["boost_slope_bar_per_N"] = float(slope)
            if params is not None:
                si = params.to_si()
                A_mc = float(piston_area(si.master_cylinder.bore))
                feats["boost_ratio"] = float(slope * BAR * A_mc
                                             / (si.pedal.ratio * si.master_cylinder.efficiency))
            above = np.isfinite(F) & np.isfinite(p) & (F > np.max(F[band]))
            line = slope * F + intercept
            drop = above & (p < (1.0 - KNEE_DROP) * line)
            if drop.any():
                i = int(np.flatnonzero(drop)[0])
                feats["knee_pedal_force_N"] = float(F[i])
                feats["knee_pressure_bar"] = float(p[i])
    if p_name and has["pedal_travel_mm"] and len(apply) > 1:
        s, p = apply["pedal_travel_mm"].to_numpy(float), apply[p_name].to_numpy(float)
        feats["travel_at_10_bar_mm"] = _crossing(s, p, 10.0)
        feats["travel_at_50_bar_mm"] = _crossing(s, p, 50.0)
    if has["pedal_travel_mm"]:
        s = frame["pedal_travel_mm"].to_numpy(float)
        if p_name:
            feats["hysteresis_pressure_travel_bar_mm"] = _loop_area(s, frame[p_name].to_numpy(float))
        if has["pedal_force_N"]:
            area = _loop_area(s, frame["pedal_force_N"].to_numpy(float))
            feats["hysteresis_force_travel_J"] = None if area is None else area * 1e-3
    if has["deceleration_mps2"] and len(apply) > 1:
        a = apply["deceleration_mps2"].to_numpy(float)
        for g_level, tag in ((0.3, "0_3g"), (0.5, "0_5g")):
            for channel, key, unit in (("pedal_force_N", "pedal_force_at", "N"),
                                       ("pedal_travel_mm", "pedal_travel_at", "mm")):
                if has[channel]:
                    feats[f"{key}_{tag}_{unit}"] = _crossing(apply[channel].to_numpy(float), a,
                                                             g_level * G)
    return feats


# ----------------------------------------------------------------------------- the job


def record_context(rig, params: BrakeSystem, config: str | None = None
                   ) -> tuple[str, list[str]]:
    """The configuration to model a record in, and every note a result on it carries: the
    import's notes (``import: ...``) first, then :func:`record_conditions`'. The one place
    compare, diagnose and ``simulate --input`` take them from."""
    notes = [f"import: {note}" for note in (getattr(rig, "meta", None) or {}).get("notes", [])]
    config, conditions = record_conditions(rig, params, config)
    return config, notes + conditions


def record_conditions(rig, params: BrakeSystem, config: str | None = None
                      ) -> tuple[str, list[str]]:
    """The configuration to model a record in, and notes on its metadata against the model.

    The configuration is :func:`~brakecalc.fileio.rigdata.config_from_metadata`'s: the one
    asked for, else the record's ``rig_configuration``, else ``full``. The record's
    ``vacuum_bar`` is compared with the parameter set's ``booster.vacuum`` where the model has
    a booster; a difference is **noted, not applied**: the parameter set is the one model
    under test, and the report's parameters are what was simulated (set ``booster.vacuum`` in
    the parameter file to model the test's depression).

    Parameters
    ----------
    rig : RigData
        The record, with its metadata sheet in ``rig.meta["metadata"]``
    params : BrakeSystem
        The parameter set of the model
    config : str, optional
        The configuration asked for (``--config``), None for the record's

    Returns
    -------
    config : str
    notes : list of str
        Where the configuration came from or how it contradicts the metadata; the vacuum.
    """
    from brakecalc.configs import get_config
    from brakecalc.fileio.rigdata import config_from_metadata, metadata_value

    config, note = config_from_metadata(rig, config)
    notes = [note] if note else []
    value = metadata_value(rig, "vacuum_bar")
    if value is None or (isinstance(value, str) and not value.strip()):
        return config, notes
    try:
        vacuum = float(value)
    except (TypeError, ValueError):
        return config, notes + [f"the record's vacuum_bar {value!r} is not a number; not used"]
    booster = get_config(config).booster
    model = params.booster.vacuum
    said = f"the record's metadata says vacuum_bar {vacuum:g} bar"
    if booster == "failed" and vacuum > VACUUM_TOLERANCE_BAR:
        notes.append(f"{said}, but configuration {config!r} models the booster without depression")
    elif booster == "assisting" and vacuum <= VACUUM_TOLERANCE_BAR:
        notes.append(f"{said}: a booster without depression gives no assist, but configuration "
                     f"{config!r} models it with booster.vacuum = {model:g} bar; use "
                     "'booster_failed' if the booster had no vacuum")
    elif booster == "assisting" and abs(vacuum - model) > VACUUM_TOLERANCE_BAR:
        notes.append(f"{said}, the parameter set's booster.vacuum is {model:g} bar; the model "
                     f"uses {model:g} bar (set booster.vacuum to model the test's depression)")
    return config, notes



@dataclass
class ComparisonResult:
    """Measured and predicted, aligned, with errors by region and features of each source."""

    aligned: pd.DataFrame
    metrics: dict
    features: dict
    provenance: dict
    driven_by: dict
    params: BrakeSystem
    config: str
    align_on: str
    measured: pd.DataFrame
    predictions: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)

    @property
    def models(self) -> tuple[str, ...]:
        return tuple(self.predictions)

    def metrics_frame(self) -> pd.DataFrame:
        """One row per model, channel and region: rmse, max_error, bias, unit, n."""
        rows = [{"model": model, "channel": channel, "region": region, **values}
                for model, channels in self.metrics.items()
                for channel, regions in channels.items()
                for region, values in regions.items()]
        return pd.DataFrame(rows, columns=["model", "channel", "region", "rmse", "max_error",
                                           "bias", "unit", "n"])

    def features_frame(self) -> pd.DataFrame:
        """One row per feature: unit, the measured value and each model's."""
        rows = []
        for name, (unit, how) in FEATURES.items():
            row = {"feature": name, "unit": unit}
            for source, values in self.features.items():
                row[source] = values.get(name)
            row["extracted as"] = how
            rows.append(row)
        return pd.DataFrame(rows)

    def summary(self) -> dict:
        """Headline numbers: the overall pressure error of each model, and what drove it."""
        ref = _reference_pressure(self.measured.columns)
        out = {"config": self.config, "align_on": self.align_on,
               "rows": len(self.measured), "models": ", ".join(self.models)}
        for model, how in self.driven_by.items():
            out[f"{model}_driven_by"] = how
        for model in self.models:
            overall = self.metrics.get(model, {}).get(ref, {}).get("overall", {})
            out[f"{model}_rmse_{ref}"] = overall.get("rmse")
            out[f"{model}_max_error_{ref}"] = overall.get("max_error")
        return out

    def to_frame(self) -> pd.DataFrame:
        return self.aligned

    def to_dict(self) -> dict:
        """The JSON document of ``brakecalc compare --json``."""
        return {
            "format": JSON_FORMAT,
            "config": self.config,
            "align_on": self.align_on,
            "driven_by": dict(self.driven_by),
            "metrics": clean(self.metrics),
            "features": clean(self.features),
            "feature_units": {k: u for k, (u, _) in FEATURES.items()},
            "provenance": clean(_jsonable_meta(self.provenance)),
            "notes": list(self.notes),
        }


def _jsonable_meta(meta: Any) -> Any:
    if isinstance(meta, dict):
        return {str(k): _jsonable_meta(v) for k, v in meta.items()}
    if isinstance(meta, (list, tuple)):
        return [_jsonable_meta(v) for v in meta]
    if isinstance(meta, (str, int, float, bool)) or meta is None:
        return meta
    if isinstance(meta, (np.generic,)):
        return meta.item()
    return str(meta)


def compare(rig, params: BrakeSystem, config: str | None = None, model: str = "both",
            align_on: str = "time") -> ComparisonResult:
    """Compare a rig record with the static and/or dynamic model.

    Parameters
    ----------
    rig : RigData
        Measured record (``rig.data`` canonical channels, ``rig.meta`` provenance)
    params : BrakeSystem
        Parameter set of the models
    config : str, optional
        Configuration of the rig or car (:data:`brakecalc.configs.CONFIGS`); by
        default the record's ``rig_configuration`` (metadata), else ``full``. The notes say
        where it came from, when it contradicts the metadata, and a metadata ``vacuum_bar``
        other than the parameters' (:func:`record_conditions`)
    model : str
        ``both``, ``static`` or ``dynamic``. With ``both``, a model that cannot run (the
        dynamic model not yet available, a configuration the static model cannot represent) is
        left out with a note; asked for alone, it is an error.
    align_on : str
        ``time``, ``pedal_force_N`` or ``pedal_travel_mm``

    Returns
    -------
    ComparisonResult
    """
    if model not in ("both", *MODELS):
        raise ParameterError(f"unknown model {model!r}; allowed: both, static, dynamic")
    data = rig.data
    input_channel = rig.input_channel
    if input_channel not in data.columns:
        raise ParameterError(
            "the record has neither pedal_force_N nor pedal_travel_mm: there is nothing to drive "
            f"the models with (channels: {', '.join(data.columns)})")
    wanted = MODELS if model == "both" else (model,)
    predictions: dict[str, pd.DataFrame] = {}
    driven_by: dict[str, str] = {}
    config, notes = record_context(rig, params, config)
    if "static" in wanted:
        mode = _static_mode(config)
        if mode is None:
            why = (f"the static model cannot represent configuration {config!r} (master "
                   "cylinder without the whole hydraulic system); use --model dynamic")
            if model == "static":
                raise ParameterError(why)
            notes.append(why)
        else:
            static_input = "pedal_force_N" if "pedal_force_N" in data.columns else "pedal_travel_mm"
            predictions["static"] = predict_static(data, params, mode, static_input)
            driven_by["static"] = static_input
            if mode != "normal":
                notes.append(f"static model in mode {mode!r} for configuration {config!r}")
    if "dynamic" in wanted:
        try:
            predictions["dynamic"] = predict_dynamic(data, params, config, input_channel)
            driven_by["dynamic"] = input_channel
        except BrakecalcError as exc:
            if model == "dynamic":
                raise
            notes.append(f"dynamic model left out: {exc}")
    aligned = align(data, predictions, align_on, input_channel)
    skip = driven_by if align_on == "time" else {m: align_on for m in predictions}
    metrics = _metrics(aligned, predictions, skip)
    features = {"measured": extract_features(data, input_channel, params)}
    for name, frame in predictions.items():
        features[name] = extract_features(frame.assign(branch=split_branches(
            data[input_channel].to_numpy(float))), input_channel, params)
    return ComparisonResult(aligned=aligned, metrics=metrics, features=features,
                            provenance=dict(rig.meta), driven_by=driven_by, params=params,
                            config=str(config), align_on=align_on, measured=data,
                            predictions=predictions, notes=notes)


# ----------------------------------------------------------------------------- mapping fix


def report_workbook(result: ComparisonResult):
    """The report workbook: summary, metrics, features, aligned data, charts, parameters."""
    from openpyxl.chart import Reference, ScatterChart, Series

    from brakecalc.fileio.excel import write_cell
    from brakecalc.fileio.results_io import build_workbook

    summary = {**result.summary(), "notes": "; ".join(result.notes) or "-"}
    tables = {"metrics": result.metrics_frame(), "features": result.features_frame(),
              "aligned": result.aligned}
    wb = build_workbook(tables, summary, result.params)
    ws = wb.create_sheet("provenance", 1)
    write_cell(ws, 1, 1, "key")
    write_cell(ws, 1, 2, "value")
    for r, (key, value) in enumerate(_jsonable_meta(result.provenance).items(), start=2):
        write_cell(ws, r, 1, key)
        write_cell(ws, r, 2, value if isinstance(value, (str, int, float, type(None)))
                   else str(value))
    ws.column_dimensions["A"].width = 22
    ws.column_dimensions["B"].width = 90

    data_ws = wb["aligned"]
    cols = {str(c): i + 1 for i, c in enumerate(result.aligned.columns)}
    n = len(result.aligned) + 1
    charts = wb.create_sheet("charts", 1)
    ref = _reference_pressure(result.measured.columns)
    sources = ["measured", *result.models]

    def x_col(source, x):
        return cols.get(f"{source}_{x}") or cols.get(x)

    plots = [("Pressure against pedal force", "pedal_force_N", ref),
             ("Pressure against pedal travel", "pedal_travel_mm", ref),
             ("Pressure against time", "time_s", ref),
             ("Pedal force against pedal travel", "pedal_travel_mm", "pedal_force_N")]
    anchor_row = 1
    for title, x, y in plots:
        if y is None:
            continue
        chart = ScatterChart()
        chart.title = title
        chart.style = 13
        chart.x_axis.title = _axis_title(x)
        chart.y_axis.title = _axis_title(y)
        chart.height, chart.width = 9, 16
        added = False
        for source in sources:
            xc, yc = x_col(source, x), cols.get(f"{source}_{y}")
            if not xc or not yc or xc == yc:
                continue
            xs = Reference(data_ws, min_col=xc, min_row=2, max_row=n)
            ys = Reference(data_ws, min_col=yc, min_row=1, max_row=n)
            series = Series(ys, xs, title_from_data=True)
            series.marker.symbol = "none"
            series.smooth = False
            chart.series.append(series)
            added = True
        if added:
            # openpyxl scatter charts hide their axes unless told otherwise
            chart.x_axis.delete = False
            chart.y_axis.delete = False
            charts.add_chart(chart, f"A{anchor_row}")
            anchor_row += 19
    return wb


def _axis_title(channel: str) -> str:
    chan = CHANNELS.get(channel)
    if chan is None:
        return channel
    return f"{channel.removesuffix('_' + chan.unit.replace('/', 'p').replace('²', '2'))} [{chan.unit}]"


def write_report(result: ComparisonResult, path, refuse_overwrite_of=None) -> Path:
    """Write the report workbook atomically; never over the measured input file.

    Parameters
    ----------
    result : ComparisonResult
    path : str or os.PathLike
        Destination .xlsx [-]
    refuse_overwrite_of : path or list of paths, optional
        Further input files to protect (the parameter file) [-]
    """
    from brakecalc.errors import InputFileError
    from brakecalc.fileio.excel import atomic_save_workbook

    if Path(path).suffix.lower() != ".xlsx":
        raise InputFileError(f"the comparison report is an .xlsx workbook, not {Path(path).name!r}")
    refuse = [p for p in [result.provenance.get("file")] if p]
    if refuse_overwrite_of:
        refuse += [refuse_overwrite_of] if isinstance(refuse_overwrite_of, (str, Path)) \
            else list(refuse_overwrite_of)
    return atomic_save_workbook(report_workbook(result), path, refuse_overwrite_of=refuse)


def report_bytes(result: ComparisonResult) -> bytes:
    """The report workbook as bytes (for a download button)."""
    buffer = io.BytesIO()
    report_workbook(result).save(buffer)
    return buffer.getvalue()


# ----------------------------------------------------------------------------- sample data

SAMPLE_NOTE = ("SIMULATED DATA, not a measurement: made by brakecalc.compare.sample_rig_frame "
               "from the {model} model of the built-in thesis car ({changes}), with a time base "
               "and Gaussian sensor noise, for trying the comparison. Regenerate with "
               "`python -m brakecalc.compare --write-sample {model}`.")

#: How the sample's "rig" differs from the default set, so that the comparison shows errors.
SAMPLE_CHANGES = {"fluid.entrained_air": 0.4, "booster.jump_in_pressure": 12.0}


def sample_rig_frame(seed: int = 4, rate_hz: float = 200.0, peak_N: float = 300.0,
                     ramp_s: float = 2.0, hold_s: float = 1.0, model: str = "auto"):
    """A simulated rig record: pedal force ramp, hold and release, with sensor noise.

    ``model="auto"`` uses the dynamic model when it is available, else the static model with a
    friction-like force offset on the release branch (the static model alone has no
    hysteresis); ``"static"`` or ``"dynamic"`` force the choice.

    Returns
    -------
    (DataFrame, dict)
        Canonical channels, and the metadata (rig configuration, note that it is simulated).
    """
    from brakecalc.params import default

    params = default().with_values(SAMPLE_CHANGES)
    changes = ", ".join(f"{k} = {v:g}" for k, v in SAMPLE_CHANGES.items())
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 2 * ramp_s + hold_s + 0.5, 1.0 / rate_hz)
    F = np.interp(t, [0, 0.25, 0.25 + ramp_s, 0.25 + ramp_s + hold_s, 0.25 + 2 * ramp_s + hold_s],
                  [0, 0, peak_N, peak_N, 0])
    frame = pd.DataFrame({"time_s": t, "pedal_force_N": F})
    used = "static"
    if model == "dynamic" or (model == "auto" and dynamic_available()):
        try:
            pred = predict_dynamic(frame, params, "full", "pedal_force_N")
            used = "dynamic"
        except BrakecalcError:
            if model == "dynamic":
                raise
            used = "static"
    if used == "static":
        # on release (once the force is 1 % below its peak), seal friction and booster valve
        # travel hold the pressure back: model it as the force seen by the static model being
        # 12 N lower
        release = np.arange(F.size) > np.flatnonzero(F >= 0.99 * peak_N)[-1]
        F_eff = np.where(release, np.clip(F - 12.0, 0.0, None), F)
        pred = predict_static(frame.assign(pedal_force_N=F_eff), params, "normal")
    noise = {"pedal_force_N": 1.0, "pedal_travel_mm": 0.2, "pressure_primary_bar": 0.3,
             "pressure_secondary_bar": 0.3, "deceleration_mps2": 0.05}
    out = {"time_s": t, "pedal_force_N": F + rng.normal(0, noise["pedal_force_N"], t.size)}
    for name in ("pedal_travel_mm", "pressure_primary_bar", "pressure_secondary_bar",
                 "deceleration_mps2"):
        out[name] = pred[name].to_numpy(float) + rng.normal(0, noise[name], t.size)
    data = pd.DataFrame(out).round(4)
    meta = {
        "rig_configuration": "full",
        "vacuum_bar": params.booster.vacuum,
        "fluid_temperature_C": 20,
        "date": "simulated",
        "operator": "brakecalc",
        "notes": SAMPLE_NOTE.format(model=used, changes=changes),
        "simulated": True,
    }
    return data, meta


def write_sample_rig_data(path=SAMPLE_RIG_DATA, model: str = "auto") -> Path:
    """Regenerate the packaged sample rig data (``brakecalc/data/sample_rig_data.xlsx``)."""
    from brakecalc.fileio.rigtemplate import write_rig_data

    data, meta = sample_rig_frame(model=model)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    return write_rig_data(data, path, meta=meta)


if __name__ == "__main__":  # pragma: no cover
    args = sys.argv[1:]
    if args[:1] == ["--write-sample"]:
        print(write_sample_rig_data(model=args[1] if len(args) > 1 else "auto"))
    else:
        print("usage: python -m brakecalc.compare --write-sample [auto|static|dynamic]")
