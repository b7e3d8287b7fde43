"""Model against measurement: align, compute errors by region, compare features.

The comparison job of brakecalc. Measured rig data (a :class:`~brakecalc.fileio.rigdata.RigData`)
is set beside the predictions of the static and of the dynamic model:

* the **static** model (:class:`~brakecalc.static.StaticModel`) is evaluated sample by sample at
  the measured pedal force (or, for a record without force, at the pressure whose static pedal
  travel equals the measured travel); it has no memory, so its release retraces its apply;
* the **dynamic** model is driven by the record's own input channel over time: its pedal travel
  when it has one (a travel-controlled rig such as the brake robot), else its pedal force.

The record is split into apply, hold and release by its input
(:func:`brakecalc.signals.split_branches`) and the apply branch into the regions of the
pedal-feel curve (:func:`brakecalc.features.classify_regions`). Errors are predicted minus
measured, in the channel's canonical unit; features are read by one function
(:func:`brakecalc.features.extract_features`) from the record and each prediction.

Usage::

    from brakecalc.compare import compare
    result = compare(read_rig_data("rig.xlsx"), default())
    result.metrics_frame(); result.features_frame(); result.to_dict()

:func:`brakecalc.fileio.reports.write_report` writes the result as a workbook with charts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from brakecalc.channels import CHANNELS
from brakecalc.effects import REGIONS
from brakecalc.errors import BrakecalcError, ParameterError
from brakecalc.feel import brake_feel_index
from brakecalc.features import (FEATURES, INPUTS, PRESSURES, classify_regions,
                                extract_features, reference_pressure)
from brakecalc.jsonable import clean, jsonable_meta
from brakecalc.params import BrakeSystem
from brakecalc.signals import split_branches
from brakecalc.static import BAR, StaticModel, spring_force

__all__ = ["MODELS", "ALIGN_ON", "ComparisonResult", "compare", "record_conditions",
           "record_context", "predict_static", "predict_dynamic", "simulate_drive", "align",
           "error_metrics"]

JSON_FORMAT = "brakecalc-compare/1"
MODELS: tuple[str, ...] = ("static", "dynamic")
ALIGN_ON: tuple[str, ...] = ("time", "pedal_force_N", "pedal_travel_mm")
#: A record's vacuum_bar (metadata) that differs from booster.vacuum by more is noted [bar]
VACUUM_TOLERANCE_BAR = 0.02
#: Points of the common grid when aligning on pedal force or travel, per branch [-]
GRID_POINTS = 200


# ----------------------------------------------------------------------------- predictions


def _static_mode(config: str) -> str | None:
    from brakecalc.configs import get_config

    return get_config(config).static_mode


def predict_static(data: pd.DataFrame, params: BrakeSystem, mode: str = "normal",
                   driven_by: str | None = None) -> pd.DataFrame:
    """Static-model prediction at every sample of a record, in canonical channels.

    Parameters
    ----------
    data : DataFrame
        The record: ``time_s`` (optional) and ``pedal_force_N`` and/or ``pedal_travel_mm``
    params : BrakeSystem
        Parameter set
    mode : str
        Static mode (``normal``, ``booster_failed``, ``primary_failed``, ``secondary_failed``)
    driven_by : str, optional
        ``pedal_force_N`` (default when present) or ``pedal_travel_mm``: the measured channel the
        static model is evaluated at

    Returns
    -------
    DataFrame
        ``time_s`` (if given), ``pedal_force_N`` [N], ``pushrod_force_N`` [N],
        ``pedal_travel_mm`` [mm], every pressure channel [bar], ``deceleration_mps2`` [m/s²].

    Notes
    -----
    :meth:`~brakecalc.static.StaticModel.operating_point` driven by force,
    :meth:`~brakecalc.static.StaticModel.pressure_at_travel` driven by travel (pedal travel
    rises monotonically with pressure): below the pressure start the pressure is 0 and travel
    and force are those the springs allow. The pushrod force is the pedal force less the pedal
    return spring at the travel, times the pedal ratio, as the dynamic model and the rig have it.
    """
    driven_by = driven_by or next((c for c in INPUTS if c in data.columns), None)
    if driven_by not in INPUTS or driven_by not in data.columns:
        raise ParameterError(
            "the record needs a pedal_force_N or pedal_travel_mm channel for the static model "
            f"(it has {', '.join(map(str, data.columns))})")
    model = StaticModel(params, mode)
    x = np.clip(data[driven_by].to_numpy(float), 0.0, None)
    if driven_by == "pedal_force_N":
        F = x
        op = model.operating_point(F)
        p, S = op.pressure, np.asarray(op.travel, float) * 1e3
    else:
        p, F = model.pressure_at_travel(x * 1e-3)
        S = x
    F = np.asarray(F, float)
    out = {} if "time_s" not in data.columns else {"time_s": data["time_s"].to_numpy(float)}
    p_bar = np.asarray(p, float) / BAR
    pushrod = model.L_p * (F - spring_force(model.F_ps0, model.k_ps, S * 1e-3))
    out.update({
        "pedal_force_N": F,
        "pushrod_force_N": np.maximum(pushrod, 0.0),
        "pedal_travel_mm": S,
    })
    for name in PRESSURES:
        out[name] = p_bar
    if mode == "secondary_failed":
        out["pressure_secondary_bar"] = np.zeros_like(p_bar)
    elif mode == "primary_failed":
        out["pressure_primary_bar"] = np.zeros_like(p_bar)
    out["deceleration_mps2"] = np.asarray(model.deceleration(p), float)
    return pd.DataFrame(out)


def predict_dynamic(data: pd.DataFrame, params: BrakeSystem, config: str = "full",
                    driven_by: str | None = None) -> pd.DataFrame:
    """Dynamic-model prediction driven by the record's own input, at the record's times.

    Parameters
    ----------
    data : DataFrame
        The record: ``time_s`` and ``pedal_travel_mm`` and/or ``pedal_force_N``
    params : BrakeSystem
        Parameter set
    config : str
        Rig or car configuration of :mod:`brakecalc.configs`
    driven_by : str, optional
        Input channel; default travel when present, else force

    Returns
    -------
    DataFrame
        Canonical channels interpolated onto the record's ``time_s``.

    Raises
    ------
    BrakecalcError
        The solver failed (a drive the model cannot follow, a step that does not converge).
    """
    from brakecalc.dynamic import simulate
    from brakecalc.dynamic.inputs import from_frame

    drive = from_frame(data, driven_by)
    frame = simulate(params, config, drive).to_frame()
    t = data["time_s"].to_numpy(float)
    t_sim = frame["time_s"].to_numpy(float)
    out = {"time_s": t}
    for name in CHANNELS:
        if name != "time_s" and name in frame.columns:
            out[name] = np.interp(t - t[0], t_sim - t_sim[0], frame[name].to_numpy(float),
                                  right=np.nan)
    return pd.DataFrame(out)


def simulate_drive(params: BrakeSystem, drive, config: str = "full", model: str = "dynamic",
                   rate_hz: float = 200.0) -> pd.DataFrame:
    """Run a drive profile (:mod:`brakecalc.dynamic.inputs`) through one model.

    Parameters
    ----------
    params : BrakeSystem
        Parameter set
    drive : Drive
        Pedal force or travel against time
    config : str
        Configuration (the static model takes its ``static_mode``)
    model : str
        ``dynamic`` or ``static`` (quasi-static: the static model at every sample, no
        hysteresis)
    rate_hz : float
        Sample rate of the result [Hz]

    Returns
    -------
    DataFrame
        Canonical channels against ``time_s``.
    """
    if model == "dynamic":
        from brakecalc.dynamic import simulate

        frame = simulate(params, config, drive, rate_hz=rate_hz).to_frame()
        return frame[[c for c in CHANNELS if c in frame.columns]]
    if model != "static":
        raise ParameterError(f"unknown model {model!r}; allowed: static, dynamic")
    mode = _static_mode(config)
    if mode is None:
        raise ParameterError(f"the static model cannot represent configuration {config!r}; "
                             "use the dynamic model")
    t = np.arange(int(math.floor(drive.duration * rate_hz + 1e-9)) + 1) / rate_hz
    value = drive.at(t)
    channel = "pedal_force_N" if drive.kind == "force" else "pedal_travel_mm"
    frame = pd.DataFrame({"time_s": t, channel: value if drive.kind == "force" else value * 1e3})
    return predict_static(frame, params, mode, channel)


# ----------------------------------------------------------------------------- alignment


def _branch_curve(x, y, grid):
    """``y`` of one branch at ``grid`` of its own independent variable ``x`` (NaN outside)."""
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 2:
        return np.full(grid.shape, np.nan)
    frame = pd.DataFrame({"x": x[ok], "y": y[ok]}).groupby("x", sort=True)["y"].mean()
    return np.interp(grid, frame.index.to_numpy(float), frame.to_numpy(float),
                     left=np.nan, right=np.nan)


def align(measured: pd.DataFrame, predictions: dict[str, pd.DataFrame], on: str = "time",
          input_channel: str | None = None) -> pd.DataFrame:
    """Measured and predicted channels side by side on one independent variable.

    Parameters
    ----------
    measured : DataFrame
        Measured record in canonical channels (time order)
    predictions : dict of str to DataFrame
        Model name → its prediction at the measured samples (same rows as ``measured``)
    on : str
        ``time`` (sample by sample), ``pedal_force_N`` or ``pedal_travel_mm`` (each source is
        interpolated at a common grid of that variable, apply and release branches separately)
    input_channel : str, optional
        Channel whose peak splits the branches; default travel when measured, else force

    Returns
    -------
    DataFrame
        ``time_s`` or the grid variable, ``branch``, ``region`` (pressure band, ``hold`` or
        ``release``), ``threshold_jump_in`` (bool) and ``measured_<channel>``,
        ``<model>_<channel>`` columns.
    """
    if on not in ALIGN_ON:
        raise ParameterError(f"cannot align on {on!r}; allowed: {', '.join(ALIGN_ON)}")
    input_channel = input_channel or next((c for c in reversed(INPUTS) if c in measured), None)
    if input_channel is None:
        raise ParameterError("the record has neither pedal_force_N nor pedal_travel_mm")
    branch = split_branches(measured[input_channel].to_numpy(float))
    sources = {"measured": measured, **predictions}
    if on == "time":
        out = {"time_s": measured["time_s"].to_numpy(float), "branch": branch}
        for source, frame in sources.items():
            for name in CHANNELS:
                if name != "time_s" and name in frame.columns:
                    out[f"{source}_{name}"] = frame[name].to_numpy(float)
        aligned = pd.DataFrame(out)
    else:
        if on not in measured.columns:
            raise ParameterError(f"cannot align on {on}: the record has no such channel")
        parts = []
        for part in ("apply", "release"):
            rows = branch == part
            if rows.sum() < 2:
                continue
            x_meas = measured[on].to_numpy(float)[rows]
            lo, hi = np.nanmin(x_meas), np.nanmax(x_meas)
            grid = np.linspace(lo, hi, GRID_POINTS)
            out = {on: grid if part == "apply" else grid[::-1], "branch": part}
            for source, frame in sources.items():
                if on not in frame.columns:
                    continue
                x = frame[on].to_numpy(float)[rows]
                for name in CHANNELS:
                    if name not in ("time_s", on) and name in frame.columns:
                        y = _branch_curve(x, frame[name].to_numpy(float)[rows], grid)
                        out[f"{source}_{name}"] = y if part == "apply" else y[::-1]
            parts.append(pd.DataFrame(out))
        aligned = pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(
            {on: [], "branch": []})
    ref = reference_pressure([c.removeprefix("measured_") for c in aligned.columns
                               if c.startswith("measured_")])
    p_ref = aligned[f"measured_{ref}"].to_numpy(float) if ref else np.full(len(aligned), np.nan)
    feats = extract_features(_source_frame(aligned, "measured"), input_channel)
    band, window = classify_regions(aligned["branch"].to_numpy(object), p_ref,
                                    feats.get("jump_in_pressure_bar"))
    aligned.insert(2, "region", band)
    aligned.insert(3, "threshold_jump_in", window)
    return aligned


def _source_frame(aligned: pd.DataFrame, source: str) -> pd.DataFrame:
    """The canonical channels of one source out of an aligned table (with ``branch``)."""
    prefix = f"{source}_"
    cols = {c: c.removeprefix(prefix) for c in aligned.columns if c.startswith(prefix)}
    frame = aligned[list(cols)].rename(columns=cols)
    for shared in ("time_s", "pedal_force_N", "pedal_travel_mm"):
        if shared in aligned.columns and shared not in frame.columns:
            frame[shared] = aligned[shared].to_numpy()
    frame["branch"] = aligned["branch"].to_numpy()
    return frame


# ----------------------------------------------------------------------------- metrics


def error_metrics(error, unit: str = "") -> dict[str, Any]:
    """RMSE, largest absolute error and mean error (bias) of an error array.

    Parameters
    ----------
    error : array
        Predicted minus measured; NaN samples are left out [unit]
    unit : str
        Unit of the error, carried into the result

    Returns
    -------
    dict
        ``rmse``, ``max_error`` (largest absolute error), ``bias`` [unit], ``unit``, ``n``;
        the numbers are None without samples.

    Examples
    --------
    >>> error_metrics([2.0, -2.0, 2.0], "bar")
    {'rmse': 2.0, 'max_error': 2.0, 'bias': 0.6666666666666666, 'unit': 'bar', 'n': 3}
    """
    e = np.asarray(error, dtype=float)
    e = e[np.isfinite(e)]
    if e.size == 0:
        return {"rmse": None, "max_error": None, "bias": None, "unit": unit, "n": 0}
    return {"rmse": float(np.sqrt(np.mean(e ** 2))), "max_error": float(np.max(np.abs(e))),
            "bias": float(np.mean(e)), "unit": unit, "n": int(e.size)}


def _region_masks(aligned: pd.DataFrame) -> dict[str, np.ndarray]:
    masks = {"overall": np.ones(len(aligned), dtype=bool)}
    for region in REGIONS:
        if region == "threshold_jump_in":
            masks[region] = aligned["threshold_jump_in"].to_numpy(bool)
        else:
            masks[region] = (aligned["region"] == region).to_numpy(bool)
    return masks


def _metrics(aligned: pd.DataFrame, models, skip: dict[str, str]) -> dict:
    masks = _region_masks(aligned)
    metrics: dict[str, dict] = {}
    for model in models:
        metrics[model] = {}
        for name, chan in CHANNELS.items():
            m_col, p_col = f"measured_{name}", f"{model}_{name}"
            if name == skip.get(model) or m_col not in aligned or p_col not in aligned:
                continue
            err = aligned[p_col].to_numpy(float) - aligned[m_col].to_numpy(float)
            metrics[model][name] = {region: error_metrics(err[mask], chan.unit)
                                    for region, mask in masks.items()}
    return metrics


# ----------------------------------------------------------------------------- the job


def record_context(rig, params: BrakeSystem, config: str | None = None
                   ) -> tuple[str, list[str]]:
    """The configuration to model a record in, and every note a result on it carries: the
    import's notes (``import: ...``) first, then :func:`record_conditions`'. The one place
    compare, diagnose and ``simulate --input`` take them from."""
    notes = [f"import: {note}" for note in (getattr(rig, "meta", None) or {}).get("notes", [])]
    config, conditions = record_conditions(rig, params, config)
    return config, notes + conditions


def record_conditions(rig, params: BrakeSystem, config: str | None = None
                      ) -> tuple[str, list[str]]:
    """The configuration to model a record in, and notes on its metadata against the model.

    The configuration is :func:`~brakecalc.fileio.rigdata.config_from_metadata`'s: the one
    asked for, else the record's ``rig_configuration``, else ``full``. The record's
    ``vacuum_bar`` is compared with the parameter set's ``booster.vacuum`` where the model has
    a booster; a difference is **noted, not applied**: the parameter set is the one model
    under test, and the report's parameters are what was simulated (set ``booster.vacuum`` in
    the parameter file to model the test's depression).

    Parameters
    ----------
    rig : RigData
        The record, with its metadata sheet in ``rig.meta["metadata"]``
    params : BrakeSystem
        The parameter set of the model
    config : str, optional
        The configuration asked for (``--config``), None for the record's

    Returns
    -------
    config : str
    notes : list of str
        Where the configuration came from or how it contradicts the metadata; the vacuum.
    """
    from brakecalc.configs import get_config
    from brakecalc.fileio.rigdata import config_from_metadata, metadata_value

    config, note = config_from_metadata(rig, config)
    notes = [note] if note else []
    value = metadata_value(rig, "vacuum_bar")
    if value is None or (isinstance(value, str) and not value.strip()):
        return config, notes
    try:
        vacuum = float(value)
    except (TypeError, ValueError):
        return config, notes + [f"the record's vacuum_bar {value!r} is not a number; not used"]
    booster = get_config(config).booster
    model = params.booster.vacuum
    said = f"the record's metadata says vacuum_bar {vacuum:g} bar"
    if booster == "failed" and vacuum > VACUUM_TOLERANCE_BAR:
        notes.append(f"{said}, but configuration {config!r} models the booster without depression")
    elif booster == "assisting" and vacuum <= VACUUM_TOLERANCE_BAR:
        notes.append(f"{said}: a booster without depression gives no assist, but configuration "
                     f"{config!r} models it with booster.vacuum = {model:g} bar; use "
                     "'booster_failed' if the booster had no vacuum")
    elif booster == "assisting" and abs(vacuum - model) > VACUUM_TOLERANCE_BAR:
        notes.append(f"{said}, the parameter set's booster.vacuum is {model:g} bar; the model "
                     f"uses {model:g} bar (set booster.vacuum to model the test's depression)")
    return config, notes



@dataclass
class ComparisonResult:
    """Measured and predicted, aligned, with errors by region and features of each source."""

    aligned: pd.DataFrame
    metrics: dict
    features: dict
    provenance: dict
    driven_by: dict
    params: BrakeSystem
    config: str
    align_on: str
    measured: pd.DataFrame
    predictions: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)

    @property
    def models(self) -> tuple[str, ...]:
        return tuple(self.predictions)

    def metrics_frame(self) -> pd.DataFrame:
        """One row per model, channel and region: rmse, max_error, bias, unit, n."""
        rows = [{"model": model, "channel": channel, "region": region, **values}
                for model, channels in self.metrics.items()
                for channel, regions in channels.items()
                for region, values in regions.items()]
        return pd.DataFrame(rows, columns=["model", "channel", "region", "rmse", "max_error",
                                           "bias", "unit", "n"])

    def features_frame(self) -> pd.DataFrame:
        """One row per feature: unit, the measured value and each model's."""
        rows = []
        for name, (unit, how) in FEATURES.items():
            row = {"feature": name, "unit": unit}
            for source, values in self.features.items():
                row[source] = values.get(name)
            row["extracted as"] = how
            rows.append(row)
        return pd.DataFrame(rows)

    def summary(self) -> dict:
        """Headline numbers: the overall pressure error of each model, and what drove it."""
        ref = reference_pressure(self.measured.columns)
        out = {"config": self.config, "align_on": self.align_on,
               "rows": len(self.measured), "models": ", ".join(self.models)}
        for model, how in self.driven_by.items():
            out[f"{model}_driven_by"] = how
        for model in self.models:
            overall = self.metrics.get(model, {}).get(ref, {}).get("overall", {})
            out[f"{model}_rmse_{ref}"] = overall.get("rmse")
            out[f"{model}_max_error_{ref}"] = overall.get("max_error")
        return out

    def to_frame(self) -> pd.DataFrame:
        return self.aligned

    def to_dict(self) -> dict:
        """The JSON document of ``brakecalc compare --json``."""
        return {
            "format": JSON_FORMAT,
            "config": self.config,
            "align_on": self.align_on,
            "driven_by": dict(self.driven_by),
            "metrics": clean(self.metrics),
            "features": clean(self.features),
            "feature_units": {k: u for k, (u, _) in FEATURES.items()},
            "brake_feel_index": {source: clean(brake_feel_index(values))
                                 for source, values in self.features.items()},
            "provenance": clean(jsonable_meta(self.provenance)),
            "notes": list(self.notes),
        }



def compare(rig, params: BrakeSystem, config: str | None = None, model: str = "both",
            align_on: str = "time") -> ComparisonResult:
    """Compare a rig record with the static and/or dynamic model.

    Parameters
    ----------
    rig : RigData
        Measured record (``rig.data`` canonical channels, ``rig.meta`` provenance)
    params : BrakeSystem
        Parameter set of the models
    config : str, optional
        Configuration of the rig or car (:data:`brakecalc.configs.CONFIGS`); by
        default the record's ``rig_configuration`` (metadata), else ``full``. The notes say
        where it came from, when it contradicts the metadata, and a metadata ``vacuum_bar``
        other than the parameters' (:func:`record_conditions`)
    model : str
        ``both``, ``static`` or ``dynamic``. With ``both``, a model that cannot run (the
        dynamic model not yet available, a configuration the static model cannot represent) is
        left out with a note; asked for alone, it is an error.
    align_on : str
        ``time``, ``pedal_force_N`` or ``pedal_travel_mm``

    Returns
    -------
    ComparisonResult
    """
    if model not in ("both", *MODELS):
        raise ParameterError(f"unknown model {model!r}; allowed: both, static, dynamic")
    data = rig.data
    input_channel = rig.input_channel
    if input_channel not in data.columns:
        raise ParameterError(
            "the record has neither pedal_force_N nor pedal_travel_mm: there is nothing to drive "
            f"the models with (channels: {', '.join(data.columns)})")
    wanted = MODELS if model == "both" else (model,)
    predictions: dict[str, pd.DataFrame] = {}
    driven_by: dict[str, str] = {}
    config, notes = record_context(rig, params, config)
    if "static" in wanted:
        mode = _static_mode(config)
        if mode is None:
            why = (f"the static model cannot represent configuration {config!r} (master "
                   "cylinder without the whole hydraulic system); use --model dynamic")
            if model == "static":
                raise ParameterError(why)
            notes.append(why)
        else:
            static_input = "pedal_force_N" if "pedal_force_N" in data.columns else "pedal_travel_mm"
            predictions["static"] = predict_static(data, params, mode, static_input)
            driven_by["static"] = static_input
            if mode != "normal":
                notes.append(f"static model in mode {mode!r} for configuration {config!r}")
    if "dynamic" in wanted:
        try:
            predictions["dynamic"] = predict_dynamic(data, params, config, input_channel)
            driven_by["dynamic"] = input_channel
        except BrakecalcError as exc:
            if model == "dynamic":
                raise
            notes.append(f"dynamic model left out: {exc}")
    aligned = align(data, predictions, align_on, input_channel)
    skip = driven_by if align_on == "time" else {m: align_on for m in predictions}
    metrics = _metrics(aligned, predictions, skip)
    features = {"measured": extract_features(data, input_channel, params)}
    for name, frame in predictions.items():
        features[name] = extract_features(frame.assign(branch=split_branches(
            data[input_channel].to_numpy(float))), input_channel, params)
    return ComparisonResult(aligned=aligned, metrics=metrics, features=features,
                            provenance=dict(rig.meta), driven_by=driven_by, params=params,
                            config=str(config), align_on=align_on, measured=data,
                            predictions=predictions, notes=notes)
