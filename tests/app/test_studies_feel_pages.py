"""The Studies and Pedal-feel pages run, show their results and offer downloads (AppTest)."""

from pathlib import Path

import pytest
from streamlit.testing.v1 import AppTest

PAGES = Path(__file__).resolve().parents[2] / "app" / "app_pages"
TIMEOUT = 180


def page(name):
    return AppTest.from_file(str(PAGES / f"{name}.py"), default_timeout=TIMEOUT)


def _button(at, label):
    return next(b for b in at.button if b.label == label)


def test_studies_page_waits_then_runs_a_static_monte_carlo():
    at = page("studies").run()
    assert not at.exception
    assert any("run the study" in i.value for i in at.info)
    next(s for s in at.selectbox if s.label == "Kind").set_value("monte_carlo")
    next(n for n in at.number_input if n.label.startswith("Samples")).set_value(300)
    at.run()
    _button(at, "Run the study").click().run()
    assert not at.exception, at.exception
    assert not at.error, [e.value for e in at.error]
    result = at.session_state["study_result"]
    assert len(result.to_frame()) == 300 and result.backend == "local"
    assert [m.value for m in at.metric][0] == "300"
    assert len(at.get("plotly_chart")) >= 3  # histogram, scatter, parallel coordinates
    labels = {e.proto.label for e in at.get("download_button")}
    assert {"Download the runs (.csv)", "Download the runs (.parquet)"} <= labels
    stats = next(d for d in at.dataframe if "meets its limit [%]" in d.value.columns)
    row = stats.value.set_index("output").loc["deceleration_mps2_at_500N"]
    assert row["meets its limit [%]"] == pytest.approx(100.0)  # 9.8 m/s² ≥ 6.43 everywhere


def test_studies_page_sensitivity_draws_the_tornado():
    at = page("studies").run()
    next(s for s in at.selectbox if s.label == "Kind").set_value("sensitivity")
    at.run()
    _button(at, "Run the study").click().run()
    assert not at.exception and not at.error
    result = at.session_state["study_result"]
    assert result.spec.kind == "sensitivity" and len(result.to_frame()) == 1 + 2 * 3
    # a tornado per output besides histogram, scatter and parallel coordinates
    assert len(at.get("plotly_chart")) >= 3 + len(result.spec.outputs)


def test_studies_page_shows_a_bad_range_in_plain_words():
    at = page("studies").run()
    # the MC efficiency is 1 at most: the default ±10 % range around 1 leaves its range
    next(m for m in at.multiselect if m.label == "Parameters to vary").set_value(
        ["master_cylinder.efficiency"]).run()
    _button(at, "Run the study").click().run()
    assert not at.exception
    assert any("master_cylinder.efficiency" in e.value and "allowed range" in e.value
               for e in at.error), [e.value for e in at.error]


@pytest.mark.parametrize("source", ["static", "dynamic"])
def test_feel_page(source):
    at = page("feel").run()
    if source == "static":
        next(r for r in at.radio if r.label == "Model").set_value("static").run()
    assert not at.exception and not at.error
    index = next(m for m in at.metric if m.label == "Brake Feel Index [points]").value
    assert (index == "—") if source == "static" else 80.0 < float(index) <= 100.0
    assert len(at.get("plotly_chart")) == 3  # three-quadrant, index, force-travel
    assert "Download the report (.html, works offline)" in {
        e.proto.label for e in at.get("download_button")}
