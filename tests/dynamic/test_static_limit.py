"""Closed-form limits: the slow apply of the dynamic model is the static calculator.

With seal friction, viscous damping and the booster's valve hysteresis taken out and the pedal
applied slowly (or quasi-statically), every piston is in equilibrium, so the dynamic model must
reduce to the static (Limpert) equations of :mod:`brakecalc.static`:

* force chain: ``P1 A_mc = F_out - F_k1`` (Eq. 3.1 of the thesis: the primary spring), where
  ``F_out`` is static.booster_output_force of the pushrod force with the return spring
  balanced by the assist (``F_return = 0``; the dynamic valve laps on the reaction-disc
  ratio), and the pushrod force carries the pedal return spring;
* travel against pressure: ``brakecalc.static.StaticModel.travel`` itself, which counts the
  volume losses, the booster's input-rod (plunger) stroke and the pedal deflection.

What the static model leaves out, and so bounds the agreement (2 % above 15 bar, below the
knee): it has one pressure for both circuits, while the tandem MC's spring preloads hold the
secondary chamber ≈ 1.1 bar above the primary ((F_k1 − F_k2)/A_mc; 0.27-0.30 mm of pedal travel
at the primary pressure), and its pushrod force lacks the MC spring force (≈ 100 N, 0.13 mm of
pedal deflection). Near and above the knee the two force chains differ (the dynamic output also
carries the primary spring and the booster return-spring rate, so its knee comes ≈ 4 bar
earlier), and below 15 bar the dynamic jump-in is spread over a contact band.
"""

import numpy as np
import pytest

from brakecalc import static
from brakecalc.dynamic import force_ramp, quasi_static, simulate
from brakecalc.effects import resolve, without

from dynamic_helpers import apply_branch

FRICTIONLESS = "seal_friction,viscous_damping"
#: the reviewer's quasi-static comparison: no hysteresis of any kind
HYSTERESIS_FREE = "seal_friction,viscous_damping,booster_hysteresis"
#: a pushrod straight on the MC, for the static model: no assist, threshold, jump-in or return
#: spring, so that the plunger takes no stroke and the pushrod force is the MC force
NO_BOOSTER = {"booster.boost_ratio": 1.0, "booster.threshold_force": 0.0,
              "booster.jump_in_pressure": 0.0, "booster.return_spring_preload": 0.0}


def _static_pressure_bar(si, F_in, booster):
    A = float(static.piston_area(si.master_cylinder.bore))
    if not booster:
        F_out = F_in
    else:
        b = si.booster
        F_out = static.booster_output_force(
            F_in, b.boost_ratio, b.threshold_force, b.jump_in_pressure * A, b.max_assist_force)
    return static.line_pressure(F_out, A) / 1e5


@pytest.mark.parametrize("config,peak,booster", [("no_booster", 800.0, False),
                                                  ("full", 150.0, True)])
def test_slow_apply_pressure_agrees_with_static_within_2_percent(params, config, peak, booster):
    p = without(params, FRICTIONLESS)
    si = resolve(p)
    A = float(static.piston_area(si.master_cylinder.bore))
    # slow: 20 s to the peak
    frame = apply_branch(simulate(p, config, force_ramp(peak, peak / 20.0, 0.0)).to_frame())
    ok = frame["pressure_primary_bar"] > 15.0  # above the jump-in and the clearance take-up
    assert ok.sum() > 100
    f = frame[ok]
    mc = si.master_cylinder
    s1 = f["primary_piston_travel_mm"] - f["secondary_piston_travel_mm"]
    F_k1 = mc.primary_spring_preload + mc.primary_spring_rate * s1 * 1e-3
    p_static = _static_pressure_bar(si, f["pushrod_force_N"].to_numpy(), booster)
    p_expected = p_static - F_k1.to_numpy() / A / 1e5
    np.testing.assert_allclose(f["pressure_primary_bar"], p_expected, rtol=0.02)


@pytest.mark.parametrize("config,mode,peak,static_values", [
    ("full", "normal", 220.0, {}),                  # knee at ≈ 234 N pedal force
    ("booster_failed", "booster_failed", 1200.0, {}),
    ("no_booster", "normal", 1500.0, NO_BOOSTER),
])
def test_quasi_static_travel_is_the_static_travel_within_2_percent(
        params, config, mode, peak, static_values):
    # the reviewer's run: brakecalc simulate --quasi-static --without seal_friction,
    # viscous_damping,booster_hysteresis --force-ramp PEAK --rate 50 --config CONFIG
    p = without(params, HYSTERESIS_FREE)
    frame = apply_branch(quasi_static(p, config, force_ramp(peak, 50.0, 0.0),
                                      rate_hz=100.0).to_frame())
    model = static.StaticModel(p.with_values(static_values), mode)
    knee_bar = model.knee()["pressure_bar"] or np.inf
    f = frame[(frame["pressure_primary_bar"] > 15.0)
              & (frame["pressure_primary_bar"] < knee_bar - 10.0)]
    assert len(f) > 20
    p_Pa = f["pressure_primary_bar"].to_numpy() * 1e5
    np.testing.assert_allclose(f["pedal_travel_mm"], model.travel(p_Pa) * 1e3, rtol=0.02)
    # the plunger stroke is the static model's booster term (4 mm at lap; on its stop at
    # 9 mm + G/1e6 N/m with the booster failed), within 1.5 %
    np.testing.assert_allclose(f["plunger_stroke_mm"],
                               model.strokes(p_Pa)["booster_plunger"] * 1e3, rtol=0.015)


def test_quasi_static_travel_at_50_bar_by_hand(params):
    # The reviewer's numbers at 50 bar, full system: the dynamic model 51.2 mm, the static
    # model 40.1 mm before the pushrod-side strokes. Static now: 40.13 mm of volumes
    # + L_p · 4.000 mm plunger at lap (10.41 mm) + L_p · F_in/k_pr with
    # F_in = (50e5 · 334.587e-6 + 200)/6.4 = 292.65 N → 0.1463 mm (0.38 mm) = 50.92 mm.
    p = without(params, HYSTERESIS_FREE)
    model = static.StaticModel(p)
    assert float(model.travel(50e5)) * 1e3 == pytest.approx(50.92, abs=0.01)
    frame = apply_branch(quasi_static(p, "full", force_ramp(200.0, 50.0, 0.0),
                                      rate_hz=100.0).to_frame())
    dynamic_mm = float(np.interp(50.0, frame["pressure_primary_bar"], frame["pedal_travel_mm"]))
    assert dynamic_mm == pytest.approx(51.2, abs=0.1)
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
