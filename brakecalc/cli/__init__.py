"""The ``brakecalc`` terminal command: a thin layer over the core package.

Each sub-command lives in its own module of this package and is registered
below. Every :class:`~brakecalc.errors.BrakecalcError` is printed as a plain
message on stderr with exit code 2; no traceback reaches the user.
"""

from __future__ import annotations

import sys

import click

from brakecalc import __version__
from brakecalc.errors import BrakecalcError

EXIT_USER_ERROR = 2


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="brakecalc")
def cli() -> None:
    """Size a passenger-car hydraulic brake system and predict its pedal feel."""


def _register() -> None:
    from brakecalc.cli import (commands_app, commands_compare, commands_diagnose,
                               commands_dynamic, commands_static)

    for module in (commands_static, commands_dynamic, commands_compare, commands_diagnose,
                   commands_app):
        for command in module.COMMANDS:
            cli.add_command(command)


_register()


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
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
