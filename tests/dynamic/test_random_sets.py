"""Random parameter sets inside the allowed ranges: the static, quasi-static and dynamic models
held to each other (``brakecalc.random_sets``; the findings in docs/design/numerics.md,
"Random parameter sets").

Every field is drawn uniformly in its allowed range (a group its rules refuse is drawn again),
friction, damping and the booster's valve dead band are out, and the pedal force rises at
50 N/s to 500 N. Where they are comparable the three models must give the same primary
pressure within 10 % or 0.5 bar (:data:`brakecalc.random_sets.RTOL`, ``ATOL_BAR``):

* the quasi-static model must run every set (a step it cannot solve is a defect);
* the dynamic model is held to the quasi-static one; where they part, only the lines' flow
  lag may be why: a line restriction R behind a caliper of low-pressure compliance C fills it
  with the time constant R C (:func:`line_time_constant`), so a set they part on must have
  R C above a tenth of the ramp, the dynamic (master-cylinder) pressure above the
  quasi-static one (by up to 40 times at 500 N: the fluid is still on its way to the
  wheels), and the two must agree once the restrictions are out;
* the static model is held to the quasi-static one where it applies: it has one pressure for
  both chambers and both pistons taking half the stroke, which does not hold where the
  secondary piston's spring preload exceeds the primary's (the primary chamber then builds
  pressure alone) or where the secondary piston's stroke ends before its port closes (its
  circuit never closes).
"""

import numpy as np
import pytest

from brakecalc.dynamic import force_ramp, quasi_static
from brakecalc.effects import without
from brakecalc.random_sets import ATOL_BAR, HYSTERESIS, RTOL, compare, draw

#: sets drawn by the fast test (≈ 1 s each, the first five of them failed before the
#: quasi-static valve's gap modes); scripts/random_sets.py runs more
N_SETS = 20
SEED = 2
#: the ramp to 500 N at 50 N/s takes 10 s; a time constant below a tenth of it lags by < 1 s
RAMP_S = 10.0
NO_RESTRICTION = {"lines.front_restriction": 0.0, "lines.rear_restriction": 0.0}


def line_time_constant(params) -> float:
    """Longest R C [s] of a caliper group: its line restriction [Pa·s/m³] times its volume
    per pressure below its threshold pressure (clearance, pads, caliper, seals) [m³/Pa]."""
    si = params.to_si()
    longest = 0.0
    for brake, R in ((si.front, si.lines.front_restriction),
                     (si.rear, si.lines.rear_restriction)):
        area = np.pi / 4 * brake.piston_diameter ** 2 * brake.pistons_per_caliper
        p_th = max(brake.threshold_pressure, 0.05e5)
        C = (area * brake.running_clearance / p_th + area * brake.pad_compressibility
             + brake.caliper_compliance
             + brake.pistons_per_caliper * brake.seal_volume_initial / 1e5)
        longest = max(longest, R * C)
    return longest


def static_applies(params) -> bool:
    """The static model's tandem master cylinder (one pressure, half the stroke each) holds."""
    mc = params.master_cylinder
    return (mc.secondary_spring_preload <= mc.primary_spring_preload
            and mc.secondary_stroke > mc.dead_stroke / 2)


def _close(a, b):
    return np.abs(a - b) <= np.maximum(ATOL_BAR, RTOL * np.maximum(a, b))


@pytest.fixture(scope="module", params=[
    (SEED, N_SETS),
    # 60 more sets of another seed (≈ 1 min); among them the 15 bar against 0.4 bar
    # (quasi-static) and 0.07 bar (static) at 500 N of the lines' flow lag
    pytest.param((3, 60), marks=pytest.mark.slow),
    # a seed none of the fixes was made on
    pytest.param((4, 60), marks=pytest.mark.slow),
], ids=lambda seed_n: f"seed{seed_n[0]}-{seed_n[1]}sets")
def sets(request):
    seed, n = request.param
    rng = np.random.default_rng(seed)
    return [draw(rng)[0] for _ in range(n)]


@pytest.fixture(scope="module")
def rows(sets):
    return [compare(p) for p in sets]


def test_draws_are_in_range_and_refusals_counted():
    rng = np.random.default_rng(SEED)
    params, refused = draw(rng)
    b = params.booster
    springs = (b.air_valve_spring_rate + b.vacuum_valve_spring_rate) * b.vacuum_valve_clearance
    assert b.vacuum_valve_spring_preload + springs * 1e-3 <= b.threshold_force
    assert 10 <= params.master_cylinder.bore <= 40
    # the booster's valve-spring rule refuses most uniform draws of the group
    assert refused["booster"] > 0


def test_quasi_static_runs_every_set(rows):
    failed = {i: r["errors"] for i, r in enumerate(rows) if r["errors"]}
    assert not failed


def test_dynamic_is_the_quasi_static_limit_on_a_slow_ramp(sets, rows):
    lagging = 0
    for i, (p, r) in enumerate(zip(sets, rows)):
        if _close(r["dynamic_bar"], r["quasi_static_bar"]).all():
            continue
        # only the lines' flow lag may part them: the ramp is not slow against R C, the
        # master cylinder leads, and without the restrictions the two agree
        assert line_time_constant(p) > 0.1 * RAMP_S, i
        assert np.all(r["dynamic_bar"] >= r["quasi_static_bar"] - ATOL_BAR), i
        again = compare(p.with_values(NO_RESTRICTION))
        assert _close(again["dynamic_bar"], again["quasi_static_bar"]).all(), (
            i, again["dynamic_bar"], again["quasi_static_bar"])
        lagging += 1
    # most sets build little pressure; the lag shows in a few
    assert lagging < len(sets) / 2


def test_static_is_the_quasi_static_limit_where_it_applies(sets, rows):
    compared = 0
    for i, (p, r) in enumerate(zip(sets, rows)):
        if not static_applies(p):
            continue
        compared += 1
        ok = _close(r["static_bar"], r["quasi_static_bar"])
        assert ok.all(), (i, r["static_bar"], r["quasi_static_bar"])
    assert compared >= 10


def test_mechanical_efficiency_scales_the_force_on_the_master_cylinder_piston(params):
    # no booster, η = 0.8, 480 N at the pedal: the quasi-static primary pressure is
    # p = (η F_in - F_k1) / A_mc with the pushrod force and the primary spring of the run
    p = without(params, HYSTERESIS).with_values({"master_cylinder.efficiency": 0.8})
    frame = quasi_static(p, "no_booster", force_ramp(480.0, 50.0, 0.0, rest_s=0.0),
                         n_points=97).to_frame()
    row = frame.iloc[int(np.argmax(frame["pedal_force_N"].to_numpy()))]
    mc = p.master_cylinder
    A = np.pi / 4 * (mc.bore * 1e-3) ** 2
    s1 = (row["primary_piston_travel_mm"] - row["secondary_piston_travel_mm"]) * 1e-3
    F_k1 = mc.primary_spring_preload + mc.primary_spring_rate * s1
    expected_bar = (0.8 * row["pushrod_force_N"] - F_k1) / A / 1e5
    assert row["pressure_primary_bar"] == pytest.approx(expected_bar, rel=1e-4)
    # and about 20 % below η = 1 (the springs take the same force at both)
    full = quasi_static(without(params, HYSTERESIS), "no_booster",
                        force_ramp(480.0, 50.0, 0.0, rest_s=0.0), n_points=97).to_frame()
    ratio = row["pressure_primary_bar"] / full["pressure_primary_bar"].max()
    assert 0.75 < ratio < 0.82


def test_a_fast_booster_valve_steps_onto_the_primary_end_stop(params):
    # found on a random in-range set (seed 3): the primary piston reaches its end stop (its
    # chamber emptied into a large front circuit) under a valve that opens over 0.01 mm; the
    # step's Gauss-Seidel between pistons and assist oscillated there and the run failed. The
    # same regime written out (random draws move with the parameter list): a short primary
    # stroke, a front circuit that takes much fluid, the fastest valve the ranges allow
    fast = params.with_values({**NO_RESTRICTION, "booster.valve_opening_stroke": 0.01,
                               "booster.fill_time_constant": 0.001,
                               "booster.exhaust_time_constant": 0.001,
                               "master_cylinder.primary_stroke": 4.0,
                               "front.running_clearance": 0.6,
                               "front.caliper_compliance": 60.0})
    r = compare(fast)
    assert not r["errors"]
    assert _close(r["dynamic_bar"], r["quasi_static_bar"]).all()
    assert r["dynamic_bar"][-1] > 0.3  # 0.45 bar at 500 N: the pistons are loaded
    from brakecalc.dynamic import simulate

    frame = simulate(without(fast, HYSTERESIS), "full",
                     force_ramp(500.0, 50.0, 0.0)).to_frame()
    stroke = frame["primary_piston_travel_mm"] - frame["secondary_piston_travel_mm"]
    assert stroke.max() >= 4.0  # on the end stop


def test_quasi_static_jump_in_starts_where_the_static_and_dynamic_ones_do(params):
    # the thesis car without hysteresis: while the output advances through the dead stroke
    # and the pad clearance, the pedal return spring takes the input below the threshold and
    # the valve laps with the rubber still off the plunger, so the pressure reaches 1 bar only
    # at ≈ 32 N (static 31.75 N, quasi-static 31.95 N, dynamic at 5 N/s 31.7 N); a quasi-static
    # lap on the disc at once put 11.5 bar at 29 N
    p = without(params, HYSTERESIS)
    drive = force_ramp(40.0, 5.0, 0.0, rest_s=0.0)
    F = np.linspace(25.0, 40.0, 301)

    def force_at_1_bar(frame):
        apply = frame[frame["time_s"] <= 8.0 + 1e-9]
        p_bar = np.interp(F, apply["pedal_force_N"], apply["pressure_primary_bar"])
        return F[np.argmax(p_bar >= 1.0)]

    from brakecalc.dynamic import simulate
    from brakecalc.static import StaticModel
    F_static = F[np.argmax(StaticModel(p).pressure(F) / 1e5 >= 1.0)]
    F_qs = force_at_1_bar(quasi_static(p, "full", drive, n_points=601).to_frame())
    F_dyn = force_at_1_bar(simulate(p, "full", drive).to_frame())
    assert F_qs == pytest.approx(F_static, abs=1.0)
    assert F_qs == pytest.approx(F_dyn, abs=1.0)


def test_quasi_static_is_the_slow_limit_of_a_travel_drive_through_the_jump_in(params):
    # the thesis car without hysteresis on the robot's travel drive: at 1 mm/s the dynamic
    # pressure is the quasi-static one through the dead stroke, the clearances and the jump-in
    # (2.55 against 2.54 bar at 24 mm); the quasi-static lap on the disc gave 11.96 bar there
    from brakecalc.dynamic import simulate, travel_ramp

    p = without(params, HYSTERESIS)
    s_mm = np.array([15.0, 18.0, 20.0, 22.0, 24.0, 26.0, 28.0, 30.0])

    def at_travel(frame, t_end):
        apply = frame[frame["time_s"] <= t_end + 1e-9]
        return np.interp(s_mm, apply["pedal_travel_mm"], apply["pressure_primary_bar"])

    slow = at_travel(simulate(p, "full", travel_ramp(32.0, 1.0, 0.0, rest_s=0.0)).to_frame(),
                     32.0)
    qs = at_travel(quasi_static(p, "full", travel_ramp(32.0, 5.0, 0.0, rest_s=0.0),
                                n_points=801).to_frame(), 6.4)
    np.testing.assert_allclose(slow, qs, atol=0.1)
