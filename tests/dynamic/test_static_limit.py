"""Closed-form limits: the slow apply of the dynamic model is the static calculator.

With seal friction, viscous damping and the booster's valve hysteresis taken out and the pedal
applied slowly (or quasi-statically), every piston is in equilibrium, so the dynamic model must
reduce to the static (Limpert) equations of :mod:`brakecalc.static`, compared directly with
its public API:

* pressure against pedal force: ``brakecalc.static.StaticModel.pressure`` itself, whose force
  chain carries the springs the dynamic pistons and rods compress (the MC primary spring of
  Eq. 3.1 at half the MC stroke, the pedal return spring at the pedal travel, the diaphragm
  return spring where the assist cannot balance it);
* travel against pressure: ``brakecalc.static.StaticModel.travel`` itself, which counts the
  volume losses, the booster's input-rod (plunger) stroke and the pedal deflection.

What the static model leaves out, and so bounds the agreement: it has one pressure for both
circuits (it reports the primary chamber's, which the pushrod drives; the tandem MC's spring
preloads hold the secondary chamber ≈ 1.1 bar above it, (F_k1 − F_k2)/A_mc; 0.27-0.30 mm of
pedal travel at the primary pressure), and below ≈ 15 bar the dynamic jump-in is spread over
a contact band of the reaction disc's rubber.
"""

import numpy as np
import pytest

from brakecalc import static
from brakecalc.dynamic import force_ramp, quasi_static, simulate
from brakecalc.effects import without

from dynamic_helpers import apply_branch

FRICTIONLESS = "seal_friction,viscous_damping"
#: the quasi-static comparison: no hysteresis of any kind
HYSTERESIS_FREE = "seal_friction,viscous_damping,booster_hysteresis"
#: a pushrod straight on the MC, for the static model: no assist, threshold, jump-in or return
#: spring, so that the plunger takes no stroke and the pushrod force is the MC force
NO_BOOSTER = {"booster.boost_ratio": 1.0, "booster.threshold_force": 0.0,
              "booster.vacuum_valve_spring_preload": 0.0, "booster.air_valve_spring_rate": 0.0,
              "booster.vacuum_valve_spring_rate": 0.0, "booster.reaction_disc_gap": 0.0,
              "booster.return_spring_preload": 0.0}


@pytest.mark.parametrize("config,peak,static_values,p_low_bar", [
    # no booster: from 5 bar (the pads are on the discs and the seals' first-bar volume is
    # taken) to 800 N pedal force, 59 bar
    ("no_booster", 800.0, NO_BOOSTER, 5.0),
    # full: from 18 bar, above the jump-in (14.5 bar static, the end of the reaction disc's
    # contact band, where the two differ in pedal force most), to 10 bar
    # below the knee (103 bar static): at the knee the dynamic assist saturates over the
    # apply chamber's filling, the static one at a point
    ("full", 220.0, {}, 18.0),
])
def test_slow_apply_pressure_agrees_with_static_within_2_percent(params, config, peak,
                                                                 static_values, p_low_bar):
    # the run: brakecalc simulate --quasi-static --without seal_friction,
    # viscous_damping,booster_hysteresis --force-ramp PEAK --rate 50 --config CONFIG; the
    # static model: brakecalc static, booster hysteresis off (it has no friction or damping)
    p = without(params, HYSTERESIS_FREE)
    frame = apply_branch(quasi_static(p, config, force_ramp(peak, 50.0, 0.0),
                                      rate_hz=100.0).to_frame())
    model = static.StaticModel(p.with_values(static_values))
    knee_bar = model.knee()["pressure_bar"] or np.inf
    f = frame[(frame["pressure_primary_bar"] > p_low_bar)
              & (frame["pressure_primary_bar"] < knee_bar - 10.0)]
    assert len(f) > 20
    p_static_bar = model.pressure(f["pedal_force_N"].to_numpy()) / 1e5
    np.testing.assert_allclose(f["pressure_primary_bar"], p_static_bar, rtol=0.02)


def test_slow_apply_pressure_by_hand(params):
    # no booster, 480 N at the pedal. Dynamic quasi-static: 34.21 bar primary, 33.97 mm pedal
    # travel, primary piston 12.44 mm (its spring 6.17 mm of it). Static at its 34.22 bar:
    #   pedal travel 33.69 mm → pedal return spring 222 N/m · 33.69 mm = 7.48 N
    #   → pushrod (480 − 7.48) · 2.60234 = 1229.66 N;
    #   MC stroke 12.33 mm → primary spring 70 N + 2400 N/m · 12.33/2 mm = 84.80 N;
    #   p = (1229.66 − 84.80) N / 334.587 mm² = 34.22 bar
    # (the spreadsheet's 480 · 2.60234 / 334.587 mm² = 37.33 bar is 9 % high)
    p = without(params, HYSTERESIS_FREE)
    model = static.StaticModel(p.with_values(NO_BOOSTER))
    p_bar = float(model.pressure(480.0)) / 1e5
    assert p_bar == pytest.approx(34.22, abs=0.01)
    frame = apply_branch(quasi_static(p, "no_booster", force_ramp(800.0, 50.0, 0.0),
                                      rate_hz=100.0).to_frame())
    dynamic_bar = float(np.interp(480.0, frame["pedal_force_N"], frame["pressure_primary_bar"]))
    assert dynamic_bar == pytest.approx(34.21, abs=0.05)
    assert p_bar == pytest.approx(dynamic_bar, rel=0.005)


@pytest.mark.parametrize("config,mode,peak,static_values", [
    ("full", "normal", 220.0, {}),                  # knee at ≈ 234 N pedal force
    ("booster_failed", "booster_failed", 1200.0, {}),
    ("no_booster", "normal", 1500.0, NO_BOOSTER),
])
def test_quasi_static_travel_is_the_static_travel_within_2_percent(
        params, config, mode, peak, static_values):
    # the run: brakecalc simulate --quasi-static --without seal_friction,
    # viscous_damping,booster_hysteresis --force-ramp PEAK --rate 50 --config CONFIG
    p = without(params, HYSTERESIS_FREE)
    frame = apply_branch(quasi_static(p, config, force_ramp(peak, 50.0, 0.0),
                                      rate_hz=100.0).to_frame())
    model = static.StaticModel(p.with_values(static_values), mode)
    knee_bar = model.knee()["pressure_bar"] or np.inf
    f = frame[(frame["pressure_primary_bar"] > 18.0)
              & (frame["pressure_primary_bar"] < knee_bar - 10.0)]
    assert len(f) > 20
    p_Pa = f["pressure_primary_bar"].to_numpy() * 1e5
    np.testing.assert_allclose(f["pedal_travel_mm"], model.travel(p_Pa) * 1e3, rtol=0.02)
    # the plunger stroke is the static model's booster term (3 mm at lap; on its stop at
    # 8 mm + (G − 77.5 N)/1e6 N/m with the booster failed), within 1.5 %
    np.testing.assert_allclose(f["plunger_stroke_mm"],
                               model.strokes(p_Pa)["booster_plunger"] * 1e3, rtol=0.015)


def test_quasi_static_travel_at_50_bar_by_hand(params):
    # At 50 bar, full system. The static model: 40.13 mm of volumes + L_p · 3.000 mm plunger
    # at lap (7.81 mm) + L_p · F_in/k_pr with the primary spring at half the 15.42 mm MC
    # stroke, 70 + 2400 · 7.710e-3 = 88.50 N, so F_in = (50e5 · 334.587e-6 + 88.50)/6.4
    # = 275.22 N → 0.1376 mm (0.36 mm) = 48.29 mm. The dynamic model: 48.56 mm.
    p = without(params, HYSTERESIS_FREE)
    model = static.StaticModel(p)
    assert float(model.travel(50e5)) * 1e3 == pytest.approx(48.29, abs=0.01)
    frame = apply_branch(quasi_static(p, "full", force_ramp(200.0, 50.0, 0.0),
                                      rate_hz=100.0).to_frame())
    dynamic_mm = float(np.interp(50.0, frame["pressure_primary_bar"], frame["pedal_travel_mm"]))
    assert dynamic_mm == pytest.approx(48.56, abs=0.1)
    assert float(model.travel(50e5)) * 1e3 == pytest.approx(dynamic_mm, rel=0.01)


def test_quasi_static_path_is_the_slow_limit(params):
    p = without(params, FRICTIONLESS)
    drive = force_ramp(150.0, 7.5, 0.0)
    slow = apply_branch(simulate(p, "full", drive).to_frame())
    qs = apply_branch(quasi_static(p, "full", drive, rate_hz=1000.0).to_frame())
    n = min(len(slow), len(qs))
    on_line = (qs["pressure_primary_bar"].iloc[:n] > 15.0).to_numpy()
    diff = np.abs(slow["pressure_primary_bar"].iloc[:n].to_numpy()
                  - qs["pressure_primary_bar"].iloc[:n].to_numpy())
    assert diff[on_line].max() < 0.2
