"""The statistics of a diagnosis: effective sample count, BIC, significance, ambiguity,
dominance and the tests of a fitted parameter against a bound or its neutral value.

Small functions on numbers and residual arrays; the search (:mod:`.search`) decides with them.
The criterion is ``BIC = χ² n_eff / n + k ln n_eff`` with χ² of the residual normalised by the
estimated sensor noise and ``n_eff`` the sample count corrected for the residual's
autocorrelation (``docs/design/diagnosis.md`` derives it and gives the constants' reasons).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["SIGNIFICANCE", "MIN_GAIN", "AMBIGUITY", "DOMINANCE", "AT_NOISE", "NEAR_NOISE",
           "BOUND_SIGMAS",
           "BOUND_TOLERANCE", "LIVE_CHI2", "Score", "rho", "n_eff", "bic", "dispersion",
           "mark", "dominates", "resolved_at", "alternatives_of", "misfit_alternatives",
           "region_fixed", "MISFIT_SCORE", "MOST"]

#: BIC decrease an effect must bring to be added (and keep to stay) [-]
SIGNIFICANCE = 30.0
#: ... and the χ² per sample it must remove, in noise variances (the sensor noise; under a
#: force drive the effective noise, ``Record.scale``; a mark of a fifth of it, RMS): on a long record a BIC decrease of 30 takes far less, and a mark that
#: small is below the lumped model's own form error (the true parameters of a record made by
#: other laws score 1.1, i.e. χ²/n 1.2), so it cannot be told from a refit of that error [-]
MIN_GAIN = 0.04
#: Candidates whose BIC is within this of the best cannot be told apart [-]
AMBIGUITY = 6.0
#: A best candidate with a parameter at a fit bound is named alone only when its BIC decrease
#: exceeds every unconstrained significant rival's by this share of itself [-]
DOMINANCE = 0.1
#: Score (RMS residual / noise) at which the model counts as fitting within noise [-]
AT_NOISE = 1.05
#: Up to this score, a residual no effect improves is called noise in the verdict [-]
NEAR_NOISE = 1.5
#: A fitted parameter within this many standard errors of a bound is "at the bound", and of
#: its neutral value "at neutral" [-]
BOUND_SIGMAS = 2.0
#: ... or, when the fit gave no standard error, within this share of its fit range [-]
BOUND_TOLERANCE = 0.01
#: A change of the model by less than this χ² is no change (a dead zone, an inert term) [-]
LIVE_CHI2 = 1.0
#: Ambiguity under misfit: when the best candidate leaves a score above this, every
#: significant rival that also removes :data:`MOST` of the excess χ² is an alternative [-]
MISFIT_SCORE = 1.5
#: ... "most": this share of the current model's χ² above the noise (χ² = n) [-]
MOST = 0.5


@dataclass(frozen=True)
class Score:
    """How one candidate of a step scores: its BIC decrease against the base-only refit
    (``delta_bic``, what the effect itself adds) and against the current model
    (``delta_bic_vs_current``, how candidates compare with each other), and its error score."""

    effect: str
    delta_bic: float
    delta_bic_vs_current: float
    score: float
    constrained: bool = False  # a fitted parameter ended at a fit bound
    #: χ² per sample the effect removes against the same reference as ``delta_bic``, in
    #: noise variances [-] (inf: not measured, the BIC alone decides)
    gain: float = math.inf

    @property
    def significant(self) -> bool:
        return self.delta_bic >= SIGNIFICANCE and self.gain >= MIN_GAIN

    def to_dict(self) -> dict:
        return {"effect": self.effect, "delta_bic": self.delta_bic,
                "delta_bic_vs_current": self.delta_bic_vs_current, "score": self.score,
                "gain": self.gain if math.isfinite(self.gain) else None}


def rho(r: np.ndarray) -> float:
    """Lag-1 autocorrelation of a residual, clipped to [0, 0.999] [-].

    Examples
    --------
    >>> round(rho(np.array([1.0, 1.0, -1.0, -1.0, 1.0, 1.0, -1.0, -1.0])), 3)
    0.125
    """
    r = r - r.mean()
    den = float(np.dot(r, r))
    if den <= 0:
        return 0.0
    return float(np.clip(np.dot(r[1:], r[:-1]) / den, 0.0, 0.999))


def n_eff(residual: np.ndarray, n_channels: int) -> float:
    """Effective number of independent samples of a residual, ``Σ n_c (1 - ρ_c)/(1 + ρ_c)``
    over its channels (a lag-1 autoregressive residual), at least 10 [-].

    Examples
    --------
    >>> n_eff(np.tile([1.0, -1.0], 50), 1)  # white-like: every sample counts
    100.0
    """
    parts = np.split(residual, n_channels)
    total = sum(len(p) * (1 - rho(p)) / (1 + rho(p)) for p in parts)
    return float(max(total, 10.0))


def bic(chi2: float, k: int, n: int, n_eff: float) -> float:
    """Bayesian information criterion with an effective sample count [-].

    .. math:: \\mathrm{BIC} = \\chi^2 \\, n_{eff} / n + k \\ln n_{eff}

    Examples
    --------
    >>> round(bic(200.0, 2, 100, 50.0), 3)  # 100 + 2 ln 50
    107.824
    """
    return chi2 * n_eff / n + k * math.log(n_eff)


def dispersion(chi2: float, n: int, k: int) -> float:
    """χ² per degree of freedom of the better model, at least 1: the noise estimate is a lower
    bound, so χ² is scaled by it before the BICs are compared [-]."""
    return max(1.0, chi2 / max(n - k, 1))


def mark(residual_a: np.ndarray, residual_b: np.ndarray) -> float:
    """χ² between two models' predictions against the record's noise (their normalised
    residuals' difference, squared and summed) [-]."""
    return float(np.sum((residual_a - residual_b) ** 2))


def dominates(delta_best: float, delta_rival: float) -> bool:
    """Whether a BIC decrease is clearly larger than a significant rival's.

    By :data:`SIGNIFICANCE` and by :data:`DOMINANCE` of itself: the χ² of a residual that is not
    white noise carries an uncertainty that grows with the size of the mark.

    Examples
    --------
    >>> dominates(500.0, 20.0), dominates(500.0, 480.0), dominates(1.9e7, 1.6e7)
    (True, False, True)
    """
    if delta_rival < SIGNIFICANCE:
        return True
    return delta_best - delta_rival >= max(SIGNIFICANCE, DOMINANCE * delta_best)


def resolved_at(value: float, target: float, stderr, lo: float, hi: float) -> bool:
    """Whether a fitted value cannot be told from ``target`` (a bound, the neutral value).

    Within :data:`BOUND_SIGMAS` standard errors of it, or within :data:`BOUND_TOLERANCE` of
    the fit range ``[lo, hi]`` when the fit gave no usable error.

    Examples
    --------
    >>> resolved_at(0.008, 0.0, 0.001, 0.0, 1.0), resolved_at(0.008, 0.0, None, 0.0, 1.0)
    (False, True)
    """
    err = stderr if stderr is not None and math.isfinite(stderr) and stderr > 0 else None
    if err is None:
        return abs(value - target) <= BOUND_TOLERANCE * (hi - lo)
    return abs(value - target) <= max(BOUND_SIGMAS * err, 1e-9 * (hi - lo))


def alternatives_of(best: Score, rivals: list[Score]) -> list[str]:
    """The candidates the best one cannot be told apart from.

    Every significant rival whose BIC against the current model is within :data:`AMBIGUITY` of
    the best's; and, when the best has a parameter at a fit bound (the mark of a look-alike
    absorbing another effect's mark), every significant rival without one that it does not
    clearly :func:`dominates`.

    Examples
    --------
    >>> best = Score("a", 100.0, 100.0, 1.0, constrained=True)
    >>> alternatives_of(best, [Score("b", 97.0, 97.0, 1.0), Score("c", 80.0, 80.0, 1.2),
    ...                        Score("d", 10.0, 10.0, 2.0)])
    ['b', 'c']
    """
    out = [r.effect for r in rivals if r.significant
           and best.delta_bic_vs_current - r.delta_bic_vs_current < AMBIGUITY]
    if best.constrained:
        out += [r.effect for r in rivals if r.effect not in out and r.significant
                and not r.constrained
                and not dominates(best.delta_bic_vs_current, r.delta_bic_vs_current)]
    return out


def misfit_alternatives(chi2_current: float, n: int, best_chi2: float,
                        rivals: dict[str, float]) -> list[str]:
    """Rivals that explain most of the disagreement, when the best leaves a misfit.

    When the best candidate's score ``√(χ²/n)`` stays above :data:`MISFIT_SCORE`, its law is
    not the record's, and a rival that removes :data:`MOST` of the excess ``χ²_current - n``
    as well is as likely the effect (a clearance taken up over 0-1 bar is fitted by entrained
    air and by the threshold-pressure clearance alike, neither to the noise).

    Parameters
    ----------
    chi2_current : float
        χ² of the current model [-]
    n : int
        Samples compared [-]
    best_chi2 : float
        χ² of the best candidate [-]
    rivals : dict
        Significant rival → its χ² [-]

    Examples
    --------
    >>> misfit_alternatives(10000.0, 1000, 4000.0, {"b": 5000.0, "c": 8000.0})
    ['b']
    >>> misfit_alternatives(10000.0, 1000, 1500.0, {"b": 1600.0})  # the best is at noise
    []
    """
    excess = chi2_current - n
    if excess <= 0 or math.sqrt(best_chi2 / n) <= MISFIT_SCORE \
            or chi2_current - best_chi2 < MOST * excess:
        return []
    return [r for r, chi2 in rivals.items() if chi2_current - chi2 >= MOST * excess]


def region_fixed(masks: dict[str, np.ndarray], before: np.ndarray, after: np.ndarray,
                 n_channels: int) -> str:
    """The region whose squared normalised residual fell most from ``before`` to ``after``."""
    b = np.split(before ** 2, n_channels)
    a = np.split(after ** 2, n_channels)
    gain = {}
    for region, mask in masks.items():
        if region == "overall" or not mask.any():
            continue
        gain[region] = sum(float(bb[mask].sum() - aa[mask].sum()) for bb, aa in zip(b, a))
    return max(gain, key=gain.get) if gain else "overall"
