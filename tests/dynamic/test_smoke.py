"""First checks of the dynamic model: it runs in every configuration and returns physics."""

import numpy as np
import pytest

from brakecalc.dynamic import CONFIGS, COLUMNS, force_ramp, quasi_static, simulate
from brakecalc.params import default


@pytest.mark.parametrize("config", list(CONFIGS))
def test_every_configuration_runs_and_returns_to_rest(config):
    result = simulate(default(), config, force_ramp(300.0, 300.0, 0.3))
    frame = result.to_frame()
    assert list(frame.columns) == list(COLUMNS)
    assert frame["pressure_primary_bar"].max() > 1.0
    assert abs(frame["pressure_primary_bar"].iloc[-1]) < 0.05  # released
    assert result.solver.n_steps == len(frame) - 1


def test_quasi_static_matches_a_slow_dynamic_run():
    drive = force_ramp(150.0, 15.0, 0.5)
    dyn = simulate(default(), "full", drive).to_frame()
    qs = quasi_static(default(), "full", drive, rate_hz=1000.0).to_frame()
    # at 15 N/s the filling lag matters only at the jump-in itself (the step is a few ms late)
    on_boost_line = (qs["pressure_primary_bar"] > 15.0).to_numpy()
    diff = np.abs(dyn["pressure_primary_bar"] - qs["pressure_primary_bar"]).to_numpy()
    assert np.max(diff[on_boost_line]) < 0.5
    assert np.median(diff) < 0.05
