"""The damping at the pushrod: pushrod_damping against the dynamic model at two speeds, and the
thesis's per-configuration AMESim values from one parameter set."""

import numpy as np
import pytest

from brakecalc.dynamic import simulate, travel_ramp
from brakecalc.dynamic.model import pushrod_damping
from brakecalc.effects import without


def _force_and_speed_at(params, config, speed_mm_s, x1_mm):
    """Pushrod force [N] and primary-piston speed [m/s] where the primary piston is at x1_mm
    on the apply of a pedal-travel ramp at speed_mm_s."""
    frame = simulate(params, config, travel_ramp(40.0 if config == "mc_front" else 80.0,
                                                 speed_mm_s, 0.0), rate_hz=2000.0).to_frame()
    apply = frame.iloc[: int(frame["pedal_travel_mm"].to_numpy().argmax())]
    x1 = apply["primary_piston_travel_mm"].to_numpy()
    v1 = np.gradient(x1 * 1e-3, apply["time_s"].to_numpy())
    return (float(np.interp(x1_mm, x1, apply["pushrod_force_N"])),
            float(np.interp(x1_mm, x1, v1)))


@pytest.mark.parametrize("config, x1_mm", [("mc_front", 4.0), ("no_booster", 12.0)])
def test_pushrod_damping_is_the_dynamic_models_speed_dependence(params, config, x1_mm):
    # with the seals frictionless, the force on the primary piston at one position grows with
    # its speed by c v (the pushrod force is that force: pedal and plunger stop are springs
    # in series)
    p = without(params, "seal_friction")
    F_slow, v_slow = _force_and_speed_at(p, config, 20.0, x1_mm)
    F_fast, v_fast = _force_and_speed_at(p, config, 120.0, x1_mm)
    assert (F_fast - F_slow) / (v_fast - v_slow) == pytest.approx(pushrod_damping(p, config),
                                                                  rel=0.1)


def test_one_parameter_set_gives_each_rigs_damping(params):
    # thesis Appendix C (AMESim): 20, 52, 60, 42 N·s/m; section 5.5: 30 with four calipers.
    # Two of them (one front, one rear caliper) set the line restrictions; the other two follow
    thesis = {"mc_only": 20.0, "mc_front": 52.0, "mc_rear": 60.0, "mc_front_rear": 42.0,
              "no_booster": 30.0}
    got = {c: pushrod_damping(params, c) for c in thesis}
    for config, value in thesis.items():
        assert got[config] == pytest.approx(value, rel=0.10), (config, got)
    # more calipers in parallel, less damping: the thesis's "fewer components, lower damping"
    # (line 6248) does not hold for the lines' share
    assert got["no_booster"] < got["mc_front_rear"] < got["mc_front"]


def test_without_restrictions_the_damping_is_the_pistons(params):
    p = params.with_values({"lines.front_restriction": 0.0, "lines.rear_restriction": 0.0})
    # the floating piston at half the pushrod speed between two equal closed chambers:
    # c (1 + 1/4)
    assert pushrod_damping(p, "mc_only") == pytest.approx(
        params.master_cylinder.damping * 1.25, rel=0.02)
    assert pushrod_damping(p, "mc_front") == pytest.approx(params.master_cylinder.damping,
                                                           rel=0.02)
