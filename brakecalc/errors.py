"""Exceptions meant for people: each says what was wrong, where, and what is allowed; and
:func:`shown`, how a message quotes the value it is about."""


class BrakecalcError(Exception):
    """Base of every error brakecalc reports to a user (CLI and app print the message only)."""


class ParameterError(BrakecalcError, ValueError):
    """A parameter value, name or unit that is not allowed."""


class UnitError(BrakecalcError, ValueError):
    """A unit that is unknown or not convertible to the one required."""


class InputFileError(BrakecalcError):
    """A workbook, CSV or JSON file that cannot be read as what it should be."""


class SolverError(BrakecalcError, RuntimeError):
    """The dynamic model's integration failed or produced a non-physical state."""


def shown(value, limit: int = 60) -> str:
    """A value as an error message shows it: its repr, cut to about `limit` characters.

    A message names the offending value, but a 100 000-character cell must not become a
    100 000-character message.

    Examples
    --------
    >>> shown("1,500"), shown("x" * 100, limit=10)
    ("'1,500'", "'xxxxxxxx… (102 characters)")
    """
    text = repr(value)
    if len(text) <= limit:
        return text
    return f"{text[:limit - 1]}… ({len(text)} characters)"
