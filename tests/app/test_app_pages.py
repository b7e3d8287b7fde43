"""Every page of the app runs without an exception and shows its key widgets (AppTest)."""

from pathlib import Path

import pytest
from streamlit.testing.v1 import AppTest

APP = Path(__file__).resolve().parents[2] / "app" / "streamlit_app.py"
PAGES = APP.parent / "app_pages"

TIMEOUT = 120


def page(name: str) -> AppTest:
    return AppTest.from_file(str(PAGES / f"{name}.py"), default_timeout=TIMEOUT)


def labels(elements):
    return [e.label for e in elements]


def test_router_opens_on_the_design_page_with_the_default_vehicle():
    at = AppTest.from_file(str(APP), default_timeout=TIMEOUT).run()
    assert not at.exception
    assert at.title[0].value == "Design"
    assert "thesis car" in at.session_state["params"].name


def test_design_page():
    at = page("design").run()
    assert not at.exception
    assert "bore [mm]" in labels(at.number_input)
    assert "Apply master cylinder values" in labels(at.button)
    assert "Knee point pressure [bar]" in labels(at.metric)
    assert len(at.get("plotly_chart")) == 5  # four characteristics and the volume budget
    assert len(at.dataframe) >= 1  # the checks
    assert {"Save parameters as .json", "Save parameters as .xlsx"} <= set(
        e.proto.label for e in at.get("download_button"))


def test_design_page_shows_a_validation_error_in_plain_words():
    at = page("design").run()
    next(n for n in at.number_input if n.label == "bore [mm]").set_value(100.0)
    next(b for b in at.button if b.label == "Apply master cylinder values").click().run()
    assert not at.exception
    assert any("master_cylinder.bore" in e.value and "10 … 40 mm" in e.value for e in at.error)
    assert at.session_state["params"].master_cylinder.bore == pytest.approx(20.64)  # unchanged


def test_design_page_applies_a_valid_value():
    at = page("design").run()
    next(n for n in at.number_input if n.label == "bore [mm]").set_value(22.0)
    next(b for b in at.button if b.label == "Apply master cylinder values").click().run()
    assert not at.exception and not at.error
    assert at.session_state["params"].master_cylinder.bore == 22.0


def test_simulate_page():
    at = page("simulate").run()
    assert not at.exception and not at.error
    assert "Configuration" in labels(at.selectbox) and "Input profile" in labels(at.radio)
    assert len(at.get("plotly_chart")) >= 4  # time series, two loops, the two-set overlays
    assert "Parameter to change" in labels(at.selectbox)


def test_compare_page_waits_for_data():
    at = page("compare").run()
    assert not at.exception
    assert "Use the sample data" in labels(at.button)
    assert any("sample" in i.value for i in at.info)


def _assert_comparison_shown(at):
    assert not at.exception, at.exception
    assert not at.error, [e.value for e in at.error]
    assert len(at.get("plotly_chart")) >= 3  # two overlays and the metrics chart
    metric_tables = [d for d in at.dataframe if "rmse" in d.value.columns]
    assert metric_tables and len(metric_tables[0].value) > 0
    assert "pressure_primary_bar" in set(metric_tables[0].value["channel"])


def test_compare_page_with_the_sample_button():
    at = page("compare").run()
    next(b for b in at.button if b.label == "Use the sample data").click().run()
    _assert_comparison_shown(at)


def test_compare_page_with_a_filled_template(filled_template):
    at = page("compare")
    at.session_state["compare_path"] = str(filled_template)  # AppTest cannot upload files
    at.run()
    _assert_comparison_shown(at)
    assert "Apply the mapping" in labels(at.button)


def test_compare_page_column_mapping_takes_up_an_unrecognised_column(tmp_path, filled_template):
    from brakecalc.fileio.rigdata import read_rig_data

    data = read_rig_data(filled_template).data
    odd = tmp_path / "odd.csv"
    # the primary pressure under a header the reader does not know, in psi
    data.assign(**{"Kanal 3 [psi]": data["pressure_primary_bar"] * 14.503774}).drop(
        columns=[c for c in data.columns if c.startswith("pressure_")]).to_csv(odd, index=False)
    at = page("compare")
    at.session_state["compare_path"] = str(odd)
    at.run()
    assert any("no recognisable pressure column" in e.value for e in at.error)
    at.session_state["mapping"] = {"Kanal 3 [psi]": "pressure_primary_bar"}
    at.run()
    _assert_comparison_shown(at)


def test_compare_page_reports_a_bad_file_and_keeps_working(tmp_path):
    bad = tmp_path / "notes.csv"
    bad.write_text("just some notes\nnothing here\n")
    at = page("compare")
    at.session_state["compare_path"] = str(bad)
    at.run()
    assert not at.exception
    assert any("no header row" in e.value for e in at.error)
    next(b for b in at.button if b.label == "Use the sample data").click().run()
    _assert_comparison_shown(at)


def test_diagnose_page():
    at = page("diagnose").run()
    assert not at.exception
    assert any("coming" in i.value for i in at.info)
    assert len(at.dataframe[0].value) == 10  # the ten effects of the catalogue
