"""Regulation and design criteria, as data, evaluated on static characteristics and on
simulated stops (:func:`stop_checks`).

Each criterion names the document its limit comes from and how sure that limit is; see
``shared/reference/coefficients.md`` section 4. The static model takes the deceleration as
constant over the stop, so its deceleration stands for the mean fully developed deceleration
(MFDD) of UN R13-H Annex 4, limited by tyre-road adhesion and by the rear wheels lifting off
(:func:`brakecalc.static.adhesion_limited_forces`). The adhesion utilisation the brakes demand
is checked separately (``r13h_adhesion_rear_first``); where the rear axle lifts off inside the
check's window its utilisation is unbounded, the value infinite (``null`` in JSON) and the
check failed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
import pandas as pd

from brakecalc.params import BrakeSystem
from brakecalc.static import MODES, G, StaticResult, static_characteristics

PEDAL_FORCE_LIMIT_N = 500.0  # UN R13-H Annex 3: performance to be reached with ≤ 500 N


@dataclass(frozen=True)
class Criterion:
    """One check: what it measures, its limit, and the document the limit comes from."""

    id: str
    description: str
    limit: float
    unit: str
    comparison: str  # ">=" (value must reach the limit) or "<=" (must not exceed it)
    document: str
    source: str
    status: str  # "regulation", "regulation (verify)", "guideline"
    value: Callable[[dict[str, StaticResult]], float | None]


def _summary(results: dict[str, StaticResult], mode: str, key: str) -> float | None:
    return results[mode].summary[key]


def _decel_at_limit(results: dict[str, StaticResult], mode: str) -> float:
    return float(_summary(results, mode, "deceleration_mps2_at_500N"))


def _travel_at_09g_or_max(results: dict[str, StaticResult]) -> float | None:
    travel = _summary(results, "normal", "pedal_travel_mm_at_0_9g")
    if travel is not None:
        return travel
    return float(results["normal"].curve["pedal_travel_mm"].max())


def _rear_before_front(results: dict[str, StaticResult]) -> float | None:
    curve = results["normal"].curve
    z = curve["braking_rate_demand"].to_numpy()
    window = (z >= 0.15) & (z <= 0.80)
    if not window.any():
        return None
    excess = curve["adhesion_rear"].to_numpy()[window] - curve["adhesion_front"].to_numpy()[window]
    return float(np.max(excess))


def stopping_distance_m(v0_kmh: float, a_mps2: float, t_react_coeff: float = 0.1) -> float:
    """Stopping distance in the R13-H form s = 0.1·v + v²/(25.92·a) [m], v in km/h.

    Examples
    --------
    >>> round(stopping_distance_m(100.0, 6.43), 1)  # type-0 limit: 0.1·v + 0.0060·v² = 70 m
    70.0
    """
    return t_react_coeff * v0_kmh + v0_kmh ** 2 / (25.92 * a_mps2) if a_mps2 > 0 else math.inf


CRITERIA: tuple[Criterion, ...] = (
    Criterion("r13h_type0", "Service brake, type-0 test: MFDD with ≤ 500 N pedal force",
              6.43, "m/s²", ">=", "UN R13-H", "Annex 3 §2.1.1 (M1): 6.43 m/s², "
              "s ≤ 0.1·v + 0.0060·v² from 100 km/h, pedal force 65-500 N", "regulation",
              lambda r: _decel_at_limit(r, "normal")),
    Criterion("r13h_type0_stopping_distance", "Service brake, type-0: stopping distance from "
              "100 km/h at the deceleration reached with 500 N", 70.0, "m", "<=", "UN R13-H",
              "Annex 3 §2.1.1: 0.1·v + 0.0060·v²", "regulation",
              lambda r: stopping_distance_m(100.0, _decel_at_limit(r, "normal"))),
    Criterion("r13h_assistance_failure", "Failure of energy assistance (booster failed): "
              "MFDD with ≤ 500 N pedal force", 2.44, "m/s²", ">=", "UN R13-H / FMVSS 135",
              "R13-H secondary braking 0.1·v + 0.0158·v²; FMVSS 135 S7.11.4 (168 m from "
              "100 km/h)", "regulation", lambda r: _decel_at_limit(r, "booster_failed")),
    Criterion("r13h_circuit_failure", "One circuit failed (worse of the two): residual MFDD "
              "with ≤ 500 N pedal force", 3.86, "m/s²", ">=", "UN R13-H",
              "residual performance, laden: 0.1·v + 0.0100·v² (coefficients.md: value from "
              "memory — verify against the regulation text before relying on it)",
              "regulation (verify)",
              lambda r: min(_decel_at_limit(r, "primary_failed"),
                            _decel_at_limit(r, "secondary_failed"))),
    Criterion("r13h_adhesion_rear_first", "Rear axle must not need more adhesion than the front "
              "for braking rates 0.15-0.80 (largest excess of rear over front utilisation)",
              0.0, "-", "<=", "UN R13-H", "Annex 5 §3.1.1 (M1)", "regulation (verify)",
              _rear_before_front),
    Criterion("limpert_pedal_travel", "Pedal travel at 0.9 g (or at the highest deceleration "
              "reached)", 90.0, "mm", "<=", "Limpert", "Limpert 1992, via thesis §6.2.2: "
              "should not exceed ≈ 90 mm at 0.9-1 g, cold brakes", "guideline",
              _travel_at_09g_or_max),
    Criterion("knee_point_pressure", "Booster knee-point line pressure", 80.0, "bar", ">=",
              "thesis", "Ho 2009 §6.2: a passenger car needs ≥ 80 bar at the knee", "guideline",
              lambda r: _summary(r, "normal", "knee_point")["pressure_bar"]),
    Criterion("booster_sensitivity", "Pedal force that starts the boost", 22.0, "N", "<=",
              "thesis", "Ho 2009 §3.2.3 (after Day & Shilton 2008, Limpert 1999): ≈ 22 N "
              "should start the boost", "guideline",
              lambda r: _summary(r, "normal", "boost_start_pedal_force_N")),
)


def evaluate(results: dict[str, StaticResult]) -> pd.DataFrame:
    """Evaluate every criterion on static results keyed by mode (see :func:`run_checks`).

    Returns
    -------
    pandas.DataFrame
        One row per criterion: id, description, value, limit, unit, comparison, passed,
        margin (positive = inside the limit, in the criterion's unit), document, source,
        status. A value that cannot be computed (e.g. no booster, so no knee) gives
        ``passed = None``.
    """
    rows = []
    for c in CRITERIA:
        value = c.value(results)
        if value is None or (isinstance(value, float) and math.isnan(value)):
            passed, margin, value = None, None, None
        else:
            value = float(value)
            margin = value - c.limit if c.comparison == ">=" else c.limit - value
            passed = bool(margin >= 0)
        rows.append({"id": c.id, "description": c.description, "value": value,
                     "limit": c.limit, "unit": c.unit, "comparison": c.comparison,
                     "passed": passed, "margin": margin, "document": c.document,
                     "source": c.source, "status": c.status})
    return pd.DataFrame(rows)


def run_checks(params: BrakeSystem, results: dict[str, StaticResult] | None = None
               ) -> tuple[dict[str, StaticResult], pd.DataFrame]:
    """Static results in every mode and the checks evaluated on them."""
    if results is None:
        results = {mode: static_characteristics(params, mode) for mode in MODES}
    return results, evaluate(results)


def stop_checks(v0_kmh: float, criterion_id: str, mfdd_mps2: float | None,
                stopping_distance: float | None, peak_pedal_force_N: float) -> pd.DataFrame:
    """A criterion's limits evaluated on a simulated stop (:mod:`brakecalc.stop`): the MFDD
    against the criterion's deceleration, the stopping distance against 0.1·v + v²/(25.92·a)
    at the stop's speed, and the pedal force against the 500 N the regulation allows.

    A stop that did not end (no MFDD, no stopping distance) fails its distance check and
    leaves the MFDD check open (``passed`` None). Columns as :func:`evaluate`'s.
    """
    criterion = next((c for c in CRITERIA if c.id == criterion_id), None)
    if criterion is None:
        raise KeyError(f"no criterion {criterion_id!r}")
    limit_s = stopping_distance_m(v0_kmh, criterion.limit)
    rows = [
        (f"{criterion.id}_mfdd", f"{criterion.description} — MFDD of the simulated stop",
         mfdd_mps2, criterion.limit, "m/s²", ">="),
        (f"{criterion.id}_stopping_distance", f"Stopping distance from {v0_kmh:g} km/h "
         f"(0.1·v + v²/(25.92·{criterion.limit:g}))", stopping_distance, limit_s, "m", "<="),
        ("r13h_pedal_force", f"Largest pedal force of the stop (R13-H: at most "
         f"{PEDAL_FORCE_LIMIT_N:g} N)", peak_pedal_force_N, PEDAL_FORCE_LIMIT_N, "N", "<="),
    ]
    out = []
    for cid, text, value, limit, unit, comparison in rows:
        if value is None:
            passed, margin = (False if cid.endswith("distance") else None), None
        else:
            margin = value - limit if comparison == ">=" else limit - value
            passed = bool(margin >= 0)
        out.append({"id": cid, "description": text, "value": value, "limit": limit,
                    "unit": unit, "comparison": comparison, "passed": passed, "margin": margin,
                    "document": criterion.document, "source": criterion.source,
                    "status": criterion.status})
    return pd.DataFrame(out)
