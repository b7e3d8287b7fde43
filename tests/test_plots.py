"""The diagnosis figures of brakecalc.plots, on a hand-made result (no model run)."""

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from brakecalc import plots
from brakecalc.diagnose import ErrorBlock, RegionError, Removal


def _error(score: float, rmse_bar: float) -> ErrorBlock:
    regions = {"below_10_bar": RegionError(score * 2, {"pressure_primary_bar": rmse_bar}),
               "hold": RegionError(None, {"pressure_primary_bar": None})}  # no samples
    return ErrorBlock(score, {"pressure_primary_bar": rmse_bar}, regions)


def _result(removed_after_last_step: bool):
    t = np.linspace(0.0, 1.0, 11)
    travel = 50.0 * t
    measured = 2.0 * travel

    def prediction(offset):
        return pd.DataFrame({"time_s": t, "pressure_primary_bar": measured + offset})

    record = SimpleNamespace(time=t, input_channel="pedal_travel_mm",
                             data=pd.DataFrame({"pedal_travel_mm": travel}),
                             y={"pressure_primary_bar": measured})
    steps = [SimpleNamespace(effect="pad_clearance", prediction=prediction(1.0),
                             error_after=_error(3.0, 1.0)),
             SimpleNamespace(effect="seal_friction", prediction=prediction(0.5),
                             error_after=_error(2.0, 0.5))]
    removed = [Removal("pad_clearance", 2, 3.0)] if removed_after_last_step else []
    return SimpleNamespace(record=record, initial_prediction=prediction(10.0),
                           initial_error=_error(20.0, 10.0), steps=steps, removed=removed,
                           final_prediction=prediction(0.6), final_error=_error(2.1, 0.6))


def test_diagnosis_overlay_draws_measurement_original_and_each_step():
    result = _result(removed_after_last_step=False)
    fig = plots.diagnosis_overlay(result, "pressure_primary_bar", "pedal_travel_mm")
    assert [t.name for t in fig.data] == ["measured", "original model", "step 1: +pad_clearance",
                                          "step 2: +seal_friction"]
    assert fig.layout.xaxis.title.text == "Pedal travel [mm]"
    assert fig.layout.yaxis.title.text == "Primary pressure [bar]"
    assert fig.data[1].line.dash == "dash"
    np.testing.assert_allclose(fig.data[1].y - fig.data[0].y, 10.0)  # the original's offset
    assert "bar" in fig.data[2].hovertemplate and "mm" in fig.data[2].hovertemplate
    by_time = plots.diagnosis_overlay(result, "pressure_primary_bar", "time_s")
    assert by_time.layout.xaxis.title.text == "Time [s]"
    assert by_time.data[0].mode == "lines"


def test_diagnosis_overlay_refuses_an_x_the_model_was_not_driven_by():
    with pytest.raises(ValueError, match="pedal_travel_mm"):
        plots.diagnosis_overlay(_result(False), "pressure_primary_bar", "pedal_force_N")


def test_diagnosis_scores_one_bar_group_per_model_with_the_final_model_after_a_removal():
    fig = plots.diagnosis_scores(_result(removed_after_last_step=False))
    assert [t.name for t in fig.data] == ["original model", "step 1: +pad_clearance",
                                          "step 2: +seal_friction"]
    original = fig.data[0]
    assert list(original.x) == ["overall", "below 10 bar"]  # a region without samples is left out
    assert list(original.y) == [20.0, 40.0]
    assert "10 bar" in original.customdata[0]
    assert fig.layout.barmode == "group" and fig.layout.yaxis.type == "log"
    assert "noise" in fig.layout.yaxis.title.text

    # the backward pass dropped an effect after the last step: the final model is a group too
    fig = plots.diagnosis_scores(_result(removed_after_last_step=True))
    assert fig.data[-1].name == "final model" and fig.data[-1].y[0] == 2.1
    overlay = plots.diagnosis_overlay(_result(True), "pressure_primary_bar", "time_s")
    assert overlay.data[-1].name == "final model"
    # a model has the same colour in both figures
    colours = {t.name: t.line.color for t in overlay.data if t.name != "measured"}
    assert all(colours[t.name] == t.marker.color for t in fig.data)


# ---- validation figures, on a hand-made result -------------------------------------------------

def _validation_result():
    from brakecalc.validation import Record, RowResult, ValidationResult

    F = np.linspace(0.0, 180.0, 181)
    frame = pd.DataFrame({"time_s": F / 100.0, "pedal_force_N": F,
                          "pedal_travel_mm": 0.3 * F})
    record = Record(frame, "pedal_force_N")

    def row(id, measure, value, unit, model, band="±10 %", changes=None):
        return RowResult(id, "st", "measured", "dynamic", "full", measure, value, unit, band,
                         True, "", "", "", dynamic_value=model, model_value=model,
                         status="evaluated", section="6.2.3", figure="Fig 6.5",
                         changes=changes or {})

    rows = [row("travel_150N", "pedal_travel_mm@pedal_force_N=150", 50.0, "mm", 45.0),
            row("travel_30N", "pedal_travel_mm@pedal_force_N=30", 2.0, "mm", 9.0,
                band="±1.2 mm"),
            row("threshold", "threshold_pedal_force_N", 25.0, "N", 31.8)]
    return ValidationResult(rows, records={("travel_150N", "dynamic"): record,
                                           ("travel_30N", "dynamic"): record})


def test_validation_study_draws_the_curve_and_the_thesis_points_with_their_bands():
    curve, points = plots.validation_study(_validation_result(), "st")
    assert curve.layout.xaxis.title.text == "Pedal force [N]"
    assert curve.layout.yaxis.title.text == "Pedal travel [mm]"
    runs = [t for t in curve.data if t.mode == "lines"]
    assert [t.name for t in runs] == ["dynamic, default set"]  # one run, drawn once
    assert list(runs[0].x)[-1] == 180.0 and list(runs[0].y)[-1] == pytest.approx(54.0)
    thesis = [t for t in curve.data if t.name == "thesis"]
    model = [t for t in curve.data if t.name == "dynamic model"]
    assert [(t.x[0], t.y[0]) for t in thesis] == [(150.0, 50.0), (30.0, 2.0)]
    assert [t.error_y.array[0] for t in thesis] == pytest.approx([5.0, 1.2])  # ±10 %, ±1.2 mm
    assert [t.y[0] for t in model] == [45.0, 9.0]
    # each row's markers in the colour of the run its model value comes from
    assert {t.marker.color for t in thesis + model} == {runs[0].line.color}
    assert not any(t.showlegend for t in thesis + model)
    assert "thesis value, band as error bar" in [t.name for t in curve.data]
    assert "mm" in thesis[0].hovertemplate
    assert points.layout.yaxis.title.text == "value [N]"
    assert list(points.data[0].x) == ["threshold"] and list(points.data[1].y) == [31.8]
    assert "N" in points.data[1].hovertemplate


def test_validation_counts_bars_leave_out_the_total():
    from brakecalc.validation import counts

    fig = plots.validation_counts(counts.kind_table(_validation_result()))
    assert list(fig.data[0].x) == ["measured", "amesim", "spreadsheet", "fea", "statement"]
    assert list(fig.data[0].y)[0] == 3 and fig.layout.yaxis.title.text == "rows [-]"
