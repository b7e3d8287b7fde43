"""Tests of the diagnosis search's machinery: the parallel candidate
fits, a candidate the record cannot show, a drive the model cannot follow.

The hidden-effect cases themselves are in tests/test_diagnose.py.
"""

from __future__ import annotations

import math
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from diagnose_cases import LOOK_ALIKES, hidden_truth, rig, robot_drive, start_params  # noqa: E402

from brakecalc import diagnose as D  # noqa: E402
from brakecalc.diagnose import evaluation, fitting, scoring  # noqa: E402
from brakecalc.effects import CATALOGUE  # noqa: E402
from brakecalc.signals import noise_sigma  # noqa: E402
from brakecalc.dynamic.solver import DriveLimitError  # noqa: E402
from brakecalc.effects import with_effects  # noqa: E402
from brakecalc.errors import ParameterError  # noqa: E402


def _search(record, params) -> tuple[fitting.Search, fitting.Fit]:
    """A search on the record as diagnose() sets it up: noise from the starting model."""
    rec = D.prepare_record(record)
    search = fitting.Search(rec, params, "full", None)
    first = search.ev.full(params)
    for c in rec.channels:
        rec.sigma[c] = noise_sigma(first[c] - rec.y[c], float(np.nanmax(np.abs(rec.y[c]))) or 1.0)
    return search, search.evaluate((), {})


def test_parallel_fits_give_the_same_diagnosis_and_report_from_the_calling_thread():
    off = LOOK_ALIKES["pad_clearance"]
    record = rig(hidden_truth(("pad_clearance",), off=off), seed=3)
    results, threads = {}, {}
    for workers in (1, 2):
        seen = []
        results[workers] = D.diagnose(
            record, start_params(off), max_steps=1, workers=workers,
            progress=lambda info, seen=seen: seen.append((info, threading.current_thread())))
        threads[workers] = seen
    one, two = results[1], results[2]
    assert one.found == two.found == ["pad_clearance"]
    assert one.verdict == two.verdict
    assert [s.candidates for s in one.steps] == [s.candidates for s in two.steps]
    assert one.final_parameters == two.final_parameters
    assert one.final_error == two.final_error
    assert one.n_evaluations == two.n_evaluations  # each memo computed once, under a lock
    # the app updates its progress bar in the callback: it must run in the calling thread,
    # once per candidate and step, before that candidate's fit
    for seen in threads.values():
        assert all(thread is threading.main_thread() for _, thread in seen)
    fits = [(i["step"], i["candidate"]) for i, _ in threads[2] if i["stage"] == "fit"]
    assert fits == [(i["step"], i["candidate"]) for i, _ in threads[1] if i["stage"] == "fit"]
    assert len(fits) == len(set(fits))
    assert {c for step, c in fits if step == 1} == set(off) | {"pedal_friction", "pedal_damping"}


def test_workers_must_be_a_whole_number_of_at_least_one():
    record = rig(hidden_truth(()), seed=3)
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ParameterError, match="workers"):
            D.diagnose(record, start_params(()), workers=bad)
    assert 1 <= evaluation.default_workers() <= evaluation.MAX_WORKERS


def test_a_value_a_constraint_refuses_is_a_failed_model_not_an_error():
    # a poppet preload of 100 N with the 70 N threshold force: the set is refused (at most
    # 62.5 N); a fit probing there must see a failed model, as for a solver failure
    off = ("booster_hysteresis",)
    search, current = _search(rig(hidden_truth((), off=off), seed=1,
                                  drive=robot_drive(peak_mm=10.0)), start_params(off))
    with pytest.raises(ParameterError, match="vacuum_valve_spring_preload"):
        start_params(off).with_values({"effects.booster_hysteresis": True,
                                       "booster.vacuum_valve_spring_preload": 100.0})
    refused = search.evaluate(("booster_hysteresis",),
                              {"booster.vacuum_valve_spring_preload": 100.0})
    assert not refused.ok and refused.chi2 == np.inf
    assert current.ok


def test_a_candidate_without_a_mark_up_to_its_upper_bound_is_not_fitted():
    # a 10 mm pedal travel ends at the booster's threshold (0.3 bar): a reaction-disc gap
    # (probed up to 1.35 mm) does not change the model, since the rubber meets the plunger
    # only once the booster assists; with the threshold force already refitted, fitting the
    # gap would cost a least-squares run of full simulations for nothing
    off = ("booster_jump_in", "booster_hysteresis")
    search, _ = _search(rig(hidden_truth((), off=off), seed=1,
                            drive=robot_drive(peak_mm=10.0)), start_params(off))
    current = search.evaluate((), {"booster.threshold_force": 70.0})
    before = (search.ev.n_full, search.ev.n_qs)
    start, trial, dead = search.probe(current, "booster_jump_in",
                                      fitting.start_points("booster_jump_in")[0])
    assert dead and fitting.mark_of(trial, current) < scoring.LIVE_CHI2
    assert start["booster.reaction_disc_gap"] > 1.3  # moved three times towards 1.5 mm
    fit = search.fit_candidate(current, "booster_jump_in", ())
    assert search.inert(fit, "booster_jump_in")
    full, qs = search.ev.n_full - before[0], search.ev.n_qs - before[1]
    assert full <= 2 * 4 and qs == 0, (full, qs)  # two probes of ≤ 4 simulations
    # with the threshold force not yet refitted the gap is never dead: the base-only refit
    # may bring the threshold within the record
    current = search.evaluate((), {})
    _, trial, dead = search.probe(current, "booster_jump_in",
                                  fitting.start_points("booster_jump_in")[0])
    assert fitting.mark_of(trial, current) < scoring.LIVE_CHI2 and not dead
    # the poppet preload sets the force at which the plunger reaches its lap point
    # (threshold less the preload), so it leaves its mark on the same short drive
    _, trial, dead = search.probe(current, "booster_hysteresis",
                                  fitting.start_points("booster_hysteresis")[0])
    assert not dead and fitting.mark_of(trial, current) >= scoring.LIVE_CHI2
    # on the robot's 70 mm drive both leave their mark
    search, current = _search(rig(hidden_truth((), off=off), seed=1), start_params(off))
    for cand in off:
        _, trial, dead = search.probe(current, cand, fitting.start_points(cand)[0])
        assert not dead and fitting.mark_of(trial, current) >= scoring.LIVE_CHI2, cand


def test_a_drive_the_model_cannot_follow_is_not_retried():
    # every catalogue effect out: the lines are rigid, and with the booster knee in, a 60 mm
    # travel needs more than the largest pedal force a drive may use. A drive limit is no
    # convergence failure: neither a finer step nor a denser point set changes it, so each
    # evaluation costs one run (a retry on the full model and on a 0.25 ms step would cost
    # 15 s of a 74 s diagnosis for this one candidate)
    everything = tuple(CATALOGUE)
    search, _ = _search(rig(hidden_truth((), off=everything), seed=1,
                            drive=robot_drive(peak_mm=60.0)), start_params(everything))
    knee = with_effects(start_params(everything), ["booster_knee"]).with_values(
        {"booster.vacuum": 0.5})
    n_full, n_qs = search.ev.n_full, search.ev.n_qs
    with pytest.raises(DriveLimitError):
        search.ev.full(knee)
    with pytest.raises(DriveLimitError):
        search.ev.qs(knee)
    assert (search.ev.n_full - n_full, search.ev.n_qs - n_qs) == (1, 1)
    fit = search.evaluate(("booster_knee",), {"booster.vacuum": 0.5})
    assert not fit.ok


def _fake_fit(residual) -> fitting.Fit:
    r = np.asarray(residual, float)
    return fitting.Fit((), {}, {}, None, r, float(r @ r), 0, {})


def test_a_full_simulation_fit_starts_from_the_better_live_start():
    origin = _fake_fit([3.0, 0.0, 0.0])  # the model without the candidate: χ² 9
    overshoot = _fake_fit([0.0, 2.0, 2.5])  # live (changes the model), but χ² 10.25 > 9
    dead = _fake_fit([3.0, 0.0, 0.1])  # changes it by 0.01 < LIVE_CHI2: a dead zone, χ² 9.01
    better = _fake_fit([1.0, 1.0, 0.0])  # live, χ² 2
    assert fitting.best_live((overshoot, dead), origin) == 0  # before: the dead one, which is lower
    assert fitting.best_live((dead, overshoot), origin) == 1
    assert fitting.best_live((overshoot, better), origin) == 1
    failed = _fake_fit([0.0, 0.0, 0.0])
    failed.ok = False
    assert fitting.best_live((failed, overshoot), origin) == 1
    assert fitting.best_live((dead, dead), origin) == 0


def test_an_interrupt_stops_the_running_fits_at_their_next_evaluation(monkeypatch):
    off = LOOK_ALIKES["pad_clearance"]
    record = rig(hidden_truth(("pad_clearance",), off=off), seed=3)
    after = []  # evaluations that ran after the interrupt
    interrupted = threading.Event()
    count = evaluation.Evaluator._count

    def counting(self, kind):
        count(self, kind)  # raises once the diagnosis is given up
        if interrupted.is_set():
            after.append(kind)

    monkeypatch.setattr(evaluation.Evaluator, "_count", counting)

    def progress(info):
        if info["stage"] == "fit" and info["index"] == 2:
            interrupted.set()
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        D.diagnose(record, start_params(off), workers=2, progress=progress)
    # the first candidate's fit was running: it ends at its next evaluation (one may start
    # between the interrupt and the stop flag), where it would otherwise have gone on for
    # dozens; nothing is left running
    assert len(after) <= 1, after
    assert not [t for t in threading.enumerate() if t.name.startswith("brakecalc-diagnose")]


def _hand_fit(effects, values, chi2, k, residual, off_of=None):
    return fitting.Fit(effects=tuple(effects), values=dict(values), stderr={}, params=None,
                       residual=residual, chi2=chi2, k=k, prediction={}, off_of=off_of or {})


def test_scores_count_for_a_candidate_only_what_its_effect_adds():
    # the significance rule of search._scores on hand-made fits (white residuals, so that
    # every sample counts): a candidate is significant by its BIC decrease against the best
    # of the simpler models at hand, never by what refitting a base parameter or an earlier
    # addition gains
    from types import SimpleNamespace

    from brakecalc.diagnose.search import _scores

    n = 2000
    white = np.tile([1.0, -1.0], n // 2)
    base = "booster.boost_ratio"
    current = _hand_fit((), {}, 4000.0, 0, white)
    # pad clearance alone: χ² 4000 -> 2000, one parameter
    clearance = _hand_fit(("pad_clearance",), {"front.running_clearance": 0.2}, 2000.0, 1, white)
    # seal friction with the boost ratio refitted: 4000 -> 2100, but the boost ratio refitted
    # alone already gives 2110, so the friction adds almost nothing
    friction = _hand_fit(("seal_friction",), {"master_cylinder.primary_coulomb": 40.0,
                                              base: 6.1}, 2100.0, 2, white)
    # damping: 4000 -> 2050, but switched off with the rest as fitted it is 2055 (the gain came
    # from refitting the clearance found in an earlier step)
    off = _hand_fit((), {}, 2055.0, 0, white)
    damping = _hand_fit(("viscous_damping",), {"master_cylinder.damping": 200.0}, 2050.0, 1,
                        white, off_of={"viscous_damping": off})
    refits = []

    def base_only(fit, paths):
        refits.append(tuple(paths))
        return _hand_fit((), {p: 6.1 for p in paths}, 2110.0 if paths else fit.chi2, len(paths),
                         white)

    search = SimpleNamespace(record=SimpleNamespace(n=n, channels=["pressure_bar"]),
                             base_only=base_only, limits=None)
    present = {"pad_clearance": clearance, "seal_friction": friction,
               "viscous_damping": damping}
    ranked, scores = _scores(search, current, present)
    # ranked by χ² plus ln n per refitted base parameter: friction falls behind the clearance
    # and the damping by its boost ratio
    assert [f.effects[-1] for f in ranked] == ["pad_clearance", "viscous_damping",
                                               "seal_friction"]
    # the χ² are scaled by the best fit's χ² per degree of freedom (here just above 1)
    phi = 2000.0 / (n - 1)
    assert scores["pad_clearance"].significant
    assert scores["pad_clearance"].delta_bic == pytest.approx(2000 / phi - math.log(n),
                                                              rel=1e-9)
    # friction beats the current model by far, but not the boost ratio refitted alone
    assert scores["seal_friction"].delta_bic_vs_current > scoring.SIGNIFICANCE
    assert not scores["seal_friction"].significant
    assert scores["seal_friction"].delta_bic == pytest.approx(10 / phi - math.log(n),
                                                              rel=1e-9)
    # damping beats the current model, but not itself switched off with the rest kept
    assert scores["viscous_damping"].delta_bic_vs_current > scoring.SIGNIFICANCE
    assert not scores["viscous_damping"].significant
    assert scores["viscous_damping"].delta_bic == pytest.approx(5 / phi - math.log(n),
                                                                rel=1e-9)
    assert (base,) in refits
    # the gain is the χ² per sample against the same reference: 1.0 for the clearance
    assert scores["pad_clearance"].gain == pytest.approx(2000.0 / n)
    assert scores["viscous_damping"].gain == pytest.approx(5.0 / n)


def test_a_significant_bic_decrease_needs_a_gain_of_a_fifth_of_the_noise():
    """On a long record ΔBIC 30 takes a mark far below the noise: 20 000 samples, the model's
    χ² 1.2 per sample (its form error), a candidate removing 0.02 per sample (400 in all:
    ΔBIC over 300) is not significant, one removing 0.05 per sample is."""
    from types import SimpleNamespace

    from brakecalc.diagnose.search import _scores

    n = 20_000
    white = np.tile([1.0, -1.0], n // 2)
    current = _hand_fit((), {}, 1.2 * n, 0, white)
    tiny = _hand_fit(("pedal_friction",), {"pedal.friction": 0.25}, 1.18 * n, 1, white)
    real = _hand_fit(("seal_deformation",), {"master_cylinder.seal_volume_initial": 8.0},
                     1.15 * n, 1, white)
    search = SimpleNamespace(record=SimpleNamespace(n=n, channels=["pressure_bar"]),
                             base_only=lambda fit, paths: fit, limits=None)
    for fit, significant in ((tiny, False), (real, True)):
        _, scores = _scores(search, current, {fit.effects[-1]: fit})
        score = scores[fit.effects[-1]]
        assert score.delta_bic > 10 * scoring.SIGNIFICANCE
        assert score.gain == pytest.approx((current.chi2 - fit.chi2) / n)
        assert score.significant is significant
