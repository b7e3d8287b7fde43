"""Tests of brakecalc.features: each feature by hand, the regions, and one definition for
every front door (calc, simulate, compare)."""

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from brakecalc.calc import calculate
from brakecalc.compare import predict_static
from brakecalc.dynamic import force_ramp, simulate
from brakecalc.features import FEATURES, classify_regions, extract_features
from brakecalc.params import default
from brakecalc.static import StaticModel

README = Path(__file__).resolve().parents[1] / "README.md"


def ramp_record(n=2001, peak=300.0):
    """Force ramp up, hold, down: 0 → peak → 0 N, 1 kHz."""
    up = np.linspace(0.0, peak, n)
    force = np.r_[up, np.full(20, peak), up[::-1]]
    return pd.DataFrame({"time_s": np.arange(force.size) * 1e-3, "pedal_force_N": force})


def test_features_of_a_hand_made_booster_curve():
    F = np.linspace(0.0, 200.0, 2001)
    # 12 bar jump-in at 30 N, 0.5 bar/N boost line, knee at 150 N (then 0.1 bar/N)
    p = np.where(F < 30.0, 0.0, 12.0 + 0.5 * (F - 30.0))
    p = np.where(F > 150.0, 72.0 + 0.1 * (F - 150.0), p)
    s = 0.4 * F
    a = p * 0.1
    f = extract_features(pd.DataFrame({"pedal_force_N": F, "pressure_primary_bar": p,
                                       "pedal_travel_mm": s, "deceleration_mps2": a,
                                       "branch": "apply"}))
    assert f["threshold_force_N"] == pytest.approx(30.0, abs=0.1)
    assert f["jump_in_pressure_bar"] == pytest.approx(13.5, abs=0.06)  # 12 + 0.5 × 3 N
    assert f["boost_slope_bar_per_N"] == pytest.approx(0.5)
    # 5 % below the line: 72 + 0.1 d = 0.95 (72 + 0.5 d) → 3.6 = 0.375 d, d = 9.6 N past the knee
    assert f["knee_pedal_force_N"] == pytest.approx(159.6, abs=0.15)
    assert f["travel_at_10_bar_mm"] == pytest.approx(0.4 * 30.0, abs=0.05)
    assert f["travel_at_50_bar_mm"] == pytest.approx(0.4 * 106.0, abs=0.05)
    # 0.3 g = 2.94 m/s² at 29.4 bar → F = 30 + 17.4 / 0.5 = 64.8 N
    assert f["pedal_force_at_0_3g_N"] == pytest.approx(64.84, abs=0.1)
    assert f["hysteresis_force_travel_J"] is None  # an apply branch has no loop


def test_features_of_the_default_static_curve():
    frame = predict_static(ramp_record(), default())
    f = extract_features(frame, "pedal_force_N", default())
    s = default()
    # threshold (1 bar reached): 70 N pushrod / pedal ratio 2.602 = 26.9 N, plus the pedal
    # return spring 222 N/m over the 21.85 mm of travel taken by then (plunger to lap, dead
    # stroke, pad clearance, seals' first bar): 31.75 N (StaticModel.pedal_force_for(1 bar))
    assert f["threshold_force_N"] == pytest.approx(
        float(StaticModel(s).pedal_force_for(1e5)), abs=0.2)
    assert f["threshold_force_N"] == pytest.approx(31.75, abs=0.2)
    # jump-in: the pressure 3 N past it, inside the reaction disc's contact band: 13.18 bar
    # (calc summary), within the sampling of the curve
    assert f["jump_in_pressure_bar"] == pytest.approx(13.18, abs=0.1)
    # the boost ratio read off the slope (20-60 bar) is 6.4 less what the pedal return spring
    # takes: dF/dp = 33.4587/(6.4 · 2.60234) + 0.222 N/mm · 0.516 mm/bar + the primary
    # spring's 0.014 = 2.0089 + 0.1146 + 0.0143 = 2.1378 N/bar → 6.4 · 2.0089/2.1378 = 6.014
    assert f["boost_ratio"] == pytest.approx(6.015, rel=1e-3)
    # knee: 103.2 bar in the calc summary (F_in = (3289 − F_ret)/5.4, the MC spring off the
    # output); the feature is where the curve falls below the boost line
    assert f["knee_pressure_bar"] == pytest.approx(103.2, abs=3)
    assert f["hysteresis_pressure_travel_bar_mm"] == pytest.approx(0.0, abs=1e-6)  # no memory
    assert f["pedal_force_at_0_3g_N"] is not None and f["pedal_force_at_0_5g_N"] is not None


def test_regions_and_the_threshold_window():
    branch = np.array(["apply"] * 6 + ["hold", "release"], dtype=object)
    band, window = classify_regions(branch, [0, 0, 15, 30, 45, 60, 60, 20], jump_in_bar=15)
    assert band.tolist() == ["below_10_bar", "below_10_bar", "10_40_bar", "10_40_bar",
                             "above_40_bar", "above_40_bar", "hold", "release"]
    # starts one sample before the pressure leaves zero, ends at 15 + 5 bar
    assert window.tolist() == [False, True, True, True, False, False, False, False]


def test_calc_simulate_and_compare_read_the_same_features():
    params = default()
    # calc: the static curve's features are those compare reads off the static prediction
    calc = calculate(params).to_dict()["features"]
    compared = extract_features(predict_static(ramp_record(peak=500.0), params),
                                "pedal_force_N", params)
    for name in ("threshold_force_N", "jump_in_pressure_bar", "travel_at_10_bar_mm",
                 "travel_at_50_bar_mm", "pedal_force_at_0_3g_N"):
        assert calc[name] == pytest.approx(compared[name], rel=2e-3), name
    # the static model's own jump-in figure is the feature of its curve
    assert calculate(params).summary()["jump_in_pressure_bar"] == pytest.approx(
        calc["jump_in_pressure_bar"], abs=0.1)
    # simulate: the summary's features are extract_features of the run, every key of FEATURES
    result = simulate(params, "full", force_ramp(200.0, 200.0, 0.3))
    summary = result.summary()
    again = extract_features(result.to_frame(), params=params)
    assert set(FEATURES) <= set(summary)
    for name in ("threshold_force_N", "jump_in_pressure_bar", "travel_at_10_bar_mm"):
        assert summary[name] == pytest.approx(again[name], rel=1e-2, abs=0.05), name


def test_the_readme_defines_every_feature_as_the_code_does():
    text = README.read_text(encoding="utf-8")
    table = dict(re.findall(r"^\| `(\w+)` \| [^|]+ \| ([^|]+) \|$", text, flags=re.M))
    for name, (unit, definition) in FEATURES.items():
        assert name in table, name
        assert table[name].strip() == definition, name
