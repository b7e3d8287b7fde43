"""The diagnosis job: greedy forward selection of missing effects, with a backward pass.

:func:`diagnose` drives the model with the record's own input (by its force where the model
cannot follow its travel), optionally after a calibration of the base parameters and sensor
terms (:mod:`brakecalc.calibrate`), estimates the sensor noise from the starting model's
residual, and then, step by step, fits every catalogue effect not yet in the model
(:meth:`~.fitting.Search.fit_candidates`) — or, when none of those is significant, a reduction
of an effect the model has — scores them (:mod:`.scoring`), adds the best when it is
significant — naming the candidates it cannot be told from — and drops earlier additions the
new one made unnecessary. It stops at the noise, when nothing is significant, or after
``max_steps``. ``docs/design/diagnosis.md`` and ``docs/design/calibration.md`` explain it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from brakecalc.channels import CHANNELS
from brakecalc.effects import CATALOGUE, active, describe, separating_measurement
from brakecalc.errors import BrakecalcError, ParameterError, SolverError
from brakecalc.params import BrakeSystem
from brakecalc.signals import noise_sigma

from .evaluation import default_workers
from .fitting import Fit, ProgressCallback, Search, at_neutral, base_in, constrained, \
    parameter_block
from .record import DRIVES, driven_record
from .result import DiagnosisResult, ErrorBlock, Removal, Step, verdict
from .scoring import AT_NOISE, MIN_GAIN, NEAR_NOISE, SIGNIFICANCE, Score, alternatives_of, \
    bic, dispersion, misfit_alternatives, n_eff, region_fixed

__all__ = ["diagnose", "estimate_noise", "NOISE_SHARE_MAX"]

#: Fit band of the base parameters in the calibration before the search, in tolerances [-]:
#: strictly within them, so that the base parameters cannot absorb a missing effect (with 3,
#: a hidden 2 mm dead stroke became a pedal lever 3 % long and a boost ratio 25 % low)
PRE_SEARCH_SPAN = 1.0
#: A channel whose noise exceeds this share of its range (1st to 99th percentile) is too noisy
#: for a diagnosis to mean anything [-]
NOISE_SHARE_MAX = 0.1


@dataclass
class _State:
    """Where the search stands: the current model and what it has done so far."""

    current: Fit
    steps: list[Step] = field(default_factory=list)
    removed: list[Removal] = field(default_factory=list)
    not_detected: list[str] = field(default_factory=list)
    excluded: set[str] = field(default_factory=set)


def _checked_options(max_steps, candidates, workers):
    from brakecalc.effects import parse_effect_ids

    if not isinstance(max_steps, int) or isinstance(max_steps, bool) or max_steps < 0:
        raise ParameterError(f"max_steps must be a whole number ≥ 0, not {max_steps!r}")
    if candidates is not None:
        candidates = list(parse_effect_ids(candidates))
    if workers is None:
        workers = default_workers()
    if not isinstance(workers, int) or isinstance(workers, bool) or workers < 1:
        raise ParameterError(f"workers must be a whole number ≥ 1, not {workers!r}")
    return candidates, workers


def _start(search: Search, first: dict, calibrated=None) -> Fit:
    """The starting model, after the sensor noise of each channel has been estimated from its
    residual to the model's ``first`` run (:func:`brakecalc.signals.noise_sigma`, against the
    channel's full scale).

    After a calibration the noise is the calibration's, estimated on the record as measured,
    divided by each channel's gain: the corrected record's delays are sub-sample shifts by
    linear interpolation, which average neighbouring samples, so its own estimate is low (a
    0.4 ms shift at 200 Hz took the force noise from 1.04 to 0.90 N) and a fit that only
    follows the noise would count as significant.
    """
    estimate_noise(search.record, first)
    if calibrated is not None:
        for c in search.record.channels:
            if c in calibrated.noise and c in calibrated.sensors:
                search.record.sigma[c] = calibrated.noise[c] / calibrated.sensors[c].gain
    return search.evaluate((), {})


def estimate_noise(record, first: dict) -> None:
    """Set ``record.sigma``: each channel's sensor noise from the residual of a first model
    run (:func:`brakecalc.signals.noise_sigma`, against the channel's full scale).

    Raises
    ------
    BrakecalcError
        A channel whose noise exceeds :data:`NOISE_SHARE_MAX` of its range.
    """
    for c in record.channels:
        # the full scale from the 99th percentile: one spike must not set the noise floor
        full_scale = float(np.nanpercentile(np.abs(record.y[c]), 99)) or 1.0
        record.sigma[c] = noise_sigma(first[c] - record.y[c], full_scale)
        span = float(np.nanpercentile(record.y[c], 99) - np.nanpercentile(record.y[c], 1))
        if span > 0 and record.sigma[c] > NOISE_SHARE_MAX * span:
            raise BrakecalcError(
                f"the record's {c} is too noisy to diagnose: its noise ({record.sigma[c]:.3g} "
                f"{CHANNELS[c].unit}) is {record.sigma[c] / span:.0%} of its range "
                f"({span:.3g} {CHANNELS[c].unit}); allowed: at most {NOISE_SHARE_MAX:.0%}")


#: candidates of a step polished in the full simulation (:meth:`~.fitting.Search.polish`)
POLISHED = 3


def _scores(search: Search, current: Fit, present: dict[str, Fit]
            ) -> tuple[list[Fit], dict[str, Score]]:
    """The candidates ranked, best first, and each one's :class:`~.scoring.Score`.

    Fairness: a candidate that refits base parameters is ranked by its BIC against the current
    model (its base parameters counted in k), but is significant only by its BIC decrease
    against the best (by BIC) of the simpler models at hand: the current model, the current
    model with the same base parameters refitted alone (the base-only refit), so that a base
    parameter cannot make an effect look significant, and the fit with the candidate switched
    off and the rest as fitted (:meth:`~.fitting.Search.inert`), so that what refitting the
    earlier additions gains is not counted for the candidate.
    """
    n, nc = search.record.n, len(search.record.channels)
    new_base = {c: [p for p in base_in(f.values) if p not in current.values]
                for c, f in present.items()}
    refs = {c: search.base_only(current, paths) for c, paths in new_base.items()}
    ranked = sorted(present.values(), key=lambda f: f.chi2 + len(new_base[f.effects[-1]])
                    * math.log(n) + f.k * 1e-9)
    best = ranked[0]
    effective = n_eff(best.residual, nc)
    phi = dispersion(best.chi2, n, best.k)
    bic_current = bic(current.chi2 / phi, current.k, n, effective)
    scores = {}
    for f in ranked:
        c = f.effects[-1]
        own = bic(f.chi2 / phi, f.k, n, effective)
        # against the best (by BIC) of the simpler models at hand: the current one; the
        # base-only refit; this fit with the candidate switched off and everything refitted
        # with it kept (a reduction whose gain came from refitting an earlier addition or a
        # base parameter is not significant for that gain)
        references = [(bic_current, current.chi2),
                      (bic(refs[c].chi2 / phi, current.k + len(new_base[c]), n, effective),
                       refs[c].chi2)]
        off = f.off_of.get(c)
        if off is not None and off.ok:
            references.append((bic(off.chi2 / phi, f.k - len(CATALOGUE[c].fit), n, effective),
                               off.chi2))
        reference, chi2_reference = min(references)
        scores[c] = Score(c, reference - own, bic_current - own, math.sqrt(f.chi2 / n),
                          constrained(f, c, search.limits),
                          gain=(chi2_reference - f.chi2) / n)
    return ranked, scores


def _step(search: Search, state: _State, pool: list[str], step_no: int) -> str | None:
    """Fit the candidates of one step and add the best if it is significant; the stop reason
    when the search ends here, else None."""
    current, record = state.current, search.record
    fits = search.fit_candidates(current, pool, step_no)
    # an effect fitted to its neutral value is not there: its gain is noise or a refit
    # (a reduction at neutral is a removal: it stays)
    present = {c: f for c, f in fits.items()
               if f.ok and (c in search.reductions or not at_neutral(f, c))
               and not search.inert(f, c)}
    # the best few by the surrogate's χ² polished in the full simulation (the others cannot
    # become the step's effect or its alternatives by it: a polish only lowers χ² a little)
    for c in sorted(present, key=lambda c: present[c].chi2)[:POLISHED]:
        polished = search.polish(present[c], c)
        if polished is not present[c]:
            if search.inert(polished, c):
                del present[c]
            else:
                present[c] = polished
    if not present:
        return "not_significant"
    ranked, scores = _scores(search, current, present)
    best = ranked[0]
    best_id = best.effects[-1]
    if not scores[best_id].significant:
        state.not_detected.append(best_id)
        return "not_significant"
    alternatives = alternatives_of(scores[best_id], [scores[f.effects[-1]] for f in ranked[1:]])
    alternatives += [c for c in misfit_alternatives(
        current.chi2, record.n, best.chi2,
        {f.effects[-1]: f.chi2 for f in ranked[1:] if scores[f.effects[-1]].significant})
        if c not in alternatives]
    direction = ("added" if best_id not in search.reductions else
                 "removed" if at_neutral(best, best_id) else "reduced")
    state.steps.append(Step(
        effect=best_id, alternatives=alternatives, direction=direction,
        model_values={p: search.base.get(p) for p in CATALOGUE[best_id].fit}
        if direction != "added" else {},
        parameters=parameter_block(best, [best_id], search.base, search.limits),
        region=region_fixed(record.masks(), current.residual, best.residual,
                            len(record.channels)),
        delta_bic=scores[best_id].delta_bic,
        error_before=ErrorBlock.of(record, current.prediction),
        error_after=ErrorBlock.of(record, best.prediction),
        description=describe(best_id, best.params, search.config),
        separate_by="; ".join(dict.fromkeys(separating_measurement(best_id, a)
                                            for a in alternatives)) or None,
        prediction=_frame_of(record, best.prediction),
        candidates=[scores[f.effects[-1]] for f in ranked]))
    state.current = best
    return None


def _backward_pass(search: Search, state: _State, step_no: int) -> None:
    """Drop the earlier additions that are no longer significant with the newest one."""
    n, nc = search.record.n, len(search.record.channels)
    for earlier in state.current.effects[:-1]:
        search.progress({"stage": "backward", "step": step_no, "candidate": earlier, "index": 0,
                         "total": 0, "message": f"step {step_no}: trying without {earlier}"})
        current = state.current
        reduced = search.refit_without(current, earlier)
        effective = n_eff(current.residual, nc)
        phi = dispersion(current.chi2, n, current.k)
        delta = (bic(reduced.chi2 / phi, reduced.k, n, effective)
                 - bic(current.chi2 / phi, current.k, n, effective))
        if delta < SIGNIFICANCE or (reduced.chi2 - current.chi2) / n < MIN_GAIN:
            state.removed.append(Removal(earlier, step_no, delta))
            state.excluded.add(earlier)
            state.current = reduced


def _frame_of(record, prediction: dict) -> pd.DataFrame:
    return pd.DataFrame({"time_s": record.time, **{c: prediction[c] for c in record.channels}})


def _calibration_options(calibration) -> dict | None:
    """``calibrate``'s ``free`` and ``tolerances`` from the diagnosis's ``calibration``
    argument (None: no calibration)."""
    if calibration is None or calibration is False:
        return None
    options = {} if calibration is True else calibration
    if not isinstance(options, dict) or set(options) - {"free", "tolerances"}:
        raise ParameterError(f"calibration is True, or a dict with 'free' and 'tolerances', "
                             f"not {calibration!r}")
    return dict(options)


def _calibration_progress(progress):
    def say(info):
        if progress:
            progress({"stage": "calibrate", "step": 0, "candidate": None, "index": 0,
                      "total": 0, "message": f"calibration: {info['message']}"})
    return say


def _start_calibration(rig, params, config, options, workers, progress, drive):
    """The calibration the search starts from, and whether the search starts from its model.

    The base parameters and sensor terms are calibrated first. When that brings the record to
    within :data:`~.scoring.NEAR_NOISE`, the search starts from the calibrated model (on the
    record with the sensor terms taken out). When it does not, an effect is missing, and the
    calibration may have bent the base parameters and sensors to imitate it (a hidden 2 mm
    dead stroke became a pedal lever 3 % long, a boost ratio 25 % low and a pressure offset of
    -2.3 bar): then only the offsets the record's rest shows are taken out, the search starts
    from the design values, and the calibration is made again with the effects found
    (:func:`_final_calibration`).
    """
    from brakecalc.calibrate import calibrate

    say = _calibration_progress(progress)
    full = calibrate(rig, params, config=config, workers=workers, progress=say, drive=drive,
                     **options)
    if full.final_error.score is not None and full.final_error.score <= NEAR_NOISE:
        return full, full, True, full.n_evaluations
    rest = calibrate(rig, params, config=config, workers=workers, progress=say, drive=drive,
                     sensors="rest", tolerances=options.get("tolerances"))
    return rest, full, False, full.n_evaluations + rest.n_evaluations


def _final_calibration(rig, start: BrakeSystem, final: BrakeSystem, config, options, workers,
                       progress, drive):
    """The calibration with the effects the search found in the model: the base parameters
    back at their design values, then calibrated with the sensors."""
    from brakecalc.calibrate import calibrate
    from brakecalc.tolerances import free_paths, tolerances_for

    paths = free_paths(tolerances_for(options.get("tolerances")), options.get("free"))
    model = final.with_values({p: start.get(p) for p in paths}) if paths else final
    return calibrate(rig, model, config=config, workers=workers, drive=drive,
                     progress=_calibration_progress(progress), **options)


def diagnose(rig, params: BrakeSystem, config: str | None = None, max_steps: int = 4,
             progress: ProgressCallback | None = None,
             candidates: list[str] | None = None, workers: int | None = None,
             calibration=None, drive: str | None = None) -> DiagnosisResult:
    """Find which catalogue effect the model is missing to explain a rig record.

    Parameters
    ----------
    rig : RigData
        Measured record in canonical channels (``read_rig_data``); driven by its pedal travel
        when it has one, else its pedal force
    params : BrakeSystem
        The model to start from (its ``effects`` say which effects are in it)
    config : str, optional
        Configuration of the rig or car (:data:`brakecalc.configs.CONFIGS`); None: the
        record's ``rig_configuration``, else ``full`` (the result's ``notes`` say which, with
        the import's notes: :func:`brakecalc.compare.record_context`)
    max_steps : int
        Most effects to add [-]
    progress : callable, optional
        Called with a dict ``{"stage", "step", "candidate", "index", "total", "message"}``
        before each candidate fit and at each stage
    candidates : list of str, optional
        Restrict the search to these catalogue effects (default: every effect not in the model)
    workers : int, optional
        Threads that fit a step's candidates in parallel [-] (default: the processor cores
        this process may use, at most 4; 1: one after the other). The result does not depend
        on it.
    calibration : bool or dict, optional
        Calibrate the base parameters and the sensor terms first
        (:func:`brakecalc.calibrate.calibrate`; a dict gives its ``free`` and
        ``tolerances``), then search (see :func:`_start_calibration` for which model the
        search starts from); the result's ``calibration`` is the calibration with the
        effects found. Default: no calibration.
    drive : str, optional
        ``"travel"`` or ``"force"``: the channel the model is driven with; default the
        travel, and the force where the model cannot follow the travel (with a note)

    Returns
    -------
    DiagnosisResult

    Raises
    ------
    BrakecalcError
        The record cannot drive the model, or the starting model cannot be simulated.
    """
    from brakecalc.compare import record_context
    from brakecalc.configs import get_config

    t_start = time.perf_counter()
    config, notes = record_context(rig, params, config)
    config = get_config(config).name
    candidates, workers = _checked_options(max_steps, candidates, workers)
    options = _calibration_options(calibration)
    calibrated, original, design, calibration_runs = None, rig, params, 0
    if options is not None:
        calibrated, full_calibration, from_calibrated, calibration_runs = _start_calibration(
            rig, params, config, options, workers, progress, drive)
        drive = "travel" if calibrated.input_channel == "pedal_travel_mm" else "force"
        rig = calibrated.corrected(rig)
        if from_calibrated:
            params = calibrated.params
    if progress:
        progress({"stage": "start", "step": 0, "candidate": None, "index": 0, "total": 0,
                  "message": "simulating the model driven by the record's "
                             + (DRIVES[drive] if drive else rig.input_channel)})
    record, first, drive_notes = driven_record(rig, params, config, drive)
    notes += drive_notes
    record_drive = "travel" if record.input_channel == "pedal_travel_mm" else "force"
    # the search runs from the design values (not a calibrated model), with the calibration
    # to be made again with the effects it finds
    searched_design = calibrated is not None and not calibrated.parameters
    between, between_for = None, None
    search = Search(record, params, config, progress, workers)
    reducible = search.allow_reductions(
        [e for e in active(params) if candidates is None or e in candidates])
    initial = _start(search, first, calibrated)
    state = _State(initial)
    stop_reason = "max_steps" if max_steps else "not_significant"
    for step_no in range(1, max_steps + 1):
        if math.sqrt(state.current.chi2 / record.n) <= AT_NOISE:
            stop_reason = "at_noise"
            break
        pool = [e for e in (candidates or CATALOGUE) if e not in active(state.current.params)
                and e not in state.excluded]
        stopped = _step(search, state, pool, step_no) if pool else "no_candidates"
        # nothing to add: perhaps the model has too much of an effect it has
        fewer = [e for e in reducible if e not in state.current.effects
                 and e not in state.excluded]
        if stopped and fewer and searched_design and state.steps:
            # before an effect of the model is reduced, the base parameters and sensors: a
            # car off its drawings is the likelier account of what is left
            between_for = state.current.params
            between = _final_calibration(original, design, between_for, config, options,
                                         workers, progress, record_drive)
            calibration_runs += between.n_evaluations
            if between.final_error.score is not None and between.final_error.score <= NEAR_NOISE:
                calibrated, stop_reason, fewer = between, "calibrated", []
                notes.append("calibrated with the effects found before any effect of the model "
                             f"was reduced: score {between.final_error.score:.2f}")
        if stopped and fewer:
            stopped = _step(search, state, fewer, step_no)
        if stop_reason == "calibrated":
            break
        if stopped:
            stop_reason = stopped
            break
        _backward_pass(search, state, step_no)
    else:
        if math.sqrt(state.current.chi2 / record.n) <= AT_NOISE:
            stop_reason = "at_noise"
    current = state.current
    recalibrated = stop_reason == "calibrated" or (
        calibrated is not None and not calibrated.parameters and bool(state.steps))
    if recalibrated and stop_reason != "calibrated":
        if between is not None and between_for is current.params:
            calibrated = between  # nothing was reduced after it: the same calibration
        else:
            calibrated = _final_calibration(original, design, current.params, config, options,
                                            workers, progress, record_drive)
            calibration_runs += calibrated.n_evaluations
        notes.append("calibrated again with the effects found: the final error is the "
                     "calibrated model's, on the record as measured")
    elif calibrated is not None and not calibrated.parameters:
        # nothing found: the calibration alone is the best account of the base parameters
        calibrated = full_calibration
        recalibrated = (calibrated.final_error.score
                        < ErrorBlock.of(record, current.prediction).score)
        notes.append(f"no effect found: the calibration is the one without effects (score "
                     f"{calibrated.final_error.score:.2f}); its base parameters may stand in "
                     "for an effect outside the catalogue")
    start_effects = active(params)
    unresolved = search.not_identifiable(current, [
        e for e in (candidates or CATALOGUE)
        if e not in start_effects and e not in active(current.params)])
    result = DiagnosisResult(
        config=config, input_channel=record.input_channel, record=record,
        start_effects=start_effects, noise=dict(record.sigma),
        initial_error=ErrorBlock.of(record, initial.prediction),
        final_error=(calibrated.final_error if recalibrated
                     else ErrorBlock.of(record, current.prediction)),
        steps=state.steps, removed=state.removed,
        final_parameters=parameter_block(current, current.effects, params, search.limits),
        stop_reason=stop_reason, not_detected=state.not_detected,
        initial_prediction=_frame_of(record, initial.prediction),
        final_prediction=_frame_of(record, current.prediction), params=params,
        final_params=current.params, provenance=dict(getattr(rig, "meta", {}) or {}),
        n_evaluations=search.ev.n_evaluations + calibration_runs,
        wall_time_s=time.perf_counter() - t_start,
        not_identifiable=unresolved, notes=notes, calibration=calibrated)
    result.verdict = verdict(result)
    search.progress({"stage": "done", "step": len(state.steps), "candidate": None, "index": 0,
                     "total": 0, "message": result.verdict})
    return result
