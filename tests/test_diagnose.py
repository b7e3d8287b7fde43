"""Tests of brakecalc.diagnose on records in which an effect is hidden.

The records are made by the dynamic model with the effect on at a realistic size, sensor noise
of 0.1 bar, 0.05 mm and 1 N, and the brake robot's drive (travel ramps at 50 and 100 mm/s, each
with a hold); the diagnosis starts from the parameters with the effect and its look-alikes
removed (tests/diagnose_cases.py).
"""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path

import openpyxl
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from diagnose_cases import (LOOK_ALIKES, NOISE, REALISTIC, case_drive,  # noqa: E402
                            hidden_truth, rig, rig_frame, robot_drive, start_params)

from brakecalc import diagnose as D  # noqa: E402
from brakecalc.diagnose import evaluation, scoring  # noqa: E402
from brakecalc.diagnose import result as result_module  # noqa: E402
from brakecalc.diagnose.result import ErrorBlock, verdict  # noqa: E402
from brakecalc.effects import CATALOGUE, REGIONS, separating_measurement  # noqa: E402
from brakecalc.fileio.reports import write_report  # noqa: E402
from brakecalc.errors import BrakecalcError, ParameterError  # noqa: E402
from brakecalc.fileio.rigdata import RigData, read_rig_data  # noqa: E402

_CACHE: dict = {}


def _score_of(result, params) -> float:
    """Score of another parameter set on the result's record, with the same noise estimate."""
    ev = evaluation.Evaluator(result.record, result.config)
    return ErrorBlock.of(result.record, ev.full(params)).score


def _hidden(effect, scale=1.0, seed=1):
    key = (effect, scale, seed)
    if key not in _CACHE:
        off = LOOK_ALIKES[effect]
        truth = hidden_truth((effect,), off=off, scale=scale)
        result = D.diagnose(rig(truth, seed=seed, drive=case_drive(effect)), start_params(off))
        _CACHE[key] = (result, truth)
    return _CACHE[key]


def _named(result) -> list[set]:
    """Per kept step: the effect and its alternatives."""
    kept = set(result.found)
    return [{s.effect, *s.alternatives} for s in result.steps if s.effect in kept]


# Effects whose realistic size a travel-controlled robot record resolves (effect_visibility
# well above the significance threshold SIGNIFICANCE + k ln n ≈ 38). The closest call is the
# booster jump-in: with the robot drive and 0.1 bar / 1 N noise its χ² is 1227 at 20 bar, but
# 0.2 at 15 bar and 0.0 at 5-12 bar (below the pressure the booster gives at its threshold
# force anyway), so only the top of its 5-20 bar range is tested here; the lower sizes are
# the not-identifiable case (test_not_identifiable_effect_is_reported_not_tested_inflated).
IDENTIFIABLE = [e for e in REALISTIC]

#: the hidden-effect cases of the default test run (about a minute of diagnosis each): a
#: volume effect at low pressure and a force effect of the full simulation; the others are
#: ``heavy`` (``pytest -m heavy``), as is the held-out confusion matrix (tests/test_heldout.py)
DEFAULT_CASES = ("pad_clearance", "seal_friction")


@pytest.mark.parametrize("effect", [
    e if e in DEFAULT_CASES else pytest.param(e, marks=pytest.mark.heavy) for e in IDENTIFIABLE])
def test_hidden_effect_is_named_first_and_the_gap_closes(effect):
    result, truth = _hidden(effect)
    assert result.steps, result.verdict
    first = result.steps[0]
    assert effect in {first.effect, *first.alternatives}, (first.effect, first.candidates)
    clean = _score_of(result, truth)
    s0, s1 = result.initial_error.score, result.final_error.score
    assert s0 > clean
    cut = (s0 - s1) / (s0 - clean)
    assert cut >= 0.7, (effect, s0, s1, clean)
    # nothing else kept: every kept step names the hidden effect (or an ambiguity group with it)
    for group in _named(result):
        assert effect in group, (effect, result.verdict)
    assert first.parameters and all(p.unit for p in first.parameters.values())
    assert effect not in {u.effect for u in result.not_identifiable}


def test_the_true_model_fits_within_noise_when_driven_by_the_denoised_input():
    # Seal friction makes the model respond to the sign of the pedal's motion: driven by the raw
    # noisy travel (0.05 mm) the true parameters scored 1.36 (2.06 in the hold), and the fit let
    # viscous damping in. Driven by the de-noised travel they score ≈ 1.12: with viscous damping
    # out (a look-alike of friction) only the lines' small laminar restrictions (App C) damp the
    # pistons, which then follow what speed noise the de-noised drive keeps (≈ 1.03 when the
    # rear line had the car's 2 bar·s/cm³ valve restriction)
    result, truth = _hidden("seal_friction")
    assert _score_of(result, truth) < 1.15
    assert result.final_error.score < 1.15


def test_a_look_alike_at_a_bound_is_named_alone_only_when_clearly_dominant():
    # line compliance 4 % of realistic on rigid lines: seal deformation (initial volume at its
    # bound 0, rate 0.85) removed a mark of ΔBIC 19 122 104, line compliance 19 122 034
    assert not scoring.dominates(19122103.8, 19122034.4)
    assert scoring.dominates(19122103.8, 15963971.4)  # residual air: 17 % less
    assert scoring.dominates(500.0, 20.0)  # a rival that is not significant
    assert not scoring.dominates(500.0, 480.0)


@pytest.mark.heavy
def test_fitted_sizes_come_back_close_to_the_hidden_ones():
    for effect, tolerance in (("pad_clearance", 0.05), ("dead_travel", 0.05),
                              ("residual_air", 0.1), ("booster_hysteresis", 0.1)):
        result, _ = _hidden(effect)
        step = next(s for s in result.steps if s.effect == effect)
        path = CATALOGUE[effect].fit[0]
        value = step.parameters[path].value
        assert value == pytest.approx(REALISTIC[effect], rel=tolerance), (effect, value)
        assert 0 < step.parameters[path].stderr < 0.1 * value


@pytest.mark.parametrize("group", [("pad_clearance", "residual_air", "seal_deformation"),
                                   pytest.param(("seal_friction", "viscous_damping",
                                                 "booster_hysteresis"),
                                                marks=pytest.mark.heavy)])
def test_null_case_adds_nothing(group):
    params = start_params(group)
    result = D.diagnose(rig(params, seed=7), params)
    assert result.steps == []
    assert result.verdict.startswith("Nothing significant is missing"), result.verdict
    assert result.final_error.score < D.NEAR_NOISE


@pytest.mark.heavy
def test_two_hidden_effects_are_both_found_and_nothing_else_kept():
    off = ("pad_clearance", "residual_air", "seal_friction", "viscous_damping")
    truth = hidden_truth(("pad_clearance", "seal_friction"), off=off)
    result = D.diagnose(rig(truth, seed=3), start_params(off))
    found = set(result.found)
    groups = _named(result)
    assert {"pad_clearance", "seal_friction"} <= set().union(*groups), result.verdict
    assert all(g & {"pad_clearance", "seal_friction"} for g in groups), result.verdict
    assert len(found) == 2, (found, result.verdict)
    clean = _score_of(result, truth)
    s0, s1 = result.initial_error.score, result.final_error.score
    assert (s0 - s1) / (s0 - clean) >= 0.7


@pytest.mark.heavy
@pytest.mark.parametrize("effect", ["pad_clearance", "residual_air", "seal_friction",
                                    "line_compliance"])
def test_small_effects_are_not_detected_or_ambiguous_never_wrong(effect):
    result, _ = _hidden(effect, scale=0.04, seed=5)
    for group in _named(result):
        assert effect in group, (effect, result.verdict)


def test_not_identifiable_effect_is_reported_not_tested_inflated():
    # a jump-in below threshold force × boost ratio (448 N of output for the thesis car; a
    # 0.3 mm gap gives ≈ 300 N) changes nothing a record can show: the visibility is nil, and a diagnosis must not name anything
    off = LOOK_ALIKES["booster_jump_in"]
    noise = {k: v for k, v in NOISE.items() if k != "pedal_travel_mm"}
    chi2 = D.effect_visibility(start_params(off), "booster_jump_in",
                               {"booster.reaction_disc_gap": 0.3}, "full", robot_drive(), noise)
    assert chi2 < D.SIGNIFICANCE
    truth = start_params(off).with_values({"effects.booster_jump_in": True,
                                           "booster.reaction_disc_gap": 0.3})
    result = D.diagnose(rig(truth, seed=2), start_params(off))
    assert result.found == []
    assert result.verdict.startswith("Nothing significant is missing")
    # and the result says that the record could not have shown it (the knee and the clearance
    # at their catalogue sizes it could)
    unresolved = {u.effect: u for u in result.not_identifiable}
    assert set(unresolved) == {"booster_jump_in"}, result.not_identifiable
    jump_in = unresolved["booster_jump_in"]
    assert jump_in.visibility < jump_in.needed
    assert jump_in.parameters["booster.reaction_disc_gap"][1] == "mm"
    assert "Not identifiable from this record" in result.verdict and "booster_jump_in" in \
        result.verdict
    doc = json.loads(json.dumps(result.to_dict()))
    assert [u["effect"] for u in doc["not_identifiable"]] == ["booster_jump_in"]


# ---------------------------------------------------------------- the file's form


def _write_workbook(frame, path, travel_unit="mm", pressure_unit="bar", title_rows=()):
    factors = {"in": 1 / 25.4, "mm": 1.0, "psi": 14.503773773, "bar": 1.0}
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = "data"
    for row in title_rows:
        ws.append([row])
    ws.append(["Time [s]", f"Pedal travel [{travel_unit}]", "Pedal force [N]",
               f"P1 [{pressure_unit}]", f"P2 [{pressure_unit}]"])
    for t, s, f, p1, p2 in frame[["time_s", "pedal_travel_mm", "pedal_force_N",
                                  "pressure_primary_bar", "pressure_secondary_bar"]].itertuples(
                                      index=False, name=None):
        ws.append([t, s * factors[travel_unit], f, p1 * factors[pressure_unit],
                   p2 * factors[pressure_unit]])
    wb.save(path)
    return path


@pytest.mark.heavy
def test_same_verdict_in_psi_inches_other_rate_and_title_rows(tmp_path):
    effect = "pad_clearance"
    off = LOOK_ALIKES[effect]
    truth = hidden_truth((effect,), off=off)
    reference, _ = _hidden(effect)
    files = {
        "psi_inches": _write_workbook(rig_frame(truth, seed=1), tmp_path / "a.xlsx", "in", "psi"),
        "rate_500": _write_workbook(rig_frame(truth, rate_hz=500.0, seed=4), tmp_path / "b.xlsx"),
        "titles": _write_workbook(rig_frame(truth, seed=6), tmp_path / "c.xlsx",
                                  title_rows=("Brake robot run 12", "Accord, 20 °C", "")),
    }
    for label, path in files.items():
        data = read_rig_data(path)
        result = D.diagnose(data, start_params(off))
        if label == "psi_inches":  # the reference's record (seed 1) in other units: the same
            assert [s.effect for s in result.steps] == [s.effect for s in reference.steps]
            assert result.found == reference.found
        # other noise (seeds 4 and 6): the hidden effect first, and every kept step naming it
        # (a later step on the look-alike entrained air depends on the noise)
        assert result.steps[0].effect == effect, (label, result.verdict)
        assert all(effect in g for g in _named(result)), (label, result.verdict)
        value = result.steps[0].parameters["front.running_clearance"].value
        assert value == pytest.approx(REALISTIC[effect], rel=0.05), label


# ---------------------------------------------------------------- contract, report, CLI


def test_json_contract():
    result, _ = _hidden("pad_clearance")
    doc = json.loads(json.dumps(result.to_dict()))
    for key in ("initial_error", "final_error", "steps", "removed", "verdict"):
        assert key in doc
    for err in (doc["initial_error"], doc["final_error"]):
        assert isinstance(err["score"], float)
        assert err["rmse"]["pressure_primary_bar"]["unit"] == "bar"
        assert err["rmse"]["pedal_force_N"]["unit"] == "N"
    assert doc["final_error"]["score"] < doc["initial_error"]["score"]
    step = doc["steps"][0]
    assert step["effect"] == "pad_clearance" and isinstance(step["alternatives"], list)
    par = step["parameters"]["front.running_clearance"]
    assert set(par) >= {"value", "stderr", "unit"} and par["unit"] == "mm"
    assert step["region"] in ("overall", *REGIONS)
    assert step["error_before"]["score"] > step["error_after"]["score"]
    assert "cm³ more fluid below 1 bar" in step["description"]
    assert isinstance(doc["verdict"], str) and doc["verdict"]


def test_report_workbook_has_overlays_errors_and_native_charts(tmp_path):
    result, _ = _hidden("pad_clearance")
    path = write_report(result, tmp_path / "report.xlsx")
    wb = openpyxl.load_workbook(path)
    for sheet in ("summary", "charts", "steps", "errors", "overlay", "error_by_region"):
        assert sheet in wb.sheetnames
    header = [c.value for c in wb["overlay"][1]]
    assert {"measured_pressure_primary_bar", "original_pressure_primary_bar",
            "step1_pressure_primary_bar"} <= set(header)
    assert len(wb["charts"]._charts) >= 3
    with pytest.raises(BrakecalcError):
        write_report(result, tmp_path / "report.csv")
    # an addition dropped on the backward pass is named in the summary
    dropped = dataclasses.replace(
        result, removed=[result_module.Removal("residual_air", 1, 12.0)])
    wb = openpyxl.load_workbook(write_report(dropped, tmp_path / "dropped.xlsx"))
    cells = {c.value for row in wb["summary"].iter_rows() for c in row}
    assert "residual_air after step 1" in cells


def test_separating_measurements_and_ambiguity_wording():
    assert "hold" in separating_measurement("seal_friction", "viscous_damping")
    assert "two pedal speeds" in separating_measurement("viscous_damping", "residual_air")
    assert "0-5 bar" in separating_measurement("pad_clearance", "seal_deformation")
    assert "0-5 bar" in separating_measurement("dead_travel", "residual_air")
    result, _ = _hidden("pad_clearance")
    step = result.steps[0]
    step_copy = D.Step(**{**step.__dict__, "alternatives": ["residual_air"],
                          "separate_by": separating_measurement("pad_clearance", "residual_air")})
    fake = D.DiagnosisResult(**{**result.__dict__, "steps": [step_copy]})
    text = verdict(fake)
    assert "ambiguous between pad_clearance and residual_air" in text
    assert "0-5 bar" in text


def test_bad_input_is_a_brakecalc_error():
    from brakecalc.fileio.rigdata import RigData

    result, _ = _hidden("pad_clearance")
    frame = result.record.data
    with pytest.raises(ParameterError, match="pressure"):
        D.diagnose(RigData(frame[["time_s", "pedal_travel_mm"]], {}), start_params(()))
    with pytest.raises(ParameterError, match="max_steps"):
        D.diagnose(RigData(frame, {}), start_params(()), max_steps=-1)
    with pytest.raises(ParameterError, match="unknown effect"):
        D.diagnose(RigData(frame, {}), start_params(()), candidates=["nonsense"])


def test_a_record_too_noisy_to_diagnose_is_refused_by_its_channel():
    # 30 bar of pressure noise on a robot record that reaches ≈ 80 bar: the noise is ~20 % of
    # the range, no verdict could mean anything
    noisy = rig(start_params(()), seed=5, noise={**NOISE, "pressure_primary_bar": 30.0})
    with pytest.raises(BrakecalcError, match="pressure_primary_bar is too noisy to diagnose"):
        D.diagnose(noisy, start_params(()), max_steps=0)


def test_progress_reports_each_candidate():
    messages = []
    off = LOOK_ALIKES["booster_hysteresis"]
    D.diagnose(rig(hidden_truth(("booster_hysteresis",), off=off)), start_params(off),
               max_steps=1, progress=messages.append)
    fits = [m for m in messages if m["stage"] == "fit"]
    # every effect not in the model (pedal friction and damping: out of the default one)
    pool = set(off) | {"pedal_friction", "pedal_damping"}
    assert {m["candidate"] for m in fits} == pool
    assert all(m["total"] == len(pool) for m in fits)
    assert messages[-1]["stage"] == "done"


def test_cli_diagnose_json_and_report(tmp_path):
    from brakecalc.cli import main
    from brakecalc.fileio.rigtemplate import write_rig_data

    off = LOOK_ALIKES["dead_travel"]
    data = tmp_path / "rig.xlsx"
    write_rig_data(rig_frame(hidden_truth(("dead_travel",), off=off)), data)
    out = tmp_path / "report.xlsx"
    import io
    from contextlib import redirect_stderr, redirect_stdout

    stdout, stderr = io.StringIO(), io.StringIO()
    with redirect_stdout(stdout), redirect_stderr(stderr):
        code = main(["diagnose", "--data", str(data), "--without", ",".join(off), "--json",
                     "--workers", "1", "--out", str(out)])
    assert code == 0, stderr.getvalue()
    doc = json.loads(stdout.getvalue())
    assert doc["steps"][0]["effect"] == "dead_travel"
    assert "fitting dead_travel" in stderr.getvalue()
    assert out.exists()
    with redirect_stdout(io.StringIO()), redirect_stderr(stderr := io.StringIO()):
        code = main(["diagnose", "--data", str(tmp_path / "missing.xlsx")])
    assert code == 2 and "error:" in stderr.getvalue()
    with redirect_stdout(io.StringIO()), redirect_stderr(stderr := io.StringIO()):
        code = main(["diagnose", "--data", str(data), "--without", "nonsense"])
    assert code == 2 and "unknown effect" in stderr.getvalue()
    with redirect_stdout(io.StringIO()), redirect_stderr(stderr := io.StringIO()):
        code = main(["diagnose", "--data", str(data), "--workers", "0"])
    assert code == 2 and "--workers" in stderr.getvalue()


def test_cli_diagnose_takes_the_configuration_from_the_record_metadata(tmp_path, capsys):
    from brakecalc.cli import main
    from brakecalc.fileio.rigtemplate import write_rig_data

    frame = rig_frame(start_params(()), config="no_booster",
                      drive=robot_drive(peak_mm=40.0, speeds=(50.0,)))
    data = write_rig_data(frame, tmp_path / "rig.xlsx", meta={"rig_configuration": "no_booster"})
    assert main(["diagnose", "--data", str(data), "--max-steps", "0", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["config"] == "no_booster"
    assert ("configuration 'no_booster' from the record's metadata (rig_configuration)"
            in doc["notes"])
    assert main(["diagnose", "--data", str(data), "--max-steps", "0"]) == 0
    assert "note: configuration 'no_booster' from the record's metadata" in capsys.readouterr().out


def test_verdict_words_the_rest_by_its_distance_from_the_noise():
    import copy

    cached, _ = _hidden("pad_clearance")
    assert cached.found
    for score, words in ((1.0, "The rest is at noise."),
                         (1.3, "The rest is close to the noise (score 1.30)."),
                         (4.0, "A residual above noise remains (score 4.00)")):
        result = copy.copy(cached)  # the cached result stays as the search left it
        result.final_error = dataclasses.replace(cached.final_error, score=score)
        assert words in result_module._finding(result), (score, result_module._finding(result))


def test_every_catalogue_effect_has_a_hidden_effect_case():
    from brakecalc.effects import CATALOGUE

    assert set(REALISTIC) == set(CATALOGUE) == set(LOOK_ALIKES)
    assert IDENTIFIABLE == list(REALISTIC)


def test_a_force_driven_record_is_diagnosed_by_its_force():
    # a rig that applies the pedal force and measures no travel: the model is driven by the
    # force, and the booster's saturation (the knee) shows in pressure against force
    from brakecalc.dynamic import force_ramp

    off = LOOK_ALIKES["booster_knee"]
    truth = hidden_truth(("booster_knee",), off=off)
    frame = rig_frame(truth, drive=force_ramp(300.0, 300.0, 0.8, rest_s=0.3)).drop(
        columns=["pedal_travel_mm"])
    record = RigData(data=frame, meta={"file": None, "sheet": "synthetic", "n_rows": len(frame)})
    result = D.diagnose(record, start_params(off))
    assert result.input_channel == "pedal_force_N"
    assert result.steps and "booster_knee" in {result.steps[0].effect,
                                               *result.steps[0].alternatives}, result.verdict
    assert result.final_error.score < 0.3 * result.initial_error.score


def test_diagnose_itself_takes_the_record_metadata_and_import_notes(tmp_path):
    # the library call (the app's path), not only the CLI: configuration from the metadata,
    # the import's notes in the result
    from brakecalc.fileio.rigtemplate import write_rig_data

    frame = rig_frame(start_params(()), config="no_booster",
                      drive=robot_drive(peak_mm=40.0, speeds=(50.0,)))
    data = write_rig_data(frame, tmp_path / "rig.xlsx", meta={"rig_configuration": "no_booster"})
    wb = openpyxl.load_workbook(data)  # a column no channel is named by: an import note
    ws = wb["data"]
    header = next(r for r in range(1, 10) if ws.cell(r, 1).value is not None
                  and "time" in str(ws.cell(r, 1).value).lower())
    ws.cell(header, ws.max_column + 1, "Operator comment")
    wb.save(data)
    rig_data = read_rig_data(data)
    assert rig_data.notes  # the unrecognised column
    result = D.diagnose(rig_data, start_params(()), max_steps=0)
    assert result.config == "no_booster"
    assert ("configuration 'no_booster' from the record's metadata (rig_configuration)"
            in result.notes)
    assert [f"import: {n}" for n in rig_data.notes] == result.notes[:len(rig_data.notes)]
    assert result.to_dict()["notes"] == result.notes
