"""Robustness: the model simulates whatever effects are taken out of it.

A user (or the diagnosis) removes effects with ``--without``; each then takes its neutral value,
which can put several kinks of the laws on one point: with no dead stroke the compensation port
edge, the piston's rest stop and the caged primary spring coincide, and with no clearance, air
or seal deformation the circuit is stiff right from the port. The return mapping must still find
the consistent stick/slip state there: a piston resting on a port edge is a solution of the
set-valued law, not a failure (taken for one, 17 of the 648 runs of this kind fail: one, two
or three effects out, or all, several configurations and drives).
"""

import itertools

import numpy as np
import pytest

from brakecalc.dynamic import force_ramp, simulate, travel_ramp
from brakecalc.effects import CATALOGUE, without

#: 50 mm: with the pads and the lines rigid (pad_clearance and line_compliance out) 60 mm
#: would need 2.6 kN, more than the 2500 N a drive may use
DRIVES = [travel_ramp(50.0, 100.0, 0.5), force_ramp(150.0, 300.0, 0.5)]
#: a closed master cylinder is nearly rigid: 60 mm of pedal travel would need 13.5 kN, which
#: the model refuses (more than the 2500 N pedal force limit); 8 mm needs about 1.7 kN
MC_ONLY_DRIVES = [travel_ramp(8.0, 100.0, 0.5), force_ramp(150.0, 300.0, 0.5)]


def _check(frame):
    for col in ("pressure_primary_bar", "pressure_secondary_bar", "pedal_force_N"):
        values = frame[col].to_numpy()
        assert np.all(np.isfinite(values)), col
    # gauge pressures: never below a perfect vacuum
    assert frame["pressure_primary_bar"].min() > -1.0
    assert frame["pressure_secondary_bar"].min() > -1.0


@pytest.mark.parametrize("pair", list(itertools.combinations(CATALOGUE, 2)),
                         ids=lambda pair: "-".join(pair))
def test_any_two_effects_out_still_simulate(params, pair):
    reduced = without(params, pair)
    for drive in DRIVES:
        frame = simulate(reduced, "full", drive, rate_hz=200.0).to_frame()
        _check(frame)
        assert frame["pressure_primary_bar"].max() > 20.0


@pytest.mark.parametrize("config", ["full", "no_booster", "mc_only", "booster_failed",
                                    "circuit_failed"])
def test_no_dead_stroke_in_every_configuration(params, config):
    # the case that failed: the piston slides back onto its stop, which is also the port edge
    reduced = without(params, ["dead_travel"])
    for drive in MC_ONLY_DRIVES if config == "mc_only" else DRIVES:
        _check(simulate(reduced, config, drive, rate_hz=200.0).to_frame())


def test_low_pressure_compliance_all_out_on_a_fast_robot_ramp(params):
    reduced = without(params, ["dead_travel", "pad_clearance", "residual_air",
                               "seal_deformation"])
    frame = simulate(reduced, "full", travel_ramp(60.0, 100.0, 1.0)).to_frame()
    _check(frame)
    # the stiffer system reaches more pressure at the same travel than the full model
    full = simulate(params, "full", travel_ramp(60.0, 100.0, 1.0)).to_frame()
    assert frame["pressure_primary_bar"].max() > full["pressure_primary_bar"].max() + 10.0
    # and it comes back to rest at the end of the release
    assert abs(frame["pressure_primary_bar"].iloc[-1]) < 0.5


def test_everything_out_still_simulates(params):
    _check(simulate(without(params, list(CATALOGUE)), "full", DRIVES[0], rate_hz=200.0)
           .to_frame())
