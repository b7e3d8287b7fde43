"""The command line's numeric options: a number that is not finite is refused with the option
named, before anything runs."""

import click
import pytest

from brakecalc.cli import COMMANDS, cli, main
from brakecalc.cli.common import FiniteFloatRange


def _float_options():
    # every command, not only those an earlier test happened to load (the registry is lazy)
    ctx = click.Context(cli)
    commands = {name: cli.get_command(ctx, name) for name in COMMANDS}
    return [(name, param) for name, command in commands.items() for param in command.params
            if isinstance(param.type, click.types.FloatParamType)]


def test_every_float_option_is_a_finite_range():
    options = _float_options()
    assert {f"{name} {param.opts[0]}" for name, param in options} >= {
        "simulate --hold", "simulate --rate-hz", "simulate --force-ramp", "simulate --rate",
        "simulate --travel-ramp", "simulate --speed"}
    assert all(isinstance(param.type, FiniteFloatRange) for _, param in options)


@pytest.mark.parametrize("option", ["--hold", "--rate-hz", "--force-ramp", "--rate",
                                    "--travel-ramp", "--speed"])
@pytest.mark.parametrize("value", ["nan", "NaN", "inf", "-inf"])
def test_a_number_that_is_not_finite_is_refused(capsys, option, value):
    assert main(["simulate", option, value]) == 2
    err = capsys.readouterr().err
    assert f"Invalid value for '{option}'" in err
    assert "is not a finite number" in err or "is not in the range" in err
    assert "Traceback" not in err


def test_a_finite_number_in_range_is_taken():
    kind = FiniteFloatRange(min=0, max=10)
    assert kind.convert("2.5", None, None) == 2.5
    with pytest.raises(click.BadParameter, match="'nan' is not a finite number"):
        kind.convert("nan", None, None)
