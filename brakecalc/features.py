"""Pedal-feel features and regions of a record, one definition each, for every source.

A feature (the threshold force, the jump-in, travel at 10 bar, a hysteresis area, ...) is read
by :func:`extract_features` the same way from a static curve, a simulation, a rig record and a
model's prediction of it, so that ``threshold_force_N`` means one thing in ``calc``,
``simulate``, ``compare`` and ``diagnose``. :data:`FEATURES` gives each feature's unit and its
definition in words (the README's feature table is generated from it).

:func:`classify_regions` splits the apply branch into the regions of the pedal-feel curve
(:data:`brakecalc.effects.REGIONS`) that comparisons and diagnoses report errors by.

Example
-------
>>> import pandas as pd
>>> F = np.linspace(0.0, 100.0, 201)
>>> p = np.where(F < 30.0, 0.0, 12.0 + 0.5 * (F - 30.0))  # a jump-in of 12 bar at 30 N
>>> # sampled every 0.5 N: the 1 bar crossing lies between 29.5 N (0 bar) and 30 N (12 bar)
>>> f = extract_features(pd.DataFrame({"pedal_force_N": F, "pressure_primary_bar": p}))
>>> [round(f[k], 2) for k in ("threshold_force_N", "jump_in_pressure_bar", "boost_slope_bar_per_N")]
[29.54, 13.25, 0.5]
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from brakecalc.channels import CHANNELS
from brakecalc.signals import first_crossing, loop_area, split_branches

__all__ = ["FEATURES", "extract_features", "classify_regions", "threshold_force",
           "jump_in_pressure", "boost_line", "knee_index", "boost_ratio", "non_reaction_stroke",
           "release_force_drop", "vacuum_valve_reopen_pressure", "response_time",
           "APPLIED_PRESSURE_BAR",
           "JUMP_WINDOW_N", "BOOST_FIT_BAND_BAR", "KNEE_DROP", "DECELERATION_LEVELS_G"]

G = 9.80665  # standard gravity [m/s²]
BAR = 1e5  # [Pa]

#: Pressure at which the brake counts as applied: the threshold force [bar]
APPLIED_PRESSURE_BAR = 1.0
#: Pedal-force window past the threshold in which the jump-in shows [N]
JUMP_WINDOW_N = 3.0
#: Pressure band of the boost-line fit [bar]
BOOST_FIT_BAND_BAR = (20.0, 60.0)
#: The knee is where the curve falls this share below the boost line [-]
KNEE_DROP = 0.05
#: Decelerations at which the pedal force and travel are read [g]: the low, moderate and high
#: deceleration of the Brake Feel Index (Ebert & Kaatz 1994, thesis Table A1)
DECELERATION_LEVELS_G = (0.3, 0.5, 0.8)
#: The response time runs to this share of the peak deceleration [-]
RESPONSE_SHARE = 0.9
#: ... from where the input first exceeds this share of its peak [-]
RESPONSE_START_SHARE = 0.02
#: Pressure levels at which the pedal travel is read [bar]
TRAVEL_LEVELS_BAR = (10.0, 50.0)
#: The non-reaction stroke ends where the pedal force exceeds the threshold by this [N]
NON_REACTION_MARGIN_N = 10.0
#: On release, the force drop is counted until the pressure has fallen this much [bar]
RELEASE_PRESSURE_FALL_BAR = 1.0
#: A release step is the vacuum valve re-opening when the pressure falls this many times
#: faster against the pedal force than the boost line rises [-]
STEEP_FACTOR = 3.0

FEATURES: dict[str, tuple[str, str]] = {
    "threshold_force_N": ("N", f"pedal force where the pressure first reaches "
                               f"{APPLIED_PRESSURE_BAR:g} bar on the apply branch"),
    "jump_in_pressure_bar": ("bar", f"highest pressure within {JUMP_WINDOW_N:g} N of pedal "
                                    "force past the threshold force: the step the booster makes "
                                    "when it starts to assist"),
    "boost_slope_bar_per_N": ("bar/N", "slope of the boost line: pressure against pedal force "
                                       f"fitted on the apply branch from {BOOST_FIT_BAND_BAR[0]:g} "
                                       f"to {BOOST_FIT_BAND_BAR[1]:g} bar"),
    "boost_ratio": ("-", "boost ratio implied by that slope, the pedal ratio and the MC bore"),
    "knee_pedal_force_N": ("N", f"pedal force where the pressure falls {KNEE_DROP:.0%} below "
                                "the boost line"),
    "knee_pressure_bar": ("bar", "pressure at the knee point"),
    "travel_at_10_bar_mm": ("mm", "pedal travel where the pressure first reaches 10 bar on the "
                                  "apply branch"),
    "travel_at_50_bar_mm": ("mm", "pedal travel where the pressure first reaches 50 bar on the "
                                  "apply branch"),
    "non_reaction_stroke_mm": ("mm", "pedal travel where the pedal force first exceeds the "
                                     f"threshold force by {NON_REACTION_MARGIN_N:g} N: the stroke "
                                     "taken at the low, non-reaction force"),
    "release_force_drop_N": ("N", "pedal-force drop on the release branch before the pressure "
                                  f"has fallen {RELEASE_PRESSURE_FALL_BAR:g} bar below its value "
                                  "at the end of the hold"),
    "vacuum_valve_reopen_pressure_bar": ("bar", "pressure on the release branch where it first "
                                                f"falls {STEEP_FACTOR:g}× steeper against the "
                                                "pedal force than the boost line rises"),
    "hysteresis_pressure_force_bar_N": ("bar·N", "area of the pressure-pedal force loop"),
    "hysteresis_pressure_travel_bar_mm": ("bar·mm", "area of the pressure-pedal travel loop"),
    "hysteresis_force_travel_J": ("J", "area of the pedal force-travel loop (energy lost)"),
    "pedal_force_at_0_3g_N": ("N", "pedal force where the deceleration first reaches 0.3 g"),
    "pedal_travel_at_0_3g_mm": ("mm", "pedal travel where the deceleration first reaches 0.3 g"),
    "pedal_force_at_0_5g_N": ("N", "pedal force where the deceleration first reaches 0.5 g"),
    "pedal_travel_at_0_5g_mm": ("mm", "pedal travel where the deceleration first reaches 0.5 g"),
    "pedal_force_at_0_8g_N": ("N", "pedal force where the deceleration first reaches 0.8 g"),
    "pedal_travel_at_0_8g_mm": ("mm", "pedal travel where the deceleration first reaches 0.8 g"),
    "response_time_s": ("s", f"time from the input first exceeding {RESPONSE_START_SHARE:.0%} of "
                             f"its peak to the deceleration first reaching "
                             f"{RESPONSE_SHARE:.0%} of its peak (on a step apply: the brake's "
                             f"response time); a record without time has none"),
}
"""Feature name → (unit, definition). The pressure is the primary circuit's where a record has
it, else the first pressure channel it has; the loops are closed from the last sample to the
first and their areas are absolute; a record without a release branch (a static curve) has
none."""

INPUTS: tuple[str, ...] = ("pedal_force_N", "pedal_travel_mm")
PRESSURES: tuple[str, ...] = tuple(n for n, c in CHANNELS.items() if c.kind == "pressure")


def reference_pressure(columns) -> str | None:
    """The pressure channel features are read from: the first of :data:`PRESSURES` present."""
    return next((c for c in PRESSURES if c in columns), None)


def threshold_force(F, p) -> float | None:
    """Force where the pressure first reaches :data:`APPLIED_PRESSURE_BAR` [N] (apply branch
    arrays: force [N], pressure [bar]); None if never."""
    return first_crossing(F, p, APPLIED_PRESSURE_BAR)


def jump_in_pressure(F, p, F_th: float | None) -> float | None:
    """Highest pressure [bar] while the force is within :data:`JUMP_WINDOW_N` past the
    threshold force ``F_th`` [N] (apply branch arrays); None without a threshold."""
    if F_th is None:
        return None
    F, p = np.asarray(F, float), np.asarray(p, float)
    window = (F >= F_th) & (F <= F_th + JUMP_WINDOW_N)
    return float(np.nanmax(p[window])) if window.any() else None


def boost_line(F, p):
    """Slope [bar/N] and intercept [bar] of pressure against force fitted in
    :data:`BOOST_FIT_BAND_BAR`, and the mask of the samples fitted; ``(None, None, mask)``
    with fewer than 3 samples there (apply branch arrays)."""
    F, p = np.asarray(F, float), np.asarray(p, float)
    lo, hi = BOOST_FIT_BAND_BAR
    band = np.isfinite(F) & np.isfinite(p) & (p >= lo) & (p <= hi)
    if band.sum() < 3 or np.ptp(F[band]) <= 0:
        return None, None, band
    slope, intercept = np.polyfit(F[band], p[band], 1)
    return float(slope), float(intercept), band


def knee_index(F, p) -> int | None:
    """Index of the first sample beyond the boost line's band whose pressure falls
    :data:`KNEE_DROP` below the line (apply branch arrays); None if none."""
    F, p = np.asarray(F, float), np.asarray(p, float)
    slope, intercept, band = boost_line(F, p)
    if slope is None:
        return None
    above = np.isfinite(F) & np.isfinite(p) & (F > np.max(F[band]))
    drop = above & (p < (1.0 - KNEE_DROP) * (slope * F + intercept))
    return int(np.flatnonzero(drop)[0]) if drop.any() else None


def boost_ratio(slope: float, params) -> float:
    """Boost ratio implied by a boost line's slope [bar/N of pedal force]:
    ``slope · A_mc / (L_p η)`` [-]."""
    si = params.to_si()
    A_mc = np.pi / 4 * si.master_cylinder.bore ** 2
    return float(slope * BAR * A_mc / (si.pedal.ratio * si.master_cylinder.efficiency))


def non_reaction_stroke(F, s, F_th: float | None) -> float | None:
    """Pedal travel [mm] where the pedal force [N] first exceeds the threshold force by
    :data:`NON_REACTION_MARGIN_N` (apply branch arrays); None without a threshold."""
    return None if F_th is None else first_crossing(s, F, F_th + NON_REACTION_MARGIN_N)


def release_force_drop(F, p) -> float | None:
    """Pedal-force drop [N] on the release branch (arrays from the end of the hold) before the
    pressure [bar] has fallen :data:`RELEASE_PRESSURE_FALL_BAR` below its first value."""
    F, p = np.asarray(F, float), np.asarray(p, float)
    if p.size < 2:
        return None
    at = first_crossing(F, -p, -(p[0] - RELEASE_PRESSURE_FALL_BAR))
    return None if at is None else float(F[0] - at)


def vacuum_valve_reopen_pressure(F, p, slope: float | None) -> float | None:
    """Pressure [bar] on the release branch (arrays from the end of the hold) at the first
    step whose pressure drop exceeds :data:`STEEP_FACTOR` × the boost line's ``slope`` × its
    force drop, above the applied level; None without a boost line or such a step."""
    if slope is None:
        return None
    F, p = np.asarray(F, float), np.asarray(p, float)
    dp, dF = np.diff(p), np.diff(F)
    steep = ((p[:-1] > APPLIED_PRESSURE_BAR) & (dp < -0.05)
             & (-dp > STEEP_FACTOR * slope * np.abs(dF)))
    return float(p[np.flatnonzero(steep)[0]]) if steep.any() else None


def response_time(t, u, a) -> float | None:
    """Time [s] from the input ``u`` (pedal force or travel) first exceeding
    :data:`RESPONSE_START_SHARE` of its peak to the deceleration ``a`` [m/s²] first reaching
    :data:`RESPONSE_SHARE` of its peak, both read linearly between samples (time-ordered
    arrays, time [s]); None without an input or a deceleration.

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 1001)
    >>> u = np.where(t >= 0.1, 100.0, 0.0)             # a force step at 0.1 s
    >>> a = 8.0 * (1 - np.exp(-np.maximum(t - 0.1, 0.0) / 0.05))  # a 50 ms lag
    >>> # 0.05 s × ln 10 = 0.115 s, and the sampled step starts 1 ms early (0.099-0.1 s)
    >>> round(response_time(t, u, a), 3)
    0.116
    """
    t, u, a = (np.asarray(x, float) for x in (t, u, a))
    if not len(t) or not np.nanmax(u, initial=0.0) > 0 or not np.nanmax(a, initial=0.0) > 0:
        return None
    start = first_crossing(t, u, RESPONSE_START_SHARE * np.nanmax(u))
    end = first_crossing(t, a, RESPONSE_SHARE * np.nanmax(a))
    if start is None or end is None:
        return None
    return max(end - start, 0.0)


def extract_features(frame: pd.DataFrame, input_channel: str | None = None,
                     params=None) -> dict[str, float | None]:
    """Pedal-feel features of one record, curve or prediction (:data:`FEATURES`).

    Parameters
    ----------
    frame : DataFrame
        Canonical channels in time order (or along an aligned grid), optionally ``branch``
        (``apply``/``hold``/``release``, else split by the input's peak,
        :func:`brakecalc.signals.split_branches`); a static curve is an apply branch
    input_channel : str, optional
        Channel whose peak splits the branches when ``branch`` is absent; default the travel
        when the frame has it, else the force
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
    p_name = reference_pressure(frame.columns)
    has = {c: c in frame.columns and frame[c].notna().any() for c in CHANNELS}
    if p_name and has["pedal_force_N"] and len(apply) > 1:
        F, p = apply["pedal_force_N"].to_numpy(float), apply[p_name].to_numpy(float)
        F_th = threshold_force(F, p)
        feats["threshold_force_N"] = F_th
        feats["jump_in_pressure_bar"] = jump_in_pressure(F, p, F_th)
        slope, _, _ = boost_line(F, p)
        if slope is not None:
            feats["boost_slope_bar_per_N"] = slope
            if params is not None:
                feats["boost_ratio"] = boost_ratio(slope, params)
            knee = knee_index(F, p)
            if knee is not None:
                feats["knee_pedal_force_N"] = float(F[knee])
                feats["knee_pressure_bar"] = float(p[knee])
        if has["pedal_travel_mm"]:
            feats["non_reaction_stroke_mm"] = non_reaction_stroke(
                F, apply["pedal_travel_mm"].to_numpy(float), F_th)
        release = frame[branch == "release"]
        if len(release) > 1:
            F_r, p_r = release["pedal_force_N"].to_numpy(float), release[p_name].to_numpy(float)
            feats["release_force_drop_N"] = release_force_drop(F_r, p_r)
            feats["vacuum_valve_reopen_pressure_bar"] = vacuum_valve_reopen_pressure(F_r, p_r,
                                                                                   slope)
    if p_name and has["pedal_travel_mm"] and len(apply) > 1:
        s, p = apply["pedal_travel_mm"].to_numpy(float), apply[p_name].to_numpy(float)
        for level in TRAVEL_LEVELS_BAR:
            feats[f"travel_at_{level:g}_bar_mm"] = first_crossing(s, p, level)
    looped = bool((branch == "release").any())  # an apply branch alone has no loop
    if looped and p_name and has["pedal_force_N"]:
        feats["hysteresis_pressure_force_bar_N"] = loop_area(
            frame["pedal_force_N"].to_numpy(float), frame[p_name].to_numpy(float))
    if looped and has["pedal_travel_mm"]:
        s = frame["pedal_travel_mm"].to_numpy(float)
        if p_name:
            feats["hysteresis_pressure_travel_bar_mm"] = loop_area(s, frame[p_name].to_numpy(float))
        if has["pedal_force_N"]:
            area = loop_area(s, frame["pedal_force_N"].to_numpy(float))
            feats["hysteresis_force_travel_J"] = None if area is None else area * 1e-3
    if has["deceleration_mps2"] and len(apply) > 1:
        a = apply["deceleration_mps2"].to_numpy(float)
        for g_level in DECELERATION_LEVELS_G:
            tag = f"{g_level:g}".replace(".", "_")
            for channel, key, unit in (("pedal_force_N", "pedal_force_at", "N"),
                                       ("pedal_travel_mm", "pedal_travel_at", "mm")):
                if has[channel]:
                    feats[f"{key}_{tag}g_{unit}"] = first_crossing(
                        apply[channel].to_numpy(float), a, g_level * G)
        u = next((c for c in INPUTS if has[c]), None)
        if "time_s" in frame.columns and u is not None:
            drive = input_channel or u
            feats["response_time_s"] = response_time(
                frame["time_s"].to_numpy(float), frame[drive].to_numpy(float),
                frame["deceleration_mps2"].to_numpy(float))
    return feats


def classify_regions(branch, p_ref, jump_in_bar=None) -> tuple[np.ndarray, np.ndarray]:
    """Pressure band of every sample, and whether it is in the threshold/jump-in window.

    The window runs on the apply branch from a little (5 % of the branch) before the pressure
    first reaches 0.5 bar until it reaches 5 bar above the jump-in pressure.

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

    Examples
    --------
    >>> band, window = classify_regions(["apply"] * 4 + ["release"], [0, 5, 20, 50, 10], 12)
    >>> band.tolist(), window.tolist()
    (['below_10_bar', 'below_10_bar', '10_40_bar', 'above_40_bar', 'release'], [True, True, True, False, False])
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
        hits = np.flatnonzero(p_apply >= 0.5)
        if hits.size:
            start = int(hits[0])
            ends = np.flatnonzero(p_apply[start:] >= (jump_in_bar or 0.0) + 5.0)
            end = idx.size - 1 if not ends.size else start + int(ends[0])
            lead = max(1, int(0.05 * idx.size))
            window[idx[max(0, start - lead):end + 1]] = True
    return band, window
