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


# ------------------------------------------------------------------------------------------
# The characteristics: legends, the volume budget, reference marks, loops, log ticks
# ------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def calc():
    from brakecalc.calc import calculate
    from brakecalc.params import default

    return calculate(default(), n_points=101)


def test_the_legend_sits_at_the_foot_of_the_figure_not_under_the_title(calc):
    curves = {m: r.curve for m, r in calc.modes.items()}
    fig = plots.pressure_vs_pedal_force(curves)
    legend = fig.layout.legend
    # in the figure's own frame, at its bottom: a legend wrapping to more rows grows upwards
    # into the bottom margin, which plotly widens, never into the title at the top
    assert legend.yref == "container" and legend.y == 0.0 and legend.yanchor == "bottom"
    assert fig.layout.title.text == "Pressure against pedal force"


def test_volume_budget_keeps_its_labels_inside_and_leaves_out_an_empty_failed_stroke(calc):
    budget = calc.normal.volume_budget
    assert "failed_chamber" in set(budget["loss"])  # in the table, 0.0 mm in normal operation
    fig = plots.volume_budget(budget)
    bar = fig.data[0]
    assert "free stroke of the failed circuit's piston" not in list(bar.y)
    longest = budget["pedal_travel_mm"].max()
    lo, hi = fig.layout.xaxis.range
    assert lo == 0.0 and hi >= 1.15 * longest  # room for "10.5 mm" beside the longest bar
    assert bar.cliponaxis is False
    # with a circuit failed the free stroke is a real bar
    failed = plots.volume_budget(calc.modes["primary_failed"].volume_budget)
    assert "free stroke of the failed circuit's piston" in list(failed.data[0].y)


def _lines(fig):
    return {(s.type, round(s.x0 if s.x0 == s.x1 else s.y0, 3))
            for s in fig.layout.shapes}


def test_reference_marks_on_the_characteristics(calc):
    s = calc.summary()
    curves = {m: r.curve for m, r in calc.modes.items()}
    assert not plots.pressure_vs_pedal_force(curves).layout.shapes  # marks only when asked
    fig = plots.pressure_vs_pedal_force(curves, marks=True, summary=s, degraded=True)
    assert (("line", 500.0) in _lines(fig))  # the R13-H pedal force
    points = {t.name: (t.x[0], t.y[0]) for t in fig.data if t.name in ("knee point", "0.9 g")}
    assert points["knee point"] == pytest.approx((s["knee_point"]["pedal_force_N"],
                                                  s["knee_point"]["pressure_bar"]))
    assert points["0.9 g"] == pytest.approx((s["pedal_force_N_at_0_9g"],
                                             s["pressure_bar_at_0_9g"]))
    decel = plots.deceleration_vs_pedal_travel(curves, marks=True, summary=s, degraded=True)
    assert {("line", 8.826), ("line", 6.43), ("line", 2.44), ("line", 3.86),
            ("line", 90.0)} <= _lines(decel)
    # without the degraded modes only the service-brake line; no knee on a travel chart
    normal = plots.deceleration_vs_pedal_travel(calc.normal.curve, marks=True, summary=s)
    assert ("line", 6.43) in _lines(normal) and ("line", 2.44) not in _lines(normal)
    assert "knee point" not in {t.name for t in normal.data}


def test_a_reference_line_far_beyond_the_curves_is_left_out():
    curve = pd.DataFrame({"pedal_force_N": [0.0, 100.0, 200.0],
                          "pedal_travel_mm": [0.0, 20.0, 40.0]})
    fig = plots.pedal_force_vs_travel(curve, marks=True)
    assert not fig.layout.shapes  # 500 N and 90 mm would squeeze a 200 N, 40 mm curve
    longer = curve.assign(pedal_travel_mm=curve["pedal_travel_mm"] * 2.2)  # to 88 mm
    assert len(plots.pedal_force_vs_travel(longer, marks=True).layout.shapes) == 1


def test_a_hysteresis_loop_has_its_apply_and_release_drawn_apart():
    t = np.linspace(0.0, 2.0, 201)
    force = np.where(t <= 1.0, 300.0 * t, 300.0 * (2.0 - t))
    travel = 0.25 * force + np.where(t > 1.0, 5.0, 0.0)  # the release 5 mm further out
    loop = pd.DataFrame({"time_s": t, "pedal_force_N": force, "pedal_travel_mm": travel})
    fig = plots.pedal_force_vs_travel(loop, branches="pedal_force_N")
    by_name = {tr.name: tr for tr in fig.data}
    assert set(by_name) == {"model: apply", "model: release"}
    apply, release = by_name["model: apply"], by_name["model: release"]
    assert apply.line.dash == "solid" and release.line.dash == "dot"
    assert apply.line.color == release.line.color
    assert max(apply.y) >= 290.0 and min(release.y) == pytest.approx(0.0)
    assert min(apply.y) == pytest.approx(0.0) and max(release.y) >= 290.0
    # the release starts where the apply ends: one loop, no gap
    assert release.x[0] == apply.x[-1]
    # a static curve (no release) stays one line
    assert len(plots.pedal_force_vs_travel(loop.iloc[:101], branches="pedal_force_N").data) == 1


@pytest.mark.parametrize("lo, hi, expected", [
    (0.8, 30.0, [1.0, 2.0, 5.0, 10.0, 20.0]),
    (0.5, 4000.0, [1.0, 10.0, 100.0, 1000.0]),
    (1e-3, 1e12, [1e-3, 1e-1, 1e1, 1e3, 1e5, 1e7, 1e9, 1e11]),  # every other decade
])
def test_log_ticks_stay_readable(lo, hi, expected):
    ticks = plots.log_ticks(lo, hi)
    assert ticks == pytest.approx(expected)
    assert len(ticks) <= 8


def test_diagnosis_scores_ticks_follow_the_scores():
    fig = plots.diagnosis_scores(_result(False))
    ticks = list(fig.layout.yaxis.tickvals)
    assert len(ticks) <= 8
    assert list(fig.layout.yaxis.ticktext) == [f"{v:g}" for v in ticks]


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
