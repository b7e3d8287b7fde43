"""What the ``brakecalc`` command loads: help without the numerical stack, calc without numba;
and the commands that run the dynamic model say so when it is about to be compiled."""

import json
import subprocess
import sys

import click
import pytest

from brakecalc.cli import COMMANDS, LazyGroup, cli, main
from brakecalc.dynamic import compile as compilation

#: the numerical stack and the parameter validation, which help texts must not need
HEAVY = {"numpy", "pandas", "scipy", "numba", "pydantic"}

REPORT_MODULES = """
import json, sys
from brakecalc.cli import main
code = main({args!r})
sys.stderr.write("\\nmodules: " + json.dumps(sorted(sys.modules)))
sys.exit(code)
"""


def run_fresh(args: list[str]) -> tuple[str, set[str]]:
    """``brakecalc ARGS`` in a fresh interpreter: its stdout and the top-level packages it
    imported."""
    done = subprocess.run([sys.executable, "-c", REPORT_MODULES.format(args=args)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    report = done.stderr.rsplit("\nmodules: ", 1)[1]
    return done.stdout, {name.split(".")[0] for name in json.loads(report)}


def test_help_lists_every_command_without_loading_the_numerical_stack():
    out, modules = run_fresh(["--help"])
    assert not modules & HEAVY, sorted(modules & HEAVY)
    listed = [line.split()[0] for line in out.split("Commands:\n")[1].splitlines()]
    assert listed == sorted(COMMANDS)


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_command_help_loads_only_click_and_the_command_module(command):
    out, modules = run_fresh([command, "--help"])
    assert f"Usage: brakecalc {command}" in out
    assert not modules & HEAVY, sorted(modules & HEAVY)


def test_calc_runs_the_static_model_without_loading_numba():
    out, modules = run_fresh(["calc"])
    assert "Key figures (normal operation)" in out and "Checks" in out
    assert "numba" not in modules


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_listed_help_line_is_the_command_s_own(name):
    command = cli.get_command(click.Context(cli), name)
    assert isinstance(command, click.Command) and command.name == name
    listed = click.Command(name, help=COMMANDS[name][1])
    for limit in (45, 200):  # the group shortens it as the command itself would
        assert listed.get_short_help_str(limit) == command.get_short_help_str(limit)


def test_group_help_is_the_same_as_with_every_command_loaded():
    lazy = LazyGroup(name="brakecalc", help=cli.help)
    eager = click.Group(name="brakecalc", help=cli.help,
                        commands={n: cli.get_command(click.Context(cli), n) for n in COMMANDS})
    for width in (60, 80, 120):
        texts = [group.get_help(click.Context(group, terminal_width=width))
                 for group in (lazy, eager)]
        assert texts[0] == texts[1]


def test_unknown_command_is_a_usage_error(capsys):
    assert main(["calculate"]) == 2
    assert "No such command 'calculate'" in capsys.readouterr().err


SIMULATE = ["simulate", "--force-ramp", "100", "--rate", "1000", "--hold", "0", "--json"]


@pytest.mark.parametrize("args, announced", [
    (SIMULATE, True),
    (["compare", "--model", "dynamic", "--json"], True),
    (["compare", "--model", "static", "--json"], False),
    (["diagnose", "--max-steps", "0", "--json"], True),
    (["calc", "--json"], False),
])
def test_a_command_about_to_compile_the_dynamic_model_says_so_on_stderr(monkeypatch, capsys,
                                                                         args, announced):
    from brakecalc.synthetic import SAMPLE_RIG_DATA

    if args[0] in ("compare", "diagnose"):
        args = [*args, "--data", str(SAMPLE_RIG_DATA)]
    monkeypatch.setattr(compilation, "compilation_pending", lambda: True)
    assert main(args) == 0
    out, err = capsys.readouterr()
    json.loads(out)  # the message stays off stdout
    assert (compilation.COMPILE_MESSAGE in err) is announced


def test_no_message_when_the_kernels_are_in_the_cache(monkeypatch, capsys):
    monkeypatch.setattr(compilation, "compilation_pending", lambda: False)
    assert main(SIMULATE) == 0
    assert compilation.COMPILE_MESSAGE not in capsys.readouterr().err
