"""A real browser drives the app: upload a rig file, wait for the overlay and the metrics.

Run it with ``.venv/bin/python -m pytest -m browser tests/app/test_browser.py``. It needs Debian's
Chromium (``apt-get install chromium``; Playwright cannot download its own browser here). Without
it the test is skipped, except in CI (environment variable ``CI`` set), where it fails.
"""

import contextlib
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

APP = Path(__file__).resolve().parents[2] / "app" / "streamlit_app.py"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]
START_TIMEOUT_S = 60
PAGE_TIMEOUT_MS = 90_000


def chromium_or_skip() -> str:
    path = shutil.which("chromium")
    if path is None:
        message = ("Debian's chromium is not installed; install it with "
                   "`apt-get install chromium` to run the browser test")
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    return path


@contextlib.contextmanager
def open_page(url: str, height: int):
    """Headless Chromium on ``url`` (1400 px wide, ``height`` px tall); closed afterwards."""
    executable = chromium_or_skip()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=executable, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1400, "height": height})
            page.goto(url, timeout=PAGE_TIMEOUT_MS)
            yield page
        finally:
            browser.close()


def no_exception_and_screenshot(page, path: Path) -> None:
    """No Streamlit exception on the page; a full-page screenshot once the charts are drawn."""
    assert page.locator("[data-testid='stException']").count() == 0
    page.wait_for_timeout(1500)  # let the charts finish drawing for the screenshot
    page.screenshot(path=str(path), full_page=True)
    assert path.stat().st_size > 10_000
    print(f"screenshot: {path}")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_server(url: str, process: subprocess.Popen, log: Path) -> None:
    deadline = time.monotonic() + START_TIMEOUT_S
    while time.monotonic() < deadline:
        if process.poll() is not None:
            pytest.fail(f"the app exited with {process.returncode}:\n{log.read_text()}")
        try:
            with urllib.request.urlopen(f"{url}/_stcore/health", timeout=2) as response:
                if response.status == 200:
                    return
        except OSError:
            time.sleep(0.3)
    pytest.fail(f"the app did not answer within {START_TIMEOUT_S} s:\n{log.read_text()}")


@pytest.fixture
def app_url(tmp_path):
    port = free_port()
    log = tmp_path / "streamlit.log"
    with open(log, "w") as out:
        process = subprocess.Popen(
            [sys.executable, "-m", "streamlit", "run", str(APP), "--server.headless", "true",
             "--server.port", str(port), "--server.address", "127.0.0.1",
             "--browser.gatherUsageStats", "false", "--server.fileWatcherType", "none"],
            stdout=out, stderr=subprocess.STDOUT, cwd=APP.parent.parent)
        url = f"http://127.0.0.1:{port}"
        try:
            wait_for_server(url, process, log)
            yield url
        finally:
            process.terminate()
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


@pytest.mark.browser
def test_upload_a_rig_file_and_see_the_comparison(app_url, filled_template, tmp_path):
    from playwright.sync_api import expect

    with open_page(f"{app_url}/compare", 1800) as page:
        expect(page.get_by_text("Compare with measurement")).to_be_visible(
            timeout=PAGE_TIMEOUT_MS)
        page.locator("input[type=file]").first.set_input_files(str(filled_template))
        expect(page.get_by_text(f"Read {filled_template.name}")).to_be_visible(
            timeout=PAGE_TIMEOUT_MS)
        expect(page.locator(".js-plotly-plot").first).to_be_visible(timeout=PAGE_TIMEOUT_MS)
        expect(page.get_by_text("Errors by region")).to_be_visible(timeout=PAGE_TIMEOUT_MS)
        # the errors and the features as static tables, every cell whole
        expect(page.locator("[data-testid='stTable']").first).to_be_visible(
            timeout=PAGE_TIMEOUT_MS)
        expect(page.get_by_text("Download the report workbook (.xlsx)")).to_be_visible(
            timeout=PAGE_TIMEOUT_MS)
        # the workbook is written when the button is pressed
        with page.expect_download(timeout=PAGE_TIMEOUT_MS) as download:
            page.get_by_text("Download the report workbook (.xlsx)").click()
        report = tmp_path / "report.xlsx"
        download.value.save_as(report)
        import openpyxl

        assert "metrics" in {s.lower() for s in openpyxl.load_workbook(report).sheetnames}
        assert page.locator(".js-plotly-plot").count() >= 3
        no_exception_and_screenshot(page, tmp_path / "compare_page.png")


@pytest.mark.browser
def test_upload_a_rig_file_and_run_the_diagnosis(app_url, filled_template, tmp_path):
    from playwright.sync_api import expect

    with open_page(f"{app_url}/diagnose", 4000) as page:
        page.locator("input[type=file]").first.set_input_files(str(filled_template))
        expect(page.get_by_text(f"Read {filled_template.name}")).to_be_visible(
            timeout=PAGE_TIMEOUT_MS)
        # take entrained air out of the starting model, for the diagnosis to find it
        page.locator("[data-testid='stMultiSelect']").first.locator("input").click()
        page.get_by_role("option", name="residual_air").click()
        page.keyboard.press("Escape")
        run = page.get_by_role("button", name="Run diagnosis")
        expect(run).to_be_enabled(timeout=PAGE_TIMEOUT_MS)
        run.click()
        expect(page.get_by_text("Verdict.")).to_be_visible(timeout=PAGE_TIMEOUT_MS)
        expect(page.get_by_text("Step 1: + entrained air")).to_be_visible(
            timeout=PAGE_TIMEOUT_MS)
        expect(page.get_by_text("Download the result (.json)")).to_be_visible(
            timeout=PAGE_TIMEOUT_MS)
        expect(page.locator(".js-plotly-plot").nth(2)).to_be_visible(timeout=PAGE_TIMEOUT_MS)
        no_exception_and_screenshot(page, tmp_path / "diagnose_page.png")


@pytest.mark.browser
def test_run_the_validation_suite_on_one_study(app_url, tmp_path):
    from playwright.sync_api import expect

    with open_page(f"{app_url}/validation", 3000) as page:
        run = page.get_by_role("button", name="Run the validation suite")
        expect(run).to_be_visible(timeout=PAGE_TIMEOUT_MS)
        studies = page.locator("[data-testid='stMultiSelect']").first.locator("input")
        studies.click()
        studies.fill("air_valve_spring")  # the list is long: filter it
        page.get_by_role("option", name="air_valve_spring", exact=True).click()
        page.keyboard.press("Escape")
        run.click()
        expect(page.get_by_text("Counts per kind of thesis result")).to_be_visible(
            timeout=PAGE_TIMEOUT_MS)
        expect(page.get_by_text("air_valve_spring: Pedal travel against pedal force")) \
            .to_be_visible(timeout=PAGE_TIMEOUT_MS)
        expect(page.get_by_text("Download the report workbook (.xlsx)")).to_be_visible(
            timeout=PAGE_TIMEOUT_MS)
        assert page.locator(".js-plotly-plot").count() >= 3  # counts, curves, points
        no_exception_and_screenshot(page, tmp_path / "validation_page.png")
