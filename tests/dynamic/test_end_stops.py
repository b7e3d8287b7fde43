"""The master cylinder's end stops: the primary piston bottoms on the secondary one when its
chamber is emptied, the secondary at the end of the bore.

With a stop on the secondary piston alone, ``simulate --travel-ramp 300 --speed 50`` would give
616.8 bar, 7019 N and 82.5 mm of primary piston travel with an 18 + 18 mm stroke.
"""

import json

import numpy as np
import pytest

from brakecalc.cli import main
from brakecalc.dynamic import (DriveLimitError, force_ramp, quasi_static, simulate,
                               travel_ramp)
from brakecalc.errors import ParameterError, SolverError

STROKE_MM = 18.0 + 18.0  # default master_cylinder.primary_stroke + secondary_stroke


def test_a_hard_push_bottoms_both_pistons_and_the_pressure_stops_rising(params):
    result = simulate(params, "full", force_ramp(2500.0, 1000.0, 0.2))
    frame = result.to_frame()
    x1 = frame["primary_piston_travel_mm"].to_numpy()
    x2 = frame["secondary_piston_travel_mm"].to_numpy()
    assert x1.max() < STROKE_MM + 0.1  # 47.9 mm without the primary stop
    assert (x1 - x2).max() < 18.0 + 0.05 and x2.max() < 18.0 + 0.05
    on_stop = x1 > STROKE_MM
    assert on_stop.any()
    p = frame["pressure_primary_bar"].to_numpy()
    p_at_contact = p[np.argmax(on_stop)]
    # from about 980 N to 2500 N of pedal force the pressure barely moves (the stop takes it)
    assert p.max() < 1.01 * p_at_contact
    F_on_stop = frame.loc[on_stop, "pedal_force_N"]
    assert F_on_stop.max() > 2.0 * F_on_stop.min()
    assert len(result.notes) == 1 and "end stop" in result.notes[0]
    assert f"{STROKE_MM:g} mm primary piston travel" in result.notes[0]


def test_an_ordinary_apply_reaches_no_stop_and_has_no_note(params):
    result = simulate(params, "full", force_ramp(300.0, 300.0, 0.2))
    assert result.notes == []
    assert result.to_frame()["primary_piston_travel_mm"].max() < STROKE_MM - 5.0


def test_a_failed_circuit_notes_the_secondary_piston_bottoming(params):
    result = simulate(params, "circuit_failed", force_ramp(500.0, 500.0, 0.2))
    assert len(result.notes) == 1 and result.notes[0].startswith("the secondary piston bottomed")
    assert result.to_frame()["secondary_piston_travel_mm"].max() < 18.0 + 0.05


@pytest.mark.parametrize("config", ["full", "circuit_failed"])
def test_a_travel_drive_past_the_stop_is_refused_with_the_largest_travel(params, config):
    with pytest.raises(DriveLimitError, match=r"pedal travel of 200 mm drives the master "
                                              r"cylinder to its end stop at 36 mm") as info:
        simulate(params, config, travel_ramp(200.0, 100.0, 0.2))
    assert isinstance(info.value, SolverError) and isinstance(info.value, ParameterError)
    largest = float(str(info.value).split("allows is about ")[1].split(" mm")[0])
    assert 100.0 < largest < 150.0
    # just short of the largest travel, the run goes through (with a note if a piston bottomed)
    frame = simulate(params, config, travel_ramp(largest - 3.0, 100.0, 0.2)).to_frame()
    assert frame["pedal_force_N"].max() < 2500.0
    assert frame["primary_piston_travel_mm"].max() < STROKE_MM + 0.01


def test_a_travel_drive_into_a_closed_master_cylinder_is_refused(params):
    # outlets closed: nearly rigid long before the stops (80 mm asked 16.9 kN and 1308 bar)
    with pytest.raises(DriveLimitError, match=r"80 mm needs a pedal force of \d+ N .* at most "
                                              r"2500 N") as info:
        simulate(params, "mc_only", travel_ramp(80.0, 100.0, 0.2))
    largest = float(str(info.value).split("allows is about ")[1].split(" mm")[0])
    frame = simulate(params, "mc_only", travel_ramp(largest - 1.0, 100.0, 0.2)).to_frame()
    assert 1500.0 < frame["pedal_force_N"].max() <= 2500.0


def test_the_quasi_static_limit_refuses_the_same_drive(params):
    with pytest.raises(DriveLimitError, match="end stop"):
        quasi_static(params, "full", travel_ramp(200.0, 100.0, 0.0), n_points=200)


def test_cli_reports_the_stop(capsys):
    assert main(["simulate", "--travel-ramp", "200", "--speed", "50"]) == 2
    err = capsys.readouterr().err
    assert "end stop" in err and "largest travel this system allows" in err
    assert "Traceback" not in err
    assert main(["simulate", "--force-ramp", "2500", "--rate", "2500", "--hold", "0.1",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert any("end stop" in n for n in doc["notes"])
    assert main(["simulate", "--force-ramp", "2500", "--rate", "2500", "--hold", "0.1"]) == 0
    assert "note: the master cylinder reached its end stop" in capsys.readouterr().out
