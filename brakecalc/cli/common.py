"""Options and loaders shared by the sub-commands.

The core package is imported inside the functions, so that a command's ``--help`` needs only
click.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import click

if TYPE_CHECKING:
    from brakecalc.params import BrakeSystem


class FiniteFloatRange(click.FloatRange):
    """A float option within a range that is also a finite number: ``nan`` compares false with
    every bound, so a plain FloatRange lets it through (``--hold nan``)."""

    name = "finite float range"

    def convert(self, value, param, ctx):
        number = super().convert(value, param, ctx)
        if not math.isfinite(number):
            self.fail(f"{value!r} is not a finite number", param, ctx)
        return number


params_option = click.option(
    "--params", "params_file", type=click.Path(dir_okay=False),
    help="Parameter file (.xlsx or .json, e.g. from `brakecalc params` or a results "
         "workbook); default: the built-in thesis car.")

without_option = click.option(
    "--without", "without", metavar="EFFECT[,EFFECT...]",
    help="Take these effects out of the model (see `brakecalc effects`).")


def load_params(params_file: str | None, without: str | None) -> BrakeSystem:
    """The parameter set of a command: the file (or the default) minus the named effects."""
    from brakecalc.effects import without as remove_effects
    from brakecalc.params import default

    if params_file:
        from brakecalc.fileio.params_io import read_params

        params = read_params(params_file)
    else:
        params = default()
    return remove_effects(params, without)


def announce_compilation() -> None:
    """Say on stderr that the dynamic model is about to be compiled, when it is (a cold numba
    cache: once per installation)."""
    from brakecalc.dynamic import compile as compilation

    if compilation.compilation_pending():
        click.echo(f"{compilation.COMPILE_MESSAGE}…", err=True)
