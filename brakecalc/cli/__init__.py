"""The ``brakecalc`` terminal command: a thin layer over the core package.

Each sub-command lives in a module of this package and is listed in :data:`COMMANDS` with its
one-line help. A module is imported only when its command runs or shows its own ``--help``, and
imports the core package inside the command, so that ``brakecalc --help`` needs click alone and
``brakecalc calc`` does not load the dynamic model. Every
:class:`~brakecalc.errors.BrakecalcError` is printed as a plain message on stderr with exit
code 2; no traceback reaches the user.
"""

from __future__ import annotations

import importlib
import sys

import click

from brakecalc import __version__
from brakecalc.errors import BrakecalcError

EXIT_USER_ERROR = 2
#: exit code of a failure that is brakecalc's own (sysexits.h EX_SOFTWARE)
EXIT_INTERNAL_ERROR = 70
#: set to 1 to see the traceback of an unexpected failure
DEBUG_VARIABLE = "BRAKECALC_DEBUG"

#: sub-command → ("module:attribute" of its click command, the line ``brakecalc --help`` shows
#: for it: the first sentence of the command's docstring, which a test holds them to)
COMMANDS = {
    "calc": ("brakecalc.cli.commands_static:calc",
             "Static characteristic and design/regulation checks (default: the thesis car)."),
    "params": ("brakecalc.cli.commands_static:params_cmd",
               "Write the default parameter set (or the one given with --params) to a file."),
    "template": ("brakecalc.cli.commands_static:template",
                 "Write the parameter workbook and the rig-data workbook templates."),
    "effects": ("brakecalc.cli.commands_dynamic:effects",
                "List the physical effects the models can switch off (--without)."),
    "simulate": ("brakecalc.cli.commands_dynamic:simulate",
                 "Simulate a pedal apply-hold-release with the dynamic model."),
    "compare": ("brakecalc.cli.commands_compare:compare",
                "Compare the static and dynamic models with a rig record."),
    "calibrate": ("brakecalc.cli.commands_calibrate:calibrate",
                  "Fit the base parameters within their tolerances and the sensor terms to a "
                  "rig record."),
    "diagnose": ("brakecalc.cli.commands_diagnose:diagnose",
                 "Find the catalogue effect the model is missing to explain a rig record."),
    "feel": ("brakecalc.cli.commands_feel:feel",
             "Pedal-feel report: forces and travels at 0.3/0.5/0.8 g, response time, "
             "hysteresis, Brake Feel Index and the three-quadrant diagram."),
    "stop": ("brakecalc.cli.commands_stop:stop",
             "Vehicle stop from a speed: stopping distance, MFDD and build-up time of the "
             "dynamic model's deceleration, with the UN R13-H checks."),
    "study": ("brakecalc.cli.commands_study:study",
              "Run a design study (sweep, Monte Carlo, LHS or sensitivity) over the static or "
              "dynamic model, on the local cores or a Dask cluster."),
    "disc-law": ("brakecalc.cli.commands_disc:disc_law",
                 "Fit the reaction disc's force-deformation law to a table (Excel or CSV)."),
    "validate": ("brakecalc.cli.commands_validate:validate",
                 "Run the thesis validation suite and print each result against the model, and "
                 "the counts."),
    "app": ("brakecalc.cli.commands_app:app",
            "Open the brakecalc web app (Streamlit options such as --server.headless true pass "
            "through)."),
}


class LazyGroup(click.Group):
    """A click group that imports a sub-command's module when the sub-command is first asked
    for, and lists the sub-commands with their help lines from :data:`COMMANDS`."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(COMMANDS)

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        if cmd_name not in self.commands and cmd_name in COMMANDS:
            module, attribute = COMMANDS[cmd_name][0].split(":")
            self.add_command(getattr(importlib.import_module(module), attribute), cmd_name)
        return self.commands.get(cmd_name)

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        limit = formatter.width - 6 - max(len(name) for name in COMMANDS)
        # a bare command shortens its help line exactly as the real one would
        rows = [(name, click.Command(name, help=COMMANDS[name][1]).get_short_help_str(limit))
                for name in self.list_commands(ctx)]
        with formatter.section("Commands"):
            formatter.write_dl(rows)


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="brakecalc")
def cli() -> None:
    """Size a passenger-car hydraulic brake system and predict its pedal feel."""


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the process exit code."""
    try:
        cli.main(args=argv, prog_name="brakecalc", standalone_mode=False)
    except BrakecalcError as exc:
        click.echo(f"error: {exc}", err=True)
        return EXIT_USER_ERROR
    except click.exceptions.Abort:
        click.echo("aborted", err=True)
        return 1
    except click.ClickException as exc:
        exc.show()
        return exc.exit_code
    except click.exceptions.Exit as exc:
        return exc.exit_code
    except OSError as exc:
        click.echo(f"error: {exc.strerror or exc} ({exc.filename or ''})", err=True)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        click.echo("interrupted", err=True)
        return 130
    except Exception as exc:  # a bug of brakecalc's: one message, the traceback on request
        import os

        if os.environ.get(DEBUG_VARIABLE, "") not in ("", "0"):
            raise
        click.echo(f"error: something unexpected went wrong ({type(exc).__name__}: {exc}); "
                   f"this is a fault in brakecalc, not in your input — please report it with "
                   f"the command you ran (set {DEBUG_VARIABLE}=1 to see the traceback)", err=True)
        return EXIT_INTERNAL_ERROR
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
