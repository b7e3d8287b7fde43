"""Hysteresis (seal friction, damping, booster valve) and the switchable effects."""

import numpy as np
import pytest

from brakecalc.dynamic import build_model, force_ramp, quasi_static, simulate, travel_ramp
from brakecalc.dynamic import _kernels as K
from brakecalc.effects import CATALOGUE, with_effects, without

from dynamic_helpers import apply_branch, value_at


def release_branch(frame):
    i = int(np.argmax(frame["pedal_travel_mm"].to_numpy()))
    return frame.iloc[i:]


def loop_area(frame):
    return quasi_area(frame["pedal_force_N"].to_numpy(), frame["pressure_primary_bar"].to_numpy())


def quasi_area(F, p):
    return 0.5 * float(np.sum(F[:-1] * p[1:] - F[1:] * p[:-1]))


@pytest.mark.parametrize("config,peak", [("no_booster", 600.0), ("full", 120.0)])
def test_release_branch_lies_above_apply_branch_in_pressure_against_force(params, config, peak):
    """Seal friction reverses on release: at the same pedal force the pressure is higher on
    the way back (the pistons must first lose 2 F_c before they move), so the loop runs
    anticlockwise in (force, pressure) and its area is positive."""
    frame = quasi_static(params, config, force_ramp(peak, peak, 0.0), n_points=600).to_frame()
    F_mid = 0.6 * peak
    p_apply = value_at(frame, "pedal_force_N", F_mid, "pressure_primary_bar")
    rel = release_branch(frame)
    k = int(np.nonzero(rel["pedal_force_N"].to_numpy() <= F_mid)[0][0])
    p_release = float(rel["pressure_primary_bar"].iloc[k])
    assert p_release > p_apply + 0.5
    assert loop_area(frame) > 0


def test_loop_area_grows_with_seal_friction(params):
    drive = force_ramp(600.0, 600.0, 0.0)
    areas = []
    for scale in (0.0, 1.0, 2.0):
        mc = params.master_cylinder
        p = params.with_values({
            "master_cylinder.primary_stiction": mc.primary_stiction * scale,
            "master_cylinder.primary_coulomb": mc.primary_coulomb * scale,
            "master_cylinder.secondary_stiction": mc.secondary_stiction * scale,
            "master_cylinder.secondary_coulomb": mc.secondary_coulomb * scale,
            "master_cylinder.primary_friction_rate": mc.primary_friction_rate * scale,
            "master_cylinder.secondary_friction_rate": mc.secondary_friction_rate * scale})
        areas.append(loop_area(quasi_static(p, "no_booster", drive, n_points=400).to_frame()))
    assert abs(areas[0]) < 0.05 * areas[1]  # no friction: no rate-independent loop
    assert areas[2] > 1.8 * areas[1]


def test_breakaway_needs_stiction_and_sliding_continues_at_coulomb(params):
    """A stuck seal holds until the net force on it exceeds stiction; once sliding it goes on
    at the (lower) Coulomb force. Load to 300 N, hold (the piston stops and sticks), load
    again: the primary piston moves only after the pushrod force has risen by F_s - F_c (with
    the chambers' pressure frozen while it is stuck), and then slides at every load step."""
    p = without(params, "viscous_damping").with_values({
        "master_cylinder.primary_stiction": 120.0, "master_cylinder.primary_coulomb": 40.0})
    q = build_model(p, "no_booster").q
    s = np.zeros(K.NS)
    s_new = s.copy()
    loads = np.r_[np.linspace(0.0, 300.0, 61), [300.0] * 3, np.linspace(300.5, 360.0, 120)]
    xs, pushrod = [], []
    for F in loads:
        assert K.step(q, s, s_new, 0.0, K.DRIVE_FORCE, F) >= 0
        s[:] = s_new
        xs.append(s[K.S_X1])
        pushrod.append(s[K.S_FIN])
    xs, pushrod = np.array(xs), np.array(pushrod)
    held = 63
    assert s[K.S_ST1] == K.SEAL_SLIDING_FORWARD
    moved = np.nonzero(np.abs(xs[held + 1:] - xs[held]) > 1e-9)[0]
    first = held + 1 + int(moved[0])
    rise = pushrod[first] - pushrod[held]
    assert rise == pytest.approx(120.0 - 40.0, abs=3.0)
    assert np.all(np.diff(xs[first:]) > 0)  # sliding continues at the Coulomb force


def test_damping_hysteresis_grows_with_speed_and_vanishes_in_a_hold(params):
    """Viscous damping (friction removed): the apply branch needs more force for the same
    pressure the faster the pedal moves; in a hold the force relaxes onto the static line."""
    p = without(params, "seal_friction").with_values({"master_cylinder.damping": 3000.0})
    gaps = []
    for speed in (20.0, 80.0):
        frame = simulate(p, "no_booster", travel_ramp(45.0, speed, 0.5)).to_frame()
        a = apply_branch(frame)
        qs = quasi_static(p, "no_booster", travel_ramp(45.0, speed, 0.5), n_points=400).to_frame()
        F_dyn = value_at(a, "pressure_primary_bar", 30.0, "pedal_force_N")
        F_qs = value_at(qs, "pressure_primary_bar", 30.0, "pedal_force_N")
        gaps.append(F_dyn - F_qs)
        hold = frame[(frame["time_s"] > 45.0 / speed + 0.4) & (frame["time_s"] < 45.0 / speed + 0.5)]
        F_hold_qs = float(qs["pedal_force_N"].max())
        assert abs(float(hold["pedal_force_N"].mean()) - F_hold_qs) < 0.01 * F_hold_qs
    assert gaps[0] > 0.5
    assert gaps[1] > 3.0 * gaps[0]


@pytest.mark.parametrize("effect", list(CATALOGUE))
def test_every_effect_changes_the_full_system_response(params, effect):
    """Each catalogue effect is a term of the model: removing it changes the record."""
    drive = force_ramp(400.0, 400.0, 0.2)  # past the knee
    on = with_effects(params, effect)  # the pedal's friction and damping: out of the default
    base = quasi_static(on, "full", drive, n_points=300).to_frame()
    other = quasi_static(without(params, effect), "full", drive, n_points=300).to_frame()
    cols = ["pressure_primary_bar", "pedal_travel_mm", "pressure_secondary_bar"]
    if effect in ("viscous_damping", "pedal_damping"):  # the quasi-static limit has none
        base = simulate(on, "full", drive).to_frame()
        other = simulate(without(params, effect), "full", drive).to_frame()
    diff = max(float(np.max(np.abs(base[c].to_numpy() - other[c].to_numpy()))) for c in cols)
    assert diff > 0.05, effect


def test_without_knee_removes_the_saturation(params):
    drive = force_ramp(600.0, 600.0, 0.0)
    with_knee = quasi_static(params, "full", drive).to_frame()["pressure_primary_bar"].max()
    no_knee = quasi_static(without(params, "booster_knee"), "full", drive).to_frame()
    assert no_knee["pressure_primary_bar"].max() > with_knee + 20.0


def test_booster_failed_needs_far_more_force(params):
    drive = force_ramp(500.0, 500.0, 0.0)
    ok = quasi_static(params, "full", drive).to_frame()
    failed = quasi_static(params, "booster_failed", drive).to_frame()
    assert failed["pressure_primary_bar"].max() < 0.35 * ok["pressure_primary_bar"].max()
    assert failed["booster_assist_pressure_bar"].abs().max() == 0.0


def test_circuit_failed_bottoms_the_secondary_piston_then_builds_primary(params):
    frame = quasi_static(params, "circuit_failed", force_ramp(150.0, 150.0, 0.0)).to_frame()
    assert frame["pressure_secondary_bar"].abs().max() == 0.0
    assert frame["secondary_piston_travel_mm"].max() == pytest.approx(
        params.master_cylinder.secondary_stroke, abs=0.5)  # the stop's contact stiffness
    assert frame["pressure_primary_bar"].max() > 20.0
    normal = quasi_static(params, "full", force_ramp(150.0, 150.0, 0.0)).to_frame()
    assert frame["pedal_travel_mm"].max() > normal["pedal_travel_mm"].max() + 20.0
