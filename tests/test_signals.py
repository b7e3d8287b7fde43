"""Tests of brakecalc.signals: noise, holds, branches, cycles, crossings, loops, de-noising."""

import math

import numpy as np
import pytest

from brakecalc.fileio.rigdata import read_rig_data
from brakecalc.signals import (RESOLUTION, cycles, denoise_input, first_crossing, hold_runs,
                               loop_area, noise_sigma, split_branches, turning_points)
from brakecalc.synthetic import SAMPLE_RIG_DATA


@pytest.mark.parametrize("sigma", [0.05, 1.0, 30.0])
def test_noise_of_a_ramp_hold_record_is_the_sensor_noise(sigma):
    rng = np.random.default_rng(2)
    x = np.r_[np.linspace(0, 300, 800), np.full(400, 300.0), np.linspace(300, 0, 800)]
    assert noise_sigma(x + rng.normal(0, sigma, x.size)) == pytest.approx(sigma, rel=0.1)


def test_noise_is_floored_at_the_resolution_of_the_full_scale():
    x = np.linspace(0.0, 60.0, 500)
    assert noise_sigma(x) == pytest.approx(RESOLUTION * 60.0)
    assert noise_sigma(x, full_scale=200.0) == pytest.approx(RESOLUTION * 200.0)
    assert noise_sigma([1.0, np.nan, 2.0], full_scale=5.0) == pytest.approx(RESOLUTION * 5.0)


def test_branches_of_a_short_record():
    labels = split_branches([0, 1, 2, 3, 3, 2, 0])
    assert labels.tolist() == ["apply"] * 3 + ["hold"] * 2 + ["release"] * 2


def apply_hold_release(seed, rate_hz=200.0):
    """One pedal apply, 1 s hold and release (profile 0 → 1 → 0), its time and its true hold."""
    t = np.arange(0.0, 5.5, 1.0 / rate_hz)
    profile = np.interp(t, [0.0, 0.25, 2.25, 3.25, 5.25], [0.0, 0.0, 1.0, 1.0, 0.0])
    held = (t >= 2.25 - 1e-9) & (t <= 3.25 + 1e-9)
    return t, profile, held, np.random.default_rng(seed)


@pytest.mark.parametrize("seed", range(6))
def test_hold_of_a_noisy_record_is_the_same_driven_by_force_or_by_travel(seed):
    t, profile, held, rng = apply_hold_release(seed)
    force = 300.0 * profile + rng.normal(0.0, 1.0, t.size)  # load cell, 1 N noise
    travel = 60.0 * profile + rng.normal(0.0, 0.05, t.size)  # travel sensor, 0.05 mm noise
    by_force, by_travel = split_branches(force), split_branches(travel)
    n_true = int(held.sum())  # 201 samples
    for labels in (by_force, by_travel):
        hold = labels == "hold"
        assert abs(hold.sum() - n_true) <= 0.02 * n_true
        assert (hold & ~held).sum() <= 3  # a sample or so of the ramps at the corners
        assert not ((labels == "release") & (t < 3.2)).any()
        assert not ((labels == "apply") & (t > 3.3)).any()
    assert abs((by_force == "hold").sum() - (by_travel == "hold").sum()) <= 0.03 * n_true


def test_sample_record_holds_one_second_by_its_force():
    data = read_rig_data(SAMPLE_RIG_DATA).data  # force: ramp to 2.25 s, hold to 3.25 s, 200 Hz
    hold = data["time_s"][split_branches(data["pedal_force_N"].to_numpy()) == "hold"]
    assert abs(len(hold) - 201) <= 4
    assert hold.min() == pytest.approx(2.25, abs=0.02) and hold.max() == pytest.approx(3.25, abs=0.02)


def test_branches_ignore_a_spike_and_a_reversal_is_no_hold():
    t, profile, held, rng = apply_hold_release(3)
    force = 300.0 * profile + rng.normal(0.0, 1.0, t.size)
    force[np.flatnonzero(held)[100]] += 60.0  # one bad sample in the hold
    assert abs((split_branches(force) == "hold").sum() - held.sum()) <= 4
    triangle = np.interp(t, [0.0, 2.0, 4.0], [0.0, 300.0, 0.0]) + rng.normal(0.0, 1.0, t.size)
    labels = split_branches(triangle)
    assert (labels == "hold").sum() == 0
    assert (labels[t < 1.9] == "apply").all() and (labels[t > 2.1] == "release").all()


def test_a_partial_release_before_the_peak_is_release():
    t = np.arange(0.0, 6.0, 0.005)
    force = np.interp(t, [0, 1, 1.5, 2.0, 3.0, 4.0, 5.0], [0, 150, 150, 50, 300, 300, 0])
    force = force + np.random.default_rng(5).normal(0.0, 1.0, t.size)
    labels = split_branches(force)
    assert (labels[(t > 1.6) & (t < 1.9)] == "release").all()
    assert (labels[(t > 2.1) & (t < 2.9)] == "apply").all()
    assert (labels[(t > 3.05) & (t < 3.95)] == "hold").all()


def test_every_hold_of_a_two_cycle_record_is_found():
    rng = np.random.default_rng(4)
    t = np.arange(0.0, 6.0, 0.005)
    x = np.interp(t, [0, 0.5, 1.5, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0],
                  [0, 0, 60, 60, 0, 0, 40, 40, 40]) + rng.normal(0, 0.05, t.size)
    runs = hold_runs(x)
    expected = [(0.0, 0.5), (1.5, 2.5), (3.0, 3.5), (4.0, 6.0)]
    assert len(runs) == len(expected), runs
    for (a, b), (ta, tb) in zip(runs, expected):
        assert t[a] == pytest.approx(ta, abs=0.02) and t[b] == pytest.approx(tb, abs=0.02)


def test_a_slow_ramp_is_no_hold():
    rng = np.random.default_rng(1)
    x = np.linspace(0.0, 3.0, 2000) + rng.normal(0.0, 1.0, 2000)  # 3 N over 10 s, 1 N noise
    assert hold_runs(x) == []


def test_cycles_turning_points_crossings_and_loops():
    assert cycles([0, 5, 5, 0, 0, 6, 6, 0]).tolist() == [0, 0, 0, 0, 1, 1, 1, 1]
    assert turning_points([0, 2, 4, 3.5, 4.2, 1, 0], 1.0) == [0, 4, 6]
    assert first_crossing([0.0, 10.0, 20.0], [0.0, 5.0, 10.0], 7.5) == pytest.approx(15.0)
    assert first_crossing([0.0, 10.0], [0.0, 5.0], 6.0) is None
    # a unit square run anticlockwise, then clockwise
    assert loop_area([0, 1, 1, 0], [0, 0, 1, 1], signed=True) == pytest.approx(1.0)
    assert loop_area([0, 0, 1, 1], [0, 1, 1, 0], signed=True) == pytest.approx(-1.0)
    assert loop_area([0, 0, 1, 1], [0, 1, 1, 0]) == pytest.approx(1.0)
    assert loop_area([0, 1], [0, 1]) is None


def test_denoised_input_is_still_in_a_hold_and_keeps_a_ramp():
    rng = np.random.default_rng(0)
    t = np.arange(0.0, 3.0, 0.005)
    truth = np.interp(t, [0, 0.3, 1.0, 1.8, 2.5, 3.0], [0, 0, 70, 70, 0, 0])
    x = truth + rng.normal(0.0, 0.05, t.size)
    x_drive, sigma = denoise_input(t, x)
    assert sigma == pytest.approx(0.05, rel=0.15)
    hold = (t > 1.05) & (t < 1.75)
    assert np.ptp(x_drive[hold]) < 1e-9  # held still (to rounding), not dithering
    assert abs(x_drive[hold][0] - 70.0) < 0.02
    apply, release = (t > 0.35) & (t < 0.95), (t > 1.85) & (t < 2.45)
    assert np.all(np.diff(x_drive[apply]) >= 0) and np.all(np.diff(x_drive[release]) <= 0)
    # the ramps keep their samples (already monotone at 100 mm/s and 200 Hz): no corner rounded
    np.testing.assert_allclose(x_drive[apply], np.clip(x[apply], 0, None))
    assert np.all(x_drive >= 0)


@pytest.mark.parametrize("rate_hz", [100.0, 1000.0, 2000.0])
def test_denoised_drive_keeps_the_pedal_speed_at_any_rate(rate_hz):
    """A travel ramp at 50 mm/s with 0.05 mm noise: the de-noised drive's speed follows the
    true speed (the isotonic fit alone is a staircase: speed 0, then a jump)."""
    from scipy.optimize import isotonic_regression

    rng = np.random.default_rng(1)
    t = np.arange(0.0, 3.2, 1.0 / rate_hz)
    truth = np.interp(t, [0, 0.3, 1.7, 2.2, 2.9, 3.2], [0, 0, 70, 70, 0, 0])
    x = truth + rng.normal(0.0, 0.05, t.size)
    x_drive, _ = denoise_input(t, x)
    apply = (t > 0.45) & (t < 1.55)
    speed = np.gradient(x_drive, t)[apply]  # [mm/s]
    assert np.all(np.diff(x_drive[(t > 0.3) & (t < 1.7)]) >= -1e-12)
    assert np.median(speed) == pytest.approx(50.0, rel=0.1)
    # the speed a viscous term sees: its spread about 50 mm/s, against the staircase's
    spread = np.sqrt(np.mean((speed - 50.0) ** 2))
    staircase = np.gradient(isotonic_regression(x[(t > 0.3) & (t < 1.7)]).x,
                            t[(t > 0.3) & (t < 1.7)])
    assert spread < 0.5 * 50.0
    if rate_hz >= 1000.0:
        assert spread < 0.5 * np.sqrt(np.mean((staircase - 50.0) ** 2))
    hold = (t > 1.8) & (t < 2.1)
    assert np.ptp(x_drive[hold]) < 1e-9


def test_denoised_drive_keeps_a_step_of_the_input_sharp():
    """A force ramp with the booster's release drop (35 N within one sample as the robot
    reverses) at 1 N noise: the smoothing that gives the ramps their speed stops at the step,
    so the drive falls by the step where the record does (smoothed across it, it was spread
    over the window: up to 17 N off on a held-out record)."""
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 3.0, 0.005)
    truth = np.interp(t, [0, 0.3, 1.5, 1.8, 2.7, 3.0], [0, 0, 216, 216, 0, 0])
    drop = (t > 1.8) & (t <= 2.7)
    truth[drop] = np.minimum(truth[drop], 181.0 * (2.7 - t[drop]) / 0.9)
    x = truth + rng.normal(0.0, 1.0, t.size)
    x_drive, _ = denoise_input(t, x)
    i = int(np.flatnonzero(t > 1.8)[0])  # the first sample after the step
    assert x_drive[i - 1] - x_drive[i] > 25.0
    assert np.max(np.abs(x_drive - truth)[(t > 0.4) & (t < 2.6)]) < 5.0
    assert np.all(np.diff(x_drive[(t > 1.85) & (t < 2.65)]) <= 1e-12)


@pytest.mark.parametrize("rate_hz, speed", [(200.0, 50.0), (500.0, 100.0), (1000.0, 50.0)])
def test_the_step_rule_leaves_a_plain_ramp_as_it_was(monkeypatch, rate_hz, speed):
    """A travel ramp that moves a few σ per sample is no row of steps: with the rule at 5 σ
    alone, ramps at 200-500 Hz (4-5 σ per sample) were cut at every noisy step above 5 σ, and
    the speed error of the held-out clean_500Hz record's drive went from 5.4 to 17 mm/s."""
    import brakecalc.signals as signals

    rng = np.random.default_rng(4)
    t = np.arange(0.0, 3.2, 1.0 / rate_hz)
    top = 0.3 + 70.0 / speed
    truth = np.interp(t, [0, 0.3, top, top + 0.5, 2 * top + 0.2, 3.2], [0, 0, 70, 70, 0, 0])
    x = truth + rng.normal(0.0, 0.05, t.size)
    with_rule, _ = denoise_input(t, x)
    monkeypatch.setattr(signals, "JUMP_SIGMAS", math.inf)
    without, _ = denoise_input(t, x)
    np.testing.assert_array_equal(with_rule, without)


def test_monotone_smooth_keeps_direction_and_range():
    from brakecalc.signals import monotone_smooth

    rng = np.random.default_rng(2)
    x = np.sort(rng.uniform(0, 10, 200))
    y = monotone_smooth(x, 15)
    assert np.all(np.diff(y) >= -1e-12) and y.min() >= x.min() and y.max() <= x.max()
    np.testing.assert_array_equal(monotone_smooth(x, 1), x)


def _longest_runs_by_scan(x, band):
    """The definition of signals._band_lengths, sample by sample."""
    lengths = []
    for i in range(len(x)):
        j = i
        while j + 1 < len(x) and x[i:j + 2].max() - x[i:j + 2].min() <= band:
            j += 1
        lengths.append(j - i + 1)
    return lengths


@pytest.mark.parametrize("seed", range(6))
def test_band_lengths_are_the_longest_runs_within_the_band(seed):
    from brakecalc.signals import _band_lengths

    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 300))
    x = np.cumsum(rng.choice([0.0, 0.0, 1.0, -1.0], n)) + rng.normal(0, 0.1, n)
    band = float(rng.uniform(0.0, 4.0))
    assert _band_lengths(x, band).tolist() == _longest_runs_by_scan(x, band)


def _corner_by_scan(d, sigma):
    """The definition of signals._corner, one candidate corner after the other."""
    i = np.arange(d.size, dtype=float)
    inside = np.cumsum(d ** 2)
    best, best_sse = d.size - 1, inside[-1] - 25.0 * sigma ** 2
    for c in range(d.size - 1):
        k, after = i[c + 1:] - c, d[c + 1:]
        sse = inside[c] + float(((after - float(k @ after) / float(k @ k) * k) ** 2).sum())
        if sse < best_sse:
            best, best_sse = c, sse
    return best


@pytest.mark.parametrize("seed", range(6))
def test_corner_is_the_best_hinge(seed):
    from brakecalc.signals import _corner

    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 60))
    c = int(rng.integers(0, n))
    d = rng.normal(0, 0.3, n) + np.maximum(np.arange(n) - c, 0) * rng.uniform(0.0, 2.0)
    assert _corner(d, 0.3) == _corner_by_scan(d, 0.3)
