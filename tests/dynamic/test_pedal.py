"""Tests of the pedal's own effects: friction (brakecalc.dynamic.pedal) and damping at the
pad, in both drives and both models.

The checks are hand calculations of the operators and closed-form properties of a massless
pedal: under the travel robot the linkage moves as without friction (the pressure is the
same), and the robot feels ±(F_0 + μ_p F_link) on top; under a force drive the linkage feels
the pad force less the friction. A pad damper adds c ṡ under the robot; driven by the force
that record needed, the model must give back its travel and pressure.
"""

from __future__ import annotations

import numpy as np
import pytest

from brakecalc.dynamic import inputs, simulate
from brakecalc.dynamic.pedal import force_through_friction, friction_under_travel
from brakecalc.dynamic.solver import quasi_static
from brakecalc.effects import with_effects, without
from brakecalc.params import default

F_0, MU = 10.0, 0.03
#: the default car without its own hysteresis, so that the pedal friction is the only one
BASE = without(default(), ("seal_friction", "viscous_damping", "booster_hysteresis"))
WITH = with_effects(BASE, "pedal_friction").with_values({"pedal.friction": F_0,
                                                         "pedal.friction_share": MU})


def _robot():
    t = np.array([0.0, 0.2, 1.4, 2.2, 3.4, 3.8])
    s = np.array([0.0, 0.0, 60.0, 60.0, 0.0, 0.0])  # 50 mm/s apply and release, 0.8 s hold
    return inputs.from_table(t, s, "travel", "robot")


def test_friction_under_travel_builds_over_the_presliding_travel_and_sticks_in_a_hold():
    s = np.r_[np.linspace(0, 1e-3, 11), np.full(5, 1e-3), np.linspace(1e-3, 0, 11)]
    F_f = friction_under_travel(s, np.zeros_like(s), 6.0, 0.0, presliding=2e-4)
    # 0.1 mm per sample at 6 N / 0.2 mm: 3 N per sample, up to the 6 N it slides at
    assert F_f[:4].tolist() == pytest.approx([0.0, 3.0, 6.0, 6.0])
    assert np.all(F_f[11:16] == 6.0)  # the hold keeps it
    # reversal (the hold's last sample repeats at 16): 3 N per sample down to -6 N
    assert F_f[16:21].tolist() == pytest.approx([6.0, 3.0, 0.0, -3.0, -6.0], abs=1e-9)
    assert np.all(np.abs(F_f) <= 6.0 + 1e-12)


def test_force_through_friction_is_the_play_operator_with_a_load_share():
    F_pad = np.array([0.0, 8.0, 100.0, 100.0, 90.0, 50.0, 0.0])
    out = force_through_friction(F_pad, 5.0, 0.1)  # f = 5 N + 0.1 × the linkage force
    # sliding on apply: y = F_pad - (5 + 0.1 y), so y = (F_pad - 5) / 1.1
    assert out[:3].tolist() == pytest.approx([0.0, 3.0 / 1.1, 95.0 / 1.1])
    # held and released to 90 N: within 86.36 ± (5 + 8.64) N, the pad sticks
    assert out[3] == out[4] == pytest.approx(95.0 / 1.1)
    # sliding back: y = F_pad + (5 + 0.1 y), so y = (F_pad + 5) / 0.9; at 0 N the friction
    # still holds the pad
    assert out[5:].tolist() == pytest.approx([55.0 / 0.9, 5.0 / 0.9])


def test_force_through_friction_does_not_depend_on_the_sampling():
    for n in (2, 5, 5000):  # points per ramp, up to 400 N and back
        F_pad = np.r_[np.linspace(0.0, 400.0, n), np.linspace(400.0, 0.0, n)]
        out = force_through_friction(F_pad, 10.0, 0.1)
        assert out.max() == pytest.approx(390.0 / 1.1)
        assert out[-1] == pytest.approx(10.0 / 0.9)


def test_under_the_travel_robot_the_pressure_is_unchanged_and_the_force_is_offset_by_f():
    drive = _robot()
    off = simulate(BASE, "full", drive, rate_hz=200).to_frame()
    on = simulate(WITH, "full", drive, rate_hz=200).to_frame()
    assert np.array_equal(on["pressure_primary_bar"], off["pressure_primary_bar"])
    assert np.array_equal(on["pedal_travel_mm"], off["pedal_travel_mm"])
    t, F = off["time_s"].to_numpy(), off["pedal_force_N"].to_numpy()
    dF = on["pedal_force_N"].to_numpy() - F
    f = F_0 + MU * np.abs(F)
    apply = (t > 0.3) & (t < 1.35)
    hold = (t > 1.45) & (t < 2.15)
    release = (t > 2.3) & (t < 3.35)
    assert dF[apply] == pytest.approx(f[apply], rel=1e-9)
    assert dF[release] == pytest.approx(-f[release], rel=1e-9)
    # in the hold the pad sticks: the friction stays where the apply left it
    assert np.ptp(dF[hold]) < 0.5 and dF[hold].min() > 0.9 * f[hold].min()


def test_under_a_force_drive_the_linkage_feels_the_pad_force_less_the_friction():
    drive = inputs.force_ramp(200.0, 200.0, hold_s=0.5)
    on = quasi_static(WITH, "full", drive, n_points=300).to_frame()
    assert on["pedal_force_N"].to_numpy() == pytest.approx(drive.at(on["time_s"].to_numpy()))
    # what the frictionless model gives at the force that gets through
    through = force_through_friction(on["pedal_force_N"], F_0, MU)
    table = inputs.from_table(on["time_s"].to_numpy(), through, "force", "through")
    off = quasi_static(BASE, "full", table, n_points=300).to_frame()
    assert on["pressure_primary_bar"].to_numpy() == pytest.approx(
        off["pressure_primary_bar"].to_numpy(), abs=1e-6)
    peak = on["pressure_primary_bar"].max()
    assert peak < quasi_static(BASE, "full", drive, n_points=300).to_frame()[
        "pressure_primary_bar"].max() - 1.0  # friction costs pressure at the same pad force


def test_under_a_force_drive_the_pad_sticks_while_the_force_falls_within_the_friction():
    # 200 N, then down to 0: the linkage keeps (200 - 10) / 1.03 = 184.5 N until the pad force
    # is below 184.5 (1 - 0.03) - 10 = 169.0 N, and the pressure with it
    t = np.array([0.0, 1.0, 1.5, 3.5])
    drive = inputs.from_table(t, np.array([0.0, 200.0, 200.0, 0.0]), "force", "apply-release")
    frame = quasi_static(WITH, "full", drive, n_points=701).to_frame()
    F, p = frame["pedal_force_N"].to_numpy(), frame["pressure_primary_bar"].to_numpy()
    held = (frame["time_s"].to_numpy() >= 1.0) & (F > 169.5)
    assert held.sum() > 20
    assert np.ptp(p[held]) < 1e-6
    sliding = (frame["time_s"].to_numpy() > 1.5) & (F < 160.0) & (F > 60.0)
    assert np.all(np.diff(p[sliding]) < 0)  # then it slides back and the pressure falls
    # at 0 N the friction still holds (10 / 0.97) N on the linkage: the pushrod's share and
    # the pedal return spring's
    ped = WITH.pedal
    last = frame.iloc[-1]
    F_link = (last["pushrod_force_N"] / ped.effective_ratio + ped.return_spring_preload
              + ped.return_spring_rate * last["pedal_travel_mm"] * 1e-3)
    assert F_link == pytest.approx(10.0 / 0.97, abs=0.01)


def test_the_switch_and_the_quasi_static_model_agree():
    drive = _robot()
    # off: the parameters are kept but act not
    kept = BASE.with_values({"pedal.friction": F_0, "pedal.friction_share": MU})
    assert np.array_equal(simulate(kept, "full", drive, rate_hz=100).to_frame()["pedal_force_N"],
                          simulate(BASE, "full", drive, rate_hz=100).to_frame()["pedal_force_N"])
    full = simulate(WITH, "full", drive, rate_hz=100).to_frame()
    qs = quasi_static(WITH, "full", drive, n_points=400, rate_hz=100).to_frame()
    ramps = (full["time_s"] > 0.3) & (full["time_s"] < 3.35)
    err = (qs["pedal_force_N"] - full["pedal_force_N"])[ramps]
    assert np.median(np.abs(err)) < 2.0  # N: the massless limit of the same friction


def test_the_reference_formulation_refuses_a_pedal_friction_it_does_not_have():
    from brakecalc.dynamic.reference import simulate_reference
    from brakecalc.errors import ParameterError

    with pytest.raises(ParameterError, match="no pedal friction"):
        simulate_reference(with_effects(default(), "pedal_friction"), "no_booster",
                           inputs.force_ramp(100.0))


# ---- damping at the pad ---------------------------------------------------------------------
C_PD = 400.0  # N·s/m
DAMPED = with_effects(BASE, "pedal_damping").with_values({"pedal.damping": C_PD})


def _apply():
    t = np.array([0.0, 0.3, 1.7, 2.5])
    return inputs.from_table(t, np.array([0.0, 0.0, 70.0, 70.0]), "travel", "50 mm/s apply")


def test_pad_damping_under_the_robot_adds_c_times_the_pad_speed_and_leaves_the_pressure():
    drive = _apply()
    plain = simulate(BASE, "full", drive, rate_hz=1000).to_frame()
    damped = simulate(DAMPED, "full", drive, rate_hz=1000).to_frame()
    dF = (damped["pedal_force_N"] - plain["pedal_force_N"]).to_numpy()
    t = damped["time_s"].to_numpy()
    ramp = (t > 0.31) & (t < 1.69)
    assert dF[ramp] == pytest.approx(C_PD * 0.050, abs=1e-6)  # 400 N·s/m × 50 mm/s = 20 N
    assert np.all(np.abs(dF[t > 1.71]) < 1e-9)  # gone in the hold
    assert np.array_equal(damped["pressure_primary_bar"], plain["pressure_primary_bar"])


def test_pad_damping_driven_by_force_gives_back_the_robots_travel_and_pressure():
    """The force-drive damper is in the kernel's pushrod chain (backward Euler); the robot's
    is added after the run. The same physics: the force the robot needed, used as the drive,
    must move the pedal as the robot did (and the undamped model must not)."""
    robot = simulate(DAMPED, "full", _apply(), rate_hz=1000).to_frame()
    force = inputs.from_table(robot["time_s"].to_numpy(), robot["pedal_force_N"].to_numpy(),
                              "force", "the robot's force")
    damped = simulate(DAMPED, "full", force, rate_hz=1000).to_frame()
    plain = simulate(BASE, "full", force, rate_hz=1000).to_frame()
    loaded = robot["pedal_force_N"] > 20.0
    for channel, tol in (("pedal_travel_mm", 0.01), ("pressure_primary_bar", 0.01)):
        err = (damped[channel] - robot[channel])[loaded].abs().max()
        assert err < tol, (channel, err)
    # without the damper the same force runs ahead of the robot by millimetres
    assert (plain["pedal_travel_mm"] - robot["pedal_travel_mm"])[loaded].max() > 5.0


def test_pad_damping_is_out_of_the_quasi_static_limit_and_of_a_model_without_the_effect():
    drive = _apply()
    kept = BASE.with_values({"pedal.damping": C_PD})  # the effect off: the value acts not
    assert np.array_equal(simulate(kept, "full", drive, rate_hz=100).to_frame()["pedal_force_N"],
                          simulate(BASE, "full", drive, rate_hz=100).to_frame()["pedal_force_N"])
    for kind, d in (("travel", drive), ("force", inputs.force_ramp(150.0))):
        on = quasi_static(DAMPED, "full", d, n_points=200).to_frame()
        off = quasi_static(BASE, "full", d, n_points=200).to_frame()
        assert np.allclose(on["pedal_force_N"], off["pedal_force_N"]), kind
        assert np.allclose(on["pedal_travel_mm"], off["pedal_travel_mm"]), kind


def test_the_reference_formulation_refuses_a_pedal_damping_it_does_not_have():
    from brakecalc.dynamic.reference import simulate_reference
    from brakecalc.errors import ParameterError

    with pytest.raises(ParameterError, match="no pedal damping"):
        simulate_reference(with_effects(default(), "pedal_damping"), "no_booster",
                           inputs.force_ramp(100.0))


def test_the_robot_never_pulls_the_pad_against_its_damping():
    """A 100 mm/s release against 400 N·s/m would need 40 N of pull near the rest: the pad leaves
    the robot's foot, whose force reads nought (without the floor it went to -29.6 N)."""
    t = np.array([0.0, 0.2, 0.9, 1.2, 1.9, 2.2])
    release = inputs.from_table(t, np.array([0.0, 0.0, 70.0, 70.0, 0.0, 0.0]), "travel", "robot")
    frame = simulate(DAMPED, "full", release, rate_hz=1000).to_frame()
    F = frame["pedal_force_N"].to_numpy()
    late = (frame["time_s"] > 1.2).to_numpy() & (frame["pedal_travel_mm"] > 0).to_numpy()
    assert F.min() == 0.0
    assert np.count_nonzero(F[late] == 0.0) > 10  # floored on the release, not only at rest
