"""Bounds on what a drive may ask for: pedal force, pedal travel, duration, samples.

Without them ``simulate --hold 100000`` would run out of memory and be killed without a message,
and ``--force-ramp 100000 --rate 100`` would run for half a minute to report 643 m/s².
"""

import numpy as np
import pandas as pd
import pytest

from brakecalc.cli import main
from brakecalc.dynamic import (force_ramp, from_frame, from_table, quasi_static, simulate,
                               travel_ramp)
from brakecalc.dynamic.inputs import (MAX_DURATION_S, MAX_PEDAL_FORCE_N, MAX_PEDAL_TRAVEL_MM,
                                      MAX_STEPS)
from brakecalc.errors import ParameterError
from brakecalc.fileio.rigtemplate import write_rig_data


def test_the_limits_are_the_documented_ones():
    assert (MAX_PEDAL_FORCE_N, MAX_PEDAL_TRAVEL_MM, MAX_DURATION_S) == (2500.0, 250.0, 600.0)
    assert MAX_STEPS == 600_000  # 600 s at the 1 ms production step


def test_pedal_force_above_the_limit_is_refused():
    with pytest.raises(ParameterError, match=r"pedal force of 100000 N .* at most 2500 N"):
        force_ramp(100000.0, 100.0)
    with pytest.raises(ParameterError, match="at most 2500 N"):
        from_table([0.0, 1.0, 2.0], [0.0, 2600.0, 0.0], "force")
    assert force_ramp(2500.0, 2500.0).value.max() == 2500.0  # the limit itself is allowed


def test_pedal_travel_above_the_limit_is_refused():
    with pytest.raises(ParameterError, match=r"pedal travel of 300 mm .* at most 250 mm"):
        travel_ramp(300.0, 50.0)
    assert travel_ramp(250.0, 100.0).value.max() == pytest.approx(0.25)


def test_a_drive_longer_than_the_limit_is_refused_with_the_reason():
    with pytest.raises(ParameterError, match=r"lasts 100003 s; at most 600 s .*memory"):
        force_ramp(150.0, 100.0, hold_s=100000.0)
    with pytest.raises(ParameterError, match="lasts 1334.53 s"):
        force_ramp(2000.0, 3.0)  # a slow ramp: 667 s up, 667 s down
    force_ramp(150.0, 100.0, hold_s=596.0)  # 599.2 s: allowed


def test_a_long_rig_record_is_refused_with_the_same_message():
    t = np.arange(0.0, 700.5, 0.5)
    record = pd.DataFrame({"time_s": t, "pedal_force_N": 100.0 * np.sin(t) ** 2})
    with pytest.raises(ParameterError, match=r"rig channel pedal_force_N\) lasts 700 s; at most"):
        from_frame(record)


def test_output_and_point_counts_are_bounded(params):
    drive = force_ramp(150.0, 100.0, hold_s=10.0)  # 13.2 s
    with pytest.raises(ParameterError, match=r"output at 100000 Hz .* at most 600000"):
        simulate(params, "full", drive, rate_hz=100_000.0)
    with pytest.raises(ParameterError, match="at most 600000"):
        quasi_static(params, "full", drive, n_points=10**9)
    with pytest.raises(ParameterError, match="at most 600000"):
        quasi_static(params, "full", drive, rate_hz=100_000.0)


@pytest.mark.parametrize("argv, message", [
    (["--hold", "100000"], "--hold"),
    (["--force-ramp", "100000", "--rate", "100"], "--force-ramp"),
    (["--travel-ramp", "300", "--speed", "50"], "--travel-ramp"),
    (["--force-ramp", "2000", "--rate", "3"], "lasts 1334.53 s; at most 600 s"),
])
def test_cli_refuses_drives_beyond_the_limits(capsys, argv, message):
    assert main(["simulate", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_cli_names_the_rig_file_whose_record_is_too_long(tmp_path, capsys):
    t = np.arange(0.0, 700.5, 0.5)
    record = pd.DataFrame({"time_s": t, "pedal_force_N": 100.0 * np.sin(t) ** 2,
                           "pressure_primary_bar": 0.0 * t})
    path = write_rig_data(record, tmp_path / "long.xlsx")
    assert main(["simulate", "--input", str(path)]) == 2
    err = capsys.readouterr().err
    assert "long.xlsx" in err and "lasts 700 s; at most 600 s" in err
