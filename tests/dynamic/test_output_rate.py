"""The output rate is only how often the result is sampled: the integration and the key
figures do not depend on it.

With the step tied to the output interval and the summary read from the output samples, at
1 kHz the threshold would be 31.3 N, the jump-in 11.2 bar and the travel at 10 bar 27.0 mm, at
1 Hz 1.22 N, 40.9 bar and 11.3 mm, and the step 2 ms at 100 Hz.
"""

import json

import numpy as np
import pandas as pd
import pytest

from brakecalc.cli import main
from brakecalc.dynamic import force_ramp, quasi_static, simulate, travel_ramp
from brakecalc.errors import ParameterError

DRIVES = {"force": force_ramp(150.0, 100.0, 1.0), "travel": travel_ramp(60.0, 50.0, 0.5)}


@pytest.mark.parametrize("kind", list(DRIVES))
def test_summary_and_step_do_not_change_with_the_output_rate(params, kind):
    results = {r: simulate(params, "full", DRIVES[kind], rate_hz=r) for r in (1.0, 100.0, 1000.0)}
    reference = results[1000.0].summary()
    assert reference["threshold_force_N"] is not None
    for rate, result in results.items():
        assert result.solver.step_s == 1e-3
        assert result.solver.n_steps == results[1000.0].solver.n_steps
        summary = result.summary()
        assert summary.keys() == reference.keys()
        for key, value in reference.items():
            expected = None if value is None else pytest.approx(value, rel=1e-9, abs=1e-9)
            assert summary[key] == expected, (rate, key)


def test_the_summary_is_that_of_the_full_resolution_run(params):
    coarse = simulate(params, "full", DRIVES["force"], rate_hz=1.0)
    s = coarse.summary()
    assert 25.0 < s["threshold_force_N"] < 35.0  # 1.22 N from the 1 Hz samples
    assert 8.0 < s["jump_in_pressure_bar"] < 15.0  # 40.9 bar from them
    assert 20.0 < s["travel_at_10_bar_mm"] < 35.0  # 11.3 mm from them
    assert s["duration_s"] == pytest.approx(DRIVES["force"].duration)


def test_a_lower_rate_sub_samples_the_same_integration(params):
    fine = simulate(params, "full", DRIVES["force"], rate_hz=1000.0).to_frame()
    coarse = simulate(params, "full", DRIVES["force"], rate_hz=100.0).to_frame()
    assert len(coarse) == 421 and np.allclose(np.diff(coarse["time_s"]), 0.01)
    pd.testing.assert_frame_equal(coarse, fine.iloc[::10].reset_index(drop=True),
                                  check_exact=False, rtol=1e-12, atol=1e-12)


def test_an_off_grid_rate_interpolates_between_steps(params):
    fine = simulate(params, "full", DRIVES["travel"], rate_hz=1000.0).to_frame()
    odd = simulate(params, "full", DRIVES["travel"], rate_hz=300.0).to_frame()
    t = odd["time_s"].to_numpy()
    assert np.allclose(np.diff(t), 1 / 300.0)
    for col in ("pressure_primary_bar", "pedal_force_N", "pedal_travel_mm"):
        np.testing.assert_allclose(odd[col], np.interp(t, fine["time_s"], fine[col]),
                                   atol=1e-9)
    assert set(odd["primary_seal_state"].unique()) <= {-1, 0, 1}


def test_a_step_longer_than_one_millisecond_is_refused(params):
    with pytest.raises(ParameterError, match="at most 0.001 s"):
        simulate(params, "full", DRIVES["force"], step_s=2e-3)


def test_quasi_static_summary_comes_from_its_points_not_the_resampled_output(params):
    drive = DRIVES["force"]
    a = quasi_static(params, "full", drive, n_points=400)
    b = quasi_static(params, "full", drive, n_points=400, rate_hz=1.0)
    assert len(b.to_frame()) == int(drive.duration) + 1
    assert b.summary() == a.summary()


def test_cli_summary_is_the_same_at_1_hz_and_1_khz(capsys):
    docs = []
    for rate in ("1", "1000"):
        assert main(["simulate", "--rate-hz", rate, "--json"]) == 0
        docs.append(json.loads(capsys.readouterr().out))
    assert docs[0]["summary"] == docs[1]["summary"]
    assert docs[0]["solver"]["step_s"] == docs[1]["solver"]["step_s"] == 0.001


@pytest.mark.parametrize("kind", list(DRIVES))
def test_trajectory_is_the_simulation_at_its_own_steps(params, kind):
    # the fit loops' lean path (no frame, no sampling, no summary): the same numbers
    from brakecalc.dynamic.solver import trajectory

    drive = DRIVES[kind]
    full = simulate(params, "full", drive, rate_hz=1000.0).to_frame()
    lean = trajectory(params, "full", drive)
    assert list(lean) == list(full.columns)
    for column in full.columns:
        np.testing.assert_array_equal(lean[column], full[column].to_numpy(), err_msg=column)
    qs = quasi_static(params, "full", drive, n_points=50).to_frame()
    lean_qs = trajectory(params, "full", drive, quasi=True, n_points=50)
    for column in qs.columns:
        np.testing.assert_array_equal(lean_qs[column], qs[column].to_numpy(), err_msg=column)


def test_trajectory_refuses_what_simulate_refuses(params):
    from brakecalc.dynamic.solver import DriveLimitError, trajectory

    too_far = travel_ramp(200.0, 100.0, 0.0)
    with pytest.raises(DriveLimitError):
        simulate(params, "full", too_far)
    with pytest.raises(DriveLimitError, match="end stop|pedal force"):
        trajectory(params, "full", too_far)
    with pytest.raises(DriveLimitError, match="end stop|pedal force"):
        trajectory(params, "full", too_far, quasi=True)
    with pytest.raises(ParameterError, match="step_s"):
        trajectory(params, "full", DRIVES["force"], step_s=0.01)
    with pytest.raises(ParameterError, match="drive"):
        trajectory(params, "full", None)
