"""Fitting a candidate effect (and the earlier additions) to a record.

:class:`Search` holds the state of one diagnosis: the record, the :class:`~.evaluation.Evaluator`,
the starting parameter set and what was learnt about each candidate (its live starts, whether
the surrogate follows it, its visibility). :meth:`Search.fit_candidates` fits every candidate of
a step, in parallel threads; a candidate is fitted with its base parameters (the few the
catalogue says it interacts with) by multi-start bounded least squares, on the quasi-static
surrogate corrected to the full simulation at the current model, or with the full simulation
where the surrogate does not follow it. :class:`Fit` is one fitted model. The method and its
constants are explained in ``docs/design/diagnosis.md``.
"""

from __future__ import annotations

import math
import threading
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.optimize import least_squares

from brakecalc.effects import BASE_PATHS, CATALOGUE, BaseParameter, with_effects
from brakecalc.errors import ParameterError, SolverError
from brakecalc.params import BrakeSystem, field_specs

from .evaluation import Evaluator
from .result import FittedParameter, Unidentifiable
from .scoring import LIVE_CHI2, MIN_GAIN, SIGNIFICANCE, mark, n_eff, resolved_at

__all__ = ["Fit", "Search", "effect_values", "fit_parameters", "reduction_limits", "start_points",
           "parameter_block", "constrained", "at_neutral", "ProgressCallback"]

ProgressCallback = Callable[[dict], None]

#: Effects the quasi-static path cannot see (rate-dependent): fitted with the full simulation
RATE_DEPENDENT = frozenset({"viscous_damping", "pedal_damping"})
#: A candidate is fitted with the full simulation when the surrogate's change of the residual
#: differs from the full model's by more than this share of it [-]
SURROGATE_TOLERANCE = 0.5
#: Most re-centrings of the surrogate on a candidate's own fit [-]
RECENTRE = 4
#: Multipliers of the catalogue start value for the multi-start fits [-]
START_FACTORS = (1.0, 0.3, 3.0)
#: Largest number of least-squares function evaluations per start [-]
MAX_NFEV = 40
#: Least-squares termination: relative change of χ² and of the scaled parameters [-]
FTOL = 1e-5
XTOL = 1e-6
#: Relative finite-difference step of the fits' Jacobians on the surrogate and on the full
#: simulation [-] (the full model's χ² is smooth only above the grain of its 1 ms step)
DIFF_STEP = 1e-3
FULL_DIFF_STEP = 1e-2


def effect_values(effect_id: str, fit_values: dict, reference: BrakeSystem) -> dict:
    """All parameters of an effect from its fitted ones: the others scale with the first."""
    effect = CATALOGUE[effect_id]
    specs = field_specs()
    first = effect.fit[0]
    base = reference.get(first)
    ratio = fit_values[first] / base if base and math.isfinite(base) and base > 0 else None
    out = dict(fit_values)
    for par in effect.parameters:
        if par.path in fit_values or ratio is None or par.neutral is None:
            continue
        value = reference.get(par.path)
        value = value / ratio if math.isinf(par.neutral) else value * ratio
        if math.isinf(par.neutral) and ratio == 0:
            value = specs[par.path].le
        spec = specs[par.path]
        lo = spec.ge if spec.ge is not None else -math.inf
        hi = spec.le if spec.le is not None else math.inf
        out[par.path] = float(min(max(value, lo), hi))
    return out


def fit_parameters(effect_id: str, limits: dict | None = None):
    """(path, low, high, start) of the parameters a diagnosis fits for an effect; ``limits``
    (path → (low, high, start)) overrides the catalogue's (a reduction's band)."""
    effect = CATALOGUE[effect_id]
    pars = {p.path: p for p in effect.parameters}
    limits = limits or {}
    return [(path, *limits[path]) if path in limits else
            (path, pars[path].fit_low, pars[path].fit_high, pars[path].fit_start)
            for path in effect.fit]


#: Starts of a reduction, as shares of the model's value [-]
REDUCTION_STARTS = (0.5, 0.15, 0.85)


def reduction_limits(effect_id: str, params: BrakeSystem) -> dict | None:
    """The fit band of an effect the model has that the diagnosis may reduce or remove: each
    fitted parameter from its neutral value to the model's value (path → (low, high, start));
    None when the effect cannot be reduced by its value (no finite neutral value, or the
    model's value is at it)."""
    pars = {p.path: p for p in CATALOGUE[effect_id].parameters}
    out = {}
    for path in CATALOGUE[effect_id].fit:
        neutral, value = pars[path].neutral, params.get(path)
        if neutral is None or not math.isfinite(neutral) or value is None or value <= neutral:
            return None
        out[path] = (neutral, float(value), neutral + REDUCTION_STARTS[0] * (value - neutral))
    return out


def start_points(effect_id: str) -> list[dict]:
    """Multi-start values for an effect: never at the neutral value."""
    out = []
    for factor in START_FACTORS:
        point = {}
        for path, lo, hi, start in fit_parameters(effect_id):
            neutral = next(p.neutral for p in CATALOGUE[effect_id].parameters if p.path == path)
            value = min(max(start * factor, lo), hi)
            if neutral is not None and math.isfinite(neutral) and abs(value - neutral) < 1e-12:
                value = lo + 0.1 * (hi - lo)
            point[path] = value
        out.append(point)
    return out


def base_parameter(path: str) -> BaseParameter:
    """The catalogue's entry for a base parameter (the first effect that names it)."""
    return next(b for e in CATALOGUE.values() for b in e.base if b.path == path)


def new_base(effect_id: str, values: dict) -> list[str]:
    """Base parameters of an effect that the model given by ``values`` does not yet refit."""
    return [b.path for b in CATALOGUE[effect_id].base if b.path not in values]


def base_in(values: dict) -> list[str]:
    """The refitted base parameters among fitted values."""
    return [p for p in values if p in BASE_PATHS]




def mark_of(a: "Fit", b: "Fit") -> float:
    """χ² between two fitted models' predictions against the noise (nan if one failed)."""
    if not (a.ok and b.ok):
        return math.nan
    return mark(a.residual, b.residual)


def best_live(trials, origin: "Fit") -> int:
    """Index of the trial with the lowest χ² among those that change the model (0 if none).

    A start in a dead zone scores as the model without the effect and would win over a live
    start that overshoots, although no fit can move from it (zero gradient).
    """
    live = [(f.chi2, i) for i, f in enumerate(trials) if f.ok and mark_of(f, origin) >= LIVE_CHI2]
    return min(live)[1] if live else 0


@dataclass
class Fit:
    """One fitted model: which added effects, their fitted values, the residual."""

    effects: tuple[str, ...]
    values: dict  # path -> value (fitted paths only)
    stderr: dict
    params: BrakeSystem
    residual: np.ndarray  # normalised, full simulation
    chi2: float
    k: int
    prediction: dict
    ok: bool = True
    #: candidate → :meth:`Search.inert` of this fit (a full simulation each: asked once)
    inert_of: dict = field(default_factory=dict, repr=False)
    #: candidate → the model of :meth:`Search.inert`: this fit with the candidate switched
    #: off (a reduction: back at the model's value), everything else as fitted
    off_of: dict = field(default_factory=dict, repr=False)
    #: base paths → :meth:`Search.base_only` of this fit (a fit each: done once)
    base_only_of: dict = field(default_factory=dict, repr=False)
    #: :meth:`Search.qs_residual` of this fit
    qs_residual: np.ndarray | None = field(default=None, repr=False)
    #: guards the memos above: a step's candidates are fitted in parallel threads
    memo_lock: threading.Lock = field(default_factory=threading.Lock, repr=False,
                                      compare=False)
    base_only_locks: dict = field(default_factory=dict, repr=False, compare=False)


class Search:
    """The state of one diagnosis: record, evaluator, the base set and the fits."""

    def __init__(self, record, params: BrakeSystem, config: str,
                 progress: ProgressCallback | None, workers: int = 1):
        self.record = record
        self.workers = workers
        self.base = params
        self.config = config
        self.ev = Evaluator(record, config)
        self.progress = progress or (lambda info: None)
        self.reference = params  # values the scaled companions scale from
        # effects fitted with the full simulation: the rate-dependent ones, and those whose
        # change the surrogate was found not to follow (surrogate_follows)
        self.full_only: set[str] = set(RATE_DEPENDENT)
        self.starts: dict[str, list[dict]] = {}  # each candidate's starts, out of dead zones
        self.visibility: dict[str, float] = {}  # χ² of each candidate at its catalogue start
        #: effects of the model the search may reduce or remove, with their fit bands
        self.reductions: dict[str, dict] = {}
        #: path → (low, high, start) replacing the catalogue's (the reductions' bands)
        self.limits: dict = {}
        self.reduction_starts: dict[str, list[dict]] = {}

    def allow_reductions(self, effect_ids) -> list[str]:
        """Make the model's effects that can be reduced by their value reduction candidates
        (:func:`reduction_limits`); the ones that can."""
        out = []
        for e in effect_ids:
            limits = reduction_limits(e, self.base)
            if limits is None:
                continue
            self.reductions[e] = limits
            self.limits.update(limits)
            self.reduction_starts[e] = [{p: lo + f * (hi - lo) for p, (lo, hi, _) in
                                         limits.items()} for f in REDUCTION_STARTS]
            out.append(e)
        return out

    # -- building parameter sets
    def params_for(self, effects, values: dict) -> BrakeSystem:
        params = with_effects(self.base, effects) if effects else self.base
        updates = {}
        for e in effects:
            fit_values = {p: values[p] for p in CATALOGUE[e].fit if p in values}
            if fit_values:
                updates.update(effect_values(e, fit_values, self.reference))
        # refitted base parameters are set as they are (they scale nothing)
        updates.update({p: v for p, v in values.items() if p in BASE_PATHS})
        return params.with_values(updates) if updates else params

    def evaluate(self, effects, values) -> Fit:
        k = sum(len(CATALOGUE[e].fit) for e in effects) + len(base_in(values))
        params = self.base
        try:
            params = self.params_for(effects, values)  # refuses values outside a constraint
            prediction = self.ev.full(params)          # between parameters (ParameterError)
        except (ParameterError, SolverError):
            return Fit(tuple(effects), dict(values), {}, params, np.zeros(self.record.n),
                       math.inf, k, {}, ok=False)
        r = self.ev.residual(prediction)
        return Fit(tuple(effects), dict(values), {}, params, r, float(r @ r), k, prediction)

    # -- fitting
    def fit(self, effects: tuple[str, ...], free: list[str], starts: list[dict],
            fixed: dict, reference: Fit, use_full: bool) -> Fit:
        """Fit the ``free`` paths of ``effects`` from each start; the best, checked in full."""
        bounds = {}
        for e in effects:
            for path, lo, hi, start in fit_parameters(e, self.limits):
                bounds[path] = (lo, hi, start)
        for path in free:  # base parameters: a band around the model's nominal value
            if path in BASE_PATHS:
                nominal = self.base.get(path)
                bounds[path] = (*base_parameter(path).bounds(nominal), nominal)
        free = [p for p in free if p in bounds]
        if not free:
            return self.evaluate(effects, fixed)
        scale = np.array([bounds[p][2] if bounds[p][2] > 0 else (bounds[p][1] - bounds[p][0])
                          for p in free])
        lo = np.array([bounds[p][0] for p in free]) / scale
        hi = np.array([bounds[p][1] for p in free]) / scale
        correction = None
        if not use_full:
            correction = reference.residual - self.qs_residual(reference)

        def fun(u):
            values = dict(fixed)
            values.update({p: float(v) for p, v in zip(free, u * scale)})
            try:
                params = self.params_for(effects, values)
                if use_full:
                    return self.ev.residual(self.ev.full(params))
                return self.ev.residual(self.ev.qs(params)) + correction
            except (SolverError, ParameterError):
                return np.full(self.record.n, 1e3)

        sols = []
        for start in starts:
            u0 = np.clip(np.array([start.get(p, fixed.get(p, bounds[p][2])) for p in free]) / scale,
                         lo, hi)
            try:
                sols.append(least_squares(fun, u0, bounds=(lo, hi),
                                          diff_step=FULL_DIFF_STEP if use_full else DIFF_STEP,
                                          x_scale=1.0,
                                          ftol=FTOL, xtol=XTOL,
                                          max_nfev=MAX_NFEV if not use_full else 8 + 6 * len(free),
                                          method="trf"))
            except ValueError:
                continue
        result = best = None
        for sol in sorted(sols, key=lambda s: s.cost):
            values = dict(fixed)
            values.update({p: float(v) for p, v in zip(free, sol.x * scale)})
            result, best = self.evaluate(effects, values), sol
            if result.ok:
                break
        if result is None or not result.ok:
            return result or self.evaluate(effects, fixed)
        for _ in range(RECENTRE if not use_full else 0):
            if abs(result.chi2 - 2 * best.cost) <= 0.01 * result.chi2 + 2.0:
                break  # the surrogate agrees with the full model at its optimum
            # the surrogate drifted from the full model here: re-centre it on this point, refit
            correction = result.residual - self.qs_residual(result)
            try:
                sol = least_squares(fun, best.x, bounds=(lo, hi), diff_step=DIFF_STEP,
                                    ftol=FTOL, xtol=XTOL,
                                    max_nfev=MAX_NFEV // 2, method="trf")
            except ValueError:
                break
            values = dict(fixed)
            values.update({p: float(v) for p, v in zip(free, sol.x * scale)})
            second = self.evaluate(effects, values)
            if not second.ok or second.chi2 >= result.chi2:
                break
            gain = result.chi2 - second.chi2
            result, best = second, sol
            if gain < 0.01 * result.chi2:
                break
        result.stderr = self._stderr(best, free, scale, result)
        return result

    def qs_residual(self, fit: Fit) -> np.ndarray:
        """The surrogate's residual at a fitted model (computed once per model: every
        candidate of a step is corrected by it).

        Where the surrogate cannot follow the drive (:class:`DriveLimitError`) but the full
        model could, the full residual stands in: the correction is then nil and the fit
        sees the surrogate's failures as failed trials.
        """
        with fit.memo_lock:
            if fit.qs_residual is None:
                try:
                    fit.qs_residual = self.ev.residual(self.ev.qs(fit.params))
                except SolverError:
                    fit.qs_residual = fit.residual
            return fit.qs_residual

    def _stderr(self, sol, free, scale, result: Fit) -> dict:
        J = np.asarray(sol.jac, float)
        n = self.record.n
        k = len(free)
        effective = n_eff(result.residual, len(self.record.channels))
        s2 = max(result.chi2 / max(n - k, 1), 1.0) * n / effective
        try:
            cov = np.linalg.pinv(J.T @ J) * s2
            err = np.sqrt(np.clip(np.diag(cov), 0.0, None)) * scale
        except np.linalg.LinAlgError:
            err = np.full(k, np.nan)
        return {p: float(e) for p, e in zip(free, err)}

    def probe(self, current: Fit, candidate: str, start: dict) -> tuple[dict, Fit, bool]:
        """The candidate added at ``start`` in the full simulation, moved out of a dead zone.

        A threshold-type parameter has no effect below the level at which its term starts to
        act (a booster jump-in below the pressure the booster gives at its threshold force
        anyway, about 15 bar for the thesis car), so its gradient there is nil just as at the
        neutral value. A start whose model differs from the current one by less than
        :data:`LIVE_CHI2` is moved half-way to the parameter's upper fit bound, at most three
        times. Returns the start, the model there, and whether the candidate is **dead**:
        still without a mark after the third move (a jump-in of 36 bar, a valve clearance of
        9.1 mm), so that no fit could make it show in this record. A candidate with base
        parameters not yet refitted is never dead: it is fitted on the base-only refit, where
        they may have moved (a jump-in dead at the model's threshold force may show at 0.85 of
        it).
        """
        pars = {p.path: p for p in CATALOGUE[candidate].parameters}
        movable = {path: hi for path, _, hi, _ in fit_parameters(candidate, self.limits)
                   if pars[path].neutral is not None and math.isfinite(pars[path].neutral)}
        start = dict(start)
        for attempt in range(4):
            trial = self.evaluate((*current.effects, candidate), {**current.values, **start})
            mark = mark_of(trial, current)
            if attempt == 0:
                self.visibility.setdefault(candidate, mark)
            if not trial.ok or mark >= LIVE_CHI2 or not movable:
                return start, trial, False
            if attempt == 3:
                if new_base(candidate, current.values):
                    return start, trial, False
                break
            start.update({path: 0.5 * (start[path] + hi) for path, hi in movable.items()})
        # dead up to near its upper fit bound: the record cannot show this effect here
        return start, trial, True

    def not_identifiable(self, current: Fit, effect_ids) -> list[Unidentifiable]:
        """Effects whose mark at their catalogue size is below what this record resolves.

        The mark is the χ² between the model with the effect at its catalogue start value
        (the size the catalogue takes as typical: jump-in 10 bar, clearance 0.1 mm, ...) and
        without it, against the record's noise, measured when the effect was first a
        candidate (or on the final model). Below ``SIGNIFICANCE + k ln n``, or below the
        ``MIN_GAIN n`` an addition must remove, no fit could add it, so its absence from the
        diagnosis says nothing about the car.
        """
        out = []
        for e in effect_ids:
            if e not in self.visibility:  # the search stopped before it was a candidate
                trial = self.evaluate((*current.effects, e),
                                      {**current.values, **start_points(e)[0]})
                self.visibility[e] = mark_of(trial, current)
            k = len(CATALOGUE[e].fit)
            needed = max(SIGNIFICANCE + k * math.log(self.record.n), MIN_GAIN * self.record.n)
            seen = self.visibility[e]
            if math.isfinite(seen) and seen < needed:
                specs = field_specs()
                out.append(Unidentifiable(e, seen, needed, {
                    path: (start, specs[path].unit) for path, _, _, start in fit_parameters(e)}))
        return out

    def inert(self, fit: Fit, candidate: str) -> bool:
        """Whether the fitted candidate leaves the model as it is without it.

        The fitted model against the same one with the candidate switched off (full
        simulation): a change below :data:`LIVE_CHI2` means the effect ended where its term
        does not act (at its neutral value, in a dead zone, a knee above the record's
        pressures), and the fit's gain came from refitting the earlier additions.
        """
        if candidate not in fit.inert_of:
            others = tuple(e for e in fit.effects if e != candidate)
            off = self.evaluate(others, {p: v for p, v in fit.values.items()
                                         if p not in CATALOGUE[candidate].fit})
            fit.off_of[candidate] = off
            fit.inert_of[candidate] = bool(off.ok and mark_of(fit, off) < LIVE_CHI2)
        return fit.inert_of[candidate]

    def surrogate_follows(self, current: Fit, candidate: str, trial: Fit) -> bool:
        """Whether the quasi-static surrogate follows the full model's change for a candidate.

        The change of the normalised residual from the current model to ``trial`` (the
        candidate added at its first start), full simulation against surrogate: the surrogate
        is used when their difference is below :data:`SURROGATE_TOLERANCE` of the full change.
        """
        if candidate in self.full_only:
            return False
        if not trial.ok:
            return True
        d_full = trial.residual - current.residual
        d_qs = self.qs_residual(trial) - self.qs_residual(current)
        size = float(np.linalg.norm(d_full))
        return size == 0.0 or float(np.linalg.norm(d_full - d_qs)) <= SURROGATE_TOLERANCE * size

    def fit_candidate(self, current: Fit, candidate: str, added: tuple[str, ...]) -> Fit:
        """Add one effect to the current model and fit it (and the earlier additions)."""
        effects = (*added, candidate)
        # probed at every step: where a threshold-type term starts to act moves with the model
        points = (self.starts.get(candidate) or self.reduction_starts.get(candidate)
                  or start_points(candidate))
        first, trial, dead = self.probe(current, candidate, points[0])
        if dead:  # no mark up to near its upper fit bound: nothing to fit
            trial.inert_of[candidate] = True
            return trial
        if candidate not in self.starts:  # the first step it is a candidate
            if not self.surrogate_follows(current, candidate, trial):
                self.full_only.add(candidate)
            if first != points[0]:  # the catalogue start was dead: so may the others be
                points = [first] + [self.probe(current, candidate, point)[0]
                                    for point in points[1:]]
            self.starts[candidate] = points
        elif first != points[0]:
            points = [first, *points[1:]]
        if candidate in self.full_only:
            return self._fit_in_full(current, candidate, added, points, trial)
        refit = ([p for e in added if e not in self.full_only for p in CATALOGUE[e].fit]
                 + base_in(current.values))
        free = refit + list(CATALOGUE[candidate].fit) + new_base(candidate, current.values)
        fixed = {p: v for p, v in current.values.items() if p not in refit}
        starts = []
        for point in points:  # from the current fit
            starts.append({**{p: current.values[p] for p in refit}, **point})
        if refit:  # from the nominal base: earlier additions back at their start values
            nominal = {p: s for e in added if e not in self.full_only
                       for p, _, _, s in fit_parameters(e, self.limits)}
            starts.append({**nominal, **points[0]})
        return self.fit(effects, free, starts, fixed, current, use_full=False)

    def polish(self, fit: Fit, candidate: str) -> Fit:
        """The candidate's own parameters refitted in the full simulation from the surrogate's
        optimum, the rest held (8 + 6 k simulations at most). The surrogate's correction is
        exact only at the model it was centred on: a 0.2 mm pad clearance came back at
        0.194 mm with a score of 4.5, and the next step added entrained air to make up the
        difference. A candidate fitted in full is returned as it is."""
        own = list(CATALOGUE[candidate].fit)
        if (candidate in self.full_only or not fit.ok
                or not all(p in fit.values for p in own)):
            return fit
        fixed = {p: v for p, v in fit.values.items() if p not in own}
        polished = self.fit(fit.effects, own, [{p: fit.values[p] for p in own}], fixed, fit,
                            use_full=True)
        if not polished.ok or polished.chi2 >= fit.chi2:
            return fit
        polished.stderr = {**fit.stderr, **polished.stderr}
        return polished

    def _fit_in_full(self, current: Fit, candidate: str, added: tuple[str, ...],
                     points: list[dict], trial: Fit) -> Fit:
        """A candidate the surrogate does not follow, fitted with the full simulation.

        Each evaluation costs a simulation, so: the candidate's own parameters alone, from
        the better of its first two starts (a least-squares run from each would cost ~25
        simulations; ``trial``, the probe, has simulated the first), on the current model
        with the candidate's base parameters refitted (:meth:`base_only`); then, when it
        improves the fit, the earlier additions and the base parameters (the candidate's and
        those refitted before) refitted around that point on the surrogate, re-centred there,
        with the candidate held at its values (~100 surrogate evaluations and a few
        simulations where a joint fit in full took ~80 simulations); when that moved the
        model by more than :data:`SIGNIFICANCE`, the candidate is refitted alone once more
        from the new point. With an earlier full-simulation effect, everything is refitted
        together in full. The candidate's standard errors are those of its own fit, given
        the others.
        """
        effects = (*added, candidate)
        own = list(CATALOGUE[candidate].fit)
        added_base = new_base(candidate, current.values)
        # on top of the base-only refit (cheap, and the reference the candidate is judged
        # against): a jump-in fitted with the threshold force 10 % off, the threshold refitted
        # afterwards, ended at χ² 6204 where the base-only refit had 4897 and the truth 4427
        origin = self.base_only(current, added_base) if added_base else current
        if origin is not current:
            trial = self.evaluate(effects, {**origin.values, **points[0]})
        other = self.evaluate(effects, {**origin.values, **points[1]})
        start = points[best_live((trial, other), origin)]
        alone = self.fit(effects, own, [start], dict(origin.values), origin, use_full=True)
        refit = ([p for e in added for p in CATALOGUE[e].fit] + base_in(current.values)
                 + added_base)
        if (not refit or not alone.ok or alone.chi2 >= origin.chi2
                or self.inert(alone, candidate)):
            return alone

        def at(fit: Fit, paths) -> dict:
            return {p: fit.values.get(p, self.base.get(p)) for p in paths}

        if any(e in self.full_only for e in added):
            fixed = {p: v for p, v in current.values.items() if p not in refit}
            joint = self.fit(effects, refit + own, [at(alone, refit + own)], fixed, current,
                             use_full=True)
            return joint if joint.ok and joint.chi2 <= alone.chi2 else alone
        fixed = {p: v for p, v in alone.values.items() if p not in refit}
        joint = self.fit(effects, refit, [at(alone, refit)], fixed, alone, use_full=False)
        if not joint.ok or joint.chi2 > alone.chi2:
            return alone
        joint.stderr = {**alone.stderr, **joint.stderr}
        # the candidate's base parameters are refitted with it in full: the surrogate moved a
        # primary spring preload 10 % off (77 N) to 74.9 N beside seal friction, where the
        # full simulation's χ² is lower at 77 N (5221 against 5352)
        again_free = own + added_base
        if alone.chi2 - joint.chi2 < SIGNIFICANCE and not added_base:
            return joint
        fixed = {p: v for p, v in joint.values.items() if p not in again_free}
        again = self.fit(effects, again_free, [at(joint, again_free)], fixed, joint,
                         use_full=True)
        if not again.ok or again.chi2 > joint.chi2:
            return joint
        again.stderr = {**joint.stderr, **again.stderr}
        return again

    def fit_candidates(self, current: Fit, pool: list[str], step_no: int) -> dict[str, Fit]:
        """Every candidate of a step fitted (:meth:`fit_candidate`), in pool order.

        The fits are independent (each reads the current model and writes its own
        candidate's entries, and the memos of the current model, :meth:`qs_residual` and
        :meth:`base_only`, which are computed once under a lock), so they run in
        :attr:`workers` threads: the compiled kernels release the GIL, and most of a fit is
        their time. The result, evaluation count included, does not depend on the number of
        threads. Progress is reported from the calling thread, as each candidate's fit starts
        (the app's progress bar must be updated from the thread that runs the page). An
        error or an interrupt stops the other fits at their next model evaluation.
        """
        def one(cand: str) -> Fit:
            fit = self.fit_candidate(current, cand, tuple(current.effects))
            if fit.ok and not at_neutral(fit, cand):
                self.inert(fit, cand)  # the step asks it next: a full simulation, in parallel
            return fit

        def announce(i: int, cand: str) -> None:
            self.progress({"stage": "fit", "step": step_no, "candidate": cand, "index": i,
                           "total": len(pool),
                           "message": f"step {step_no}: fitting {cand} "
                                      f"({CATALOGUE[cand].title}) [{i}/{len(pool)}]"})

        if self.workers <= 1 or len(pool) <= 1:
            fits = {}
            for i, cand in enumerate(pool, start=1):
                announce(i, cand)
                fits[cand] = one(cand)
            return fits
        fits, queue, running = {}, list(enumerate(pool, start=1)), {}
        with ThreadPoolExecutor(max_workers=self.workers,
                                thread_name_prefix="brakecalc-diagnose") as pool_:
            try:
                while queue or running:
                    while queue and len(running) < self.workers:
                        i, cand = queue.pop(0)
                        announce(i, cand)
                        running[pool_.submit(one, cand)] = cand
                    done, _ = wait(running, return_when=FIRST_COMPLETED)
                    for future in done:
                        fits[running.pop(future)] = future.result()
            except BaseException:
                # an error or Ctrl-C: start nothing more, and stop the running fits at their
                # next model evaluation (leaving the pool waits for them)
                self.ev.stop.set()
                for future in running:
                    future.cancel()
                raise
        return {cand: fits[cand] for cand in pool}

    def base_only(self, current: Fit, paths: list[str]) -> Fit:
        """The current model with these base parameters refitted, and no effect added.

        The reference a candidate that refits them is scored against (see the module
        docstring, "fairness"): quasi-static path, from the current values, once per model
        and set of base parameters (a full-simulation candidate is also fitted on top of it,
        :meth:`_fit_in_full`).
        """
        if not paths:
            return current
        key = tuple(sorted(paths))
        with current.memo_lock:  # one lock per key: other keys are computed meanwhile
            lock = current.base_only_locks.setdefault(key, threading.Lock())
        with lock:
            if key not in current.base_only_of:
                refit = ([p for e in current.effects if e not in self.full_only
                          for p in CATALOGUE[e].fit] + base_in(current.values))
                fixed = {p: v for p, v in current.values.items() if p not in refit}
                start = {p: current.values.get(p, self.base.get(p)) for p in refit + paths}
                fit = self.fit(current.effects, refit + paths, [start], fixed, current,
                               use_full=False)
                current.base_only_of[key] = (fit if fit.ok and fit.chi2 < current.chi2
                                             else current)
            return current.base_only_of[key]

    def refit_without(self, current: Fit, drop: str) -> Fit:
        effects = tuple(e for e in current.effects if e != drop)
        kept_base = {b.path for e in effects for b in CATALOGUE[e].base}
        values = {p: v for p, v in current.values.items() if p not in CATALOGUE[drop].fit
                  and (p not in BASE_PATHS or p in kept_base)}
        free = ([p for e in effects if e not in self.full_only for p in CATALOGUE[e].fit]
                + base_in(values))
        fixed = {p: v for p, v in values.items() if p not in free}
        starts = [{p: values[p] for p in free}]
        return self.fit(effects, free, starts, fixed, current, use_full=False)


# ----------------------------------------------------------------------------- results



def parameter_block(fit: Fit, effect_ids, nominal: BrakeSystem | None = None,
                    limits: dict | None = None) -> dict[str, FittedParameter]:
    """Fitted parameters of the effects; with ``nominal``, also their refitted base parameters
    (``base``, at a bound of the band around the nominal value); ``limits`` as in
    :func:`fit_parameters`."""
    specs = field_specs()
    rows = []
    for e in effect_ids:
        rows += [(path, lo, hi, False) for path, lo, hi, _ in fit_parameters(e, limits)]
        if nominal is not None:
            rows += [(b.path, *b.bounds(nominal.get(b.path)), True) for b in CATALOGUE[e].base]
    out = {}
    for path, lo, hi, is_base in rows:
        if path not in fit.values or path in out:
            continue
        v, err = fit.values[path], fit.stderr.get(path)
        out[path] = FittedParameter(
            v, err, specs[path].unit,
            bool(resolved_at(v, lo, err, lo, hi) or resolved_at(v, hi, err, lo, hi)),
            is_base, nominal.get(path) if is_base else None)
    return out


def constrained(fit: Fit, effect_id: str, limits: dict | None = None) -> bool:
    """Whether a fitted parameter of the effect ended at a fit bound."""
    return any(v.at_bound for v in parameter_block(fit, [effect_id], limits=limits).values())


def at_neutral(fit: Fit, effect_id: str) -> bool:
    """Whether every fitted parameter of the effect ended at its neutral value."""
    pars = {p.path: p for p in CATALOGUE[effect_id].parameters}
    for path, lo, hi, _ in fit_parameters(effect_id):
        neutral = pars[path].neutral
        if neutral is None or not math.isfinite(neutral) or path not in fit.values:
            return False
        if not resolved_at(fit.values[path], neutral, fit.stderr.get(path), lo, hi):
            return False
    return True
