"""The static-calculation job: characteristics in every mode plus the checks, as one result.

This is what ``brakecalc calc`` prints and writes, and what the app's Design page shows.
"""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from brakecalc.checks import run_checks
from brakecalc.feel import brake_feel_index
from brakecalc.params import BrakeSystem
from brakecalc.plausible import result_notes
from brakecalc.jsonable import clean, records
from brakecalc.static import MODES, StaticResult, static_characteristics

JSON_FORMAT = "brakecalc-calc/1"


@dataclass
class CalcResult:
    """Static characteristics (normal and degraded modes) and the checks of one system; the
    pedal-feel features of the normal mode."""

    params: BrakeSystem
    modes: dict[str, StaticResult]
    checks: pd.DataFrame

    @property
    def normal(self) -> StaticResult:
        return self.modes["normal"]

    def to_frame(self) -> pd.DataFrame:
        """The normal-mode characteristic curve."""
        return self.normal.curve

    def summary(self) -> dict:
        """Key figures of the normal mode (units in the key names)."""
        return self.normal.summary

    def degraded_summary(self) -> dict:
        """Key figures of each degraded mode, keyed by mode."""
        keys = ("pressure_bar_at_0_9g", "pedal_force_N_at_0_9g", "pedal_travel_mm_at_0_9g",
                "deceleration_mps2_at_500N", "pedal_travel_mm_at_500N",
                "brake_gain_front_N_per_bar", "brake_gain_rear_N_per_bar")
        return {mode: {k: clean(r.summary[k]) for k in keys}
                for mode, r in self.modes.items() if mode != "normal"}

    @property
    def notes(self) -> list[str]:
        """Results no car shows (:func:`brakecalc.plausible.result_notes`), mode by mode."""
        return [note for mode, r in self.modes.items()
                for note in result_notes(r.curve, "" if mode == "normal"
                                         else f"{mode.replace('_', ' ')}: ")]

    def to_dict(self) -> dict:
        """The JSON document of ``brakecalc calc --json`` (schema in the README)."""
        return {
            "format": JSON_FORMAT,
            "notes": self.notes,
            "summary": clean(self.summary()),
            "curve": records(self.normal.curve),
            "volume_budget": records(self.normal.volume_budget),
            "checks": records(self.checks),
            "degraded": self.degraded_summary(),
            "features": clean(self.normal.features),
            "brake_feel_index": clean(brake_feel_index(self.normal.features)),
        }


def calculate(params: BrakeSystem, n_points: int = 201) -> CalcResult:
    """Run the static calculation and the checks for one parameter set."""
    # the pedal-feel features of the normal mode only: nothing shows those of the others
    modes = {m: static_characteristics(params, m, n_points=n_points,
                                       with_features=m == "normal") for m in MODES}
    _, checks = run_checks(params, modes)
    return CalcResult(params, modes, checks)
