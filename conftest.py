"""Repository-wide pytest set-up."""

import numpy as np
import pytest


@pytest.fixture(autouse=True, scope="session")
def _numpy_scalar_repr():
    # Doctests show numbers as an engineer reads them (0.5, not np.float64(0.5)), as numpy 1
    # prints them anyway.
    if np.lib.NumpyVersion(np.__version__) >= "2.0.0":
        np.set_printoptions(legacy="1.25")
    yield


def pytest_terminal_summary(terminalreporter, config):
    """The validation suite's counts at the end of the run, when a test ran the whole suite
    (tests/test_validate.py): reported in every CI log, never asserted as goals."""
    lines = getattr(config, "brakecalc_validation_report", None)
    if lines:
        terminalreporter.section("brakecalc validation suite (reported, not asserted)")
        for line in lines:
            terminalreporter.write_line(line)
