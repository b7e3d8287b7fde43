"""The Validation page (AppTest): the thesis's values before a run, then one study run with
its counts, figures and downloads, and the result kept for the next session."""

import json
from pathlib import Path

from streamlit.testing.v1 import AppTest

PAGE = Path(__file__).resolve().parents[2] / "app" / "app_pages" / "validation.py"
TIMEOUT = 120
STUDY = "mc_seal_friction"


def page() -> AppTest:
    return AppTest.from_file(str(PAGE), default_timeout=TIMEOUT)


def choose(at: AppTest, study: str) -> AppTest:
    next(m for m in at.multiselect if m.label == "Studies (empty: all)").set_value([study])
    return at.run()


def test_before_a_run_the_page_shows_the_thesis_values_and_the_run_button():
    at = page().run()
    assert not at.exception and not at.error
    assert "Run the validation suite" in [b.label for b in at.button]
    table = at.dataframe[0].value
    assert len(table) == 158 and table["model value"].isna().all()
    assert {"thesis value", "unit", "pass band", "verdict"} <= set(table.columns)
    assert set(table["verdict"]) == {"not run", "not expressible"}


def test_a_run_shows_counts_the_study_figures_and_downloads_and_is_kept():
    at = choose(page().run(), STUDY)
    next(b for b in at.button if b.label == "Run the validation suite").click().run()
    assert not at.exception, at.exception
    assert not at.error, [e.value for e in at.error]
    metrics = {m.label: m.value for m in at.metric}
    assert {"Measured within ±10 %", "Trends right / wrong", "AMESim studies reproduced",
            "Studies not expressible", "Wall time [s]"} <= set(metrics)
    assert metrics["Studies not expressible"] == "0 / 1"
    charts = at.get("plotly_chart")
    assert len(charts) >= 2  # the counts, and the study's figures
    titles = [json.loads(c.proto.spec)["layout"]["title"]["text"] for c in charts]
    assert any(t.startswith(f"{STUDY}:") for t in titles)
    axes = [json.loads(c.proto.spec)["layout"]["yaxis"]["title"]["text"] for c in charts]
    assert all("[" in a and a.endswith("]") for a in axes)  # units on every axis
    rows = at.dataframe[-1].value
    assert len(rows) == 7 and rows["model value"].notna().all()
    labels = {d.proto.label for d in at.get("download_button")}
    assert {"Download the report workbook (.xlsx)", "Download the result (.json)"} <= labels

    again = choose(page().run(), STUDY)  # a new session: the kept result, no run
    assert not again.exception
    assert {m.label for m in again.metric} >= {"Measured within ±10 %"}
    assert not again.info
