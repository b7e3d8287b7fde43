"""Tests of the record a diagnosis compares with (brakecalc.diagnose.record): the effective
noise of a force-driven record.

Driven by its force, the model is off by the drive's error times each channel's slope
against the force: millimetres of travel where the pedal moves at almost constant force.
The residual is scaled by the effective noise (Orear's effective variance) so that the true
parameters of a record score near the noise under either drive.
"""

from __future__ import annotations

import numpy as np
import pytest

from brakecalc.diagnose.evaluation import Evaluator
from brakecalc.diagnose.record import input_slopes, prepare_record
from brakecalc.diagnose.result import ErrorBlock
from brakecalc.heldout import CASES, NOISE, make_record


def test_input_slopes_are_the_channels_slope_against_the_input():
    rate = 200.0
    t = np.arange(0.0, 3.0, 1.0 / rate)
    x = np.interp(t, [0, 0.5, 1.5, 2.0, 3.0], [0, 0, 100, 100, 100])  # N: ramp, then held
    y = {"a": 0.5 * x,  # bar: half a bar per newton
         # mm: moves 10 mm in the last second while the input holds
         "b": np.interp(t, [0, 2.0, 3.0], [0, 0, 10])}
    slopes = input_slopes(t, x, y, rate, x_sigma=1.0)
    ramp = (t > 0.7) & (t < 1.3)
    assert slopes["a"][ramp] == pytest.approx(0.5, rel=1e-6)
    # held input, moving channel: the input's speed floored at 1 N per window (11 samples,
    # 0.055 s: 18.2 N/s), so 10 mm/s over it: 0.55 mm/N, a large effective noise
    held_moving = (t > 2.2) & (t < 2.8)
    assert np.abs(slopes["b"][held_moving]) == pytest.approx(10.0 * 11 / rate, rel=1e-6)
    # nothing moves: no slope
    assert np.all(np.abs(slopes["a"][(t > 2.2) & (t < 2.8)]) < 1e-9)


def _truth_scores(name: str, drive: str) -> tuple[float, float]:
    """The true car's score on a held-out record with nothing missing, driven as asked, with
    the record's scale and with one noise per channel."""
    case = next(c for c in CASES if c.name == name)
    rig, car = make_record(case)
    rec = prepare_record(rig, drive)
    for c in rec.channels:
        rec.sigma[c] = NOISE[c]
    prediction = Evaluator(rec, "full").full(car)
    scaled = ErrorBlock.of(rec, prediction).score
    rec.slopes = None
    return scaled, ErrorBlock.of(rec, prediction).score


def test_a_force_driven_record_scores_its_true_car_near_the_noise():
    """force_clean: a robot record with nothing missing, driven by its force. With one noise
    per channel the true car scored 7.2 (the pedal's first 10 mm take 2 N; 0.5 N of drive
    error is 0.3 bar); with the effective noise 0.99."""
    scaled, plain = _truth_scores("force_clean", "force")
    assert plain > 5.0
    assert scaled < 1.5


def test_a_travel_driven_record_keeps_one_noise_per_channel():
    case = next(c for c in CASES if c.name == "clean_200Hz")
    rig, _ = make_record(case)
    rec = prepare_record(rig)
    assert rec.input_channel == "pedal_travel_mm" and rec.slopes is None
    rec.sigma["pressure_primary_bar"] = 0.1
    assert rec.scale("pressure_primary_bar") == 0.1
