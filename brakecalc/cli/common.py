"""Options and loaders shared by the sub-commands."""

from __future__ import annotations

import math

import click

from brakecalc.effects import without as remove_effects
from brakecalc.params import BrakeSystem, default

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
    if params_file:
        from brakecalc.fileio.params_io import read_params

        params = read_params(params_file)
    else:
        params = default()
    return remove_effects(params, without)
