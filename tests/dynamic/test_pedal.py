"""Tests of brakecalc.dynamic.pedal: friction at the pedal pad, in both drives and both models.

The checks are hand calculations of the operators and closed-form properties of a massless
pedal: under the travel robot the linkage moves as without friction (the pressure is the
same), and the robot feels ±(F_0 + μ_p F_link) on top; under a force drive the linkage feels
the pad force less the friction.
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
    out = force_through_friction(F_pad, 5.0, 0.1)  # f = 5 N + 0.1 × the force before
    assert out[:2].tolist() == pytest.approx([0.0, 3.0])  # 8 - 5
    assert out[2] == pytest.approx(100.0 - (5.0 + 0.3))
    # held and released to 90 N: f = 5 + 9.47 = 14.47 N, 90 N is within it: the pad sticks
    assert out[3] == out[4] == pytest.approx(94.7)
    assert out[5] == pytest.approx(50.0 + 14.47)  # sliding back: 50 N + f
    assert out[6] == pytest.approx(5.0 + 6.447)  # 0 N on the pad: the friction holds it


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
