"""Notes on results no car shows (brakecalc.plausible), in the static and dynamic results."""

import pandas as pd
import pytest

from brakecalc.calc import calculate
from brakecalc.params import default
from brakecalc.plausible import CEILINGS, result_notes


def test_no_note_for_the_thesis_car():
    assert calculate(default(), n_points=51).notes == []


@pytest.mark.parametrize("column, value, words", [
    ("pressure_primary_bar", 1548.0, "line pressure reaches 1548 bar"),
    ("pressure_bar", 300.0, "line pressure reaches 300 bar"),
    ("pedal_travel_mm", 650.0, "pedal travel reaches 650 mm"),
    ("deceleration_mps2", 20.0, "deceleration reaches 20 m/s²"),
])
def test_a_result_past_its_ceiling_is_noted(column, value, words):
    (note,) = result_notes(pd.DataFrame({column: [0.0, value]}), "booster failed: ")
    assert note.startswith("booster failed: the ") and words in note
    assert "physically implausible" in note


def test_at_the_ceiling_no_note():
    frame = pd.DataFrame({c.channels[0]: [0.0, c.high] for c in CEILINGS})
    assert result_notes(frame) == []


def test_static_travel_past_the_floor_is_noted_in_the_calculation():
    # a small bore and much air: every value in range, the pedal travels past the floor
    params = default().with_values({"master_cylinder.bore": 12.0, "fluid.entrained_air": 20.0})
    result = calculate(params, n_points=51)
    assert result.normal.curve["pedal_travel_mm"].max() > 200.0
    assert any(n.startswith("the pedal travel reaches") for n in result.notes)
    assert result.to_dict()["notes"] == result.notes


def test_dynamic_pressure_past_the_ceiling_is_noted():
    from brakecalc.dynamic import simulate
    from brakecalc.dynamic.inputs import force_ramp

    params = default().with_values({"master_cylinder.bore": 10.0, "pedal.ratio": 4.0})
    r = simulate(params, "mc_only", force_ramp(2500.0, 2000.0, 0.2))
    assert r.summary()["peak_pressure_bar"] > 250.0
    assert any("line pressure reaches" in n for n in r.notes)
