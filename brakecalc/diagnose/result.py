"""What a diagnosis found, as typed results: error blocks, fitted parameters, steps, the
verdict.

:class:`DiagnosisResult` is what :func:`brakecalc.diagnose.diagnose` returns; its
:meth:`~DiagnosisResult.to_dict` is the JSON document of ``brakecalc diagnose --json``
(``"format": "brakecalc-diagnose/1"``, the README's contract), its frames feed the report
workbook (:mod:`brakecalc.fileio.reports`) and the app. :func:`verdict` puts the finding in one
or two sentences.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from brakecalc.channels import CHANNELS
from brakecalc.effects import CATALOGUE, active
from brakecalc.jsonable import clean
from brakecalc.params import BrakeSystem

from .scoring import AT_NOISE, NEAR_NOISE, Score, resolved_at

__all__ = ["JSON_FORMAT", "RegionError", "ErrorBlock", "FittedParameter", "Step", "Removal",
           "Unidentifiable", "DiagnosisResult", "verdict"]

JSON_FORMAT = "brakecalc-diagnose/1"


@dataclass(frozen=True)
class RegionError:
    """Score (RMS residual / noise over every channel) and RMSE per channel of one region."""

    score: float | None
    rmse: dict[str, float | None]  # channel -> RMSE in its canonical unit

    def to_dict(self) -> dict:
        return {"score": clean(self.score), "rmse": clean(self.rmse)}


@dataclass(frozen=True)
class ErrorBlock:
    """How far a model is from the record: overall and by region (the README's ERROR)."""

    score: float | None
    rmse: dict[str, float | None]  # channel -> overall RMSE in its canonical unit
    regions: dict[str, RegionError]

    @classmethod
    def of(cls, record, prediction: dict) -> "ErrorBlock":
        """The errors of a prediction at the record's samples, overall and per region."""
        blocks = {}
        for region, mask in record.masks().items():
            rmse, z2, n = {}, 0.0, 0
            for c in record.channels:
                e = (prediction[c] - record.y[c])[mask]
                z = (e / (np.broadcast_to(record.scale(c), mask.shape)[mask]))
                ok = np.isfinite(e)
                e, z = e[ok], z[ok]
                rmse[c] = float(np.sqrt(np.mean(e ** 2))) if e.size else None
                z2 += float(np.sum(z ** 2))
                n += e.size
            blocks[region] = RegionError(math.sqrt(z2 / n) if n else None, rmse)
        overall = blocks.pop("overall")
        return cls(overall.score, overall.rmse, blocks)

    def to_dict(self) -> dict:
        return {"score": clean(self.score),
                "rmse": {c: {"value": clean(v), "unit": CHANNELS[c].unit}
                         for c, v in self.rmse.items()},
                "regions": {r: v.to_dict() for r, v in self.regions.items()}}


@dataclass(frozen=True)
class FittedParameter:
    """One fitted parameter: value and standard error in the parameter's unit, whether it
    ended at a fit bound, and for a refitted base parameter its nominal value."""

    value: float
    stderr: float | None
    unit: str
    at_bound: bool
    base: bool = False
    nominal: float | None = None

    @property
    def moved(self) -> bool:
        """A base parameter that the fit moved off its nominal value, beyond its error."""
        return self.base and not resolved_at(self.value, self.nominal, self.stderr, 0.0,
                                             self.nominal)

    def to_dict(self) -> dict:
        out = {"value": clean(self.value), "stderr": clean(self.stderr), "unit": self.unit,
               "at_bound": self.at_bound, "base": self.base}
        if self.base:
            out["nominal"] = clean(self.nominal)
        return out


@dataclass
class Step:
    """One effect added by the diagnosis."""

    effect: str
    alternatives: list[str]
    parameters: dict[str, FittedParameter]
    region: str  # the one it fixed most
    delta_bic: float
    error_before: ErrorBlock
    error_after: ErrorBlock
    description: str
    separate_by: str | None
    prediction: pd.DataFrame  # the model after this step at the record's times
    candidates: list[Score]  # the step's fits, best first
    #: "added" (an effect the model lacked), "reduced" or "removed" (one it had too much of)
    direction: str = "added"
    #: a reduction's fitted parameters as the model had them [parameter unit]
    model_values: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"effect": self.effect, "direction": self.direction,
                "model_values": clean(self.model_values),
                "title": CATALOGUE[self.effect].title,
                "description": self.description, "alternatives": list(self.alternatives),
                "separate_by": self.separate_by,
                "parameters": {p: v.to_dict() for p, v in self.parameters.items()},
                "region": self.region, "delta_bic": clean(self.delta_bic),
                "error_before": self.error_before.to_dict(),
                "error_after": self.error_after.to_dict(),
                "candidates": [clean(c.to_dict()) for c in self.candidates]}


@dataclass(frozen=True)
class Removal:
    """An earlier addition dropped on the backward pass after a later step."""

    effect: str
    after_step: int
    delta_bic: float

    def to_dict(self) -> dict:
        return {"effect": self.effect, "after_step": self.after_step,
                "delta_bic": clean(self.delta_bic)}


@dataclass(frozen=True)
class Unidentifiable:
    """An effect not found that the record could not have shown at its catalogue size: its
    mark (χ² against the noise) and what a detection takes."""

    effect: str
    visibility: float
    needed: float
    parameters: dict[str, tuple[float, str]]  # path -> (size tried, unit)

    def text(self) -> str:
        """The entry in words: the effect, the size tried, its mark."""
        size = ", ".join(f"{path} = {value:.3g} {unit}"
                         for path, (value, unit) in self.parameters.items())
        return (f"{self.effect} ({size} leaves χ² {self.visibility:.2g} against the noise, "
                f"{self.needed:.0f} needed)")

    def to_dict(self) -> dict:
        return {"effect": self.effect, "visibility": clean(self.visibility),
                "needed": clean(self.needed),
                "parameters": {p: {"value": clean(v), "unit": u}
                               for p, (v, u) in self.parameters.items()}}


@dataclass
class DiagnosisResult:
    """What the diagnosis found: errors before and after, the steps, the verdict."""

    config: str
    input_channel: str
    record: object  # the Record the search ran on
    start_effects: tuple[str, ...]
    noise: dict[str, float]  # channel -> noise estimate, canonical unit
    initial_error: ErrorBlock
    final_error: ErrorBlock
    steps: list[Step]
    removed: list[Removal]
    final_parameters: dict[str, FittedParameter]
    stop_reason: str
    not_detected: list[str]
    initial_prediction: pd.DataFrame
    final_prediction: pd.DataFrame
    params: BrakeSystem  # the starting set
    final_params: BrakeSystem
    provenance: dict = field(default_factory=dict)
    n_evaluations: int = 0
    wall_time_s: float = 0.0
    notes: list[str] = field(default_factory=list)
    not_identifiable: list[Unidentifiable] = field(default_factory=list)
    #: the CalibrationResult the search started from (None: none)
    calibration: object = None
    verdict: str = ""

    @property
    def found(self) -> list[str]:
        """Effects in the final model that the diagnosis added."""
        in_model = active(self.final_params)
        return [e for e in dict.fromkeys(s.effect for s in self.steps)
                if e in in_model and e not in self.start_effects]

    def to_dict(self) -> dict:
        """The JSON document of ``brakecalc diagnose --json`` (README)."""
        return {
            "format": JSON_FORMAT,
            "config": self.config,
            "input_channel": self.input_channel,
            "n_samples": len(self.record.time),
            "start_effects": list(self.start_effects),
            "noise": {c: {"value": clean(v), "unit": CHANNELS[c].unit}
                      for c, v in self.noise.items()},
            "initial_error": self.initial_error.to_dict(),
            "final_error": self.final_error.to_dict(),
            "steps": [s.to_dict() for s in self.steps],
            "removed": [r.to_dict() for r in self.removed],
            "final_parameters": {p: v.to_dict() for p, v in self.final_parameters.items()},
            "stop_reason": self.stop_reason,
            "not_detected": list(self.not_detected),
            "not_identifiable": [u.to_dict() for u in self.not_identifiable],
            "verdict": self.verdict,
            "n_evaluations": self.n_evaluations,
            "wall_time_s": self.wall_time_s,
            "notes": list(self.notes),
            "calibration": (self.calibration.to_dict() if self.calibration is not None
                            else None),
        }

    def summary(self) -> dict:
        return {"verdict": self.verdict, "config": self.config,
                "initial_score": self.initial_error.score,
                "final_score": self.final_error.score,
                "effects_added": ", ".join(s.effect for s in self.steps) or "-",
                "effects_removed": ", ".join(r.effect for r in self.removed) or "-",
                "stop_reason": self.stop_reason, "n_evaluations": self.n_evaluations,
                "wall_time_s": self.wall_time_s}

    def errors_frame(self) -> pd.DataFrame:
        """Score and RMSE per model (original, after each step), region and channel."""
        rows = []
        models = [("original", self.initial_error)] + [
            (f"step {i + 1}: +{s.effect}", s.error_after) for i, s in enumerate(self.steps)]
        for label, err in models:
            for region, values in err.regions.items():
                row = {"model": label, "region": region, "score": values.score}
                for c, v in values.rmse.items():
                    row[f"rmse_{c}"] = v
                rows.append(row)
        return pd.DataFrame(rows)

    def steps_frame(self) -> pd.DataFrame:
        """One row per step and fitted parameter."""
        rows = []
        for i, s in enumerate(self.steps, start=1):
            for path, p in s.parameters.items():
                rows.append({"step": i, "effect": s.effect,
                             "alternatives": ", ".join(s.alternatives) or "-",
                             "region": s.region, "delta_bic": s.delta_bic,
                             "score_before": s.error_before.score,
                             "score_after": s.error_after.score, "parameter": path,
                             "value": p.value, "stderr": p.stderr, "unit": p.unit,
                             "at_bound": p.at_bound, "description": s.description})
        return pd.DataFrame(rows, columns=["step", "effect", "alternatives", "region",
                                           "delta_bic", "score_before", "score_after",
                                           "parameter", "value", "stderr", "unit", "at_bound",
                                           "description"])

    def overlay_frame(self) -> pd.DataFrame:
        """time_s, the input, and measured / original / each step's channels side by side."""
        rec = self.record
        out = {"time_s": rec.time, rec.input_channel: rec.data[rec.input_channel].to_numpy(float),
               "region": rec.region, "threshold_jump_in": rec.window}
        for c in rec.channels:
            out[f"measured_{c}"] = rec.y[c]
        for c in rec.channels:
            out[f"original_{c}"] = self.initial_prediction[c].to_numpy(float)
        for i, s in enumerate(self.steps, start=1):
            for c in rec.channels:
                out[f"step{i}_{c}"] = s.prediction[c].to_numpy(float)
        return pd.DataFrame(out)


def _names(ids) -> str:
    ids = list(ids)
    return ids[0] if len(ids) == 1 else ", ".join(ids[:-1]) + " and " + ids[-1]


def verdict(res: DiagnosisResult) -> str:
    """One sentence on what is missing, one on what the record could not have shown, and,
    after a calibration, the base parameters outside their tolerance."""
    return _finding(res) + _unresolved(res) + _calibration_findings(res)


def _calibration_findings(res: DiagnosisResult) -> str:
    if res.calibration is None:
        return ""
    found = res.calibration.findings()
    if not found:
        return (" Calibration: every calibrated base parameter is within its tolerance"
                + (" or not separable by this record." if res.calibration.groups else "."))
    return " Calibration: " + "; ".join(found) + "."


def _unresolved(res: DiagnosisResult) -> str:
    if not res.not_identifiable:
        return ""
    items = [u.text() for u in res.not_identifiable]
    return (f" Not identifiable from this record at a typical size: {'; '.join(items)}; "
            "that the diagnosis did not add "
            + ("it" if len(items) == 1 else "them") + " says nothing about the car.")


def _look_at(res: DiagnosisResult) -> str:
    if res.calibration is None:
        return "look at the base parameters or at an effect outside the catalogue"
    return ("the base parameters were calibrated within their tolerances: look at a base "
            "parameter not calibrated (--free) or at an effect outside the catalogue")


def _finding(res: DiagnosisResult) -> str:
    kept = [s for s in res.steps if s.effect in active(res.final_params)]
    s0, s1 = res.initial_error.score, res.final_error.score
    if not kept:
        if res.stop_reason == "at_noise" or s1 <= AT_NOISE:
            return (f"Nothing significant is missing: the model fits the measurement within noise "
                    f"(score {s1:.2f}).")
        if s1 <= NEAR_NOISE:
            hint = (f" (the best candidate, {res.not_detected[0]}, was not significant)"
                    if res.not_detected else "")
            return (f"Nothing significant is missing: no catalogue effect improves the fit "
                    f"significantly{hint}; the residual is close to the noise (score {s1:.2f}).")
        worst = max(res.initial_error.regions.items(), key=lambda kv: kv[1].score or 0.0)[0]
        hint = (f"; the best candidate, {res.not_detected[0]}, was not significant"
                if res.not_detected else "")
        return (f"No catalogue effect explains the remaining disagreement significantly (score "
                f"{s1:.2f}, largest in {worst.replace('_', ' ')}){hint}: "
                + _look_at(res) + ".")
    parts = []
    for s in kept:
        text = s.description
        if s.direction != "added":
            was = ", ".join(f"{p} {v:.3g} → {s.parameters[p].value:.3g} {s.parameters[p].unit}"
                            for p, v in s.model_values.items() if p in s.parameters)
            text = (f"the model has too much {CATALOGUE[s.effect].title}, "
                    + ("none of it is in the record" if s.direction == "removed"
                       else "it is smaller in the record") + f" ({was}): {text}")
        if s.alternatives:
            text = (f"ambiguous between {_names([s.effect, *s.alternatives])} "
                    f"({text}); {s.separate_by} would separate them")
        parts.append(text)
    bound = [p for s in kept for p, v in s.parameters.items() if v.at_bound and not v.base]
    tail = (f" Note: {', '.join(bound)} ended at a fit bound (a look-alike may be absorbing "
            "something else)." if bound else "")
    rest = (" The rest is at noise." if s1 <= AT_NOISE else
            f" The rest is close to the noise (score {s1:.2f})." if s1 <= NEAR_NOISE else
            f" A residual above noise remains (score {s1:.2f}): {_look_at(res)}.")
    moved = [f"{path} {v.nominal:.3g} → {v.value:.3g} {v.unit}"
             for path, v in res.final_parameters.items() if v.moved]
    refitted = (f" Refitted with {'it' if len(kept) == 1 else 'them'}: {', '.join(moved)}."
                if moved else "")
    head = ("Missing " + ("effect" if len(kept) == 1 else "effects")
            if all(s.direction == "added" for s in kept) else
            "Too much in the model" if all(s.direction != "added" for s in kept) else
            "Missing, or too much in the model")
    return (f"{head}: " + "; ".join(parts)
            + f" (score {s0:.2f} → {s1:.2f}).{rest}{refitted}{tail}")
