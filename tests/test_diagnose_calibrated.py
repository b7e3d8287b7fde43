"""Tests of the diagnosis on top of a calibration (``diagnose(..., calibration=True)``).

Records made by the dynamic model with base parameters beyond their tolerance and sensor
offsets (tests/diagnose_cases.py), with and without a hidden effect: the calibration must not
absorb a missing effect, nor the search add one for base parameters that are off; a base
parameter outside its tolerance is a finding of the verdict.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from diagnose_cases import LOOK_ALIKES, case_drive, hidden_truth, rig_frame, start_params  # noqa: E402,E501

from brakecalc.diagnose import diagnose, diagnosis_text  # noqa: E402
from brakecalc.errors import ParameterError  # noqa: E402
from brakecalc.fileio.rigdata import RigData  # noqa: E402

_CACHE: dict = {}
LOW_PRESSURE = ("pad_clearance", "residual_air", "seal_deformation")


def _case(name: str):
    if name not in _CACHE:
        if name == "dead_travel":
            off = LOOK_ALIKES["dead_travel"]
            truth = hidden_truth(("dead_travel",), off=off)
            drive = case_drive("dead_travel")
        else:  # nothing missing
            off = LOW_PRESSURE
            truth = start_params(off)
            drive = None
        truth = truth.with_values({"booster.boost_ratio": 6.4 * 0.86})
        frame = rig_frame(truth, seed=2, drive=drive)
        frame["pressure_primary_bar"] += 0.3
        frame["pedal_force_N"] += 4.0
        rig = RigData(data=frame, meta={"file": None, "sheet": "synthetic", "n_rows": len(frame)})
        _CACHE[name] = diagnose(rig, start_params(off), calibration=True, workers=2)
    return _CACHE[name]


@pytest.mark.heavy
def test_a_missing_effect_is_not_absorbed_by_the_calibration():
    res = _case("dead_travel")
    assert "dead_travel" in {res.steps[0].effect, *res.steps[0].alternatives}
    assert res.steps[0].parameters["master_cylinder.dead_stroke"].value == pytest.approx(
        2.0, rel=0.15)
    cal = res.calibration
    assert cal is not None and cal.parameters  # calibrated again with the effect in the model
    assert cal.parameters["booster.boost_ratio"].value == pytest.approx(6.4 * 0.86, rel=0.04)
    assert cal.sensors["pressure_primary_bar"].offset == pytest.approx(0.3, abs=0.05)
    assert res.final_error.score < 1.3
    assert "boost ratio" in res.verdict and "below its design value" in res.verdict
    # the base parameters were tried before the model's seal friction could be reduced
    assert res.stop_reason == "calibrated"
    assert [s.direction for s in res.steps] == ["added"]


@pytest.mark.heavy
def test_base_parameters_off_add_no_effect_and_are_the_finding():
    res = _case("nothing_missing")
    assert res.found == []
    assert res.final_error.score < 1.3
    boost = res.calibration.parameters["booster.boost_ratio"]
    assert not boost.within_tolerance and boost.deviation < -0.1
    assert "Nothing significant is missing" in res.verdict
    assert "boost ratio" in res.verdict
    doc = json.loads(json.dumps(res.to_dict()))
    assert doc["calibration"]["format"] == "brakecalc-calibrate/1"
    assert doc["calibration"]["parameters"]["booster.boost_ratio"]["within_tolerance"] is False
    assert "Calibrated first" in diagnosis_text(res)


def test_the_search_uses_the_noise_of_the_record_as_measured():
    """The corrected record's sub-sample delays are linear interpolations, which average
    neighbouring samples: the noise estimated on it would be low. The search uses the
    calibration's, from the record as measured, divided by the gain."""
    import numpy as np

    from brakecalc.signals import noise_sigma

    frame = rig_frame(start_params(LOW_PRESSURE), seed=3)
    t = frame["time_s"].to_numpy()
    frame["pedal_force_N"] = 1.04 * np.interp(t - 0.002, t, frame["pedal_force_N"])
    rig = RigData(data=frame, meta={})
    res = diagnose(rig, start_params(LOW_PRESSURE), calibration=True, workers=2, max_steps=0)
    cal = res.calibration
    force = cal.sensors["pedal_force_N"]
    assert force.gain == pytest.approx(1.04, abs=0.01)
    assert force.delay_s == pytest.approx(0.002, abs=0.0005)
    for c in res.record.channels:
        assert res.noise[c] == pytest.approx(cal.noise[c] / cal.sensors[c].gain, rel=1e-12)
    # what the corrected record alone would have said: lower than the sensor's noise
    corrected = cal.corrected(rig).data["pedal_force_N"].to_numpy()
    assert noise_sigma(np.diff(corrected) / np.sqrt(2)) < 0.97 * noise_sigma(
        np.diff(frame["pedal_force_N"].to_numpy()) / np.sqrt(2)) / force.gain


def test_calibration_option_is_checked():
    frame = rig_frame(start_params(LOW_PRESSURE), seed=2)
    rig = RigData(data=frame, meta={})
    with pytest.raises(ParameterError, match="calibration is True"):
        diagnose(rig, start_params(LOW_PRESSURE), calibration={"frees": "x"})


@pytest.mark.heavy
def test_an_effect_the_model_has_too_much_of_is_reduced():
    from brakecalc.params import default

    truth = default().with_values({"front.running_clearance": 0.02,
                                   "rear.running_clearance": 0.02})
    frame = rig_frame(truth, seed=5)
    res = diagnose(RigData(data=frame, meta={}), default(), workers=2)
    step = res.steps[0]
    assert step.effect == "pad_clearance" and step.direction == "reduced"
    assert step.model_values == {"front.running_clearance": 0.15}
    assert step.parameters["front.running_clearance"].value == pytest.approx(0.02, abs=0.005)
    assert res.final_error.score < 1.2
    assert res.verdict.startswith("Too much in the model")
    assert res.to_dict()["steps"][0]["direction"] == "reduced"
    assert res.found == []  # nothing added


@pytest.mark.heavy
def test_a_record_the_model_cannot_follow_by_travel_is_driven_by_force_with_a_note():
    from diagnose_cases import robot_drive

    from brakecalc.diagnose.record import prepare_record
    from brakecalc.effects import without
    from brakecalc.params import default

    truth = default().with_values({"fluid.entrained_air": 1.5})
    rig = RigData(data=rig_frame(truth, seed=5, drive=robot_drive(peak_mm=96.0)), meta={})
    model = without(default(), ["residual_air", "line_compliance"])
    res = diagnose(rig, model, max_steps=0, workers=2)
    assert res.input_channel == "pedal_force_N"
    assert any("driven by the record's pedal force instead" in n for n in res.notes)
    assert "pedal_travel_mm" in res.record.channels
    with pytest.raises(Exception, match="cannot be simulated"):
        diagnose(rig, model, max_steps=0, workers=2, drive="travel")
    assert diagnose(rig, model, max_steps=0, workers=2,
                    drive="force").input_channel == "pedal_force_N"
    with pytest.raises(ParameterError, match="'travel' or 'force'"):
        prepare_record(rig, "speed")


@pytest.mark.heavy
def test_the_report_workbook_carries_the_calibration(tmp_path):
    import openpyxl

    from brakecalc.fileio.reports import write_report

    res = _case("nothing_missing")
    path = write_report(res, tmp_path / "report.xlsx")
    wb = openpyxl.load_workbook(path, read_only=True)
    assert {"calibrated_parameters", "sensors"} <= set(wb.sheetnames)
    header = next(wb["sensors"].iter_rows(values_only=True))
    assert {"channel", "offset", "offset_unit", "gain", "delay_s"} <= set(header)
