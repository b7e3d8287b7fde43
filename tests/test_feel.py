"""The Brake Feel Index, the pedal-feel report and brakecalc feel."""

import json
import re

import numpy as np
import pandas as pd
import pytest

from brakecalc.cli import main
from brakecalc.errors import ParameterError
from brakecalc.feel import BFI_ITEMS, INCH, LBF, FeelTargets, brake_feel_index, feel_report
from brakecalc.params import default
from brakecalc.plots import three_quadrant

ON_TARGET = {"threshold_force_N": 22.0, "pedal_force_at_0_3g_N": 51.0,
             "pedal_travel_at_0_3g_mm": 33.0, "pedal_force_at_0_5g_N": 78.0,
             "pedal_travel_at_0_5g_mm": 39.0, "pedal_force_at_0_8g_N": 117.0,
             "response_time_s": 0.035}  # the default targets


def test_the_weights_are_table_a1_and_add_up_to_100():
    weights = {i.id: i.weight for i in BFI_ITEMS}
    assert weights == {"preload_force": 5, "low_decel_force": 5, "low_decel_travel": 20,
                       "moderate_decel_force": 10, "moderate_decel_travel": 10,
                       "high_decel_force": 20, "response_time": 30}
    assert sum(weights.values()) == 100


def test_index_by_hand():
    t = FeelTargets()
    assert ON_TARGET == {"threshold_force_N": t.preload_force_N,
                         "pedal_force_at_0_3g_N": t.low_decel_force_N,
                         "pedal_travel_at_0_3g_mm": t.low_decel_travel_mm,
                         "pedal_force_at_0_5g_N": t.moderate_decel_force_N,
                         "pedal_travel_at_0_5g_mm": t.moderate_decel_travel_mm,
                         "pedal_force_at_0_8g_N": t.high_decel_force_N,
                         "response_time_s": t.response_time_s}
    assert brake_feel_index(ON_TARGET)["index"] == pytest.approx(100.0)
    # below a target costs nothing
    assert brake_feel_index({**ON_TARGET, "pedal_force_at_0_8g_N": 90.0})["index"] == 100.0
    worse = {**ON_TARGET,
             "threshold_force_N": 22.0 + 2 * LBF,       # 2 lb over: 5 − 2 × 1.5 = 2
             "pedal_travel_at_0_5g_mm": 39.0 + INCH,    # 1 in over, 1 point per 2 in: 9.5
             "response_time_s": 0.035 + 0.04,           # 4 × 0.01 s over: 30 − 6 = 24
             "pedal_force_at_0_8g_N": 117.0 + 30 * LBF}  # 30 lb over 20 points: 0, not −10
    bfi = brake_feel_index(worse)
    scores = {i["id"]: i["score"] for i in bfi["items"]}
    assert scores["preload_force"] == pytest.approx(2.0)
    assert scores["moderate_decel_travel"] == pytest.approx(9.5)
    assert scores["response_time"] == pytest.approx(24.0)
    assert scores["high_decel_force"] == 0.0
    assert bfi["index"] == pytest.approx(2 + 5 + 20 + 10 + 9.5 + 0 + 24)


def test_an_item_without_its_measure_leaves_the_index_open():
    bfi = brake_feel_index({**ON_TARGET, "response_time_s": None})
    assert bfi["index"] is None and bfi["missing"] == ["response_time"]
    assert bfi["points_available"] == 70 and bfi["points_scored"] == pytest.approx(70.0)


def test_targets_are_inputs_with_sources():
    t = FeelTargets.from_dict({"preload_force_N": 30})
    assert t.preload_force_N == 30.0 and t.sources["preload_force_N"] == "given"
    assert "22 N" in FeelTargets().sources["preload_force_N"]
    assert brake_feel_index({**ON_TARGET, "threshold_force_N": 30.0}, t)["index"] == 100.0
    with pytest.raises(ParameterError, match="unknown feel target 'preload_N'; allowed"):
        FeelTargets.from_dict({"preload_N": 30})
    with pytest.raises(ParameterError, match="must be a positive number"):
        FeelTargets.from_dict({"response_time_s": -1})


def test_dynamic_report_times_a_step_and_a_slow_booster_scores_lower():
    base = feel_report(default(), "dynamic")
    assert 0.02 < base.features["response_time_s"] < 0.2  # [s]
    assert base.bfi["index"] is not None
    assert base.features["hysteresis_force_travel_J"] > 0
    slow = feel_report(default().with_values({"booster.fill_time_constant": 0.2}), "dynamic")
    assert slow.features["response_time_s"] > base.features["response_time_s"] + 0.05
    assert slow.bfi["index"] < base.bfi["index"] - 5


def test_static_report_has_the_calc_features_and_no_response_time():
    from brakecalc.calc import calculate

    report = feel_report(default(), "static")
    calc = calculate(default()).to_dict()
    assert report.features["pedal_force_at_0_8g_N"] == pytest.approx(
        calc["features"]["pedal_force_at_0_8g_N"])
    assert report.bfi["missing"] == ["response_time"]
    assert calc["brake_feel_index"]["points_scored"] == pytest.approx(
        report.bfi["points_scored"], rel=1e-3)


def test_rig_report_reads_the_record(tmp_path):
    from brakecalc.dynamic import force_ramp, simulate
    from brakecalc.fileio.rigdata import read_rig_data
    from brakecalc.fileio.rigtemplate import write_rig_data

    frame = simulate(default(), "full", force_ramp(150.0, 10_000.0, 1.0)).to_frame()
    path = tmp_path / "step.csv"
    write_rig_data(frame[["time_s", "pedal_force_N", "pedal_travel_mm", "pressure_primary_bar",
                          "deceleration_mps2"]], path)
    report = feel_report(default(), "rig", rig=read_rig_data(path))
    assert report.features["response_time_s"] == pytest.approx(
        simulate(default(), "full", force_ramp(150.0, 10_000.0, 1.0)).summary()[
            "response_time_s"], abs=2e-3)  # the 1 kHz record against every step


def test_three_quadrant_shares_pressure_and_force_axes():
    curve = pd.DataFrame({"pedal_force_N": [0, 50, 100], "pressure_bar": [0, 30, 60],
                          "pedal_travel_mm": [0, 30, 50], "deceleration_mps2": [0, 4, 8]})
    fig = three_quadrant(curve)
    assert len(fig.data) == 3
    layout = fig.layout
    assert layout.xaxis.title.text == "Pedal travel [mm]" and layout.xaxis.autorange == "reversed"
    assert layout.yaxis.title.text == "Line pressure [bar]"
    assert layout.yaxis4.title.text == "Deceleration [m/s²]"
    assert layout.yaxis4.autorange == "reversed"
    assert list(fig.data[2].y) == [0, 4, 8] and list(fig.data[2].x) == [0, 50, 100]


def test_cli_writes_one_offline_html_file_and_json(capsys, tmp_path):
    targets = tmp_path / "targets.json"
    targets.write_text(json.dumps({"preload_force_N": 35}))
    out = tmp_path / "report.html"
    code = main(["feel", "--model", "static", "--targets", str(targets), "--out", str(out),
                 "--json"])
    text, err = capsys.readouterr()
    assert code == 0, err
    doc = json.loads(text)
    assert doc["source"] == "static"
    preload = next(i for i in doc["brake_feel_index"]["items"] if i["id"] == "preload_force")
    assert preload["target"] == 35.0 and preload["score"] == 5.0
    page = out.read_text(encoding="utf-8")
    assert not re.search(r"<script[^>]+src=", page)  # nothing fetched: plotly.js is inline
    assert "Plotly.newPlot" in page and "Three-quadrant diagram" in page
    assert "66.5 of 70 points" in page or "of 70 points with a measure" in page
    code = main(["feel", "--model", "static", "--out", str(tmp_path / "r.pdf")])
    _, err = capsys.readouterr()
    assert code == 2 and "use one of .html, .json" in err


def test_simulate_and_compare_json_carry_the_index_of_their_features():
    from brakecalc.compare import compare
    from brakecalc.dynamic import force_ramp, simulate
    from brakecalc.fileio.rigdata import read_rig_data
    from brakecalc.synthetic import SAMPLE_RIG_DATA

    doc = simulate(default(), "full", force_ramp(150.0, 10_000.0, 1.0)).to_dict()
    expected = brake_feel_index(doc["summary"])
    assert doc["brake_feel_index"]["index"] == pytest.approx(expected["index"])
    assert [i["score"] for i in doc["brake_feel_index"]["items"]] == pytest.approx(
        [i["score"] for i in expected["items"]])
    assert doc["brake_feel_index"]["index"] is not None  # a step: every item has its measure
    result = compare(read_rig_data(SAMPLE_RIG_DATA), default(), model="static")
    cmp = result.to_dict()
    assert set(cmp["brake_feel_index"]) == set(cmp["features"])
    measured = cmp["brake_feel_index"]["measured"]
    assert measured["points_scored"] == pytest.approx(
        brake_feel_index(result.features["measured"])["points_scored"])
