"""Signal quantities of a record, one definition each: noise, holds, branches, cycles,
crossings, loop areas and the de-noised drive.

Every front door and model reads a record through these functions, so that "the noise", "the
hold" or "where the pressure first reaches 10 bar" mean the same thing in a comparison, a
diagnosis, a simulation summary and the static calculation. Each works on plain arrays in time
order (evenly sampled), in the channel's own unit.

* :func:`noise_sigma` — the sensor noise of a channel (second differences, robust);
* :func:`hold_runs` — every run in which a channel is held still;
* :func:`split_branches` — ``apply`` / ``hold`` / ``release`` per sample;
* :func:`cycles` — the apply-release cycles of a record;
* :func:`turning_points` — reversals larger than a threshold;
* :func:`first_crossing` — where one channel first reaches a level of another;
* :func:`loop_area` — the area a closed path encloses (hysteresis);
* :func:`denoise_input` — a record's input as a model is driven with it.

The methods and their constants are described in ``docs/design/signals.md``.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

__all__ = ["noise_sigma", "hold_runs", "split_branches", "cycles", "turning_points",
           "first_crossing", "loop_area", "denoise_input", "monotone_smooth", "RESOLUTION",
           "HOLD_WINDOW", "SPEED_SIGMAS", "JUMP_SIGMAS",
           "HOLD_BAND", "MOTION_SIGMAS", "REVERSAL"]

#: The noise of a channel is never taken below this share of its full scale: no sensor resolves
#: a record more finely (a 14-bit converter over the range) [-]
RESOLUTION = 1e-4
#: Samples of the centred running median that holds and branches are read from [-]
HOLD_WINDOW = 11
#: A hold stays within ± this many noise sigmas of the running median (σ √(π / 2w)) [-]
HOLD_BAND = 4.0
#: Apply and release turn on a motion of the running median larger than this many sigmas [-]
MOTION_SIGMAS = 5.0
#: Reversals of a drive smaller than this many noise sigmas are noise, not motion [-]
REVERSAL = 4.0
#: A hold ramps by less than this many standard errors of its linear trend [-]
TREND_SIGMAS = 3.0
#: Shortest hold of a drive (:func:`denoise_input`), where the sample rate is known [s]
HOLD_MIN_S = 0.1
#: The de-noised drive is smoothed over the samples in which a ramp moves by this many noise
#: sigmas (an isotonic fit alone is a staircase where the noise exceeds the motion per
#: sample, and a model driven by a staircase sees no pedal speed) [-]
SPEED_SIGMAS = 10.0
#: ... but not across a step of the isotonic fit larger than this many sigmas (and ten times
#: the ramp's median step) from one sample to the next: that is the input's own (the force
#: falling by the booster's dead band as the robot reverses, 35 N in 5 ms), and smoothed it
#: would be spread over the window [-]
JUMP_SIGMAS = 5.0


def noise_sigma(x, full_scale: float | None = None) -> float:
    r"""Sensor noise (standard deviation) of a channel, from its second differences.

    .. math:: \sigma = \max\left(\frac{1.4826\,\mathrm{MAD}(\Delta^2 x)}{\sqrt{6}},\;
              \rho \, x_{fs}\right)

    The second difference of a ramp or a hold is zero, so only the noise is left in it (its
    variance is 6 σ² for white noise); the median absolute deviation ignores the few corners
    and spikes. :data:`RESOLUTION` ρ of the full scale :math:`x_{fs}` is the floor: a
    noiseless channel is resolved no better than that.

    Parameters
    ----------
    x : array
        The channel in time order; NaN is left out [unit of x]
    full_scale : float, optional
        Full scale of the channel [unit of x]; default the largest absolute value of ``x``

    Returns
    -------
    float
        Standard deviation of the noise [unit of x]; the floor when fewer than 5 samples

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> x = np.r_[np.linspace(0, 300, 400), np.full(200, 300.0)] + rng.normal(0, 2.0, 600)
    >>> bool(abs(noise_sigma(x) - 2.0) < 0.2)  # noise of 2 N on a ramp and a hold
    True
    >>> noise_sigma(np.linspace(0.0, 60.0, 100))  # noiseless: 1e-4 of 60 mm
    0.006
    """
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if full_scale is None:
        full_scale = float(np.max(np.abs(x))) if x.size else 0.0
    floor = max(RESOLUTION * abs(full_scale), 1e-9)
    if x.size < 5:
        return floor
    d2 = np.diff(x, 2)
    mad = float(np.median(np.abs(d2 - np.median(d2))))
    return max(1.4826 * mad / math.sqrt(6.0), floor)


def _smoothed(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, int, float, float]:
    """The input gap-filled, its running median over ``w`` samples, ``w``, σ and σ of the
    median."""
    filled = pd.Series(np.asarray(x, dtype=float)).ffill().bfill().to_numpy()
    w = max(1, min(HOLD_WINDOW, filled.size // 4))
    smooth = pd.Series(filled).rolling(w, center=True, min_periods=1).median().to_numpy()
    sigma = noise_sigma(filled)
    return filled, smooth, w, sigma, sigma * math.sqrt(math.pi / (2 * w))


def hold_runs(x, min_samples: int | None = None) -> list[tuple[int, int]]:
    """Every run in which the channel is held still: ``[(first, last), ...]`` sample indices.

    A hold is a run of at least ``min_samples`` samples whose running median (over
    :data:`HOLD_WINDOW` samples) spans at most ``2 HOLD_BAND`` sigmas of that median, joined to
    a hold it touches; its ends are put at the corners between the plateau and the ramps next
    to it (a hinge fitted to the raw channel), so that a hold starts where the pedal stopped
    whatever the slope of the ramp against the noise; and it is a hold only without a
    significant linear trend (the change along the trend within :data:`TREND_SIGMAS` standard
    errors, ``σ √(12 / L)`` for L samples, of zero: a slow ramp is no hold) and still at least
    ``min_samples`` long between its corners (a reversal's rounded top is no hold).

    Parameters
    ----------
    x : array
        The channel in time order (pedal force [N] or travel [mm]), evenly sampled
    min_samples : int, optional
        Shortest hold [-]; default the running-median window

    Returns
    -------
    list of (int, int)
        First and last sample of each hold, in time order, not overlapping

    Examples
    --------
    >>> hold_runs(np.r_[np.zeros(20), np.linspace(0, 30, 31), np.full(30, 30.0)])
    [(0, 20), (50, 80)]
    """
    return _hold_runs(_smoothed(x), min_samples)


def _hold_runs(smoothed, min_samples: int | None) -> list[tuple[int, int]]:
    """:func:`hold_runs` of a channel already through :func:`_smoothed`."""
    filled, smooth, w, sigma, sigma_smooth = smoothed
    n = filled.size
    min_len = max(2, w if min_samples is None else int(min_samples))
    band = 2.0 * HOLD_BAND * sigma_smooth
    # greedily from the start: the longest run from i within the band; a run long enough is
    # kept (joined to one it touches) and the search goes on after it, else from i + 1
    length = _band_lengths(smooth, band)
    first = np.arange(n)
    next_long = np.minimum.accumulate(np.where(length >= min_len, first, n)[::-1])[::-1]
    runs: list[list[int]] = []
    i = 0
    while i < n and next_long[i] < n:
        i = int(next_long[i])
        j = i + int(length[i]) - 1
        if runs and runs[-1][1] + 1 >= i:
            runs[-1][1] = j
        else:
            runs.append([i, j])
        i = j + 1
    held: list[tuple[int, int]] = []
    for a, b in runs:
        a, b = _corners(filled, a, b, w, sigma)
        if held and a <= held[-1][1]:
            a = held[-1][1] + 1
        k = np.arange(b - a + 1, dtype=float)
        if k.size < min_len:
            continue
        change = np.polyfit(k, filled[a:b + 1], 1)[0] * k[-1]
        if abs(change) <= TREND_SIGMAS * sigma * math.sqrt(12.0 / len(k)):
            held.append((int(a), int(b)))
    return held


def _corners(x: np.ndarray, start: int, end: int, w: int, sigma: float) -> tuple[int, int]:
    """The ends of a plateau ``x[start:end + 1]`` moved to its corners with the ramps next to
    it (:func:`_corner`, from inside the plateau outwards, on the raw channel)."""
    level = float(np.median(x[start:end + 1]))
    outwards = np.arange(max(start, end - w), min(x.size, end + 3 * w + 1))
    end = int(outwards[_corner(x[outwards] - level, sigma)])
    inwards = np.arange(min(end, start + w), max(-1, start - 3 * w - 1), -1)
    start = int(inwards[_corner(x[inwards] - level, sigma)])
    return start, end


def _corner(d: np.ndarray, sigma: float) -> int:
    """Last sample of a plateau followed by a ramp: the least-squares continuous hinge
    ``d = 0`` up to the corner ``c`` and ``m (i - c)`` after it, where ``d`` is the deviation
    from the plateau level from inside the plateau outwards [unit of x]. A hinge that does not
    beat the plateau alone by (5 σ)² is no corner: the plateau goes on to the last sample."""
    n = d.size
    inside = np.cumsum(d ** 2)
    if n < 2:
        return n - 1
    # row c: the ramp's abscissa i - c after the corner c (0 up to it), for every c at once
    k = np.maximum(np.arange(n, dtype=float)[None, :] - np.arange(n - 1, dtype=float)[:, None],
                   0.0)
    m = (k @ d) / (k * k).sum(axis=1)
    after = k > 0.0
    sse = inside[:-1] + (np.where(after, d[None, :] - m[:, None] * k, 0.0) ** 2).sum(axis=1)
    c = int(np.argmin(sse))  # the first of equal minima, as a scan keeping strict improvements
    return c if sse[c] < inside[-1] - 25.0 * sigma ** 2 else n - 1


def _band_lengths(x: np.ndarray, band: float) -> np.ndarray:
    """For each sample i, the length of the longest run ``x[i:i + L]`` whose range (largest
    less smallest value) is at most ``band``: binary lifting over a sparse table of the
    running maxima and minima, O(n log n) and vectorised over i."""
    n = x.size
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    levels = max(1, int(n).bit_length())  # 2**(levels - 1) <= n
    hi = np.full((levels, n), -np.inf)
    lo = np.full((levels, n), np.inf)
    hi[0], lo[0] = x, x
    for t in range(1, levels):  # level t: over x[i:i + 2**t], where that fits
        half, width = 1 << (t - 1), n - (1 << t) + 1
        hi[t, :width] = np.maximum(hi[t - 1, :width], hi[t - 1, half:half + width])
        lo[t, :width] = np.minimum(lo[t - 1, :width], lo[t - 1, half:half + width])
    start = np.arange(n)
    length = np.ones(n, dtype=np.int64)
    for t in range(levels - 1, -1, -1):
        trial = length + (1 << t)
        fits = start + trial <= n
        span = np.where(fits, trial, 1)
        level = (np.frexp(span)[1] - 1).astype(np.int64)  # floor(log2), exact
        tail = start + span - (1 << level)
        top = np.maximum(hi[level, start], hi[level, tail])
        bottom = np.minimum(lo[level, start], lo[level, tail])
        length = np.where(fits & (top - bottom <= band), trial, length)
    return length


def split_branches(x) -> np.ndarray:
    """Label each sample of a record ``apply``, ``hold`` or ``release`` by its input.

    The **hold** is the hold (:func:`hold_runs`) that contains the peak of the input's running
    median; without one the peak ends the apply branch. **Apply** comes before the hold and
    **release** after it, except where the running median moves the other way by more than
    :data:`MOTION_SIGMAS` times the noise of that motion: a release before the peak (a partial
    release and re-apply), an apply after it.

    Parameters
    ----------
    x : array
        The input channel in time order (pedal force [N] or travel [mm]), evenly sampled

    Returns
    -------
    numpy.ndarray of str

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
    smoothed = _smoothed(x)
    filled, smooth, w, sigma, sigma_smooth = smoothed
    n = filled.size
    peak = int(np.argmax(smooth))
    start, end = peak + 1, peak  # no hold: the peak ends the apply branch
    for a, b in _hold_runs(smoothed, None):
        if a <= peak <= b or (a - w <= peak <= b + w and smooth[peak] - smooth[a:b + 1].max()
                              <= HOLD_BAND * sigma_smooth):
            start, end = a, b
            break
    labels[start:end + 1] = "hold"
    labels[end + 1:] = "release"
    h = w // 2 if w > 1 else 1
    motion = smooth[np.minimum(np.arange(n) + h, n - 1)] - smooth[np.maximum(np.arange(n) - h, 0)]
    moving = np.abs(motion) > MOTION_SIGMAS * math.sqrt(2.0) * sigma_smooth
    before, after = np.arange(n) < start, np.arange(n) > end
    labels[before & moving & (motion < 0)] = "release"
    labels[after & moving & (motion > 0)] = "apply"
    return labels


def cycles(x) -> np.ndarray:
    """Index of the apply-release cycle of each sample: runs of the input above 3 % of its
    range are cycles, split half-way between them.

    Examples
    --------
    >>> cycles([0, 5, 5, 0, 0, 6, 0]).tolist()
    [0, 0, 0, 0, 1, 1, 1]
    """
    x = np.nan_to_num(np.asarray(x, float))
    level = np.min(x) + 0.03 * (np.max(x) - np.min(x))
    up = x > level
    starts = np.flatnonzero(up & ~np.r_[False, up[:-1]])
    ends = np.flatnonzero(up & ~np.r_[up[1:], False])
    labels = np.zeros(x.size, int)
    for i in range(len(starts) - 1):
        labels[(ends[i] + starts[i + 1]) // 2 + 1:] = i + 1
    return labels


def turning_points(x, threshold: float) -> list[int]:
    """Indices where ``x`` reverses by more than ``threshold`` (a zig-zag), with both ends.

    Examples
    --------
    >>> turning_points([0, 1, 3, 2.5, 3.2, 1, 0], 1.0)
    [0, 4, 6]
    """
    x = np.asarray(x, float)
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


def first_crossing(x, y, level: float) -> float | None:
    """``x`` where ``y`` first reaches ``level``, linear between samples; None if never.

    Samples where either is NaN are left out.

    Examples
    --------
    >>> first_crossing([10.0, 20.0, 30.0], [0.0, 4.0, 8.0], 6.0)
    25.0
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    hits = np.flatnonzero(y >= level)
    if not hits.size:
        return None
    i = int(hits[0])
    if i == 0 or y[i] == y[i - 1]:
        return float(x[i])
    return float(x[i - 1] + (level - y[i - 1]) * (x[i] - x[i - 1]) / (y[i] - y[i - 1]))


def loop_area(x, y, signed: bool = False) -> float | None:
    """Area enclosed by the path (x, y), closed from its last point to its first (shoelace).

    Signed, it is positive when the path runs anticlockwise: for an apply along x and a
    release back, when the release branch lies above the apply branch. NaN samples are left
    out; None with fewer than 3 points [x unit · y unit].

    Examples
    --------
    >>> loop_area([0, 1, 1, 0], [0, 0, 1, 1], signed=True)
    1.0
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if x.size < 3:
        return None
    area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    return area if signed else abs(area)


def denoise_input(t, x) -> tuple[np.ndarray, float]:
    """A record's input as a model is driven with it: still where it is held, monotone between
    reversals the noise cannot explain.

    A massless model with stick-slip friction and a booster valve responds to the *sign* of
    the input's motion: sensor noise on a held pedal is, to it, a pedal that keeps moving. So
    each hold (:func:`hold_runs`) is held at its median, and between the turning points of
    the running median (reversals larger than :data:`REVERSAL` σ; a reversal inside a hold is
    taken at its end) the drive is the isotonic (monotone least-squares) fit of the input,
    smoothed by a running mean (:func:`monotone_smooth`) over the samples in which the ramp
    moves :data:`SPEED_SIGMAS` σ, so that the drive keeps the record's speed (the isotonic fit
    alone is a staircase where the noise exceeds the motion per sample), but not across a step
    of more than :data:`JUMP_SIGMAS` σ from one sample to the next. Ramps that move that
    far in fewer than 3 samples keep their samples. A hold lasts at least :data:`HOLD_MIN_S`.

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
        Noise σ of the input, :func:`noise_sigma` [unit of x]
    """
    from scipy.optimize import isotonic_regression

    x = np.asarray(x, float)
    filled, smooth, w, sigma, _ = _smoothed(x)
    out = filled.copy()
    rate = 1.0 / float(np.median(np.diff(np.asarray(t, float))))
    holds = hold_runs(filled, max(w, int(round(HOLD_MIN_S * rate))))
    for a, b in holds:
        out[a:b + 1] = np.median(filled[a:b + 1])
    turns = sorted({0, len(x) - 1} | {next((b for a, b in holds if a <= i <= b), i)
                                      for i in turning_points(smooth, REVERSAL * sigma)})
    held = np.zeros(len(x), bool)
    for a, b in holds:
        held[a:b + 1] = True
    iso = out.copy()
    for a, b in zip(turns[:-1], turns[1:]):
        iso[a:b + 1] = isotonic_regression(out[a:b + 1], increasing=bool(
            smooth[b] >= smooth[a])).x
    out = iso.copy()
    for a, b in zip(turns[:-1], turns[1:]):
        moving = int(np.count_nonzero(~held[a:b + 1]))
        steps = np.abs(np.diff(iso[a:b + 1]))
        jump = _jump(steps, sigma)
        kept = float(steps[steps > jump].sum())  # the input's own steps: not smoothed
        slope = max(abs(float(iso[b] - iso[a])) - kept, 0.0) / max(moving, 1)
        out[a:b + 1] = _smooth_between_jumps(iso[a:b + 1], _speed_window(sigma, slope, moving),
                                             jump)
    # still where held: the smoothing rounds only the ramps' corners (and stays within the
    # hold's value, so the drive stays monotone)
    out[held] = iso[held]
    return np.clip(out, 0.0, None), sigma


def _jump(steps: np.ndarray, sigma: float) -> float:
    """The smallest step of an isotonic fit that is the input's own [unit of the input]:
    :data:`JUMP_SIGMAS` σ, and ten times the ramp's median step (a ramp that moves a few σ per
    sample is not a row of steps)."""
    moving = steps[steps > 0]
    typical = float(np.median(moving)) if moving.size else 0.0
    return max(JUMP_SIGMAS * sigma, 10.0 * typical)


def _smooth_between_jumps(x: np.ndarray, w: int, jump: float) -> np.ndarray:
    """:func:`monotone_smooth` of a monotone ``x`` over ``w`` samples, piece by piece between
    the steps larger than ``jump`` (kept as they are). Each piece stays within its end values,
    so the result is monotone like ``x``."""
    if w <= 1 or x.size < 3:
        return x.copy()
    cuts = np.flatnonzero(np.abs(np.diff(x)) > jump) + 1
    if not cuts.size:
        return monotone_smooth(x, w)
    return np.concatenate([monotone_smooth(piece, w) for piece in np.split(x, cuts)])


def _speed_window(sigma: float, slope: float, samples: int) -> int:
    """Odd window of :func:`monotone_smooth` for a ramp of ``slope`` per sample [-]: the
    samples it takes to move :data:`SPEED_SIGMAS` σ, at most a quarter of the ramp; 1 (no
    smoothing) where each sample already moves that far in 3."""
    if slope <= 0 or sigma <= 0:
        return 1
    w = int(math.ceil(SPEED_SIGMAS * sigma / slope))
    w = min(w, max(1, samples // 4))
    if w < 3:
        return 1
    return w if w % 2 else w + 1


def monotone_smooth(x, w: int) -> np.ndarray:
    """A centred running mean over ``w`` samples, the ends padded with the end values.

    The running mean of a monotone sequence is monotone and stays within its end values, so
    an isotonic fit smoothed by it keeps its direction, its first and last values bound its
    range, and its slope (the pedal speed) is no longer a staircase.

    Parameters
    ----------
    x : array
        A monotone sequence [any unit]
    w : int
        Window [-]; 1 or less returns ``x``

    Examples
    --------
    >>> monotone_smooth(np.array([0.0, 0.0, 0.0, 3.0, 3.0, 3.0]), 3).tolist()
    [0.0, 0.0, 1.0, 2.0, 3.0, 3.0]
    """
    x = np.asarray(x, float)
    if w <= 1 or x.size < 3:
        return x.copy()
    w = min(w if w % 2 else w + 1, 2 * (x.size // 2) + 1)
    half = w // 2
    padded = np.r_[np.full(half, x[0]), x, np.full(half, x[-1])]
    kernel = np.full(w, 1.0 / w)
    return np.convolve(padded, kernel, mode="valid")
