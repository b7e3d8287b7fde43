"""Every page of the app runs without an exception and shows its key widgets (AppTest)."""

import dataclasses
import json
from pathlib import Path

import pytest
from streamlit.testing.v1 import AppTest

from brakecalc.diagnose import Removal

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
    (checks,) = [t.value for t in at.table]  # a static table: its sentences wrap, never cut
    assert "Service brake, type-0 test: MFDD with ≤ 500 N pedal force" in set(checks["check"])
    assert set(checks["result"]) <= {"PASS", "FAIL", "n/a"}
    assert "None" not in set(checks["margin"])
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


def test_design_page_names_an_edited_set_as_edited():
    at = page("design").run()
    next(n for n in at.number_input if n.label == "bore [mm]").set_value(25.4)
    next(b for b in at.button if b.label == "Apply master cylinder values").click().run()
    assert not at.exception and not at.error
    edited = at.session_state["params"]
    assert edited.master_cylinder.bore == 25.4
    assert edited.name == "Honda Accord 1.8 diesel, edited"  # not "(thesis car)" any more
    assert "Honda Accord 1.8 diesel, edited" in at.caption[0].value
    help_text = next(n for n in at.number_input if n.label == "bore [mm]").help
    assert help_text.startswith("Master cylinder bore. Allowed")  # no "13/16 in" as its meaning
    # the name field follows: applying vehicle values later keeps the new name
    assert at.text_input[0].value == "Honda Accord 1.8 diesel, edited"
    next(n for n in at.number_input if n.label == "wheelbase [mm]").set_value(2800.0)
    next(b for b in at.button if b.label == "Apply vehicle values").click().run()
    assert not at.exception and not at.error
    assert at.session_state["params"].vehicle.wheelbase == 2800.0  # engineering units, mm
    assert at.session_state["params"].name == "Honda Accord 1.8 diesel, edited"
    # nothing changed: said so under the form
    next(b for b in at.button if b.label == "Apply vehicle values").click().run()
    assert any(i.value == "Nothing changed." for i in at.info)


def test_design_page_marks_the_characteristics():
    at = page("design").run()
    figures = _figures(at)
    pressure_force = figures[0]
    assert {"knee point", "0.9 g"} <= {t.get("name") for t in pressure_force["data"]}
    shapes = pressure_force["layout"].get("shapes", [])
    assert any(s.get("x0") == 500.0 for s in shapes)  # the R13-H pedal force


def test_simulate_page_fields_follow_the_input_profile():
    at = page("simulate").run()
    assert "Peak pedal force [N]" in labels(at.number_input)
    next(r for r in at.radio if r.label == "Input profile").set_value(
        "Travel ramp (brake robot)").run()
    assert not at.exception and not at.error
    shown = labels(at.number_input)
    assert {"Peak pedal travel [mm]", "Pedal speed [mm/s]"} <= set(shown)
    assert "Peak pedal force [N]" not in shown  # without pressing Simulate
    # the changed set's value: 0.8 × 6.4 without float noise
    value = next(n for n in at.number_input if n.label.startswith("New value"))
    assert value.value == 5.12 and repr(value.value) == "5.12"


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
    # the errors of the chosen channel as a pivot: regions in words, units in the columns
    # (static tables: every cell whole)
    metric_tables = [t.value for t in at.table
                     if any("RMS error [bar]" in c for c in t.value.columns)]
    assert metric_tables and "overall" in set(metric_tables[0].index)
    assert "threshold and jump-in" in set(metric_tables[0].index)
    features = next(t.value for t in at.table if "extracted as" in t.value.columns)
    assert "threshold force [N]" in set(features.index)
    shown = features.drop(columns=["extracted as"]).to_numpy().ravel()
    assert "None" not in set(shown)
    # about three significant digits: 244, 31.5, 0.467 (not 244.4909, 31.518432)
    assert all(len(v.lstrip("-").replace(".", "").lstrip("0")) <= 3 for v in shown
               if "." in v)  # (2924 bar·N stays a whole number)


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


def _button(at, label):
    return next(b for b in at.button if b.label == label)


def _figures(at) -> list[dict]:
    return [json.loads(chart.proto.spec) for chart in at.get("plotly_chart")]


def test_diagnose_page_waits_for_data():
    at = page("diagnose").run()
    assert not at.exception
    assert "Use the sample data" in labels(at.button)
    assert len(at.file_uploader) == 1
    assert any("sample" in i.value for i in at.info)


def test_diagnose_page_with_the_sample_does_not_run_before_the_button():
    at = page("diagnose").run()
    _button(at, "Use the sample data").click().run()
    assert not at.exception and not at.error
    assert {"Run diagnosis", "Use the sample data"} <= set(labels(at.button))
    assert "Max steps" in labels(at.number_input)
    assert {"Effects to remove from the starting model",
            "Search only these effects (empty: all not in the model)"} <= set(labels(at.multiselect))
    assert "Configuration of the record" in labels(at.selectbox)
    # every effect but pedal friction (out of the default model) is in it: that one is searched
    assert not any("nothing to search" in i.value for i in at.info)
    assert any("pedal friction" in o.lower() for o in at.multiselect(key="diagnose_candidates").options)
    assert "diagnosis" not in at.session_state
    assert not at.get("plotly_chart")


def test_diagnose_page_runs_the_diagnosis_on_the_sample():
    at = page("diagnose").run()
    _button(at, "Use the sample data").click().run()
    at.multiselect(key="diagnose_without").set_value(["residual_air"])
    next(n for n in at.number_input if n.label == "Max steps").set_value(1)
    _button(at.run(), "Run diagnosis").click().run(timeout=60)
    assert not at.exception, at.exception
    assert not at.error, [e.value for e in at.error]

    # progress: a finished status box with one line per candidate fitted
    assert at.status and "Diagnosis done" in at.status[0].label
    assert any("fitting residual_air" in m.value for m in at.status[0].markdown)

    # the verdict names the effect taken out of the model
    verdicts = [b.value for b in [*at.success, *at.warning] if "Verdict" in b.value]
    assert verdicts and "entrained air" in verdicts[0]

    # where the starting model disagrees: score and RMSE with units, overall and per region
    table = next(d.value for d in at.dataframe if "score [-]" in d.value.columns)
    assert "RMSE primary pressure [bar]" in table.columns
    assert {"overall", "below 10 bar", "release"} <= set(table["region"])
    # the sample has no hold: no row of None, a caption says so
    assert "hold" not in set(table["region"]) and not table.isna().any().any()
    assert any("no samples in: hold" in c.value for c in at.caption)

    # the step: fitted parameter with its stderr and unit, error before and after
    fitted = next(d.value for d in at.dataframe if "± stderr" in d.value.columns)
    assert fitted["parameter"].iloc[0] == "fluid.entrained_air" and fitted["unit"].iloc[0] == "cm³"
    assert 0 < fitted["± stderr"].iloc[0] < fitted["value"].iloc[0]
    change = next(d.value for d in at.dataframe if "score after [-]" in d.value.columns
                  and "region" in d.value.columns)
    overall = change[change["region"] == "overall"].iloc[0]
    assert overall["score after [-]"] < overall["score before [-]"]

    # the gap shrink: two overlays and the score bars, axes with units
    figures = _figures(at)
    assert len(figures) == 3
    names = [t["name"] for t in figures[0]["data"]]
    assert names == ["measured", "original model", "step 1: +residual_air"]
    assert figures[0]["layout"]["xaxis"]["title"]["text"] == "Pedal travel [mm]"
    assert figures[1]["layout"]["xaxis"]["title"]["text"] == "Time [s]"
    assert "[bar]" in figures[0]["layout"]["yaxis"]["title"]["text"]
    assert figures[2]["layout"]["barmode"] == "group"
    assert [t["name"] for t in figures[2]["data"]] == ["original model", "step 1: +residual_air"]

    assert {"Download the report workbook (.xlsx)", "Download the result (.json)"} <= set(
        e.proto.label for e in at.get("download_button"))

    # a rerun shows the result kept in the session, without running the diagnosis again
    kept = at.session_state["diagnosis"]["result"]
    at.selectbox(key="diagnose_channel").set_value("pedal_force_N").run()
    assert not at.exception
    assert at.session_state["diagnosis"]["result"] is kept
    assert not at.status  # no progress box: nothing was recomputed
    assert "[N]" in _figures(at)[0]["layout"]["yaxis"]["title"]["text"]

    # changed settings: the old result stays, with a note that it is out of date
    next(n for n in at.number_input if n.label == "Max steps").set_value(2).run()
    assert any("changed since this diagnosis" in w.value for w in at.warning)
    assert at.session_state["diagnosis"]["result"] is kept


    # what an ambiguous step, a parameter at its bound and a backward-pass removal look like
    step = kept.steps[0]
    step.alternatives, step.separate_by = ["pad_clearance"], "data from 0-5 bar at fine resolution"
    path, fitted = next(iter(step.parameters.items()))
    step.parameters[path] = dataclasses.replace(fitted, at_bound=True)
    kept.removed = [Removal("residual_air", 1, 2.5)]
    at.run()
    assert not at.exception
    assert any("Ambiguous between `residual_air`, `pad_clearance`" in w.value
               and "Data from 0-5 bar at fine resolution would separate them" in w.value
               for w in at.warning)
    fitted = next(d.value for d in at.dataframe if "± stderr" in d.value.columns)
    assert fitted["at a fit bound"].iloc[0].startswith("yes")
    removed = next(d.value for d in at.dataframe if "after step" in d.value.columns)
    assert removed["effect"].iloc[0].startswith("residual_air")
    assert [t["name"] for t in _figures(at)[2]["data"]][-1] == "final model"


def test_diagnose_page_reports_a_bad_upload_and_keeps_working(filled_template):
    at = page("diagnose").run()
    at.file_uploader[0].set_value(("notes.csv", b"just some notes\nnothing here\n", "text/csv"))
    at.run()
    assert not at.exception
    assert any("notes.csv could not be read" in e.value and "no header row" in e.value
               for e in at.error)
    at.file_uploader[0].set_value((filled_template.name, filled_template.read_bytes(),
                                   "application/octet-stream"))
    at.run()
    assert not at.exception and not at.error
    assert any(f"Read **{filled_template.name}**" in s.value for s in at.success)
    assert "Run diagnosis" in labels(at.button)


def test_diagnose_page_reports_a_record_the_diagnosis_cannot_use(tmp_path):
    short = tmp_path / "short.csv"
    short.write_text("time_s,pedal_force_N,pressure_primary_bar\n"
                     + "".join(f"{0.01 * i},{10 * i},{i}\n" for i in range(5)))
    at = page("diagnose")
    at.session_state["diagnose_path"] = str(short)
    # a result of an earlier run, which a failed run must not leave on the screen
    at.session_state["diagnosis"] = {"key": "earlier", "file": "earlier.csv", "result": None,
                                     "report": None, "json": "{}"}
    at.run()
    at.multiselect(key="diagnose_without").set_value(["pad_clearance"])
    _button(at.run(), "Run diagnosis").click().run()
    assert not at.exception
    assert any("could not run" in e.value and "needs at least 20" in e.value for e in at.error)
    assert "diagnosis" not in at.session_state
    assert not any("Diagnosis of" in h.value for h in at.header)
    _button(at, "Use the sample data").click().run()  # the page keeps working
    assert not at.exception and "Run diagnosis" in labels(at.button)


# --- failures are error boxes, never tracebacks -------------------------------------------


def _no_traceback(at):
    assert not at.exception, at.exception
    shown = [e.value for e in [*at.error, *at.warning, *at.info, *at.markdown, *at.caption]]
    assert not any("Traceback" in text or 'File "' in text for text in shown)


def test_an_unexpected_failure_reading_a_record_is_an_error_box_and_logged(tmp_path, monkeypatch,
                                                                           caplog):
    import logging

    import rig_input

    def broken(*args, **kwargs):
        raise ValueError("Exceeds the limit (4300 digits) for integer string conversion")

    monkeypatch.setattr(rig_input, "read_rig_data", broken)
    record = tmp_path / "odd_record.csv"
    record.write_text("time_s,P1\n0,1\n1,2\n")
    at = page("compare")
    at.session_state["compare_path"] = str(record)
    with caplog.at_level(logging.ERROR, logger="brakecalc.app"):
        at.run()
    _no_traceback(at)
    (box,) = [e.value for e in at.error]
    assert box.startswith("odd_record.csv could not be read: something unexpected went wrong "
                          "while reading odd_record.csv (ValueError)")
    reference = box.split("reference ")[1].split(";")[0]
    (logged,) = [r for r in caplog.records if r.name == "brakecalc.app"]
    assert reference in logged.getMessage() and logged.exc_info[0] is ValueError


@pytest.mark.parametrize("content, message", [
    ('{"parameters": ' + "[" * 100_000 + "]" * 100_000 + "}", "nested far too deeply"),
    ('{"parameters": {"master_cylinder": {"bore": ' + "9" * 5000 + "}}}",
     "a number of 5000 digits"),
    ('{"parameters": {"master_cylinder": {"bore": 22.0, "bore": 20.0}}}',
     "the key 'bore' is given more than once"),
])
def test_a_hostile_parameter_upload_is_refused_in_plain_words(content, message):
    at = page("design").run()
    at.file_uploader(key="params_upload").set_value(("hostile.json", content.encode(),
                                                     "application/json"))
    at.run()
    _no_traceback(at)
    assert any(e.value.startswith("hostile.json could not be used: ") and message in e.value
               for e in at.error)
    assert at.session_state["params"].master_cylinder.bore == pytest.approx(20.64)  # unchanged


def test_an_unexpected_failure_on_the_design_page_is_an_error_box(monkeypatch):
    from brakecalc.fileio import params_io

    def broken(path):
        raise RecursionError("maximum recursion depth exceeded")

    monkeypatch.setattr(params_io, "read_params", broken)
    at = page("design").run()
    at.file_uploader(key="params_upload").set_value(("p.json", b"{}", "application/json"))
    at.run()
    _no_traceback(at)
    assert any("p.json could not be used: something unexpected went wrong while reading p.json "
               "(RecursionError)" in e.value for e in at.error)


def test_a_hostile_record_upload_is_refused_in_plain_words():
    at = page("compare").run()
    rows = "time_s,pedal_force_N,pressure_primary_bar\n" + "".join(
        f"{0.01 * i},{10 * i},{1e30 if i == 7 else i}\n" for i in range(20))
    at.file_uploader(key="rig_upload").set_value(("spike.csv", rows.encode(), "text/csv"))
    at.run()
    _no_traceback(at)
    assert any("spike.csv could not be read" in e.value and "line 9, column 3 = 1e+30 bar" in e.value
               for e in at.error)


def test_a_brakecalc_simulation_export_opens_cleanly(tmp_path):
    from brakecalc.cli.commands_dynamic import write_simulation
    from brakecalc.dynamic import quasi_static
    from brakecalc.dynamic.inputs import force_ramp
    from brakecalc.params import default

    result = quasi_static(default(), "full", force_ramp(150.0, 300.0, 0.2), rate_hz=200.0)
    export = write_simulation(result, default(), tmp_path / "run.xlsx")
    at = page("compare")
    at.session_state["compare_path"] = str(export)
    at.run()
    _assert_comparison_shown(at)
    assert not any("Columns not read" in w.value for w in at.warning)
    (expander,) = [e for e in at.expander if e.label.startswith("Column mapping")]
    assert expander.label == "Column mapping"  # not "please check"
    assert len(at.selectbox(key="mapping_time_s").options) > 1
    assert not [s for s in at.selectbox if s.key and s.key.startswith("mapping_primary_seal")]
    assert any("Model states of a brakecalc simulation" in c.value and "primary_seal_state" in c.value
               for c in at.caption)


def test_diagnose_page_calibrates_first_with_editable_tolerances():
    at = page("diagnose").run()
    _button(at, "Use the sample data").click().run()
    at.multiselect(key="diagnose_without").set_value(["residual_air"])
    next(n for n in at.number_input if n.label == "Max steps").set_value(1)
    assert "Drive the model with" in labels(at.selectbox)
    at.checkbox(key="diagnose_calibrate").check().run()
    assert not at.exception
    editor = at.session_state["diagnose_tolerances"]  # the data editor's state is there
    assert editor is not None
    _button(at, "Run diagnosis").click().run(timeout=240)
    assert not at.exception, at.exception
    assert not at.error, [e.value for e in at.error]
    result = at.session_state["diagnosis"]["result"]
    assert result.calibration is not None
    assert any(s.value == "Calibration" for s in at.subheader)
    sensors = next(d.value for d in at.dataframe if "gain [-]" in d.value.columns)
    assert {"offset", "unit", "delay [ms]"} <= set(sensors.columns)
    assert "bar" in set(sensors["unit"])
    assert any("calibration:" in m.value for m in at.status[0].markdown)
