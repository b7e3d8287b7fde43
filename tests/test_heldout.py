"""Tests of the held-out generator (brakecalc.heldout) and of the diagnosis on a few of its
cases; the whole suite and its confusion matrix are ``benchmarks/bench_heldout.py``."""

from __future__ import annotations

import math
from collections import Counter
from types import SimpleNamespace

import numpy as np
import pytest

from brakecalc.heldout import (ANSWER, CASES, Case, _volume_mm3, make_record, score_case,
                               start_model)
from brakecalc.params import default


def test_the_suite_covers_what_it_must():
    assert len(CASES) >= 40
    assert len({c.name for c in CASES}) == len(CASES)
    per_law = Counter(law for c in CASES for law in c.laws)
    assert set(per_law) == set(ANSWER) and min(per_law.values()) >= 2
    assert {c.drive for c in CASES} == {"travel", "force"}
    assert min(c.rate_hz for c in CASES) == 100.0 and max(c.rate_hz for c in CASES) == 2000.0
    assert any(len(c.laws) == 2 for c in CASES)
    assert any(not c.laws and c.base for c in CASES) and any(not c.laws and c.sensors
                                                             for c in CASES)
    # the answer is never in the starting model: the diagnosis must find it
    from brakecalc.effects import active

    for c in CASES:
        assert not c.expected & set(active(start_model(c))), c.name


def test_volume_laws_take_what_they_say():
    car = default()
    p = np.array([0.0, 0.25, 0.5, 1.0, 5.0, 50.0])
    area = sum(2 * math.pi / 4 * car.get(f"{a}.piston_diameter") ** 2 for a in ("front", "rear"))
    band = _volume_mm3("clearance_band", 0.1, p, car)
    assert band[0] == 0.0 and band[3:] == pytest.approx(0.1 * area)
    assert 0 < band[1] < band[2] < band[3]  # taken up across the 0-1 bar band
    assert _volume_mm3("power_compliance", 1200.0, np.array([50.0]), car)[0] == pytest.approx(1200)
    air = _volume_mm3("adiabatic_air", 400.0, np.array([0.0, 1.0, 1e6]), car)
    assert air[0] == 0.0 and air[1] == pytest.approx(400 * (1 - 0.5 ** (1 / 1.4)))
    assert air[2] == pytest.approx(400.0, rel=1e-3)


def test_a_volume_law_adds_its_pedal_travel_at_pressure():
    case = Case("t", laws={"clearance_band": 0.1}, seed=3)
    rig, car = make_record(case)
    # the car's own travel peaks at the robot's 70 mm; the law adds ratio × V / A_mc there
    d = rig.data
    ratio = car.pedal.effective_ratio
    a_mc = math.pi / 4 * car.get("master_cylinder.bore") ** 2
    area = sum(2 * math.pi / 4 * car.get(f"{a}.piston_diameter") ** 2 for a in ("front", "rear"))
    expected = ratio * 0.1 * area / a_mc  # [mm]
    assert 4.0 < expected < 8.0  # 0.1 mm on 4 pistons of 57 and 38 mm: 5.7 mm of pedal
    assert d["pedal_travel_mm"].max() - 70.0 == pytest.approx(expected, rel=0.05)


def test_a_force_driven_record_reads_nought_at_rest():
    """The robot model's force at zero travel is the linkage's preload (8.7 N at the pad); a
    force-driven record reads what a rig reads there: nothing, to its noise. A travel-driven
    record keeps the model's preload, which the model driven by it shares."""
    force, _ = make_record(Case("f", drive="force", seed=3))
    travel, _ = make_record(Case("t", seed=3))
    rest = force.data["time_s"] < 0.25
    assert abs(force.data["pedal_force_N"][rest].mean()) < 0.5
    assert travel.data["pedal_force_N"][rest].mean() > 5.0


def test_grades():
    case = Case("c", laws={"clearance_band": 0.1})
    null = Case("n")
    err = SimpleNamespace(score=5.0)
    done = SimpleNamespace(score=1.0)

    def res(effect, alternatives=()):
        steps = [SimpleNamespace(effect=effect, alternatives=list(alternatives),
                                 direction="added")] if effect else []
        return SimpleNamespace(steps=steps, found=[effect] if effect else [],
                               initial_error=err, final_error=done, calibration=None)

    assert score_case(case, res("pad_clearance"))["grade"] == "right"
    assert score_case(case, res("residual_air", ["pad_clearance"]))["grade"] == "alternatives"
    assert score_case(case, res("residual_air"))["grade"] == "wrong"
    assert score_case(case, res(None))["grade"] == "nothing"
    assert score_case(null, res(None))["grade"] == "right"
    assert score_case(null, res("residual_air"))["grade"] == "wrong"
    assert score_case(case, res("pad_clearance"))["excess_removed"] == pytest.approx(1.0)


def _diagnosed(name: str):
    from brakecalc.diagnose import diagnose

    case = next(c for c in CASES if c.name == name)
    rig, _ = make_record(case)
    drive = None if case.drive == "travel" else "force"
    result = diagnose(rig, start_model(case), calibration=True, drive=drive, workers=2)
    return case, result


@pytest.mark.heavy
def test_sensor_errors_alone_add_no_effect():
    case, result = _diagnosed("offsets")
    graded = score_case(case, result)
    assert graded["grade"] == "right" and graded["named"] == []
    sensors = result.calibration.sensors
    assert sensors["pressure_primary_bar"].offset == pytest.approx(0.3, abs=0.05)
    assert sensors["pedal_force_N"].offset == pytest.approx(4.0, abs=0.6)
    assert sensors["pedal_travel_mm"].offset == pytest.approx(0.4, abs=0.05)


@pytest.mark.heavy
def test_a_clearance_over_a_pressure_band_is_named_with_its_look_alikes():
    """Taken up over 0-1 bar (the catalogue's clearance is taken at the threshold pressure):
    no catalogue law fits it to the noise, so the look-alikes that explain most of it are
    named together, with what would separate them."""
    case, result = _diagnosed("clearance_band_0.1_200Hz")
    graded = score_case(case, result)
    assert graded["grade"] in ("right", "alternatives")
    step = result.steps[0]
    assert step.separate_by
    assert graded["excess_removed"] > 0.9
