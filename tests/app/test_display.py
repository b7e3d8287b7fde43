"""The app's number formatting and tables (app/display.py), on hand-made inputs."""

import math

import pandas as pd
import pytest

from display import (checks_table, features_table, metrics_pivot, number, progress_fraction,
                     tidy)


def test_tidy_removes_float_noise_only():
    assert repr(tidy(6.4 * 0.8)) == "5.12"
    assert tidy(20.64) == 20.64 and tidy(1e-7 * 3) == 3e-7
    assert math.isnan(tidy(float("nan")))


@pytest.mark.parametrize("value, digits, text", [
    (32.32370165570977, None, "32.3"), (0.46782187708833195, None, "0.468"),
    (244.75, None, "245"), (6.014865132262225, None, "6.01"), (0.0, None, "0"),
    (None, None, "—"), (float("nan"), None, "—"), (2924.228, None, "2924"), (1.0, 2, "1.00"),
])
def test_number(value, digits, text):
    assert number(value, digits) == text


def test_metrics_pivot_is_one_row_per_region_with_units():
    rows = [{"model": m, "channel": "pressure_primary_bar", "region": r, "rmse": 1.23456,
             "max_error": 4.5, "bias": -0.012345, "unit": "bar", "n": 10}
            for m in ("static", "dynamic") for r in ("overall", "hold", "below_10_bar")]
    rows += [{"model": "static", "channel": "pedal_travel_mm", "region": "overall",
              "rmse": 9.0, "max_error": 9.0, "bias": 9.0, "unit": "mm", "n": 10}]
    rows[1].update(rmse=None, max_error=None, bias=None, n=0)  # static, hold: no samples
    table = metrics_pivot(pd.DataFrame(rows), "pressure_primary_bar")
    assert list(table["region"]) == ["overall", "below 10 bar", "hold"]
    assert list(table.columns) == [
        "region", "static: RMS error [bar]", "static: largest error [bar]",
        "static: mean error [bar]", "dynamic: RMS error [bar]", "dynamic: largest error [bar]",
        "dynamic: mean error [bar]", "samples"]
    overall = table.iloc[0]
    assert overall["static: RMS error [bar]"] == "1.23"
    assert overall["dynamic: mean error [bar]"] == "-0.0123"
    assert table.iloc[2]["static: RMS error [bar]"] == "—"


def test_features_table_in_words_rounded_and_no_none():
    frame = pd.DataFrame([
        {"feature": "threshold_force_N", "unit": "N", "measured": 31.518432,
         "static": 31.662959, "extracted as": "pedal force where ..."},
        {"feature": "boost_slope_bar_per_N", "unit": "bar/N", "measured": 0.467187,
         "static": None, "extracted as": "slope ..."},
        {"feature": "boost_ratio", "unit": "-", "measured": 6.006699, "static": 6.014864,
         "extracted as": "ratio ..."},
    ])
    table = features_table(frame)
    assert list(table["feature"]) == ["threshold force [N]", "boost slope [bar/N]",
                                      "boost ratio [-]"]
    assert list(table["measured"]) == ["31.5", "0.467", "6.01"]
    assert table["static"].iloc[1] == "—"


def test_checks_table_keeps_every_sentence_whole():
    from brakecalc.checks import evaluate
    from brakecalc.static import MODES, static_characteristics
    from brakecalc.params import default

    checks = evaluate({m: static_characteristics(default(), m, n_points=51,
                                                 with_features=False) for m in MODES})
    checks["result"] = checks["passed"].map({True: "PASS", False: "FAIL"}).fillna("n/a")
    table = checks_table(checks)
    assert list(table["check"]) == list(checks["description"])  # whole, not cut
    assert list(table["source"]) == list(checks["source"])
    assert table["limit"].iloc[0] == "≥\u00a06.43"  # not ">=", a Markdown quotation in st.table
    assert "-" not in set(table["unit"])  # a Markdown bullet
    assert not table.isin(["None", "nan"]).any().any()


def test_progress_counts_against_the_steps_that_can_be_taken():
    fit = {"stage": "fit", "step": 1, "index": 2, "total": 4}
    assert progress_fraction(fit, 1) == pytest.approx(0.25)  # one candidate done of four
    assert progress_fraction(fit, 4) == pytest.approx(0.0625)
    assert progress_fraction({"stage": "fit", "step": 2, "index": 1, "total": 3}, 2) == 0.5
    assert progress_fraction({"stage": "backward", "step": 1}, 2) == 0.5
    assert progress_fraction({"stage": "start", "step": 0}, 2) == 0.0
    assert progress_fraction({"stage": "done", "step": 1}, 4) == 1.0
