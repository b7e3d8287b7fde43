"""Exceptions meant for people: each says what was wrong, where, and what is allowed."""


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
