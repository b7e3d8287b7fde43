"""Diagnose: where the model and a rig record disagree, which missing effect explains it, how sure.

The search itself is :func:`brakecalc.diagnose.diagnose`; this page takes its inputs, runs it only
when asked (it takes seconds), keeps the result in the session and shows it.
"""

import json
from pathlib import Path

import pandas as pd
import streamlit as st

from brakecalc import plots
from brakecalc.channels import CHANNELS
from brakecalc.diagnose import MIN_GAIN, SIGNIFICANCE, diagnose
from brakecalc.effects import CATALOGUE, active, without
from brakecalc.fileio.reports import report_bytes
from brakecalc.params import BrakeSystem, default, edited_name, field_specs
from brakecalc.tolerances import TOLERANCES
from display import progress_fraction  # app/, next to the router
from failures import error_text  # app/, next to the router
from rig_input import Keys, config_select, record_key, rig_record  # app/, next to the router
from warm_up import warm_up_dynamic_model

#: The record's session keys (tests put a file path under "diagnose_path").
KEYS = Keys(path="diagnose_path", upload="diagnose_upload", mapping="diagnose_mapping")
#: Session key of the last diagnosis: {"key", "file", "result", "report" (built on the first
#: download), "json"}
RESULT = "diagnosis"
STOP_REASONS = {
    "at_noise": "the residual reached the noise level",
    "not_significant": "no remaining candidate improves the fit significantly",
    "max_steps": "the most steps allowed were taken",
    "no_candidates": "no candidate effect was left to try (every one searched is in the model)",
    "calibrated": "a calibration of the base parameters and sensors with the effects found "
                  "brought the residual close to the noise",
}
NUMBER = st.column_config.NumberColumn(format="%.3g")
#: A column of sentences: wide, so that they are read, not cut
WORDS = st.column_config.TextColumn(width="large")


def channel_name(channel: str) -> str:
    """``primary pressure`` for ``pressure_primary_bar``."""
    return plots.axis_title(channel).split(" [")[0].lower()


def effect_label(effect_id: str) -> str:
    return f"{effect_id}: {CATALOGUE[effect_id].title}"


def keep_valid(key: str, options: list) -> None:
    """Drop a multiselect's remembered choices that are no longer offered (e.g. a new parameter
    set on the Design page), which Streamlit would refuse."""
    if key in st.session_state:
        st.session_state[key] = [v for v in st.session_state[key] if v in options]


def error_table(error) -> pd.DataFrame:
    """Score and RMSE of every channel, overall and per region the record has samples of
    (:func:`empty_regions` names the others); units in the column names."""
    rows = [("overall", error.score, error.rmse)]
    rows += [(region, v.score, v.rmse) for region, v in error.regions.items()
             if v.score is not None]
    return pd.DataFrame([{"region": plots.REGION_LABELS.get(region, region), "score [-]": score,
                          **{f"RMSE {channel_name(c)} [{CHANNELS[c].unit}]": value
                             for c, value in rmse.items()}}
                         for region, score, rmse in rows])


def empty_regions(error) -> str:
    """The regions without samples in the record, in words, for a caption ('' if none)."""
    empty = [plots.REGION_LABELS.get(r, r) for r, v in error.regions.items() if v.score is None]
    return f"The record has no samples in: {', '.join(empty)}." if empty else ""


def before_after_table(step) -> pd.DataFrame:
    """Score before and after a step, overall and per region."""
    before, after = error_table(step.error_before), error_table(step.error_after)
    change = 100.0 * (after["score [-]"] / before["score [-]"] - 1.0)
    return pd.DataFrame({"region": before["region"], "score before [-]": before["score [-]"],
                         "score after [-]": after["score [-]"], "change [%]": change})


def rmse_table(step) -> pd.DataFrame:
    """Overall RMSE of each channel before and after a step, with its unit."""
    after = step.error_after.rmse
    return pd.DataFrame([{"channel": channel_name(c), "RMSE before": v,
                          "RMSE after": after[c], "unit": CHANNELS[c].unit}
                         for c, v in step.error_before.rmse.items()])


def parameter_table(parameters: dict) -> pd.DataFrame:
    specs = field_specs()
    return pd.DataFrame([{"parameter": path, "meaning": specs[path].description,
                          "value": p.value, "± stderr": p.stderr, "unit": p.unit,
                          "at a fit bound": "yes" if p.at_bound else "no"}
                         for path, p in parameters.items()])


def bound_caption(parameters: dict) -> None:
    """What a parameter at its fit bound means, under its table, when there is one."""
    if any(p.at_bound for p in parameters.values()):
        st.caption("A parameter at a fit bound: a look-alike effect may be absorbing something "
                   "else.")


DRIVES = {"the record's travel (its force where the model cannot follow the travel)": None,
          "pedal travel": "travel", "pedal force": "force"}


def tolerance_frame() -> pd.DataFrame:
    """The tolerance table as the page edits it: tolerance in per cent, fitted or not."""
    specs = field_specs()
    return pd.DataFrame([{"parameter": path, "meaning": specs[path].description,
                          "tolerance [%]": 100.0 * t.share, "fit": t.default_free,
                          "source": t.source} for path, t in TOLERANCES.items()])


def calibration_options(edited: pd.DataFrame) -> dict:
    """``diagnose``'s calibration argument from the edited tolerance table."""
    rows = edited.dropna(subset=["tolerance [%]"])
    return {"tolerances": {r["parameter"]: float(r["tolerance [%]"]) / 100.0
                           for _, r in rows.iterrows()},
            "free": [r["parameter"] for _, r in rows.iterrows() if bool(r["fit"])]}


def calibration_tables(cal) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The calibrated base parameters and the sensor terms, units in the column names."""
    params = pd.DataFrame([{"parameter": p.path, "value": p.value, "± stderr": p.stderr,
                            "nominal": p.nominal, "unit": p.unit,
                            "deviation [%]": 100.0 * p.deviation,
                            "tolerance [%]": 100.0 * p.tolerance,
                            "within tolerance": "yes" if p.within_tolerance else "NO",
                            "separable": "yes" if p.group is None else
                            f"no (group {p.group + 1})"} for p in cal.parameters.values()])
    sensors = pd.DataFrame([{"channel": channel_name(c), "offset": t.offset,
                             "offset ± stderr": t.offset_stderr, "unit": CHANNELS[c].unit,
                             "gain [-]": t.gain, "gain ± stderr [-]": t.gain_stderr,
                             "delay [ms]": 1e3 * t.delay_s,
                             "role": "drives the model (gain and delay: reference)"
                             if t.driving else "compared"} for c, t in cal.sensors.items()])
    return params, sensors


def show_calibration(cal) -> None:
    st.subheader("Calibration")
    st.caption(f"Score {cal.initial_error.score:.2f} at the design values → "
               f"{cal.final_error.score:.2f} calibrated (with the effects found). "
               "Each sensor reads gain × true(t − delay) + offset.")
    found = cal.findings()
    if found:
        st.warning("Outside tolerance: " + "; ".join(found) + ".")
    params, sensors = calibration_tables(cal)
    if len(params):
        st.dataframe(params, hide_index=True, width="stretch",
                     column_config={c: NUMBER for c in ("value", "± stderr", "nominal",
                                                         "deviation [%]", "tolerance [%]")})
    st.dataframe(sensors, hide_index=True, width="stretch",
                 column_config={c: NUMBER for c in ("offset", "offset ± stderr", "gain [-]",
                                                     "gain ± stderr [-]", "delay [ms]")})
    for i, g in enumerate(cal.groups, start=1):
        st.caption(f"Group {i}, not separable by this record (correlation "
                   f"{g['correlation']:.2f}): " + ", ".join(g["members"]))


def run(rig, params: BrakeSystem, config: str, max_steps: int, candidates: list,
        n_searched: int, calibration=None, drive=None):
    """The diagnosis with its progress shown; None (after a message) when it cannot run.

    ``n_searched`` is the number of candidate effects searched: with fewer than ``max_steps``
    the search ends after that many steps, and the bar counts against the smaller number.
    """
    warm_up_dynamic_model()
    status = st.status("Running the diagnosis…", expanded=True)
    bar = status.progress(0.0, text="Simulating the starting model")
    steps = max(min(max_steps, n_searched), 1)

    def progress(info: dict) -> None:
        done = progress_fraction(info, steps)
        if info["stage"] in ("fit", "backward", "calibrate"):
            status.write(info["message"])  # the log, once; the bar says how far
        if info["stage"] == "fit":
            text = (f"step {info['step']} of at most {steps}: candidate {info['index']} of "
                    f"{info['total']}")
        elif info["stage"] == "calibrate":
            text = info["message"]
        else:
            text = info["message"] if info["stage"] != "backward" else f"step {info['step']}: " \
                "backward pass"
        bar.progress(done, text=text)

    try:
        result = diagnose(rig, params, config=config, max_steps=max_steps, progress=progress,
                          candidates=candidates or None, calibration=calibration,
                          drive=drive)
    except Exception as exc:  # noqa: BLE001 - an error box, never a traceback
        status.update(label="The diagnosis could not run", state="error", expanded=False)
        st.error(f"The diagnosis could not run: {error_text(exc, 'diagnosing the record')}")
        return None
    status.update(label=f"Diagnosis done: {len(result.steps)} step(s), {result.n_evaluations} "
                        f"model evaluations, {result.wall_time_s:.1f} s",
                  state="complete", expanded=False)
    return result


def show_verdict(result) -> None:
    kept = result.found
    ambiguous = any(s.alternatives for s in result.steps if s.effect in kept)
    box = st.warning if ambiguous else st.success if kept else st.info
    box(f"**Verdict.** {result.verdict}")
    s0, s1 = result.initial_error.score, result.final_error.score
    cols = st.columns(4)
    cols[0].metric("Error score, starting model", f"{s0:.2f}",
                   help="RMS of the residual / sensor noise, all channels; 1 is at noise "
                        "(driven by force: the effective noise, the force's noise through "
                        "each channel's slope against it included)")
    change = round(s1 - s0, 2)  # a change that rounds to 0.00 is no change: no arrow
    cols[1].metric("Error score, final model", f"{s1:.2f}",
                   delta=f"{change:+.2f}" if change else None, delta_color="inverse")
    cols[2].metric("Effects added", ", ".join(kept) or "none")
    cols[3].metric("Model evaluations", f"{result.n_evaluations}",
                   help=f"{result.wall_time_s:.1f} s")
    st.caption(f"Stopped because {STOP_REASONS.get(result.stop_reason, result.stop_reason)}.")


def show_step(number: int, step) -> None:
    with st.container(border=True):
        sign = "+" if step.direction == "added" else "−"
        st.markdown(f"#### Step {number}: {sign} {CATALOGUE[step.effect].title} "
                    f"(`{step.effect}`, {step.direction})")
        st.write(step.description)
        if step.alternatives:
            names = ", ".join(f"`{e}`" for e in [step.effect, *step.alternatives])
            how = step.separate_by or "another measurement"
            st.warning(f"Ambiguous between {names}: this record cannot tell them apart. "
                       f"{how[0].upper()}{how[1:]} would separate them.")
        st.dataframe(parameter_table(step.parameters), hide_index=True, width="stretch",
                     column_config={"value": NUMBER, "± stderr": NUMBER, "meaning": WORDS})
        bound_caption(step.parameters)
        st.caption(f"Region it fixed most: **{plots.REGION_LABELS.get(step.region, step.region)}**"
                   f" · it lowered the BIC by {step.delta_bic:.1f} (an effect is added when it "
                   f"lowers it by more than {SIGNIFICANCE:g} and removes at least {MIN_GAIN:g} "
                   "of χ² per sample, in noise variances)")
        left, right = st.columns(2)
        left.dataframe(before_after_table(step), hide_index=True, width="stretch",
                       column_config={c: NUMBER for c in ("score before [-]", "score after [-]",
                                                          "change [%]")})
        right.dataframe(rmse_table(step), hide_index=True, width="stretch",
                        column_config={"RMSE before": NUMBER, "RMSE after": NUMBER})
        with st.expander("Candidates of this step, best first"):
            st.dataframe(pd.DataFrame([{"effect": effect_label(c.effect),
                                        "ΔBIC": c.delta_bic, "score after [-]": c.score}
                                       for c in step.candidates]),
                         hide_index=True, width="stretch",
                         column_config={"ΔBIC": NUMBER, "score after [-]": NUMBER})


def report_workbook(entry: dict) -> bytes:
    """The diagnosis report workbook of a session's result, built on the first download."""
    if entry.get("report") is None:
        entry["report"] = report_bytes(entry["result"])
    return entry["report"]


def show_result(entry: dict) -> None:
    result = entry["result"]
    st.header(f"Diagnosis of {entry['file']}")
    show_verdict(result)
    for note in result.notes:
        st.caption(f"Note: {note}")

    if result.calibration is not None:
        show_calibration(result.calibration)

    st.subheader("Where the starting model disagrees")
    st.caption(f"The model is driven by the record's **{result.input_channel}**. Score: RMS of "
               "the residual divided by the sensor noise over all channels (1 is at noise; "
               "driven by force, by the effective noise: the force's noise reaches each channel "
               "through its slope against the force). Sensor noise estimated from the record: "
               + ", ".join(f"{channel_name(c)} {v:.3g} {CHANNELS[c].unit}"
                           for c, v in result.noise.items()) + ".")
    table = error_table(result.initial_error)
    st.dataframe(table, hide_index=True, width="stretch",
                 column_config={c: NUMBER for c in table.columns if c != "region"})
    if empty_regions(result.initial_error):
        st.caption(empty_regions(result.initial_error))

    st.subheader("Steps")
    if not result.steps:
        st.write("No effect was added.")
    for number, step in enumerate(result.steps, start=1):
        show_step(number, step)
    if result.removed:
        st.markdown("**Removed on the backward pass** (no longer significant after a later "
                    "addition):")
        st.dataframe(pd.DataFrame([{"effect": effect_label(r.effect),
                                    "after step": r.after_step, "ΔBIC": r.delta_bic}
                                   for r in result.removed]),
                     hide_index=True, width="stretch", column_config={"ΔBIC": NUMBER})
    else:
        st.caption("Removed on the backward pass: none.")
    if result.not_detected:
        st.caption("Best candidate that was not significant: "
                   + ", ".join(effect_label(e) for e in result.not_detected) + ".")

    st.subheader("The gap shrink")
    record = result.record
    channel = st.selectbox("Channel", list(record.channels), format_func=plots.axis_title,
                           key="diagnose_channel")
    left, right = st.columns(2)
    left.plotly_chart(plots.diagnosis_overlay(result, channel, record.input_channel),
                      width="stretch", key="diagnose_overlay_input")
    right.plotly_chart(plots.diagnosis_overlay(result, channel, "time_s"), width="stretch",
                       key="diagnose_overlay_time")
    st.plotly_chart(plots.diagnosis_scores(result), width="stretch", key="diagnose_scores")

    with st.expander("Final parameters of the effects added"):
        st.dataframe(parameter_table(result.final_parameters), hide_index=True, width="stretch",
                     column_config={"value": NUMBER, "± stderr": NUMBER, "meaning": WORDS})
        bound_caption(result.final_parameters)

    stem = Path(entry["file"]).stem
    left, right = st.columns(2)
    # the workbook is built when the button is pressed (it takes seconds), once per result
    left.download_button("Download the report workbook (.xlsx)",
                         lambda: report_workbook(entry),
                         file_name=f"{stem}_diagnosis.xlsx",
                         mime="application/vnd.openxmlformats-officedocument.spreadsheetml.sheet")
    right.download_button("Download the result (.json)", entry["json"],
                          file_name=f"{stem}_diagnosis.json", mime="application/json")


st.session_state.setdefault("params", default())
params: BrakeSystem = st.session_state["params"]

st.title("Diagnose")
st.caption(f"Parameter set: **{params.name}** (edit it on the Design page). The diagnosis drives "
           "the model with the record's own input, finds where it disagrees, and searches the "
           "effect catalogue for what is missing, one effect at a time.")

rig, path = rig_record(KEYS, "the diagnosis")

left, right = st.columns([3, 1])
config = config_select(rig, left)
max_steps = int(right.number_input("Max steps", min_value=0, max_value=10, value=4, step=1,
                                   help="Most effects to add"))
in_model = list(active(params))
keep_valid("diagnose_without", in_model)
removed_ids = st.multiselect(
    "Effects to remove from the starting model", in_model, format_func=effect_label,
    key="diagnose_without",
    help="The diagnosis searches among the effects not in the model: take out the ones you doubt "
         "(as `brakecalc diagnose --without`).")
start = without(params, removed_ids)
if removed_ids:  # effects taken out: no longer the set the name says
    start = start.with_values({"name": edited_name(params.name)})
pool = [e for e in CATALOGUE if e not in active(start)]
with st.expander("Search options"):
    keep_valid("diagnose_candidates", pool)
    candidates = st.multiselect("Search only these effects (empty: all not in the model)", pool,
                                format_func=effect_label, key="diagnose_candidates")
    drive = DRIVES[st.selectbox("Drive the model with", list(DRIVES), key="diagnose_drive",
                                help="as `brakecalc diagnose --drive`")]
    calibrate_first = st.checkbox(
        "Calibrate the base parameters and the sensors first", value=False,
        key="diagnose_calibrate",
        help="Fits the base parameters within their tolerances and each channel's zero offset, "
             "gain and delay before the search (as `brakecalc diagnose` does by default); "
             "adds about half a minute.")
    calibration = None
    if calibrate_first:
        st.caption("Tolerances (share of the design value) and which base parameters are "
                   "fitted; edit them here.")
        edited = st.data_editor(tolerance_frame(), hide_index=True, width="stretch",
                                key="diagnose_tolerances",
                                disabled=["parameter", "meaning", "source"],
                                column_config={"tolerance [%]": st.column_config.NumberColumn(
                                    min_value=0.01, max_value=99.0, format="%.2f")})
        calibration = calibration_options(edited)
if not pool:
    st.info("Every catalogue effect is in the starting model, so there is nothing to search for: "
            "choose the effects you doubt under **Effects to remove from the starting model**.")

key = json.dumps([record_key(KEYS), start.model_dump_json(), config, max_steps,
                  sorted(candidates), calibration, drive])
if st.button("Run diagnosis", type="primary"):
    # a failed run leaves no result of other settings on the screen under its error
    st.session_state.pop(RESULT, None)
    result = run(rig, start, config, max_steps, candidates, len(candidates or pool),
                 calibration, drive)
    if result is not None:
        try:
            st.session_state[RESULT] = {
                "key": key, "file": Path(path).name, "result": result, "report": None,
                "json": json.dumps(result.to_dict(), ensure_ascii=False, indent=2)}
        except Exception as exc:  # noqa: BLE001 - an error box, never a traceback
            st.error(f"The diagnosis ran, but its result could not be written out: "
                     f"{error_text(exc, 'writing the diagnosis result')}")
    else:
        st.stop()

entry = st.session_state.get(RESULT)
if entry is None:
    st.info("Press **Run diagnosis** to start the search (it takes from a few seconds to about "
            "half a minute).")
    st.stop()
if entry["key"] != key:
    st.warning("The record or the settings changed since this diagnosis: press **Run diagnosis** "
               "to bring it up to date.")
show_result(entry)
