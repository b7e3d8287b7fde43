"""Tests of the CLI's last line of defence: an unexpected failure is one message, no traceback."""

import pytest

from brakecalc import calc
from brakecalc.cli import DEBUG_VARIABLE, EXIT_INTERNAL_ERROR, main


def _broken(*args, **kwargs):
    raise RuntimeError("a fault no input explains")


def test_an_unexpected_failure_is_one_message_and_exit_code_70(monkeypatch, capsys):
    monkeypatch.delenv(DEBUG_VARIABLE, raising=False)
    monkeypatch.setattr(calc, "calculate", _broken)
    assert main(["calc"]) == EXIT_INTERNAL_ERROR
    err = capsys.readouterr().err
    assert "something unexpected went wrong (RuntimeError: a fault no input explains)" in err
    assert "Traceback" not in err and DEBUG_VARIABLE in err


def test_the_traceback_is_shown_on_request(monkeypatch):
    monkeypatch.setenv(DEBUG_VARIABLE, "1")
    monkeypatch.setattr(calc, "calculate", _broken)
    with pytest.raises(RuntimeError, match="no input explains"):
        main(["calc"])
