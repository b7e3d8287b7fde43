"""Fixtures of the dynamic-model tests."""

import pytest

from brakecalc.params import default


@pytest.fixture(scope="session")
def params():
    return default()
