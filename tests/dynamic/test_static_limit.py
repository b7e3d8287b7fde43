"""Closed-form limits: the slow apply of the dynamic model is the static calculator.

With seal friction and viscous damping taken out and the pedal applied slowly, every piston is
in equilibrium, so the dynamic model must reduce to the static (Limpert) equations of
:mod:`brakecalc.static` plus the terms the static model leaves out, written out here by hand:

* force chain: ``P1 A_mc = F_out - F_k1`` (Eq. 3.1 of the thesis: the primary spring), where
  ``F_out`` is static.booster_output_force of the pushrod force with the return spring
  balanced by the assist (``F_return = 0``; the dynamic valve laps on the reaction-disc
  ratio), and the pushrod force carries the pedal return spring;
* travel: pedal travel = L_p (MC stroke + pushrod deflection F_in / k_pr + plunger stroke),
  the MC stroke being the static volume budget at the chamber pressures.
"""

import numpy as np
import pytest

from brakecalc import static
from brakecalc.dynamic import force_ramp, quasi_static, simulate
from brakecalc.effects import resolve, without

from dynamic_helpers import apply_branch

FRICTIONLESS = "seal_friction,viscous_damping"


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
def test_slow_apply_pressure_and_travel_agree_with_static_within_2_percent(
        params, config, peak, booster):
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

    # pressure against travel: the static volume budget at the two chamber pressures
    model = static.StaticModel(p, "normal")
    V_half = lambda p_bar: (sum(static.volume_losses(si, p_bar * 1e5).values())  # noqa: E731
                            - mc.dead_stroke * A) / 2
    stroke = mc.dead_stroke + (V_half(f["pressure_primary_bar"].to_numpy())
                               + V_half(f["pressure_secondary_bar"].to_numpy())) / A
    pushrod = f["pushrod_force_N"].to_numpy() / si.pedal.pushrod_stiffness
    plunger = f["plunger_stroke_mm"].to_numpy() * 1e-3
    travel_expected = si.pedal.ratio * (stroke + pushrod + plunger) * 1e3
    np.testing.assert_allclose(f["pedal_travel_mm"], travel_expected, rtol=0.02)
    # and the static calculator's own travel differs only by those written-out terms
    static_travel = model.travel(f["pressure_primary_bar"].to_numpy() * 1e5) * 1e3
    extra = si.pedal.ratio * (pushrod + plunger) * 1e3
    np.testing.assert_allclose(f["pedal_travel_mm"], static_travel + extra, rtol=0.02)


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
