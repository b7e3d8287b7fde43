"""``brakecalc app``: the Streamlit web app of the checkout brakecalc is installed from."""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import click

from brakecalc.errors import BrakecalcError


def app_script() -> Path:
    """``app/streamlit_app.py`` of the repository checkout brakecalc is installed from."""
    package = Path(__file__).resolve().parents[1]
    script = package.parent / "app" / "streamlit_app.py"
    if not script.is_file():
        raise BrakecalcError(
            f"the web app is not installed with this copy of brakecalc (looked for {script}); "
            "the app lives in the repository checkout: install brakecalc from it with "
            "`pip install -e .` and run `brakecalc app` again, or run "
            "`streamlit run app/streamlit_app.py` in the checkout")
    return script


@click.command("app", context_settings={"ignore_unknown_options": True,
                                        "allow_extra_args": True})
@click.option("--port", type=click.IntRange(1, 65535), default=None,
              help="Port to serve on (Streamlit's default is 8501).")
@click.pass_context
def app(ctx, port):
    """Open the brakecalc web app (Streamlit options such as --server.headless true pass through)."""
    script = app_script()
    command = [sys.executable, "-m", "streamlit", "run", str(script)]
    if port is not None:
        command += ["--server.port", str(port)]
    command += list(ctx.args)
    if not any(a.startswith("--browser.gatherUsageStats") for a in ctx.args):
        # an engineering tool sends nothing home unless the user asks it to
        command += ["--browser.gatherUsageStats", "false"]
    server = subprocess.Popen(command)

    def stop(signum, _frame):  # a terminated `brakecalc app` takes its server with it
        server.send_signal(signum)

    previous = {sig: signal.signal(sig, stop) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        returncode = server.wait()
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if returncode not in (0, -signal.SIGINT, -signal.SIGTERM, 130):
        raise click.exceptions.Exit(returncode)
