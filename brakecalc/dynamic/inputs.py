"""Drive profiles of the dynamic model: what the foot, the dead weights or the robot do.

A :class:`Drive` is a piecewise-linear table of either the pedal force (force control: dead
weights, a human driver, the robot in force mode) or the pedal travel (travel control: the brake
robot of [1]_ section 4.7.2, which moves the pedal at a set speed). Values are SI inside
(N, m); the constructors take the engineering units an engineer types (N, N/s, mm, mm/s).

References
----------
.. [1] H. P. Ho, "The influence of braking system component design parameters on pedal force
   and displacement characteristics", PhD thesis, University of Bradford, 2009.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from brakecalc.dynamic.limits import (  # noqa: F401 (MAX_STEPS for the solver)
    MAX_DURATION_S, MAX_PEDAL_FORCE_N, MAX_PEDAL_TRAVEL_MM, MAX_STEPS)
from brakecalc.errors import ParameterError


@dataclass(frozen=True)
class Drive:
    """A pedal force [N] or pedal travel [m] against time [s], linear between points."""

    kind: str  # "force" or "travel"
    time: np.ndarray  # [s], strictly increasing, starting at 0
    value: np.ndarray  # pedal force [N] or pedal travel [m]
    description: str = ""

    def __post_init__(self):
        if self.kind not in ("force", "travel"):
            raise ParameterError(f"drive kind must be 'force' or 'travel', not {self.kind!r}")
        t, v = np.asarray(self.time, float), np.asarray(self.value, float)
        if t.ndim != 1 or t.shape != v.shape or len(t) < 2:
            raise ParameterError("a drive table needs at least two (time, value) rows of equal length")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
            raise ParameterError("the drive table contains empty or non-numeric values")
        if np.any(np.diff(t) <= 0):
            i = int(np.argmax(np.diff(t) <= 0))
            raise ParameterError(f"drive time must increase strictly; row {i + 2} "
                                 f"({t[i + 1]:g} s) does not follow {t[i]:g} s")
        if np.any(v < 0):
            raise ParameterError("pedal force and pedal travel of a drive must not be negative")
        _check_limits(self.kind, t, v, self.description)
        object.__setattr__(self, "time", t - t[0])
        object.__setattr__(self, "value", v)

    @property
    def duration(self) -> float:
        """Length of the drive [s]."""
        return float(self.time[-1])

    def at(self, t):
        """Pedal force [N] or travel [m] at time(s) ``t`` [s] (held after the end)."""
        return np.interp(t, self.time, self.value)


def force_ramp(peak_N: float, rate_N_per_s: float = 200.0, hold_s: float = 1.0,
               release_rate_N_per_s: float | None = None, rest_s: float = 0.2) -> Drive:
    """Pedal force ramp: 0 → peak at a rate, hold, back to 0, rest.

    Parameters
    ----------
    peak_N : float
        Peak pedal force [N]
    rate_N_per_s : float
        Apply rate [N/s]
    hold_s : float
        Hold time at the peak [s]
    release_rate_N_per_s : float, optional
        Release rate [N/s]; default the apply rate
    rest_s : float
        Time at zero force after the release [s]
    """
    _positive(peak_N=peak_N, rate_N_per_s=rate_N_per_s)
    release = rate_N_per_s if release_rate_N_per_s is None else release_rate_N_per_s
    _positive(release_rate_N_per_s=release)
    t_up, t_down = peak_N / rate_N_per_s, peak_N / release
    t = np.cumsum([0.0, t_up, max(hold_s, 0.0), t_down, max(rest_s, 0.0)])
    v = np.array([0.0, peak_N, peak_N, 0.0, 0.0])
    keep = np.r_[True, np.diff(t) > 0]
    return Drive("force", t[keep], v[keep],
                 f"force ramp to {peak_N:g} N at {rate_N_per_s:g} N/s, hold {hold_s:g} s")


def travel_ramp(peak_mm: float, speed_mm_per_s: float = 50.0, hold_s: float = 1.0,
                release_speed_mm_per_s: float | None = None, rest_s: float = 0.2) -> Drive:
    """Pedal travel ramp like the brake robot: 0 → peak at a speed, hold, back, rest.

    Parameters
    ----------
    peak_mm : float
        Pedal travel to reach [mm]
    speed_mm_per_s : float
        Pedal speed [mm/s] (the thesis car tests used 50 and 100 mm/s)
    hold_s : float
        Hold time [s]
    release_speed_mm_per_s : float, optional
        Release speed [mm/s]; default the apply speed
    rest_s : float
        Time at zero travel after the release [s]
    """
    _positive(peak_mm=peak_mm, speed_mm_per_s=speed_mm_per_s)
    release = speed_mm_per_s if release_speed_mm_per_s is None else release_speed_mm_per_s
    _positive(release_speed_mm_per_s=release)
    t = np.cumsum([0.0, peak_mm / speed_mm_per_s, max(hold_s, 0.0), peak_mm / release,
                   max(rest_s, 0.0)])
    v = np.array([0.0, peak_mm, peak_mm, 0.0, 0.0]) * 1e-3
    keep = np.r_[True, np.diff(t) > 0]
    return Drive("travel", t[keep], v[keep],
                 f"travel ramp to {peak_mm:g} mm at {speed_mm_per_s:g} mm/s, hold {hold_s:g} s")


def from_table(time_s, values, kind: str, description: str = "table") -> Drive:
    """A drive from a force-time [s, N] or travel-time [s, mm] table."""
    values = np.asarray(values, float)
    return Drive(kind, np.asarray(time_s, float), values * (1e-3 if kind == "travel" else 1.0),
                 description)


def from_frame(frame: pd.DataFrame, channel: str | None = None) -> Drive:
    """A drive from a rig record in canonical channels (``time_s`` and the input channel).

    Parameters
    ----------
    frame : DataFrame
        Columns ``time_s`` and ``pedal_travel_mm`` and/or ``pedal_force_N``.
    channel : str, optional
        Which column drives the model; default ``pedal_travel_mm`` if present (the robot
        controls travel), else ``pedal_force_N``.
    """
    if "time_s" not in frame.columns:
        raise ParameterError("the rig record has no 'time_s' column to drive the model with")
    if channel is None:
        channel = next((c for c in ("pedal_travel_mm", "pedal_force_N") if c in frame.columns), None)
    if channel not in ("pedal_travel_mm", "pedal_force_N") or channel not in frame.columns:
        raise ParameterError(
            f"cannot drive the model with channel {channel!r}: the record needs 'pedal_travel_mm' "
            f"or 'pedal_force_N' (it has {', '.join(map(str, frame.columns))})")
    data = frame[["time_s", channel]].apply(pd.to_numeric, errors="coerce").dropna()
    data = data.sort_values("time_s").drop_duplicates("time_s")
    if len(data) < 2:
        raise ParameterError(f"the rig record has fewer than two usable rows of {channel}")
    # Sensors read slightly negative at rest; the model's inputs cannot be.
    values = np.clip(data[channel].to_numpy(float), 0.0, None)
    kind = "travel" if channel == "pedal_travel_mm" else "force"
    return from_table(data["time_s"].to_numpy(float), values, kind, f"rig channel {channel}")


def _check_limits(kind: str, t: np.ndarray, v: np.ndarray, description: str) -> None:
    """Refuse a drive beyond what a driver, the rig or a run's memory allows."""
    what = f"the drive ({description})" if description else "the drive"
    i = int(np.argmax(v))
    if kind == "force" and v[i] > MAX_PEDAL_FORCE_N:
        raise ParameterError(
            f"{what} asks for a pedal force of {v[i]:g} N (at t = {t[i] - t[0]:g} s); at most "
            f"{MAX_PEDAL_FORCE_N:g} N is allowed (a strong driver pushes about 1500 N, the "
            f"thesis rig went to 800 N)")
    if kind == "travel" and v[i] * 1e3 > MAX_PEDAL_TRAVEL_MM:
        raise ParameterError(
            f"{what} asks for a pedal travel of {v[i] * 1e3:g} mm (at t = {t[i] - t[0]:g} s); "
            f"at most {MAX_PEDAL_TRAVEL_MM:g} mm is allowed (more than any passenger-car pedal "
            f"travels)")
    duration = float(t[-1] - t[0])
    if duration > MAX_DURATION_S:
        raise ParameterError(
            f"{what} lasts {duration:g} s; at most {MAX_DURATION_S:g} s is allowed "
            f"(6·10⁵ integration steps at the model's 1 kHz keep a run below about 0.5 GB "
            f"of memory): shorten the hold or the ramp, or cut the record into pieces")


def _positive(**values: float) -> None:
    for name, value in values.items():
        if not (value > 0 and np.isfinite(value)):
            raise ParameterError(f"{name} must be a positive number, not {value!r}")
