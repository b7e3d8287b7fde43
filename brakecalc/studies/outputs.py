"""What a study reads from each run: the output names each model gives, and one run's values.

A static study's outputs are the figures of ``brakecalc calc``, named as its JSON names them:
a summary key (``pressure_bar_at_0_9g``, ``knee_point.pressure_bar``), a pedal-feel feature
(``threshold_force_N``; ``features.boost_ratio`` for the one whose name the summary
also uses), a degraded mode's figure (``degraded.booster_failed.
deceleration_mps2_at_500N``) or a check's value (``checks.r13h_type0``). Those in
:data:`brakecalc.studies.static_batch.BATCH_OUTPUTS` are computed for a whole chunk of designs
at once; the others by :func:`brakecalc.calc.calculate` design by design (slower: a few ms
each). A dynamic study's outputs are the keys of ``brakecalc simulate``'s summary (the peaks
and the same pedal-feel features).
"""

from __future__ import annotations

import difflib
import functools
import math

from brakecalc.errors import ParameterError
from brakecalc.fileio.results_io import flatten

#: the outputs a spec without ``outputs`` reads
DEFAULT_OUTPUTS = {
    "static": ("pressure_bar_at_0_9g", "pedal_force_N_at_0_9g", "pedal_travel_mm_at_0_9g",
               "deceleration_mps2_at_500N", "knee_point.pressure_bar"),
    "dynamic": ("peak_pressure_bar", "peak_pedal_travel_mm", "peak_deceleration_mps2",
                "threshold_force_N", "hysteresis_force_travel_J"),
}


def default_outputs(model: str) -> list[str]:
    return list(DEFAULT_OUTPUTS[model])


#: the numeric figures of a static characteristic's summary (``brakecalc calc``'s summary)
STATIC_SUMMARY = (
    "pedal_ratio", "boost_ratio", "master_cylinder_area_mm2", "max_assist_force_N",
    "boost_start_pedal_force_N", "jump_in_pressure_bar", "knee_point.pushrod_force_N",
    "knee_point.pedal_force_N", "knee_point.pressure_bar", "knee_point.deceleration_mps2",
    "brake_gain_front_N_per_bar", "brake_gain_rear_N_per_bar", "brake_force_distribution_rear",
    "pressure_bar_at_0_9g", "pedal_force_N_at_0_9g", "pedal_travel_mm_at_0_9g",
    "max_deceleration_mps2", "deceleration_mps2_at_500N", "pedal_travel_mm_at_500N",
    "volume_budget_pressure_bar", "system_compliance_mm3_per_bar", "total_volume_cm3")
#: the figures of each degraded mode (``brakecalc calc``'s ``degraded`` block)
DEGRADED_SUMMARY = ("pressure_bar_at_0_9g", "pedal_force_N_at_0_9g", "pedal_travel_mm_at_0_9g",
                    "deceleration_mps2_at_500N", "pedal_travel_mm_at_500N",
                    "brake_gain_front_N_per_bar", "brake_gain_rear_N_per_bar")
DEGRADED_MODES = ("booster_failed", "primary_failed", "secondary_failed")


def static_row(params, names, mode: str = "normal") -> dict[str, float | None]:
    """The static outputs ``names`` of one design, as ``brakecalc calc`` computes them: the
    characteristic in ``mode`` (summary and features), and every mode with the checks only
    when a degraded figure or a check is asked for."""
    from brakecalc.static import static_characteristics

    if any(n.startswith(("degraded.", "checks.")) for n in names):
        from brakecalc.calc import calculate

        calc = calculate(params)
        out = dict(flatten(calc.degraded_summary(), "degraded."))
        out.update({f"checks.{row.id}": row.value for row in calc.checks.itertuples(index=False)})
        normal = calc.modes[mode]
    else:
        out, normal = {}, static_characteristics(params, mode)
    out.update(flatten(normal.summary))
    for key, value in flatten(normal.features):
        out.setdefault(key, value)  # the summary's boost_ratio is B, the feature's the slope's
        out[f"features.{key}"] = value
    return {n: out.get(n) for n in names}


@functools.lru_cache(maxsize=None)
def output_names(model: str) -> tuple[str, ...]:
    """Every output name a study of ``model`` (static or dynamic) can read."""
    from brakecalc.features import FEATURES

    if model == "static":
        from brakecalc.checks import CRITERIA
        from brakecalc.studies.static_batch import BATCH_OUTPUTS

        names = [*STATIC_SUMMARY, *FEATURES, *(f"features.{k}" for k in FEATURES),
                 *(f"degraded.{m}.{k}" for m in DEGRADED_MODES for k in DEGRADED_SUMMARY),
                 *(f"checks.{c.id}" for c in CRITERIA)]
        return tuple(dict.fromkeys([*BATCH_OUTPUTS, *names]))
    peaks = ("peak_pressure_bar", "peak_pressure_secondary_bar", "peak_pedal_force_N",
             "peak_pedal_travel_mm", "peak_deceleration_mps2", "duration_s")
    return (*peaks, *FEATURES)


def check_outputs(model: str, outputs, where: str = "") -> None:
    """Raise ParameterError naming the first output that ``model`` does not give."""
    known = output_names(model)
    for name in outputs:
        if name not in known:
            close = difflib.get_close_matches(name, known, n=3)
            hint = f"; did you mean {', '.join(close)}?" if close else ""
            prefix = f"{where}: " if where else ""
            raise ParameterError(f"{prefix}'outputs': {name!r} is not an output of a {model} "
                                 f"study{hint} (`brakecalc study --list-outputs` lists them)")


def number(value) -> float:
    """An output value as a float column holds it: None and non-numbers as NaN."""
    if value is None or isinstance(value, bool) or not isinstance(value, (int, float)):
        return math.nan
    return float(value)


def unit_of(name: str) -> str:
    """The unit of an output: a check's unit, else read from the name as the results
    workbook reads it (``pedal_force_N_at_0_9g`` → N)."""
    from brakecalc.checks import CRITERIA
    from brakecalc.fileio.results_io import unit_of as unit_from_name

    if name.startswith("checks."):
        return next((c.unit for c in CRITERIA if f"checks.{c.id}" == name), "-")
    return unit_from_name(name)


#: outputs that a criterion of brakecalc.checks limits, besides the checks' own values
LIMITED_BY = {"deceleration_mps2_at_500N": "r13h_type0",
              "degraded.booster_failed.deceleration_mps2_at_500N": "r13h_assistance_failure",
              "degraded.primary_failed.deceleration_mps2_at_500N": "r13h_circuit_failure",
              "degraded.secondary_failed.deceleration_mps2_at_500N": "r13h_circuit_failure",
              "pedal_travel_mm_at_0_9g": "limpert_pedal_travel",
              "knee_point.pressure_bar": "knee_point_pressure",
              "boost_start_pedal_force_N": "booster_sensitivity"}


def limits_of(name: str) -> dict[str, float]:
    """The regulation or design limit an output is held to, as ``{label: value}`` (empty if
    none), for histograms: ``UN R13-H ≥ 6.43 m/s²``."""
    from brakecalc.checks import CRITERIA

    cid = name[len("checks."):] if name.startswith("checks.") else LIMITED_BY.get(name)
    criterion = next((c for c in CRITERIA if c.id == cid), None)
    if criterion is None:
        return {}
    sign = "≥" if criterion.comparison == ">=" else "≤"
    return {f"{criterion.document} {sign} {criterion.limit:g} {criterion.unit}": criterion.limit}


def pass_share(values, name: str) -> float | None:
    """Share of the runs [-] that meet the output's limit (None without a limit or values)."""
    import numpy as np
    from brakecalc.checks import CRITERIA

    cid = name[len("checks."):] if name.startswith("checks.") else LIMITED_BY.get(name)
    criterion = next((c for c in CRITERIA if c.id == cid), None)
    x = np.asarray(values, float)
    x = x[np.isfinite(x)]
    if criterion is None or not len(x):
        return None
    ok = x >= criterion.limit if criterion.comparison == ">=" else x <= criterion.limit
    return float(ok.mean())
