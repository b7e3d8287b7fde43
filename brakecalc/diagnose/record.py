"""The rig record as a diagnosis uses it: outputs, regions, cycles and the drives.

:func:`prepare_record` checks the record, picks the channels the model is compared on (every
pressure, the other input channel, the deceleration), classifies each sample into the regions
of the pedal-feel curve per apply-release cycle, and builds the two drives: the record's input
de-noised (:func:`brakecalc.signals.denoise_input`) at every sample for the full simulation,
and a few hundred points along it for the quasi-static surrogate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from brakecalc.channels import CHANNELS
from brakecalc.effects import REGIONS
from brakecalc.errors import ParameterError
from brakecalc.features import classify_regions, extract_features
from brakecalc.signals import cycles, denoise_input, split_branches

__all__ = ["Record", "prepare_record", "driven_record", "DRIVES", "QS_POINTS"]

#: ``--drive`` choice → the channel the model is driven with
DRIVES = {"travel": "pedal_travel_mm", "force": "pedal_force_N"}

#: Points along the drive for the quasi-static surrogate [-]
QS_POINTS = 320
#: Fewest usable rows of a record [-]
MIN_ROWS = 20
#: Window of the record's slopes against its input (:func:`input_slopes`) [s], at least
#: :data:`SLOPE_MIN_SAMPLES` samples
SLOPE_WINDOW_S = 0.05
SLOPE_MIN_SAMPLES = 5


@dataclass
class Record:
    """A rig record prepared for the diagnosis."""

    data: pd.DataFrame
    input_channel: str
    channels: tuple[str, ...]  # the outputs compared
    time: np.ndarray  # [s], starting at 0
    y: dict  # channel -> measured values
    sigma: dict  # channel -> noise estimate (canonical unit)
    region: np.ndarray  # per sample: pressure band, hold or release
    window: np.ndarray  # per sample: in the threshold / jump-in window
    cycles: np.ndarray  # per sample: index of the apply-release cycle
    rate_hz: float
    drive: object  # Drive from the record's input (every sample)
    qs_drive: object  # Drive at the surrogate's points
    #: channel -> the record's slope against its input per sample (dy/dx, :func:`input_slopes`):
    #: the input's noise reaches each channel through it (:meth:`scale`); None: not used
    slopes: dict | None = None
    input_sigma: float = 0.0  # noise of the input channel [its unit]

    def scale(self, c: str):
        """The residual scale of channel ``c``: its noise σ, or under a force drive the
        effective noise ``√(σ² + (dy/dx σ_x)²)`` per sample (the input's noise σ_x reaches
        the channel through the record's slope against it: Orear's effective variance)."""
        sigma = self.sigma[c]
        if not self.slopes or c not in self.slopes:
            return sigma
        return np.sqrt(sigma ** 2 + (self.slopes[c] * self.input_sigma) ** 2)

    @property
    def n(self) -> int:
        """Samples compared, all channels together [-]."""
        return len(self.time) * len(self.channels)

    def masks(self) -> dict[str, np.ndarray]:
        """Per region (and ``overall``): which samples are in it."""
        out = {"overall": np.ones(len(self.time), bool)}
        for region in REGIONS:
            out[region] = self.window if region == "threshold_jump_in" else self.region == region
        return out


def _qs_points(t: np.ndarray, x: np.ndarray, n_points: int) -> tuple[np.ndarray, np.ndarray]:
    """Sample indices for the surrogate: even in input path length, plus one per 0.1 s; and the
    input smoothed by a short running median (the surrogate's values there)."""
    k = max(3, min(len(x) // 8, 9))
    smooth = pd.Series(x).rolling(k, center=True, min_periods=1).median().to_numpy()
    path = np.r_[0.0, np.cumsum(np.abs(np.diff(smooth)))]
    marks = np.linspace(0.0, path[-1], n_points) if path[-1] > 0 else np.array([0.0])
    by_path = np.searchsorted(path, marks).clip(0, len(x) - 1)
    by_time = np.searchsorted(t, np.arange(0.0, t[-1], 0.1)).clip(0, len(x) - 1)
    return np.unique(np.r_[0, by_path, by_time, len(x) - 1]), smooth


def prepare_record(rig, drive: str | None = None) -> Record:
    """The record as the diagnosis uses it (see :class:`Record`).

    Parameters
    ----------
    rig : RigData
        Measured record in canonical channels (``read_rig_data``)
    drive : str, optional
        ``"travel"`` or ``"force"``: the channel the model is driven with (default: the
        record's travel when it has one, else its force)

    Raises
    ------
    ParameterError
        No time, no input or no pressure channel, fewer than 20 usable rows, or a time that
        does not increase.
    """
    from brakecalc.dynamic.inputs import from_frame, from_table

    data = rig.data
    if "time_s" not in data.columns:
        raise ParameterError("the rig record needs a time_s column for the dynamic model")
    if drive is not None and drive not in DRIVES:
        raise ParameterError(f"the drive is 'travel' or 'force', not {drive!r}")
    input_channel = DRIVES[drive] if drive else rig.input_channel
    if drive and input_channel not in data.columns:
        raise ParameterError(f"the rig record has no {input_channel} to drive the model by "
                             f"{drive} (channels: {', '.join(map(str, data.columns))})")
    if input_channel not in data.columns:
        raise ParameterError(
            "the rig record has neither pedal_travel_mm nor pedal_force_N: there is nothing to "
            f"drive the model with (channels: {', '.join(map(str, data.columns))})")
    other = "pedal_force_N" if input_channel == "pedal_travel_mm" else "pedal_travel_mm"
    pressures = [c for c, ch in CHANNELS.items() if ch.kind == "pressure" and c in data.columns]
    if not pressures:
        raise ParameterError("the rig record has no pressure channel to compare the model with")
    channels = tuple(pressures + [c for c in (other, "deceleration_mps2") if c in data.columns])
    data = data.dropna(subset=[input_channel]).reset_index(drop=True)
    if len(data) < MIN_ROWS:
        raise ParameterError(f"the rig record has only {len(data)} usable rows; the diagnosis "
                             f"needs at least {MIN_ROWS}")
    t = data["time_s"].to_numpy(float)
    t = t - t[0]
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise ParameterError("time_s of the rig record must increase strictly")
    rate = 1.0 / float(np.median(dt))
    x = data[input_channel].to_numpy(float)
    cycle = cycles(x)
    region = np.empty(len(t), dtype=object)
    window = np.zeros(len(t), bool)
    p_ref = data[pressures[0]].to_numpy(float)
    for c in np.unique(cycle):
        rows = cycle == c
        branch = split_branches(x[rows])
        feats = extract_features(data[rows].assign(branch=branch), input_channel)
        region[rows], window[rows] = classify_regions(branch, p_ref[rows],
                                                      feats.get("jump_in_pressure_bar"))
    x_drive, x_sigma = denoise_input(t, x)
    drive = from_frame(data.assign(time_s=t, **{input_channel: x_drive}), input_channel)
    idx, smooth = _qs_points(t, x_drive, QS_POINTS)
    qs_drive = from_table(t[idx], np.clip(smooth[idx], 0.0, None), drive.kind,
                          "surrogate points of the record")
    y = {c: data[c].to_numpy(float) for c in channels}
    sigma = {c: 1.0 for c in channels}  # replaced by the noise of the initial residual
    slopes = (input_slopes(t, x_drive, y, rate, x_sigma)
              if input_channel == "pedal_force_N" else None)
    return Record(data=data, input_channel=input_channel, channels=channels, time=t, y=y,
                  sigma=sigma, region=region, window=window, cycles=cycle, rate_hz=rate,
                  drive=drive, qs_drive=qs_drive, slopes=slopes, input_sigma=x_sigma)


def input_slopes(t: np.ndarray, x_drive: np.ndarray, y: dict, rate_hz: float,
                 x_sigma: float) -> dict:
    """Each channel's slope against the input, ``dy/dx``, per sample, from the record.

    The model driven by a noisy input is off by the input's error times that slope: under a
    force drive, 0.5 N of drive error is 0.3 bar of pressure on the thesis car (boost and
    pedal ratio: 0.6 bar/N) and millimetres of travel where the pedal moves at almost constant
    force (the booster's threshold); so the residual is scaled by the effective noise
    (:meth:`Record.scale`). The slope is the ratio of the time derivatives of the
    Savitzky-Golay smoothed channel and of the de-noised input over :data:`SLOPE_WINDOW_S`;
    the input's speed is floored at its noise ``x_sigma`` per window (slower, the direction
    of its motion is not known). So a channel that moves while the input holds (the pedal's
    first millimetres against its weak return spring, 0.2 N/mm) has a large slope and a
    small weight, and in a hold the slope is only the derivative of the channel's noise (and of
    what still settles) over the floor: in the holds of the held-out force_clean record at
    200 Hz the weight σ / scale has a median of 0.8 (10th percentile 0.45). Used only for force
    drives: see
    ``docs/design/diagnosis.md``.
    """
    from scipy.signal import savgol_filter

    w = max(SLOPE_MIN_SAMPLES, int(round(SLOPE_WINDOW_S * rate_hz)))
    w = w if w % 2 else w + 1
    if len(t) <= w:
        return {c: np.zeros(len(t)) for c in y}
    dt = float(np.median(np.diff(t)))
    dx = savgol_filter(x_drive, w, 2, deriv=1, delta=dt)
    floor = max(x_sigma, 1e-12) / (w * dt)  # the input's noise per window
    dx = np.where(np.abs(dx) < floor, floor, dx)  # (the slope's sign does not matter)
    out = {}
    for c, values in y.items():
        v = pd.Series(values).interpolate(limit_direction="both").to_numpy(float)
        if not np.isfinite(v).all():
            out[c] = np.zeros(len(t))
            continue
        out[c] = savgol_filter(v, w, 2, deriv=1, delta=dt) / dx
    return out


def driven_record(rig, params, config: str, drive: str | None = None
                  ) -> tuple[Record, dict, list[str]]:
    """The record prepared with the drive the model can follow, the model's first run on it,
    and a note when the drive was changed.

    ``drive`` None: by the record's travel, and by its force when the model cannot follow the
    travel (:class:`~brakecalc.dynamic.solver.DriveLimitError`: more than the largest pedal
    force, the master cylinder's end stop) and the record has a force channel.

    Raises
    ------
    BrakecalcError
        The model cannot be simulated with the record's input.
    """
    from brakecalc.diagnose.evaluation import Evaluator
    from brakecalc.dynamic.solver import DriveLimitError
    from brakecalc.errors import BrakecalcError, SolverError

    record = prepare_record(rig, drive)
    notes = []
    try:
        return record, Evaluator(record, config).full(params), notes
    except DriveLimitError as exc:
        if drive is not None or record.input_channel != "pedal_travel_mm" \
                or "pedal_force_N" not in rig.data.columns:
            raise BrakecalcError(f"the starting model cannot be simulated with this record's "
                                 f"input: {exc}") from None
        notes.append(f"the model cannot follow the record's pedal travel ({exc}); it is "
                     "driven by the record's pedal force instead")
    except SolverError as exc:
        raise BrakecalcError(f"the starting model cannot be simulated with this record's input: "
                             f"{exc}") from None
    record = prepare_record(rig, "force")
    try:
        return record, Evaluator(record, config).full(params), notes
    except SolverError as exc:
        raise BrakecalcError(f"the starting model cannot be simulated with this record's "
                             f"input, by its travel nor by its force: {exc}") from None
