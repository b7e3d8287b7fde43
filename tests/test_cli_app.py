"""``brakecalc app``: the launcher finds the checkout's app and hands options to Streamlit."""

from brakecalc.cli import main
from brakecalc.cli.commands_app import app_script


def test_app_command_finds_the_app_of_the_checkout():
    assert app_script().name == "streamlit_app.py" and app_script().is_file()


def test_app_command_passes_options_through_and_sends_no_usage_statistics(monkeypatch):
    import subprocess

    seen = []

    class FakeServer:
        def __init__(self, command):
            seen.append(command)

        def wait(self):
            return 0

        def send_signal(self, signum):  # pragma: no cover - not signalled here
            pass

    monkeypatch.setattr(subprocess, "Popen", FakeServer)
    assert main(["app", "--port", "8601", "--server.headless", "true"]) == 0
    command = seen[-1]
    assert command[1:4] == ["-m", "streamlit", "run"]
    assert command[command.index("--server.port") + 1] == "8601"
    assert command[command.index("--server.headless") + 1] == "true"
    assert command[command.index("--browser.gatherUsageStats") + 1] == "false"
    # the user's own choice stands
    assert main(["app", "--browser.gatherUsageStats", "true"]) == 0
    assert seen[-1].count("--browser.gatherUsageStats") == 1
    assert seen[-1][seen[-1].index("--browser.gatherUsageStats") + 1] == "true"
