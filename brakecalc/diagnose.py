"""Diagnosis: where model and measurement disagree, which missing effect explains it, how sure.

The diagnosis job of brakecalc (issue 5). :func:`diagnose` drives the given dynamic model with
the rig record's own input (its pedal travel when it has one, else its force) on the record's
time base, measures the residual by channel and region, and then searches the effect catalogue
(:data:`brakecalc.effects.CATALOGUE`) for what is missing:

1. **greedy forward selection**: each catalogue effect not yet in the model is added in turn
   and its parameters fitted (together with the effects the diagnosis added before) by
   multi-start bounded :func:`scipy.optimize.least_squares`. Threshold-type parameters have
   zero gradient at their neutral value, so no start is ever neutral, nor in a **dead zone**
   (a booster jump-in below the ≈ 15 bar the booster gives at its threshold force anyway
   changes nothing): a start that changes χ² by less than :data:`LIVE_CHI2` is moved towards
   the upper fit bound. A candidate the surrogate follows is fitted from the current fit and
   from the nominal base (the earlier additions back at their catalogue start values); one
   fitted with the full simulation as :meth:`_Search._fit_in_full` says. **Base parameters**: with
   an effect the fit also frees the few base parameters the catalogue says it interacts with
   (:attr:`brakecalc.effects.Effect.base`: entrained air with the fluid's bulk modulus, seal
   friction with the primary spring preload, booster jump-in with the threshold force, booster
   knee with the boost ratio), from their current value, within a relative band around the
   nominal value of the model given (±15 %); once an effect is added with its base
   parameters, they are refitted with the earlier additions at every later step, and they
   count in k;
2. **scoring**: the Bayesian information criterion with the sensor noise estimated from the
   record and an effective sample count from the residual's autocorrelation,
   ``BIC = χ² n_eff / n + k ln n_eff`` (χ² of the residual normalised by the noise of each
   channel, ``n_eff = Σ n_c (1 - ρ_c) / (1 + ρ_c)`` with ``ρ_c`` the lag-1 autocorrelation of
   the better model's residual, so that a smooth misfit does not count as n independent
   samples). **Fairness**: a base parameter that improves the fit on its own must not make an
   arbitrary effect look significant, so a candidate that refits base parameters is scored
   against the current model *with the same base parameters refitted and no effect added*
   (the "base-only" refit: quasi-static path with the defect correction, once per step and set
   of base parameters, :meth:`_Search.base_only`), with those base parameters counted in the k
   of both, so their penalty cancels: ``delta_bic`` is what the effect itself adds. Candidates
   are ranked, and compared with each other for ambiguity and dominance, by their BIC against
   the current model (``delta_bic_vs_current``; base parameters counted in k), so that the
   model that explains the record best is preferred, but a candidate is significant (added,
   or named as an alternative) only by its ``delta_bic``;
3. **an effect that does nothing is not there**: a candidate whose fitted parameters are all
   within :data:`BOUND_SIGMAS` standard errors of their neutral values, or whose fitted term
   changes the model by less than :data:`LIVE_CHI2` (switched off against on), is dropped
   before the ranking: its gain came from refitting the earlier additions. "Within a share of
   the fit range" would not do: a 0.008 mm clearance is 0.8 % of the 0-1 mm range, yet the
   record shows it at a score of 4.7;
4. the best candidate is added when it lowers the BIC by more than :data:`SIGNIFICANCE`;
   candidates within :data:`AMBIGUITY` of it are reported as alternatives ("ambiguous between A
   and B", with the measurement that would separate them). **A parameter at a fit bound** (within
   :data:`BOUND_SIGMAS` standard errors) is the mark of a look-alike absorbing another effect's
   mark (seal deformation with its per-bar rate at zero standing in for a clearance): it is
   flagged, and such a best candidate is named alone only when it is clearly dominant over
   every significant candidate without a parameter at a bound (its BIC decrease larger by
   :data:`SIGNIFICANCE` and by :data:`DOMINANCE` of itself, :func:`_dominates`); otherwise
   those are its alternatives. After each addition a **backward pass** drops earlier
   additions that are no longer significant;
5. the search stops when nothing improves significantly, when the residual is at the noise
   level (score ≤ :data:`AT_NOISE`), or after ``max_steps`` additions;
6. **not identifiable**: every effect not found whose mark at its catalogue size (the fit's
   start value: jump-in 10 bar, clearance 0.1 mm, ...) is below ``SIGNIFICANCE + k ln n`` χ²
   against the record's noise is listed, and the verdict says so: no fit could have added it,
   so its absence says nothing about the car (:func:`effect_visibility` computes the same mark
   for a planned test).

Input: the model is driven with the record's input **de-noised** (:func:`denoise_input`): held
exactly still where the record holds, monotone between reversals the noise cannot explain.
A massless model with stick-slip seal friction and a booster valve responds to the sign of the
input's motion, so raw sensor noise on a held pedal is, to it, a pedal that keeps moving: with
55 N of seal friction hidden, the true parameters scored 1.36 on the record driven by the raw
travel (hold region 2.06) and 1.03 driven by the de-noised one.

Speed: effects are fitted with the quasi-static (massless) path of the model on a few hundred
points along the drive, corrected by the difference between the full simulation and the
quasi-static path at the current model (a defect correction: the surrogate equals the full
simulation at the reference point). Every candidate's result is re-checked with the full
simulation, and re-fitted around its own point when the two disagree. The surrogate is used
only where it follows the full model's changes: at each candidate's first start the change of
the residual is computed both ways, and a candidate for which they differ by more than
:data:`SURROGATE_TOLERANCE` of the full change is fitted with the full simulation (viscous
damping, which the massless path cannot see, always is). Measured on the robot records: volume
effects, line compliance and booster hysteresis 0.03-0.24; seal friction 1.0-1.4 (the full
model relaxes in a hold, the massless path cannot), booster jump-in 5-15 (on a travel ramp
the massless path of the thesis car builds pressure from about 11 mm of pedal travel, the full
model from about 16.5 mm, and a 20 bar jump-in moves the first by up to 2.7 bar, the second
by 0.1 bar). A full-simulation candidate is fitted alone, on the base-only refit of its base
parameters, from the better of its first two live starts, with a finite-difference step of
:data:`FULL_DIFF_STEP` (the full model's χ² is grainy at its 1 ms step); its base parameters
and the earlier additions are then refitted around it on the surrogate (re-centred there, the
candidate held), and the candidate once more in full when that moved the model; only two
full-simulation effects are refitted together in full (:meth:`_Search._fit_in_full`). A
candidate still without a mark after its start was moved up to near its upper bound is
**dead** in this record and not fitted (:meth:`_Search.probe`; probed at every step, since
where a threshold acts moves with the model). A drive the model cannot follow
(:class:`~brakecalc.dynamic.solver.DriveLimitError`: more than the largest pedal force, the
master cylinder's end stop) fails an evaluation at once, without the retries a convergence
failure gets. The candidates of a step are fitted in parallel threads (``workers``: the
kernels release the GIL). A record of 2000 samples with the whole catalogue takes about 1500
model evaluations (``benchmarks/bench_diagnose.py``).

JSON contract (``brakecalc diagnose --json``, ``DiagnosisResult.to_dict()``)
----------------------------------------------------------------------------

.. code-block:: text

    {
      "format": "brakecalc-diagnose/1",
      "config": "full", "input_channel": "pedal_travel_mm", "n_samples": 1360,
      "start_effects": [...],                       # effects in the model given
      "noise": {"<channel>": {"value": 0.1, "unit": "bar"}},   # estimated sensor noise
      "initial_error": ERROR, "final_error": ERROR,
      "steps": [                                    # effects added, in the order added
        {"effect": "pad_clearance",                 # catalogue id
         "title": "pad running clearance",
         "description": "pad running clearance: the model needs 1.9 cm³ more fluid below 1 bar",
         "alternatives": ["residual_air"],          # ids it cannot be told apart from ([] if none)
         "separate_by": "data from 0-5 bar at fine resolution ...",   # null without alternatives
         "parameters": {"front.running_clearance":
                        {"value": 0.21, "stderr": 0.004, "unit": "mm", "at_bound": false,
                         "base": false},
                        "fluid.bulk_modulus":       # a base parameter refitted with the effect
                        {"value": 1.44, "stderr": 0.002, "unit": "GPa", "at_bound": false,
                         "base": true, "nominal": 1.6}},   # at_bound: of its ±15 % band
         "region": "below_10_bar",                  # the region it fixed most
         "delta_bic": 812.4,                        # against the base-only refit (fairness)
         "error_before": ERROR, "error_after": ERROR,
         "candidates": [{"effect": "...", "delta_bic": 812.4,   # the step's fits, best first
                         "delta_bic_vs_current": 905.1, "score": 1.02}]}
      ],
      "removed": [{"effect": "...", "after_step": 2, "delta_bic": 1.3}],  # backward pass
      "final_parameters": {"<path>": {"value": ..., "stderr": ..., "unit": ..., "at_bound": ...,
                                      "base": ..., ("nominal": ...)}},   # as in "parameters"
      "stop_reason": "at_noise" | "not_significant" | "max_steps" | "no_candidates",
      "not_detected": ["..."],                      # best candidates that were not significant
      "not_identifiable": [                         # not found, and could not have been:
        {"effect": "booster_jump_in",               # mark at the catalogue size below
         "visibility": 0.0, "needed": 38.3,         # SIGNIFICANCE + k ln n (χ² vs noise)
         "parameters": {"booster.jump_in_pressure": {"value": 10.0, "unit": "bar"}}}
      ],
      "verdict": "one sentence",
      "n_evaluations": 1834, "wall_time_s": 12.3
    }

    ERROR = {"score": 1.02,                         # RMS of the residual / noise, all channels;
                                                    # ≈ 1 means "at noise"; lower is better
             "rmse": {"pressure_primary_bar": {"value": 0.11, "unit": "bar"}, ...},
             "regions": {"below_10_bar": {"score": 1.1,
                                          "rmse": {"pressure_primary_bar": 0.12, ...}}, ...}}

Regions are those of :mod:`brakecalc.compare` (``threshold_jump_in``, ``below_10_bar``,
``10_40_bar``, ``above_40_bar``, ``hold``, ``release``), classified per apply-release cycle of
the record.
"""

from __future__ import annotations

import io
import math
import os
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from brakecalc.channels import CHANNELS
from brakecalc.compare import classify_regions, extract_features, split_branches
from brakecalc.effects import BASE_PATHS, CATALOGUE, REGIONS, BaseParameter, active, with_effects
from brakecalc.errors import BrakecalcError, ParameterError, SolverError
from brakecalc.jsonable import clean
from brakecalc.params import BrakeSystem, field_specs

__all__ = ["diagnose", "DiagnosisResult", "Step", "Record", "prepare_record", "denoise_input",
           "effect_visibility",
           "write_report", "report_workbook", "report_bytes", "SIGNIFICANCE", "AMBIGUITY",
           "AT_NOISE", "SEPARATING_MEASUREMENTS"]

JSON_FORMAT = "brakecalc-diagnose/1"
#: BIC decrease an effect must bring to be added (and keep to stay) [-]
SIGNIFICANCE = 30.0
#: Candidates whose BIC is within this of the best cannot be told apart [-]
AMBIGUITY = 6.0
#: A best candidate with a parameter at a fit bound is named alone only when its BIC decrease
#: exceeds every unconstrained significant rival's by this share of itself [-]
DOMINANCE = 0.1
#: Score (RMS residual / noise) at which the model counts as fitting within noise [-]
AT_NOISE = 1.05
#: Up to this score, a residual no effect improves is called noise in the verdict [-]
NEAR_NOISE = 1.5
#: A fitted parameter within this many standard errors of a bound is "at the bound", and of
#: its neutral value "at neutral" [-]
BOUND_SIGMAS = 2.0
#: ... or, when the fit gave no standard error, within this share of its fit range [-]
BOUND_TOLERANCE = 0.01
#: Effects the quasi-static path cannot see (rate-dependent): fitted with the full simulation
RATE_DEPENDENT = frozenset({"viscous_damping"})
#: A candidate is fitted with the full simulation when the surrogate's change of the residual
#: differs from the full model's by more than this share of it [-]
SURROGATE_TOLERANCE = 0.5
#: A start that changes χ² by less than this is in a dead zone of the parameter [-]
LIVE_CHI2 = 1.0
#: Points along the drive for the quasi-static surrogate [-]
QS_POINTS = 320
#: Most re-centrings of the surrogate on a candidate's own fit [-]
RECENTRE = 4
#: Multipliers of the catalogue start value for the multi-start fits [-]
START_FACTORS = (1.0, 0.3, 3.0)
#: Largest number of least-squares function evaluations per start [-]
MAX_NFEV = 40
#: Least-squares termination: relative change of χ² [-] (1e-5 of a χ² of 10⁴ is 0.1, far
#: below the SIGNIFICANCE and AMBIGUITY steps the search decides on) and of the scaled
#: parameters [-]
FTOL = 1e-5
XTOL = 1e-6
#: Relative finite-difference step of the fits' Jacobians, on the surrogate [-] and on the
#: full simulation [-]: the full model's χ² is smooth only at scales above its 1 ms step (a
#: seal breaking away a step earlier or later); at 1e-3 (0.04 N of seal friction) the
#: difference saw that grain, not the slope, and the fit stopped at 41 of 55 N
DIFF_STEP = 1e-3
FULL_DIFF_STEP = 1e-2
#: Input de-noising (:func:`denoise_input`): a hold is a run of at least HOLD_MIN_S [s] whose
#: running mean over HOLD_WINDOW_S [s] stays within 2 HOLD_BAND σ/√w [-]; reversals of the
#: input below REVERSAL σ [-] are noise
HOLD_MIN_S = 0.1
HOLD_WINDOW_S = 0.05
HOLD_BAND = 3.0
REVERSAL = 4.0
#: Regions reported (overall first)
REPORT_REGIONS = ("overall", *REGIONS)

#: Which measurement separates effects that leave the same mark: (effects, measurement)
SEPARATING_MEASUREMENTS: tuple[tuple[frozenset, str], ...] = (
    (frozenset({"seal_friction", "viscous_damping"}),
     "a hold phase (seal friction keeps its force offset in a hold, damping relaxes to zero)"),
    (frozenset({"viscous_damping", "residual_air"}),
     "applies at two pedal speeds (damping grows with speed, air compression does not)"),
    (frozenset({"dead_travel", "pad_clearance", "residual_air", "seal_deformation"}),
     "data from 0-5 bar at fine pressure resolution (dead stroke, clearance, air and seal "
     "deformation take their volume at different pressures)"),
    (frozenset({"booster_hysteresis", "seal_friction"}),
     "a force-controlled apply with a hold (seal friction also offsets the apply branch, the "
     "booster valve dead band only the release)"),
    (frozenset({"seal_deformation", "line_compliance"}),
     "a record in the mc_only configuration (master cylinder with its outlets closed: the seals "
     "still take their volume, the lines and calipers do not)"),
    (frozenset({"booster_jump_in", "dead_travel"}),
     "pedal force near the threshold at fine resolution (jump-in is a pressure step at the "
     "booster threshold force, dead stroke travel without force)"),
)

ProgressCallback = Callable[[dict], None]

#: Most threads :func:`diagnose` uses by default (a step has at most 10 candidates) [-]
MAX_WORKERS = 4


def default_workers() -> int:
    """The processor cores this process may use, at most :data:`MAX_WORKERS`; 1 without
    numba (the pure-Python kernels hold the GIL: threads would only add overhead)."""
    from brakecalc.dynamic._kernels import HAVE_NUMBA

    if not HAVE_NUMBA:
        return 1
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not on every platform
        cores = os.cpu_count() or 1
    return max(1, min(cores, MAX_WORKERS))


# ----------------------------------------------------------------------------- the record


@dataclass
class Record:
    """A rig record prepared for the diagnosis: outputs, noise, regions, drives."""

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

    @property
    def n(self) -> int:
        return len(self.time) * len(self.channels)

    def masks(self) -> dict[str, np.ndarray]:
        out = {"overall": np.ones(len(self.time), bool)}
        for region in REGIONS:
            out[region] = self.window if region == "threshold_jump_in" else self.region == region
        return out


def _cycles(x: np.ndarray) -> np.ndarray:
    """Apply-release cycles of an input channel: runs above 3 % of its range, split between."""
    x = np.nan_to_num(np.asarray(x, float))
    level = np.min(x) + 0.03 * (np.max(x) - np.min(x))
    up = x > level
    starts = np.flatnonzero(up & ~np.r_[False, up[:-1]])
    ends = np.flatnonzero(up & ~np.r_[up[1:], False])
    labels = np.zeros(x.size, int)
    if len(starts) <= 1:
        return labels
    cuts = [(ends[i] + starts[i + 1]) // 2 for i in range(len(starts) - 1)]
    for i, cut in enumerate(cuts):
        labels[cut + 1:] = i + 1
    return labels


def _noise(residual: np.ndarray, scale: float) -> float:
    """Noise of a residual from its second differences, robust to a few outliers (MAD)."""
    r = np.asarray(residual, float)
    r = r[np.isfinite(r)]
    if r.size < 5:
        return max(scale * 1e-3, 1e-9)
    d = r[2:] - 2 * r[1:-1] + r[:-2]
    mad = 1.4826 * np.median(np.abs(d - np.median(d)))
    return float(max(mad / math.sqrt(6.0), 1e-4 * scale, 1e-9))


def _turning_points(x: np.ndarray, threshold: float) -> list[int]:
    """Indices where ``x`` reverses by more than ``threshold`` (a zig-zag), with both ends."""
    turns = [0]
    hi = lo = 0
    direction = 0  # +1 rising, -1 falling, 0 not yet known
    for i in range(1, len(x)):
        if direction >= 0 and x[i] > x[hi]:
            hi = i
        if direction <= 0 and x[i] < x[lo]:
            lo = i
        if direction >= 0 and x[hi] - x[i] > threshold:
            turns.append(hi)
            direction, lo = -1, i
        elif direction <= 0 and x[i] - x[lo] > threshold:
            turns.append(lo)
            direction, hi = 1, i
    turns.append(len(x) - 1)
    return sorted(set(turns))


def _hold_runs(x: np.ndarray, smooth: np.ndarray, band: float, min_len: int,
               sigma: float) -> list[tuple[int, int]]:
    """Runs of at least ``min_len`` samples in which the input is held still.

    Candidates are maximal runs whose running mean ``smooth`` stays within ``band``; touching
    candidates are joined (a long hold can exceed the band by chance and split), and a run is
    kept only when the linear trend of ``x`` over it is not significant: the change along the
    trend within 3 standard errors (``σ √(12 / L)`` for L samples) of zero, so that a slow
    ramp is never turned into a staircase.
    """
    runs, i, n = [], 0, len(smooth)
    while i < n:
        j, lo, hi = i, smooth[i], smooth[i]
        while j + 1 < n and max(hi, smooth[j + 1]) - min(lo, smooth[j + 1]) <= band:
            j += 1
            lo, hi = min(lo, smooth[j]), max(hi, smooth[j])
        if j - i + 1 >= min_len:
            if runs and runs[-1][1] + 1 >= i:
                runs[-1] = (runs[-1][0], j)
            else:
                runs.append((i, j))
            i = j + 1
        else:
            i += 1
    held = []
    for a, b in runs:
        k = np.arange(b - a + 1, dtype=float)
        change = np.polyfit(k, x[a:b + 1], 1)[0] * k[-1]
        if abs(change) <= 3.0 * sigma * math.sqrt(12.0 / len(k)):
            held.append((a, b))
    return held


def denoise_input(t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, float]:
    """The record's input as the model is driven with it: still where it is held, monotone
    between resolved reversals.

    A massless model with stick-slip friction and a booster valve responds to the *sign* of
    the input's motion, not only to its size: sensor noise of 0.05 mm on a held pedal travel
    is, to the model, a pedal that keeps moving back and forth, so the piston ratchets and the
    force never relaxes as it does on the rig (seal friction 55 N, robot drive: the model at
    the true parameters scores 1.36 driven by the noisy travel and 1.03 by this one). So:

    * a run of at least :data:`HOLD_MIN_S` in which the input's running mean (over
      :data:`HOLD_WINDOW_S`) stays within a band of ``2 HOLD_BAND σ/√w`` and shows no
      significant trend is a hold, extended to the neighbouring samples within
      ``HOLD_BAND σ`` of its level (so that it starts where the pedal stopped), and the drive
      is held at its median there;
    * a reversal smaller than :data:`REVERSAL` σ is noise, not motion: between the resolved
      turning points the drive is the isotonic (monotone least-squares) fit of the input.

    Ramps keep their samples (no corner is rounded: at the robot's 50-100 mm/s the samples
    are monotone already).

    Parameters
    ----------
    t : array
        Time [s], increasing
    x : array
        The input channel: pedal travel [mm] or pedal force [N]

    Returns
    -------
    numpy.ndarray
        The input to drive the model with, same unit, not negative
    float
        Noise estimate σ of the input (second differences, MAD) [unit of x]
    """
    from scipy.optimize import isotonic_regression

    x = np.asarray(x, float)
    sigma = _noise(x, float(np.nanmax(np.abs(x))) or 1.0)
    rate = 1.0 / float(np.median(np.diff(t)))
    w = max(5, int(round(HOLD_WINDOW_S * rate)))
    smooth = pd.Series(x).rolling(w, center=True, min_periods=1).mean().to_numpy()
    out = x.copy()
    band = 2.0 * HOLD_BAND * sigma / math.sqrt(w)
    holds = []
    for a, b in _hold_runs(x, smooth, band, max(5, int(round(HOLD_MIN_S * rate))), sigma):
        # the running mean reaches the plateau half a window after the corner: take in the
        # samples next to the run that lie within HOLD_BAND σ of its level, so that the hold
        # starts where the pedal stopped (a hysteretic model keeps the state it stopped in)
        level = float(np.median(x[a:b + 1]))
        lo_end = holds[-1][1] + 1 if holds else 0
        while a > lo_end and abs(x[a - 1] - level) <= HOLD_BAND * sigma:
            a -= 1
        while b < len(x) - 1 and abs(x[b + 1] - level) <= HOLD_BAND * sigma:
            b += 1
        holds.append((a, b))
        out[a:b + 1] = np.median(x[a:b + 1])
    # a reversal inside a hold is taken at its end, so that the hold stays one level
    turns = sorted({0, len(x) - 1} | {next((b for a, b in holds if a <= i <= b), i)
                                      for i in _turning_points(smooth, REVERSAL * sigma)})
    for a, b in zip(turns[:-1], turns[1:]):
        out[a:b + 1] = isotonic_regression(out[a:b + 1], increasing=bool(
            smooth[b] >= smooth[a])).x
    return np.clip(out, 0.0, None), sigma


def _qs_points(t: np.ndarray, x: np.ndarray, n_points: int) -> np.ndarray:
    """Sample indices for the surrogate: even in input path length, plus one per 0.1 s."""
    k = max(3, min(len(x) // 8, 9))
    smooth = pd.Series(x).rolling(k, center=True, min_periods=1).median().to_numpy()
    path = np.r_[0.0, np.cumsum(np.abs(np.diff(smooth)))]
    marks = np.linspace(0.0, path[-1], n_points) if path[-1] > 0 else np.array([0.0])
    by_path = np.searchsorted(path, marks).clip(0, len(x) - 1)
    by_time = np.searchsorted(t, np.arange(0.0, t[-1], 0.1)).clip(0, len(x) - 1)
    return np.unique(np.r_[0, by_path, by_time, len(x) - 1]), smooth


def prepare_record(rig, config: str = "full") -> Record:
    """The record as the diagnosis uses it (see :class:`Record`).

    Parameters
    ----------
    rig : RigData
        Measured record in canonical channels (``read_rig_data``)
    config : str
        Configuration name, only checked here
    """
    from brakecalc.dynamic.inputs import from_frame, from_table

    data = rig.data
    if "time_s" not in data.columns:
        raise ParameterError("the rig record needs a time_s column for the dynamic model")
    input_channel = rig.input_channel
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
    if len(data) < 20:
        raise ParameterError(f"the rig record has only {len(data)} usable rows; the diagnosis "
                             "needs at least 20")
    t = data["time_s"].to_numpy(float)
    t = t - t[0]
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise ParameterError("time_s of the rig record must increase strictly")
    rate = 1.0 / float(np.median(dt))
    x = data[input_channel].to_numpy(float)
    cycles = _cycles(x)
    region = np.empty(len(t), dtype=object)
    window = np.zeros(len(t), bool)
    p_ref = data[pressures[0]].to_numpy(float)
    for c in np.unique(cycles):
        rows = cycles == c
        branch = split_branches(x[rows])
        part = data[rows].assign(branch=branch)
        feats = extract_features(part, input_channel)
        band, win = classify_regions(branch, p_ref[rows], feats.get("jump_in_pressure_bar"))
        region[rows], window[rows] = band, win
    x_drive, _ = denoise_input(t, x)
    drive = from_frame(data.assign(time_s=t, **{input_channel: x_drive}), input_channel)
    idx, smooth = _qs_points(t, x_drive, QS_POINTS)
    qs_values = np.clip(smooth[idx], 0.0, None)
    qs_drive = from_table(t[idx], qs_values, drive.kind, "surrogate points of the record")
    y = {c: data[c].to_numpy(float) for c in channels}
    sigma = {c: 1.0 for c in channels}  # replaced by the noise of the initial residual
    return Record(data=data, input_channel=input_channel, channels=channels, time=t, y=y,
                  sigma=sigma, region=region, window=window, cycles=cycles, rate_hz=rate,
                  drive=drive, qs_drive=qs_drive)


# ----------------------------------------------------------------------------- evaluation


class _Stopped(Exception):
    """A model evaluation asked for after the diagnosis was given up (not a BrakecalcError:
    no fit may take it for a failed trial)."""


class _Evaluator:
    """Model predictions at the record's samples: full simulation or quasi-static surrogate."""

    def __init__(self, record: Record, config: str):
        self.record = record
        self.config = config
        self.n_full = 0
        self.n_qs = 0
        self._lock = threading.Lock()  # candidates are fitted in parallel threads
        #: set when the diagnosis is given up (an error, an interrupt): every evaluation
        #: after it raises _Stopped, so that the other threads' fits end at once
        self.stop = threading.Event()

    def _count(self, kind: str) -> None:
        if self.stop.is_set():
            raise _Stopped()
        with self._lock:
            setattr(self, kind, getattr(self, kind) + 1)

    def _at_record(self, columns: dict) -> dict:
        t_sim = columns["time_s"]
        return {c: np.interp(self.record.time, t_sim, columns[c], right=np.nan)
                for c in self.record.channels}

    def full(self, params: BrakeSystem) -> dict:
        """The full simulation (1 ms steps) at the record's samples."""
        from brakecalc.dynamic.solver import DriveLimitError, trajectory

        self._count("n_full")
        try:
            columns = trajectory(params, self.config, self.record.drive)
        except DriveLimitError:
            raise  # the system cannot follow the drive: no step would change that
        except SolverError:
            # a step that does not converge at 1 ms often does at a finer one
            self._count("n_full")
            columns = trajectory(params, self.config, self.record.drive, step_s=0.25e-3)
        return self._at_record(columns)

    def qs(self, params: BrakeSystem) -> dict:
        """The quasi-static surrogate at the record's samples (linear between its points)."""
        from brakecalc.dynamic.solver import DriveLimitError, trajectory

        self._count("n_qs")
        drive = self.record.qs_drive
        try:
            columns = trajectory(params, self.config, drive, quasi=True, n_points=2)
        except DriveLimitError:
            raise  # more than the largest pedal force, or the end stop: so is the full model
        except SolverError:
            # the return mapping can miss at one point set; a denser one usually does not
            try:
                columns = trajectory(params, self.config, drive, quasi=True,
                                     n_points=len(drive.time) + 7)
            except SolverError:
                return self.full(params)
        return self._at_record(columns)

    def residual(self, prediction: dict) -> np.ndarray:
        """Normalised residual (predicted - measured) / noise, channels concatenated."""
        rec = self.record
        parts = []
        for c in rec.channels:
            r = (prediction[c] - rec.y[c]) / rec.sigma[c]
            parts.append(np.nan_to_num(r, nan=0.0))
        return np.concatenate(parts)


def _rho(r: np.ndarray) -> float:
    r = r - r.mean()
    den = float(np.dot(r, r))
    if den <= 0:
        return 0.0
    return float(np.clip(np.dot(r[1:], r[:-1]) / den, 0.0, 0.999))


def _n_eff(residual: np.ndarray, n_channels: int) -> float:
    """Effective number of independent samples of a residual, per channel by lag-1 AR."""
    parts = np.split(residual, n_channels)
    total = sum(len(p) * (1 - _rho(p)) / (1 + _rho(p)) for p in parts)
    return float(max(total, 10.0))


def _mark(a: "_Fit", b: "_Fit") -> float:
    """χ² between two models' predictions against the record's noise (nan if one failed)."""
    if not (a.ok and b.ok):
        return math.nan
    return float(np.sum((a.residual - b.residual) ** 2))


def _best_live(trials, origin: "_Fit") -> int:
    """Index of the trial with the lowest χ² among those that change the model (0 if none).

    A start in a dead zone scores as the model without the effect and would win over a live
    start that overshoots, although no fit can move from it (zero gradient).
    """
    live = [(f.chi2, i) for i, f in enumerate(trials) if f.ok and _mark(f, origin) >= LIVE_CHI2]
    return min(live)[1] if live else 0


def _bic(chi2: float, k: int, n: int, n_eff: float) -> float:
    return chi2 * n_eff / n + k * math.log(n_eff)


# ----------------------------------------------------------------------------- parameters


def _effect_values(effect_id: str, fit_values: dict, reference: BrakeSystem) -> dict:
    """All parameters of an effect from its fitted ones: the others scale with the first."""
    effect = CATALOGUE[effect_id]
    specs = field_specs()
    first = effect.fit[0]
    base = reference.get(first)
    ratio = fit_values[first] / base if base and math.isfinite(base) and base > 0 else None
    out = dict(fit_values)
    for par in effect.parameters:
        if par.path in fit_values or ratio is None or par.neutral is None:
            continue
        value = reference.get(par.path)
        value = value / ratio if math.isinf(par.neutral) else value * ratio
        if math.isinf(par.neutral) and ratio == 0:
            value = specs[par.path].le
        spec = specs[par.path]
        lo = spec.ge if spec.ge is not None else -math.inf
        hi = spec.le if spec.le is not None else math.inf
        out[par.path] = float(min(max(value, lo), hi))
    return out


def _fit_parameters(effect_id: str):
    """(path, low, high, start) of the parameters a diagnosis fits for an effect."""
    effect = CATALOGUE[effect_id]
    pars = {p.path: p for p in effect.parameters}
    return [(path, pars[path].fit_low, pars[path].fit_high, pars[path].fit_start)
            for path in effect.fit]


def _start_points(effect_id: str) -> list[dict]:
    """Multi-start values for an effect: never at the neutral value."""
    out = []
    for factor in START_FACTORS:
        point = {}
        for path, lo, hi, start in _fit_parameters(effect_id):
            neutral = next(p.neutral for p in CATALOGUE[effect_id].parameters if p.path == path)
            value = min(max(start * factor, lo), hi)
            if neutral is not None and math.isfinite(neutral) and abs(value - neutral) < 1e-12:
                value = lo + 0.1 * (hi - lo)
            point[path] = value
        out.append(point)
    return out


def _base_parameter(path: str) -> BaseParameter:
    """The catalogue's entry for a base parameter (the first effect that names it)."""
    return next(b for e in CATALOGUE.values() for b in e.base if b.path == path)


def _new_base(effect_id: str, values: dict) -> list[str]:
    """Base parameters of an effect that the model given by ``values`` does not yet refit."""
    return [b.path for b in CATALOGUE[effect_id].base if b.path not in values]


def _base_in(values: dict) -> list[str]:
    """The refitted base parameters among fitted values."""
    return [p for p in values if p in BASE_PATHS]


@dataclass
class _Fit:
    """One fitted model: which added effects, their fitted values, the residual."""

    effects: tuple[str, ...]
    values: dict  # path -> value (fitted paths only)
    stderr: dict
    params: BrakeSystem
    residual: np.ndarray  # normalised, full simulation
    chi2: float
    k: int
    prediction: dict
    ok: bool = True
    #: candidate → :meth:`_Search.inert` of this fit (a full simulation each: asked once)
    inert_of: dict = field(default_factory=dict, repr=False)
    #: base paths → :meth:`_Search.base_only` of this fit (a fit each: done once)
    base_only_of: dict = field(default_factory=dict, repr=False)
    #: :meth:`_Search.qs_residual` of this fit
    qs_residual: np.ndarray | None = field(default=None, repr=False)
    #: guards the memos above: a step's candidates are fitted in parallel threads
    memo_lock: threading.Lock = field(default_factory=threading.Lock, repr=False,
                                      compare=False)
    base_only_locks: dict = field(default_factory=dict, repr=False, compare=False)


class _Search:
    """The state of one diagnosis: record, evaluator, the base set and the fits."""

    def __init__(self, record: Record, params: BrakeSystem, config: str,
                 progress: ProgressCallback | None, workers: int = 1):
        self.record = record
        self.workers = workers
        self.base = params
        self.config = config
        self.ev = _Evaluator(record, config)
        self.progress = progress or (lambda info: None)
        self.reference = params  # values the scaled companions scale from
        # effects fitted with the full simulation: the rate-dependent ones, and those whose
        # change the surrogate was found not to follow (surrogate_follows)
        self.full_only: set[str] = set(RATE_DEPENDENT)
        self.starts: dict[str, list[dict]] = {}  # each candidate's starts, out of dead zones
        self.visibility: dict[str, float] = {}  # χ² of each candidate at its catalogue start

    # -- building parameter sets
    def params_for(self, effects, values: dict) -> BrakeSystem:
        params = with_effects(self.base, effects) if effects else self.base
        updates = {}
        for e in effects:
            fit_values = {p: values[p] for p in CATALOGUE[e].fit if p in values}
            if fit_values:
                updates.update(_effect_values(e, fit_values, self.reference))
        # refitted base parameters are set as they are (they scale nothing)
        updates.update({p: v for p, v in values.items() if p in BASE_PATHS})
        return params.with_values(updates) if updates else params

    def evaluate(self, effects, values) -> _Fit:
        params = self.params_for(effects, values)
        k = sum(len(CATALOGUE[e].fit) for e in effects) + len(_base_in(values))
        try:
            prediction = self.ev.full(params)
        except SolverError:
            return _Fit(tuple(effects), dict(values), {}, params, np.zeros(self.record.n),
                        math.inf, k, {}, ok=False)
        r = self.ev.residual(prediction)
        return _Fit(tuple(effects), dict(values), {}, params, r, float(r @ r), k, prediction)

    # -- fitting
    def fit(self, effects: tuple[str, ...], free: list[str], starts: list[dict],
            fixed: dict, reference: _Fit, use_full: bool) -> _Fit:
        """Fit the ``free`` paths of ``effects`` from each start; the best, checked in full."""
        bounds = {}
        for e in effects:
            for path, lo, hi, start in _fit_parameters(e):
                bounds[path] = (lo, hi, start)
        for path in free:  # base parameters: a band around the model's nominal value
            if path in BASE_PATHS:
                nominal = self.base.get(path)
                bounds[path] = (*_base_parameter(path).bounds(nominal), nominal)
        free = [p for p in free if p in bounds]
        if not free:
            return self.evaluate(effects, fixed)
        scale = np.array([bounds[p][2] if bounds[p][2] > 0 else (bounds[p][1] - bounds[p][0])
                          for p in free])
        lo = np.array([bounds[p][0] for p in free]) / scale
        hi = np.array([bounds[p][1] for p in free]) / scale
        correction = None
        if not use_full:
            correction = reference.residual - self.qs_residual(reference)

        def fun(u):
            values = dict(fixed)
            values.update({p: float(v) for p, v in zip(free, u * scale)})
            try:
                params = self.params_for(effects, values)
                if use_full:
                    return self.ev.residual(self.ev.full(params))
                return self.ev.residual(self.ev.qs(params)) + correction
            except (SolverError, ParameterError):
                return np.full(self.record.n, 1e3)

        sols = []
        for start in starts:
            u0 = np.clip(np.array([start.get(p, fixed.get(p, bounds[p][2])) for p in free]) / scale,
                         lo, hi)
            try:
                sols.append(least_squares(fun, u0, bounds=(lo, hi),
                                          diff_step=FULL_DIFF_STEP if use_full else DIFF_STEP,
                                          x_scale=1.0,
                                          ftol=FTOL, xtol=XTOL,
                                          max_nfev=MAX_NFEV if not use_full else 8 + 6 * len(free),
                                          method="trf"))
            except ValueError:
                continue
        result = best = None
        for sol in sorted(sols, key=lambda s: s.cost):
            values = dict(fixed)
            values.update({p: float(v) for p, v in zip(free, sol.x * scale)})
            result, best = self.evaluate(effects, values), sol
            if result.ok:
                break
        if result is None or not result.ok:
            return result or self.evaluate(effects, fixed)
        for _ in range(RECENTRE if not use_full else 0):
            if abs(result.chi2 - 2 * best.cost) <= 0.01 * result.chi2 + 2.0:
                break  # the surrogate agrees with the full model at its optimum
            # the surrogate drifted from the full model here: re-centre it on this point, refit
            correction = result.residual - self.qs_residual(result)
            try:
                sol = least_squares(fun, best.x, bounds=(lo, hi), diff_step=DIFF_STEP,
                                    ftol=FTOL, xtol=XTOL,
                                    max_nfev=MAX_NFEV // 2, method="trf")
            except ValueError:
                break
            values = dict(fixed)
            values.update({p: float(v) for p, v in zip(free, sol.x * scale)})
            second = self.evaluate(effects, values)
            if not second.ok or second.chi2 >= result.chi2:
                break
            gain = result.chi2 - second.chi2
            result, best = second, sol
            if gain < 0.01 * result.chi2:
                break
        result.stderr = self._stderr(best, free, scale, result)
        return result

    def qs_residual(self, fit: _Fit) -> np.ndarray:
        """The surrogate's residual at a fitted model (computed once per model: every
        candidate of a step is corrected by it).

        Where the surrogate cannot follow the drive (:class:`DriveLimitError`) but the full
        model could, the full residual stands in: the correction is then nil and the fit
        sees the surrogate's failures as failed trials.
        """
        with fit.memo_lock:
            if fit.qs_residual is None:
                try:
                    fit.qs_residual = self.ev.residual(self.ev.qs(fit.params))
                except SolverError:
                    fit.qs_residual = fit.residual
            return fit.qs_residual

    def _stderr(self, sol, free, scale, result: _Fit) -> dict:
        J = np.asarray(sol.jac, float)
        n = self.record.n
        k = len(free)
        n_eff = _n_eff(result.residual, len(self.record.channels))
        s2 = max(result.chi2 / max(n - k, 1), 1.0) * n / n_eff
        try:
            cov = np.linalg.pinv(J.T @ J) * s2
            err = np.sqrt(np.clip(np.diag(cov), 0.0, None)) * scale
        except np.linalg.LinAlgError:
            err = np.full(k, np.nan)
        return {p: float(e) for p, e in zip(free, err)}

    def probe(self, current: _Fit, candidate: str, start: dict) -> tuple[dict, _Fit, bool]:
        """The candidate added at ``start`` in the full simulation, moved out of a dead zone.

        A threshold-type parameter has no effect below the level at which its term starts to
        act (a booster jump-in below the pressure the booster gives at its threshold force
        anyway, about 15 bar for the thesis car), so its gradient there is nil just as at the
        neutral value. A start whose model differs from the current one by less than
        :data:`LIVE_CHI2` is moved half-way to the parameter's upper fit bound, at most three
        times. Returns the start, the model there, and whether the candidate is **dead**:
        still without a mark after the third move (a jump-in of 36 bar, a valve clearance of
        9.1 mm), so that no fit could make it show in this record. A candidate with base
        parameters not yet refitted is never dead: it is fitted on the base-only refit, where
        they may have moved (a jump-in dead at the model's threshold force may show at 0.85 of
        it).
        """
        pars = {p.path: p for p in CATALOGUE[candidate].parameters}
        movable = {path: hi for path, _, hi, _ in _fit_parameters(candidate)
                   if pars[path].neutral is not None and math.isfinite(pars[path].neutral)}
        start = dict(start)
        for attempt in range(4):
            trial = self.evaluate((*current.effects, candidate), {**current.values, **start})
            mark = _mark(trial, current)
            if attempt == 0:
                self.visibility.setdefault(candidate, mark)
            if not trial.ok or mark >= LIVE_CHI2 or not movable:
                return start, trial, False
            if attempt == 3:
                if _new_base(candidate, current.values):
                    return start, trial, False
                break
            start.update({path: 0.5 * (start[path] + hi) for path, hi in movable.items()})
        # dead up to near its upper fit bound: the record cannot show this effect here
        return start, trial, True

    def not_identifiable(self, current: _Fit, effect_ids) -> list[dict]:
        """Effects whose mark at their catalogue size is below what this record resolves.

        The mark is the χ² between the model with the effect at its catalogue start value
        (the size the catalogue takes as typical: jump-in 10 bar, clearance 0.1 mm, ...) and
        without it, against the record's noise, measured when the effect was first a
        candidate (or on the final model). Below ``SIGNIFICANCE + k ln n`` no fit could add
        it, so its absence from the diagnosis says nothing about the car.
        """
        out = []
        for e in effect_ids:
            if e not in self.visibility:  # the search stopped before it was a candidate
                trial = self.evaluate((*current.effects, e),
                                      {**current.values, **_start_points(e)[0]})
                self.visibility[e] = _mark(trial, current)
            k = len(CATALOGUE[e].fit)
            needed = SIGNIFICANCE + k * math.log(self.record.n)
            mark = self.visibility[e]
            if math.isfinite(mark) and mark < needed:
                specs = field_specs()
                out.append({"effect": e, "visibility": mark, "needed": needed,
                            "parameters": {path: {"value": start, "unit": specs[path].unit}
                                           for path, _, _, start in _fit_parameters(e)}})
        return out

    def inert(self, fit: _Fit, candidate: str) -> bool:
        """Whether the fitted candidate leaves the model as it is without it.

        The fitted model against the same one with the candidate switched off (full
        simulation): a change below :data:`LIVE_CHI2` means the effect ended where its term
        does not act (at its neutral value, in a dead zone, a knee above the record's
        pressures), and the fit's gain came from refitting the earlier additions.
        """
        if candidate not in fit.inert_of:
            others = tuple(e for e in fit.effects if e != candidate)
            off = self.evaluate(others, {p: v for p, v in fit.values.items()
                                         if p not in CATALOGUE[candidate].fit})
            fit.inert_of[candidate] = bool(off.ok and _mark(fit, off) < LIVE_CHI2)
        return fit.inert_of[candidate]

    def surrogate_follows(self, current: _Fit, candidate: str, trial: _Fit) -> bool:
        """Whether the quasi-static surrogate follows the full model's change for a candidate.

        The change of the normalised residual from the current model to ``trial`` (the
        candidate added at its first start), full simulation against surrogate: the surrogate
        is used when their difference is below :data:`SURROGATE_TOLERANCE` of the full change.
        """
        if candidate in self.full_only:
            return False
        if not trial.ok:
            return True
        d_full = trial.residual - current.residual
        d_qs = self.qs_residual(trial) - self.qs_residual(current)
        size = float(np.linalg.norm(d_full))
        return size == 0.0 or float(np.linalg.norm(d_full - d_qs)) <= SURROGATE_TOLERANCE * size

    def fit_candidate(self, current: _Fit, candidate: str, added: tuple[str, ...]) -> _Fit:
        """Add one effect to the current model and fit it (and the earlier additions)."""
        effects = (*added, candidate)
        # probed at every step: where a threshold-type term starts to act moves with the model
        points = self.starts.get(candidate) or _start_points(candidate)
        first, trial, dead = self.probe(current, candidate, points[0])
        if dead:  # no mark up to near its upper fit bound: nothing to fit
            trial.inert_of[candidate] = True
            return trial
        if candidate not in self.starts:  # the first step it is a candidate
            if not self.surrogate_follows(current, candidate, trial):
                self.full_only.add(candidate)
            if first != points[0]:  # the catalogue start was dead: so may the others be
                points = [first] + [self.probe(current, candidate, point)[0]
                                    for point in points[1:]]
            self.starts[candidate] = points
        elif first != points[0]:
            points = [first, *points[1:]]
        if candidate in self.full_only:
            return self._fit_in_full(current, candidate, added, points, trial)
        refit = ([p for e in added if e not in self.full_only for p in CATALOGUE[e].fit]
                 + _base_in(current.values))
        free = refit + list(CATALOGUE[candidate].fit) + _new_base(candidate, current.values)
        fixed = {p: v for p, v in current.values.items() if p not in refit}
        starts = []
        for point in points:  # from the current fit
            starts.append({**{p: current.values[p] for p in refit}, **point})
        if refit:  # from the nominal base: earlier additions back at their start values
            nominal = {p: s for e in added if e not in self.full_only
                       for p, _, _, s in _fit_parameters(e)}
            starts.append({**nominal, **points[0]})
        return self.fit(effects, free, starts, fixed, current, use_full=False)

    def _fit_in_full(self, current: _Fit, candidate: str, added: tuple[str, ...],
                     points: list[dict], trial: _Fit) -> _Fit:
        """A candidate the surrogate does not follow, fitted with the full simulation.

        Each evaluation costs a simulation, so: the candidate's own parameters alone, from
        the better of its first two starts (a least-squares run from each would cost ~25
        simulations; ``trial``, the probe, has simulated the first), on the current model
        with the candidate's base parameters refitted (:meth:`base_only`); then, when it
        improves the fit, the earlier additions and the base parameters (the candidate's and
        those refitted before) refitted around that point on the surrogate, re-centred there,
        with the candidate held at its values (~100 surrogate evaluations and a few
        simulations where a joint fit in full took ~80 simulations); when that moved the
        model by more than :data:`SIGNIFICANCE`, the candidate is refitted alone once more
        from the new point. With an earlier full-simulation effect, everything is refitted
        together in full. The candidate's standard errors are those of its own fit, given
        the others.
        """
        effects = (*added, candidate)
        own = list(CATALOGUE[candidate].fit)
        new_base = _new_base(candidate, current.values)
        # on top of the base-only refit (cheap, and the reference the candidate is judged
        # against): a jump-in fitted with the threshold force 10 % off, the threshold refitted
        # afterwards, ended at χ² 6204 where the base-only refit had 4897 and the truth 4427
        origin = self.base_only(current, new_base) if new_base else current
        if origin is not current:
            trial = self.evaluate(effects, {**origin.values, **points[0]})
        other = self.evaluate(effects, {**origin.values, **points[1]})
        start = points[_best_live((trial, other), origin)]
        alone = self.fit(effects, own, [start], dict(origin.values), origin, use_full=True)
        refit = ([p for e in added for p in CATALOGUE[e].fit] + _base_in(current.values)
                 + new_base)
        if (not refit or not alone.ok or alone.chi2 >= origin.chi2
                or self.inert(alone, candidate)):
            return alone

        def at(fit: _Fit, paths) -> dict:
            return {p: fit.values.get(p, self.base.get(p)) for p in paths}

        if any(e in self.full_only for e in added):
            fixed = {p: v for p, v in current.values.items() if p not in refit}
            joint = self.fit(effects, refit + own, [at(alone, refit + own)], fixed, current,
                             use_full=True)
            return joint if joint.ok and joint.chi2 <= alone.chi2 else alone
        fixed = {p: v for p, v in alone.values.items() if p not in refit}
        joint = self.fit(effects, refit, [at(alone, refit)], fixed, alone, use_full=False)
        if not joint.ok or joint.chi2 > alone.chi2:
            return alone
        joint.stderr = {**alone.stderr, **joint.stderr}
        if alone.chi2 - joint.chi2 < SIGNIFICANCE:
            return joint
        fixed = {p: v for p, v in joint.values.items() if p not in own}
        again = self.fit(effects, own, [at(joint, own)], fixed, joint, use_full=True)
        if not again.ok or again.chi2 > joint.chi2:
            return joint
        again.stderr = {**joint.stderr, **again.stderr}
        return again

    def fit_candidates(self, current: _Fit, pool: list[str], step_no: int) -> dict[str, _Fit]:
        """Every candidate of a step fitted (:meth:`fit_candidate`), in pool order.

        The fits are independent (each reads the current model and writes its own
        candidate's entries, and the memos of the current model, :meth:`qs_residual` and
        :meth:`base_only`, which are computed once under a lock), so they run in
        :attr:`workers` threads: the compiled kernels release the GIL, and most of a fit is
        their time. The result, evaluation count included, does not depend on the number of
        threads. Progress is reported from the calling thread, as each candidate's fit starts
        (the app's progress bar must be updated from the thread that runs the page). An
        error or an interrupt stops the other fits at their next model evaluation.
        """
        def one(cand: str) -> _Fit:
            fit = self.fit_candidate(current, cand, tuple(current.effects))
            if fit.ok and not _at_neutral(fit, cand):
                self.inert(fit, cand)  # the step asks it next: a full simulation, in parallel
            return fit

        def announce(i: int, cand: str) -> None:
            self.progress({"stage": "fit", "step": step_no, "candidate": cand, "index": i,
                           "total": len(pool),
                           "message": f"step {step_no}: fitting {cand} "
                                      f"({CATALOGUE[cand].title}) [{i}/{len(pool)}]"})

        if self.workers <= 1 or len(pool) <= 1:
            fits = {}
            for i, cand in enumerate(pool, start=1):
                announce(i, cand)
                fits[cand] = one(cand)
            return fits
        fits, queue, running = {}, list(enumerate(pool, start=1)), {}
        with ThreadPoolExecutor(max_workers=self.workers,
                                thread_name_prefix="brakecalc-diagnose") as pool_:
            try:
                while queue or running:
                    while queue and len(running) < self.workers:
                        i, cand = queue.pop(0)
                        announce(i, cand)
                        running[pool_.submit(one, cand)] = cand
                    done, _ = wait(running, return_when=FIRST_COMPLETED)
                    for future in done:
                        fits[running.pop(future)] = future.result()
            except BaseException:
                # an error or Ctrl-C: start nothing more, and stop the running fits at their
                # next model evaluation (leaving the pool waits for them)
                self.ev.stop.set()
                for future in running:
                    future.cancel()
                raise
        return {cand: fits[cand] for cand in pool}

    def base_only(self, current: _Fit, paths: list[str]) -> _Fit:
        """The current model with these base parameters refitted, and no effect added.

        The reference a candidate that refits them is scored against (see the module
        docstring, "fairness"): quasi-static path, from the current values, once per model
        and set of base parameters (a full-simulation candidate is also fitted on top of it,
        :meth:`_fit_in_full`).
        """
        if not paths:
            return current
        key = tuple(sorted(paths))
        with current.memo_lock:  # one lock per key: other keys are computed meanwhile
            lock = current.base_only_locks.setdefault(key, threading.Lock())
        with lock:
            if key not in current.base_only_of:
                refit = ([p for e in current.effects if e not in self.full_only
                          for p in CATALOGUE[e].fit] + _base_in(current.values))
                fixed = {p: v for p, v in current.values.items() if p not in refit}
                start = {p: current.values.get(p, self.base.get(p)) for p in refit + paths}
                fit = self.fit(current.effects, refit + paths, [start], fixed, current,
                               use_full=False)
                current.base_only_of[key] = (fit if fit.ok and fit.chi2 < current.chi2
                                             else current)
            return current.base_only_of[key]

    def refit_without(self, current: _Fit, drop: str) -> _Fit:
        effects = tuple(e for e in current.effects if e != drop)
        kept_base = {b.path for e in effects for b in CATALOGUE[e].base}
        values = {p: v for p, v in current.values.items() if p not in CATALOGUE[drop].fit
                  and (p not in BASE_PATHS or p in kept_base)}
        free = ([p for e in effects if e not in self.full_only for p in CATALOGUE[e].fit]
                + _base_in(values))
        fixed = {p: v for p, v in values.items() if p not in free}
        starts = [{p: values[p] for p in free}]
        return self.fit(effects, free, starts, fixed, current, use_full=False)


# ----------------------------------------------------------------------------- results


@dataclass
class Step:
    """One effect added by the diagnosis."""

    effect: str
    alternatives: list
    parameters: dict  # path -> {value, stderr, unit, at_bound}
    region: str
    delta_bic: float
    error_before: dict
    error_after: dict
    description: str
    separate_by: str | None
    prediction: pd.DataFrame  # the model after this step at the record's times
    candidates: list  # [{effect, delta_bic, score}] of the step, best first

    def to_dict(self) -> dict:
        return {"effect": self.effect, "title": CATALOGUE[self.effect].title,
                "description": self.description, "alternatives": list(self.alternatives),
                "separate_by": self.separate_by, "parameters": clean(self.parameters),
                "region": self.region, "delta_bic": clean(self.delta_bic),
                "error_before": clean(self.error_before), "error_after": clean(self.error_after),
                "candidates": clean(self.candidates)}


@dataclass
class DiagnosisResult:
    """What the diagnosis found: errors before and after, the steps, the verdict."""

    config: str
    input_channel: str
    record: Record
    start_effects: tuple
    noise: dict
    initial_error: dict
    final_error: dict
    steps: list
    removed: list
    final_parameters: dict
    stop_reason: str
    not_detected: list
    verdict: str
    initial_prediction: pd.DataFrame
    final_prediction: pd.DataFrame
    params: BrakeSystem  # the starting set
    final_params: BrakeSystem
    provenance: dict = field(default_factory=dict)
    n_evaluations: int = 0
    wall_time_s: float = 0.0
    notes: list = field(default_factory=list)
    #: effects not found whose mark at their catalogue size this record cannot resolve:
    #: [{effect, visibility, needed, parameters: {path: {value, unit}}}]
    not_identifiable: list = field(default_factory=list)

    @property
    def found(self) -> list[str]:
        """Effects in the final model that the diagnosis added."""
        dropped = {r["effect"] for r in self.removed}
        out = []
        for s in self.steps:
            if s.effect not in dropped or s.effect in out:
                out.append(s.effect)
        return [e for e in dict.fromkeys(out) if e in active(self.final_params)
                and e not in self.start_effects]

    def to_dict(self) -> dict:
        """The JSON document of ``brakecalc diagnose --json`` (see the module docstring)."""
        units = {c: CHANNELS[c].unit for c in self.noise}
        return {
            "format": JSON_FORMAT,
            "config": self.config,
            "input_channel": self.input_channel,
            "n_samples": len(self.record.time),
            "start_effects": list(self.start_effects),
            "noise": {c: {"value": clean(v), "unit": units[c]} for c, v in self.noise.items()},
            "initial_error": clean(self.initial_error),
            "final_error": clean(self.final_error),
            "steps": [s.to_dict() for s in self.steps],
            "removed": clean(self.removed),
            "final_parameters": clean(self.final_parameters),
            "stop_reason": self.stop_reason,
            "not_detected": list(self.not_detected),
            "not_identifiable": clean(self.not_identifiable),
            "verdict": self.verdict,
            "n_evaluations": self.n_evaluations,
            "wall_time_s": self.wall_time_s,
            "notes": list(self.notes),
        }

    def summary(self) -> dict:
        return {"verdict": self.verdict, "config": self.config,
                "initial_score": self.initial_error["score"],
                "final_score": self.final_error["score"],
                "effects_added": ", ".join(s.effect for s in self.steps) or "-",
                "effects_removed": ", ".join(r["effect"] for r in self.removed) or "-",
                "stop_reason": self.stop_reason, "n_evaluations": self.n_evaluations,
                "wall_time_s": self.wall_time_s}

    def errors_frame(self) -> pd.DataFrame:
        """Score and RMSE per model (original, after each step), region and channel."""
        rows = []
        models = [("original", self.initial_error)] + [
            (f"step {i + 1}: +{s.effect}", s.error_after) for i, s in enumerate(self.steps)]
        for label, err in models:
            for region, values in err["regions"].items():
                row = {"model": label, "region": region, "score": values["score"]}
                for c, v in values["rmse"].items():
                    row[f"rmse_{c}"] = v
                rows.append(row)
        return pd.DataFrame(rows)

    def steps_frame(self) -> pd.DataFrame:
        rows = []
        for i, s in enumerate(self.steps, start=1):
            for path, p in s.parameters.items():
                rows.append({"step": i, "effect": s.effect,
                             "alternatives": ", ".join(s.alternatives) or "-",
                             "region": s.region, "delta_bic": s.delta_bic,
                             "score_before": s.error_before["score"],
                             "score_after": s.error_after["score"], "parameter": path,
                             "value": p["value"], "stderr": p["stderr"], "unit": p["unit"],
                             "at_bound": p["at_bound"], "description": s.description})
        return pd.DataFrame(rows, columns=["step", "effect", "alternatives", "region",
                                           "delta_bic", "score_before", "score_after",
                                           "parameter", "value", "stderr", "unit", "at_bound",
                                           "description"])

    def overlay_frame(self) -> pd.DataFrame:
        """time_s, the input, and measured / original / each step's channels side by side."""
        rec = self.record
        out = {"time_s": rec.time, rec.input_channel: rec.data[rec.input_channel].to_numpy(float),
               "region": rec.region, "threshold_jump_in": rec.window}
        for c in rec.channels:
            out[f"measured_{c}"] = rec.y[c]
        for c in rec.channels:
            out[f"original_{c}"] = self.initial_prediction[c].to_numpy(float)
        for i, s in enumerate(self.steps, start=1):
            for c in rec.channels:
                out[f"step{i}_{c}"] = s.prediction[c].to_numpy(float)
        return pd.DataFrame(out)


# ----------------------------------------------------------------------------- errors


def _errors(record: Record, prediction: dict) -> dict:
    """Score and RMSE per channel, overall and by region."""
    out = {}
    for region, mask in record.masks().items():
        rmse, z2, n = {}, 0.0, 0
        for c in record.channels:
            e = (prediction[c] - record.y[c])[mask]
            e = e[np.isfinite(e)]
            rmse[c] = float(np.sqrt(np.mean(e ** 2))) if e.size else None
            z2 += float(np.sum((e / record.sigma[c]) ** 2))
            n += e.size
        out[region] = {"score": math.sqrt(z2 / n) if n else None, "rmse": rmse}
    overall = out.pop("overall")
    return {"score": overall["score"],
            "rmse": {c: {"value": v, "unit": CHANNELS[c].unit} for c, v in overall["rmse"].items()},
            "regions": out}


def _region_fixed(record: Record, before: np.ndarray, after: np.ndarray) -> str:
    """The region whose squared normalised residual fell most."""
    nc = len(record.channels)
    b = np.split(before ** 2, nc)
    a = np.split(after ** 2, nc)
    gain = {}
    for region, mask in record.masks().items():
        if region == "overall" or not mask.any():
            continue
        gain[region] = sum(float(bb[mask].sum() - aa[mask].sum()) for bb, aa in zip(b, a))
    return max(gain, key=gain.get) if gain else "overall"


def _separating(a: str, b: str) -> str:
    for group, text in SEPARATING_MEASUREMENTS:
        if a in group and b in group:
            return text
    ra, rb = set(CATALOGUE[a].regions), set(CATALOGUE[b].regions)
    differ = sorted((ra ^ rb) & set(REGIONS), key=REGIONS.index)
    if differ:
        return ("a record that resolves the " + ", ".join(r.replace("_", " ") for r in differ)
                + " region" + ("s" if len(differ) > 1 else "") + " well")
    return "a second record in another configuration (e.g. no_booster or mc_front)"


def _describe(effect_id: str, params: BrakeSystem, config: str) -> str:
    """Plain words: what the fitted effect means, with its size."""
    from brakecalc.configs import get_config

    e = CATALOGUE[effect_id]
    g = params.get
    cfg = get_config(config)
    ratio = params.pedal.effective_ratio

    def area_mm2(axle):
        return math.pi / 4 * g(f"{axle}.piston_diameter") ** 2 * g(f"{axle}.pistons_per_caliper")

    if effect_id == "pad_clearance":
        v = (cfg.front_wheels * area_mm2("front") * g("front.running_clearance")
             + cfg.rear_wheels * area_mm2("rear") * g("rear.running_clearance")) / 1e3
        return (f"{e.title}: the model needs {v:.2g} cm³ more fluid below 1 bar "
                f"({g('front.running_clearance'):.2g} mm front, "
                f"{g('rear.running_clearance'):.2g} mm rear per piston)")
    if effect_id == "dead_travel":
        s = g("master_cylinder.dead_stroke")
        return (f"{e.title}: {s:.2g} mm of master-cylinder stroke (≈ {s * ratio:.2g} mm of pedal "
                "travel) before any pressure builds")
    if effect_id == "residual_air":
        v = g("fluid.entrained_air")
        return (f"{e.title}: the model needs {v * 10 / 11:.2g} cm³ more fluid by 10 bar, half of "
                f"it below 1 bar ({v:.2g} cm³ of air at atmospheric pressure)")
    if effect_id == "seal_deformation":
        v0 = g("master_cylinder.seal_volume_initial")
        rate = g("master_cylinder.seal_volume_rate")
        return (f"{e.title}: the master-cylinder seals take {v0 + rate:.3g} mm³ of fluid by 1 bar "
                f"and {v0 + 50 * rate:.3g} mm³ by 50 bar")
    if effect_id == "line_compliance":
        k = g("lines.hose_expansion")
        return (f"{e.title}: hoses, pipes and calipers take more volume per bar (hose expansion "
                f"{k:.3g} mm³/(bar·m)): pressure rises more slowly with pedal travel above 10 bar")
    if effect_id == "seal_friction":
        f = g("master_cylinder.primary_coulomb")
        return (f"{e.title}: a friction force of {f:.3g} N at the primary piston that reverses on "
                "release (force hysteresis, also in a hold)")
    if effect_id == "viscous_damping":
        c = g("master_cylinder.damping")
        return (f"{e.title}: {c:.3g} N·s/m at the master-cylinder piston, "
                f"{c * 0.1 / ratio:.2g} N at 100 mm/s pedal speed, gone in a hold")
    if effect_id == "booster_jump_in":
        return (f"{e.title}: the pressure jumps to {g('booster.jump_in_pressure'):.3g} bar when "
                "the booster starts to assist")
    if effect_id == "booster_knee":
        return (f"{e.title}: the assist saturates at a depression of {g('booster.vacuum'):.2g} "
                "bar; above the knee the pressure rises with the foot force alone")
    if effect_id == "booster_hysteresis":
        return (f"{e.title}: on release the vacuum valve travels "
                f"{g('booster.vacuum_valve_clearance'):.2g} mm before it re-opens, so the release "
                "branch lags the apply branch")
    return e.title


def _resolved_at(value: float, target: float, stderr, lo: float, hi: float) -> bool:
    """Whether a fitted value cannot be told from ``target`` (a bound, the neutral value).

    Within :data:`BOUND_SIGMAS` standard errors of it, or within :data:`BOUND_TOLERANCE` of
    the fit range when the fit gave no usable error. A share of the fit range alone would not
    do: the ranges are wide (pad clearance 0-1 mm, hose expansion 0-100 mm³/(bar·m)) and a
    small effect (a 0.008 mm clearance) would count as absent however well the record shows it.
    """
    err = stderr if stderr is not None and math.isfinite(stderr) and stderr > 0 else None
    if err is None:
        return abs(value - target) <= BOUND_TOLERANCE * (hi - lo)
    return abs(value - target) <= max(BOUND_SIGMAS * err, 1e-9 * (hi - lo))


def _parameter_block(fit: _Fit, effect_ids, nominal: BrakeSystem | None = None) -> dict:
    """Fitted parameters of the effects; with ``nominal``, also their refitted base parameters
    (``"base": true``, at_bound against the band around the nominal value)."""
    specs = field_specs()
    rows = []
    for e in effect_ids:
        rows += [(path, lo, hi, False) for path, lo, hi, _ in _fit_parameters(e)]
        if nominal is not None:
            rows += [(b.path, *b.bounds(nominal.get(b.path)), True) for b in CATALOGUE[e].base]
    out = {}
    for path, lo, hi, is_base in rows:
        if path not in fit.values or path in out:
            continue
        v, err = fit.values[path], fit.stderr.get(path)
        out[path] = {"value": v, "stderr": err, "unit": specs[path].unit,
                     "at_bound": bool(_resolved_at(v, lo, err, lo, hi)
                                      or _resolved_at(v, hi, err, lo, hi)),
                     "base": is_base}
        if is_base:
            out[path]["nominal"] = nominal.get(path)
    return out


def _dominates(delta_best: float, delta_rival: float) -> bool:
    """Whether a BIC decrease is clearly larger than a significant rival's.

    By :data:`SIGNIFICANCE` (as much as an effect must beat nothing by to be added) and by
    :data:`DOMINANCE` of itself: the χ² of a record whose residual is not white noise (errors
    in the measured input, a model that is not exact) carries an uncertainty that grows with
    the size of the mark, so between two look-alikes that each remove a mark of ΔBIC 2·10⁷
    (line compliance and the per-bar seal deformation, 4 % of a realistic compliance on rigid
    lines) a difference of 69 says nothing.
    """
    if delta_rival < SIGNIFICANCE:
        return True
    return delta_best - delta_rival >= max(SIGNIFICANCE, DOMINANCE * delta_best)


def _constrained(fit: _Fit, effect_id: str) -> bool:
    """Whether a fitted parameter of the effect ended at a fit bound."""
    return any(v["at_bound"] for v in _parameter_block(fit, [effect_id]).values())


def _at_neutral(fit: _Fit, effect_id: str) -> bool:
    """Whether every fitted parameter of the effect ended at its neutral value."""
    pars = {p.path: p for p in CATALOGUE[effect_id].parameters}
    for path, lo, hi, _ in _fit_parameters(effect_id):
        neutral = pars[path].neutral
        if neutral is None or not math.isfinite(neutral) or path not in fit.values:
            return False
        if not _resolved_at(fit.values[path], neutral, fit.stderr.get(path), lo, hi):
            return False
    return True


def _frame_of(record: Record, prediction: dict) -> pd.DataFrame:
    return pd.DataFrame({"time_s": record.time, **{c: prediction[c] for c in record.channels}})


def _names(ids) -> str:
    ids = list(ids)
    return ids[0] if len(ids) == 1 else ", ".join(ids[:-1]) + " and " + ids[-1]


# ----------------------------------------------------------------------------- the job


def diagnose(rig, params: BrakeSystem, config: str | None = None, max_steps: int = 4,
             progress: ProgressCallback | None = None,
             candidates: list[str] | None = None, workers: int | None = None) -> DiagnosisResult:
    """Find which catalogue effect the model is missing to explain a rig record.

    Parameters
    ----------
    rig : RigData
        Measured record in canonical channels (``read_rig_data``); driven by its pedal travel
        when it has one, else its pedal force
    params : BrakeSystem
        The model to start from (its ``effects`` say which effects are in it)
    config : str, optional
        Configuration of the rig or car (:data:`brakecalc.configs.CONFIGS`); None:
        the record's ``rig_configuration``, else ``full`` (the result's ``notes`` say which,
        with the import's notes: :func:`brakecalc.compare.record_context`)
    max_steps : int
        Most effects to add [-]
    progress : callable, optional
        Called with a dict ``{"stage", "step", "candidate", "index", "total", "message"}``
        before each candidate fit and at each stage
    candidates : list of str, optional
        Restrict the search to these catalogue effects (default: every effect not in the model)
    workers : int, optional
        Threads that fit a step's candidates in parallel [-] (default: the processor cores
        this process may use, at most :data:`MAX_WORKERS`; 1: one after the other). The
        result does not depend on it.

    Returns
    -------
    DiagnosisResult

    Raises
    ------
    BrakecalcError
        The record cannot drive the model, or the starting model cannot be simulated.
    """
    from brakecalc.configs import get_config

    from brakecalc.compare import record_context

    t_start = time.perf_counter()
    config, notes = record_context(rig, params, config)
    config = get_config(config).name
    if not isinstance(max_steps, int) or max_steps < 0:
        raise ParameterError(f"max_steps must be a whole number ≥ 0, not {max_steps!r}")
    if candidates is not None:
        from brakecalc.effects import parse_effect_ids
        candidates = list(parse_effect_ids(candidates))
    if workers is None:
        workers = default_workers()
    if not isinstance(workers, int) or isinstance(workers, bool) or workers < 1:
        raise ParameterError(f"workers must be a whole number ≥ 1, not {workers!r}")
    record = prepare_record(rig, config)
    search = _Search(record, params, config, progress, workers)
    say = search.progress
    say({"stage": "start", "step": 0, "candidate": None, "index": 0, "total": 0,
         "message": f"simulating the model driven by the record's {record.input_channel}"})
    try:
        first = search.ev.full(params)
    except SolverError as exc:
        raise BrakecalcError(f"the starting model cannot be simulated with this record's input: "
                             f"{exc}") from None
    for c in record.channels:
        scale = float(np.nanmax(np.abs(record.y[c]))) or 1.0
        record.sigma[c] = _noise(first[c] - record.y[c], scale)
    current = search.evaluate((), {})
    initial = current
    n, nc = record.n, len(record.channels)
    start_effects = active(params)
    steps: list[Step] = []
    removed: list[dict] = []
    not_detected: list[str] = []
    excluded: set[str] = set()
    stop_reason = "max_steps"
    for step_no in range(1, max_steps + 1):
        score = math.sqrt(current.chi2 / n)
        if score <= AT_NOISE:
            stop_reason = "at_noise"
            break
        pool = [e for e in (candidates or CATALOGUE) if e not in active(current.params)
                and e not in excluded]
        if not pool:
            stop_reason = "no_candidates"
            break
        fits = search.fit_candidates(current, pool, step_no)
        # an effect fitted to its neutral value is not there: its gain is noise or a refit
        present = {c: f for c, f in fits.items()
                   if f.ok and not _at_neutral(f, c) and not search.inert(f, c)}
        if not present:
            stop_reason = "not_significant"
            break
        # fairness: a candidate that refits base parameters is ranked by its BIC against the
        # current model (its base parameters counted in k), but it is significant only by its
        # BIC decrease against the current model with the same base parameters refitted alone
        # the base parameters each fit did refit (a full-simulation candidate that did not
        # improve on its base-only refit comes back without them)
        new_base = {c: [p for p in _base_in(f.values) if p not in current.values]
                    for c, f in present.items()}
        n_base = {c: len(paths) for c, paths in new_base.items()}
        refs = {c: search.base_only(current, paths) for c, paths in new_base.items()}
        ranked = sorted(present.values(), key=lambda f: f.chi2 + n_base[f.effects[-1]]
                        * math.log(n) + f.k * 1e-9)
        best = ranked[0]
        n_eff = _n_eff(best.residual, nc)
        # the noise estimate is a lower bound: scale χ² by the dispersion of the best model
        phi = max(1.0, best.chi2 / max(n - best.k, 1))
        bic_cur = _bic(current.chi2 / phi, current.k, n, n_eff)
        bics = {f.effects[-1]: _bic(f.chi2 / phi, f.k, n, n_eff) for f in ranked}
        # against the current model: how candidates compare with each other
        versus = {c: bic_cur - b for c, b in bics.items()}
        # against the base-only refit: what the effect itself adds (reported, and tested)
        deltas = {c: _bic(refs[c].chi2 / phi, current.k + n_base[c], n, n_eff) - b
                  for c, b in bics.items()}
        best_id = best.effects[-1]
        table = [{"effect": f.effects[-1], "delta_bic": deltas[f.effects[-1]],
                  "delta_bic_vs_current": versus[f.effects[-1]],
                  "score": math.sqrt(f.chi2 / n)} for f in ranked]
        if deltas[best_id] < SIGNIFICANCE:
            stop_reason = "not_significant"
            not_detected.append(best_id)
            break
        alternatives = [f.effects[-1] for f in ranked[1:]
                        if deltas[f.effects[-1]] >= SIGNIFICANCE
                        and versus[best_id] - versus[f.effects[-1]] < AMBIGUITY]
        if _constrained(best, best_id):
            # a look-alike absorbing another effect's mark ends with a parameter at a fit
            # bound: named alone only when it is clearly dominant over every significant
            # rival without a parameter at a bound
            alternatives += [f.effects[-1] for f in ranked[1:]
                             if f.effects[-1] not in alternatives
                             and deltas[f.effects[-1]] >= SIGNIFICANCE
                             and not _constrained(f, f.effects[-1])
                             and not _dominates(versus[best_id], versus[f.effects[-1]])]
        region = _region_fixed(record, current.residual, best.residual)
        block = _parameter_block(best, [best_id], params)
        steps.append(Step(
            effect=best_id, alternatives=alternatives, parameters=block, region=region,
            delta_bic=deltas[best_id], error_before=_errors(record, current.prediction),
            error_after=_errors(record, best.prediction),
            description=_describe(best_id, best.params, config),
            separate_by="; ".join(_separating(best_id, a) for a in alternatives) or None,
            prediction=_frame_of(record, best.prediction), candidates=table))
        current = best
        # backward pass: earlier additions that the new one made unnecessary
        for earlier in [e for e in current.effects[:-1]]:
            say({"stage": "backward", "step": step_no, "candidate": earlier, "index": 0,
                 "total": 0, "message": f"step {step_no}: trying without {earlier}"})
            reduced = search.refit_without(current, earlier)
            n_eff_b = _n_eff(current.residual, nc)
            phi = max(1.0, current.chi2 / max(n - current.k, 1))
            delta = (_bic(reduced.chi2 / phi, reduced.k, n, n_eff_b)
                     - _bic(current.chi2 / phi, current.k, n, n_eff_b))
            if delta < SIGNIFICANCE:
                removed.append({"effect": earlier, "after_step": step_no, "delta_bic": delta})
                excluded.add(earlier)
                current = reduced
    else:
        stop_reason = "max_steps" if max_steps else "not_significant"
        if math.sqrt(current.chi2 / n) <= AT_NOISE:
            stop_reason = "at_noise"
    final_error = _errors(record, current.prediction)
    unresolved = search.not_identifiable(current, [
        e for e in (candidates or CATALOGUE)
        if e not in start_effects and e not in active(current.params)])
    result = DiagnosisResult(
        config=config, input_channel=record.input_channel, record=record,
        start_effects=start_effects, noise=dict(record.sigma),
        initial_error=_errors(record, initial.prediction), final_error=final_error,
        steps=steps, removed=removed,
        final_parameters=_parameter_block(current, current.effects, params),
        stop_reason=stop_reason, not_detected=not_detected, verdict="",
        initial_prediction=_frame_of(record, initial.prediction),
        final_prediction=_frame_of(record, current.prediction), params=params,
        final_params=current.params, provenance=dict(getattr(rig, "meta", {}) or {}),
        n_evaluations=search.ev.n_full + search.ev.n_qs,
        wall_time_s=time.perf_counter() - t_start, not_identifiable=unresolved, notes=notes)
    result.verdict = _verdict(result)
    say({"stage": "done", "step": len(steps), "candidate": None, "index": 0, "total": 0,
         "message": result.verdict})
    return result


def _verdict(res: DiagnosisResult) -> str:
    """One sentence on what is missing, and one on what the record could not have shown."""
    return _finding(res) + _unresolved(res)


def unidentifiable_text(entry: dict) -> str:
    """One ``not_identifiable`` entry in words: the effect, the size tried, its mark."""
    size = ", ".join(f"{path} = {v['value']:.3g} {v['unit']}"
                     for path, v in entry["parameters"].items())
    return (f"{entry['effect']} ({size} leaves χ² {entry['visibility']:.2g} against the noise, "
            f"{entry['needed']:.0f} needed)")


def _unresolved(res: DiagnosisResult) -> str:
    if not res.not_identifiable:
        return ""
    items = [unidentifiable_text(u) for u in res.not_identifiable]
    return (f" Not identifiable from this record at a typical size: {'; '.join(items)}; "
            "that the diagnosis did not add "
            + ("it" if len(items) == 1 else "them") + " says nothing about the car.")


def _finding(res: DiagnosisResult) -> str:
    kept = [s for s in res.steps if s.effect in active(res.final_params)]
    s0, s1 = res.initial_error["score"], res.final_error["score"]
    if not kept:
        if res.stop_reason == "at_noise" or s1 <= AT_NOISE:
            return (f"Nothing significant is missing: the model fits the measurement within noise "
                    f"(score {s1:.2f}).")
        if s1 <= NEAR_NOISE:
            hint = (f" (the best candidate, {res.not_detected[0]}, was not significant)"
                    if res.not_detected else "")
            return (f"Nothing significant is missing: no catalogue effect improves the fit "
                    f"significantly{hint}; the residual is close to the noise (score {s1:.2f}).")
        worst = max(res.initial_error["regions"].items(),
                    key=lambda kv: kv[1]["score"] or 0.0)[0]
        hint = (f"; the best candidate, {res.not_detected[0]}, was not significant"
                if res.not_detected else "")
        return (f"No catalogue effect explains the remaining disagreement significantly (score "
                f"{s1:.2f}, largest in {worst.replace('_', ' ')}){hint}: look at the base "
                "parameters or at an effect outside the catalogue.")
    parts = []
    for s in kept:
        text = s.description
        if s.alternatives:
            text = (f"ambiguous between {_names([s.effect, *s.alternatives])} "
                    f"({text}); {s.separate_by} would separate them")
        parts.append(text)
    bound = [p for s in kept for p, v in s.parameters.items()
             if v["at_bound"] and not v.get("base")]
    tail = f" Note: {', '.join(bound)} ended at a fit bound (a look-alike may be absorbing " \
           "something else)." if bound else ""
    rest = (" The rest is at noise." if s1 <= AT_NOISE else
            f" The rest is close to the noise (score {s1:.2f})." if s1 <= NEAR_NOISE else
            f" A residual above noise remains (score {s1:.2f}): look at the base parameters "
            "or at an effect outside the catalogue.")
    moved = [f"{path} {v['nominal']:.3g} → {v['value']:.3g} {v['unit']}"
             for path, v in res.final_parameters.items() if v.get("base")
             and not _resolved_at(v["value"], v["nominal"], v["stderr"], 0.0, v["nominal"])]
    refitted = (f" Refitted with {'it' if len(kept) == 1 else 'them'}: {', '.join(moved)}."
                if moved else "")
    return (f"Missing {'effect' if len(kept) == 1 else 'effects'}: " + "; ".join(parts)
            + f" (score {s0:.2f} → {s1:.2f}).{rest}{refitted}{tail}")


# ----------------------------------------------------------------------------- visibility


def effect_visibility(params: BrakeSystem, effect_id: str, values: dict, config: str,
                      drive, noise: dict, rate_hz: float = 200.0) -> float:
    """How strongly a record shows an effect: the χ² its removal leaves against the noise.

    The model with the effect at ``values`` and without it, noise-free, driven by ``drive``;
    the squared difference of every channel in ``noise``, normalised by that channel's noise,
    summed. Below about ``SIGNIFICANCE + k ln n`` the effect cannot be resolved from such a
    record whatever the fit does.

    Returns
    -------
    float
        χ² of the difference [-]
    """
    from brakecalc.dynamic import simulate
    from brakecalc.effects import without

    on = with_effects(params, [effect_id]).with_values(values) if values else \
        with_effects(params, [effect_id])
    off = without(on, [effect_id])
    a = simulate(on, config, drive, rate_hz=rate_hz).to_frame()
    b = simulate(off, config, drive, rate_hz=rate_hz).to_frame()
    return float(sum(np.sum(((a[c] - b[c]) / s) ** 2) for c, s in noise.items()
                     if c in a.columns and s > 0))


# ----------------------------------------------------------------------------- report


def report_workbook(result: DiagnosisResult):
    """The report workbook: summary, steps, errors by step and region, overlay data, charts."""
    from openpyxl.chart import BarChart, Reference, ScatterChart, Series

    from brakecalc.fileio.results_io import build_workbook

    overlay = result.overlay_frame()
    errors = result.errors_frame()
    tables = {"steps": result.steps_frame(), "errors": errors,
              "candidates": pd.DataFrame([{"step": i, **c} for i, s in
                                          enumerate(result.steps, start=1) for c in s.candidates],
                                         columns=["step", "effect", "delta_bic", "score"]),
              "overlay": overlay}
    summary = {**result.summary(), "removed": "; ".join(
        f"{r['effect']} after step {r['after_step']}" for r in result.removed) or "-"}
    wb = build_workbook(tables, summary, result.final_params)
    charts = wb.create_sheet("charts", 1)
    ws = wb["overlay"]
    cols = {str(c): i + 1 for i, c in enumerate(overlay.columns)}
    n = len(overlay) + 1
    rec = result.record
    sources = ["measured", "original"] + [f"step{i}" for i in range(1, len(result.steps) + 1)]
    anchor = 1
    for y in rec.channels:
        for x in (rec.input_channel, "time_s"):
            chart = ScatterChart()
            chart.title = f"{y} against {x}: measurement, original model, each step"
            chart.style = 13
            chart.x_axis.title = f"{x} [{CHANNELS[x].unit}]"
            chart.y_axis.title = f"{y} [{CHANNELS[y].unit}]"
            chart.height, chart.width = 9, 16
            for src in sources:
                yc = cols.get(f"{src}_{y}")
                if not yc:
                    continue
                series = Series(Reference(ws, min_col=yc, min_row=1, max_row=n),
                                Reference(ws, min_col=cols[x], min_row=2, max_row=n),
                                title_from_data=True)
                series.marker.symbol = "none"
                chart.series.append(series)
            chart.x_axis.delete = False
            chart.y_axis.delete = False
            charts.add_chart(chart, f"A{anchor}" if x == "time_s" else f"K{anchor}")
        anchor += 19
    # error per step and region: a pivot of the score, one bar series per model
    pivot = errors.pivot(index="region", columns="model", values="score")
    pivot = pivot.reindex([r for r in REPORT_REGIONS if r in pivot.index])
    pivot = pivot[[m for m in dict.fromkeys(errors["model"]) if m in pivot.columns]]
    pws = wb.create_sheet("error_by_region", 2)
    pws.append(["region", *pivot.columns])
    for region, row in pivot.iterrows():
        pws.append([region, *[clean(v) for v in row.to_list()]])
    bar = BarChart()
    bar.type = "col"
    bar.title = "Error score (RMS residual / noise) per region, original model and each step"
    bar.y_axis.title = "score [-] (1 = at noise)"
    bar.x_axis.title = "region"
    bar.height, bar.width = 10, 24
    data = Reference(pws, min_col=2, max_col=1 + len(pivot.columns), min_row=1,
                     max_row=1 + len(pivot))
    bar.add_data(data, titles_from_data=True)
    bar.set_categories(Reference(pws, min_col=1, min_row=2, max_row=1 + len(pivot)))
    bar.x_axis.delete = False
    bar.y_axis.delete = False
    charts.add_chart(bar, f"A{anchor}")
    return wb


def write_report(result: DiagnosisResult, path, refuse_overwrite_of=None) -> Path:
    """Write the report workbook atomically; never over the measured input file."""
    from brakecalc.errors import InputFileError
    from brakecalc.fileio.excel import atomic_save_workbook

    if Path(path).suffix.lower() != ".xlsx":
        raise InputFileError(f"the diagnosis report is an .xlsx workbook, not {Path(path).name!r}")
    refuse = [p for p in [result.provenance.get("file")] if p]
    if refuse_overwrite_of:
        refuse += [refuse_overwrite_of] if isinstance(refuse_overwrite_of, (str, Path)) \
            else list(refuse_overwrite_of)
    return atomic_save_workbook(report_workbook(result), path, refuse_overwrite_of=refuse)


def report_bytes(result: DiagnosisResult) -> bytes:
    """The report workbook as bytes (for a download button)."""
    buffer = io.BytesIO()
    report_workbook(result).save(buffer)
    return buffer.getvalue()
