"""Design: the parameter set in forms, its key figures, the checks and the characteristic charts."""

import json
import tempfile
from pathlib import Path

import pandas as pd
import streamlit as st

from brakecalc import plots
from brakecalc.calc import CalcResult
from brakecalc.checks import evaluate
from brakecalc.fileio.params_io import params_to_json_dict, read_params, write_params
from brakecalc.params import GROUPS, BrakeSystem, default, edited_name, field_specs
from brakecalc.static import MODES, static_characteristics
from display import checks_table, number  # app/, next to the router
from failures import error_text  # app/, next to the router

GROUP_TITLES = {"vehicle": "Vehicle", "pedal": "Pedal", "booster": "Booster",
                "master_cylinder": "Master cylinder", "front": "Front brakes",
                "rear": "Rear brakes", "lines": "Lines", "fluid": "Fluid", "effects": "Effects"}


#: Points of a characteristic the page only reads key figures from (a degraded mode whose
#: curve is not shown): its figures are the same at any number of points
FIGURES_ONLY_POINTS = 11


@st.cache_data(show_spinner=False, max_entries=128)
def characteristic(params_json: str, mode: str, n_points: int):
    """One mode's static characteristic, without the pedal-feel features (not shown here)."""
    return static_characteristics(BrakeSystem.model_validate_json(params_json), mode,
                                  n_points=n_points, with_features=False)


def calculation(params_json: str, degraded_curves: bool) -> CalcResult:
    """The static calculation as the page shows it: the normal curve and the checks, and the
    degraded modes' curves only when they are drawn (:func:`brakecalc.calc.calculate` less
    what is not on the screen)."""
    modes = {mode: characteristic(params_json, mode, 201 if mode == "normal" or degraded_curves
                                  else FIGURES_ONLY_POINTS) for mode in MODES}
    return CalcResult(BrakeSystem.model_validate_json(params_json), modes, evaluate(modes))


@st.cache_data(show_spinner=False, max_entries=16)
def parameter_workbook(params_json: str) -> bytes:
    with tempfile.TemporaryDirectory() as folder:
        path = write_params(BrakeSystem.model_validate_json(params_json), Path(folder) / "p.xlsx")
        return path.read_bytes()


def use_params(params: BrakeSystem) -> None:
    """Make `params` the current set; the form widgets are rebuilt with its values."""
    st.session_state["params"] = params
    st.session_state["params_version"] = st.session_state.get("params_version", 0) + 1


def apply_group(group: str, version: int) -> None:
    """Apply button of a group's form (a callback, run before the page): the values entered
    there into the parameter set, or a message (shown under the form) why not."""
    params: BrakeSystem = st.session_state["params"]
    entered = {s.path: st.session_state[f"{s.path}@{version}"]
               for s in field_specs().values() if s.group == group}
    changed = {p: v for p, v in entered.items() if v != params.get(p)}
    name_key = f"name@{version}"
    if group == "vehicle" and st.session_state.get(name_key, params.name) != params.name:
        changed["name"] = st.session_state[name_key]
    elif changed:  # edited values: no longer the preset the name says
        changed["name"] = edited_name(params.name)
    if not changed:
        st.session_state["form_message"] = (group, "info", "Nothing changed.")
        return
    try:
        new = params.with_values(changed)
    except Exception as exc:  # noqa: BLE001 - an error box, never a traceback
        st.session_state["form_message"] = (group, "error",
                                            error_text(exc, f"applying the {group} values"))
        return
    st.session_state["params"] = new
    st.session_state.pop(name_key, None)  # the name field shows the set's new name


def field_widget(spec, value, key):
    unit = "" if spec.unit == "-" else f" [{spec.unit}]"
    label = f"{spec.name.replace('_', ' ')}{unit}"
    help_text = f"{spec.description}. Allowed: {spec.allowed}. Source: {spec.source}"
    if spec.kind == "bool":
        return st.checkbox(label, value=bool(value), key=key, help=help_text)
    if spec.kind == "choice":
        return st.selectbox(label, spec.choices, index=spec.choices.index(value), key=key,
                            help=help_text)
    if spec.kind == "int":
        return st.number_input(label, value=int(value), step=1, key=key, help=help_text)
    return st.number_input(label, value=None if value is None else float(value), format="%g",
                           key=key, help=help_text, placeholder="empty")


st.session_state.setdefault("params", default())
params: BrakeSystem = st.session_state["params"]
version = st.session_state.get("params_version", 0)

st.title("Design")
st.caption(f"Parameter set: **{params.name}**")

with st.expander("Load, save or reset the parameter set"):
    load_col, save_col = st.columns(2)
    with load_col:
        upload = st.file_uploader("Load a parameter file (.xlsx or .json)", type=["xlsx", "json"],
                                  key="params_upload")
        if upload is not None and st.session_state.get("params_upload_id") != upload.file_id:
            st.session_state["params_upload_id"] = upload.file_id
            with tempfile.TemporaryDirectory() as folder:
                path = Path(folder) / Path(upload.name).name
                path.write_bytes(upload.getvalue())
                try:
                    use_params(read_params(path))
                    st.session_state["params_message"] = f"Loaded {upload.name}."
                except Exception as exc:  # noqa: BLE001 - an error box, never a traceback
                    st.session_state["params_message"] = None
                    st.error(f"{upload.name} could not be used: "
                             f"{error_text(exc, f'reading {upload.name}')}")
            if st.session_state.get("params_message"):
                st.rerun()
        if st.session_state.get("params_message"):
            st.success(st.session_state["params_message"])
        if st.button("Reset to the built-in default vehicle"):
            use_params(default())
            st.session_state["params_message"] = "Reset to the default vehicle."
            st.rerun()
    with save_col:
        params_json = params.model_dump_json()
        st.download_button("Save parameters as .json",
                           json.dumps(params_to_json_dict(params), indent=2, ensure_ascii=False),
                           file_name="brakecalc_parameters.json", mime="application/json")
        # the workbook is written when the button is pressed, not on every change
        st.download_button("Save parameters as .xlsx", lambda: parameter_workbook(params_json),
                           file_name="brakecalc_parameters.xlsx",
                           mime="application/vnd.openxmlformats-officedocument.spreadsheetml.sheet")

st.subheader("Parameters")
specs = field_specs()
# what the last Apply said (apply_group runs before this run of the page)
message = st.session_state.pop("form_message", None)
tabs = st.tabs([GROUP_TITLES[g] for g in GROUPS])
for group, tab in zip(GROUPS, tabs):
    with tab, st.form(f"form_{group}"):
        if group == "vehicle":
            st.text_input("name of this parameter set", value=params.name, key=f"name@{version}")
        columns = st.columns(3)
        group_specs = [s for s in specs.values() if s.group == group]
        for i, spec in enumerate(group_specs):
            with columns[i % 3]:
                field_widget(spec, params.get(spec.path), key=f"{spec.path}@{version}")
        # a callback: the new set is in place before the page runs again, in one run
        st.form_submit_button(f"Apply {GROUP_TITLES[group].lower()} values",
                              on_click=apply_group, args=(group, version))
        if message and message[0] == group:
            (st.error if message[1] == "error" else st.info)(message[2])

with st.spinner("Calculating…"):
    try:
        result = calculation(params.model_dump_json(),
                             st.session_state.get("show_degraded", False))
    except Exception as exc:  # noqa: BLE001 - an error box, never a traceback
        st.error(error_text(exc, "calculating the characteristic"))
        st.stop()
s = result.summary()
knee = s["knee_point"]


def fmt(value, digits=1):
    return number(value, digits, missing="not reached")


for note in result.notes:  # results no car shows, though each value is in its range
    st.warning(f"Note: {note}")

st.subheader("Key figures (normal operation)")
row1 = st.columns(5)
row1[0].metric("Pedal ratio [-]", fmt(s["pedal_ratio"], 2))
row1[1].metric("Boost ratio [-]", fmt(s["boost_ratio"], 2))
row1[2].metric("Boost starts at pedal force [N]", fmt(s["boost_start_pedal_force_N"]))
row1[3].metric("Jump-in pressure [bar]", fmt(s["jump_in_pressure_bar"]))
row1[4].metric("Knee point pressure [bar]", fmt(knee["pressure_bar"]))
row2 = st.columns(5)
row2[0].metric("Pressure at 0.9 g [bar]", fmt(s["pressure_bar_at_0_9g"]))
row2[1].metric("Pedal force at 0.9 g [N]", fmt(s["pedal_force_N_at_0_9g"]))
row2[2].metric("Pedal travel at 0.9 g [mm]", fmt(s["pedal_travel_mm_at_0_9g"]))
row2[3].metric("Deceleration at 500 N [m/s²]", fmt(s["deceleration_mps2_at_500N"], 2))
row2[4].metric("Compliance [mm³/bar]", fmt(s["system_compliance_mm3_per_bar"]),
               help="System compliance dV/dp at the volume budget's pressure")

st.subheader("Checks")
checks = result.checks.copy()
checks["result"] = checks["passed"].map({True: "PASS", False: "FAIL"}).fillna("n/a")
n_fail = int((checks["passed"] == False).sum())  # noqa: E712 - None means not applicable
if n_fail:
    st.warning(f"{n_fail} check(s) fail.")
else:
    st.success("Every applicable check passes.")
# a static table: its sentences wrap in their cells instead of being cut
st.table(checks_table(checks))

st.subheader("Characteristics")
show_degraded = st.toggle("Show the degraded modes too (booster failed, one circuit failed)",
                          key="show_degraded")
curves = {"normal": result.normal.curve}
if show_degraded:
    curves.update({mode.replace("_", " "): r.curve for mode, r in result.modes.items()
                   if mode != "normal"})
# knee point, 0.9 g, 500 N, R13-H, 90 mm
marks = dict(marks=True, summary=s, degraded=show_degraded)
left, right = st.columns(2)
left.plotly_chart(plots.pressure_vs_pedal_force(curves, **marks), width="stretch")
right.plotly_chart(plots.pressure_vs_pedal_travel(curves, **marks), width="stretch")
left.plotly_chart(plots.deceleration_vs_pedal_travel(curves, **marks), width="stretch")
right.plotly_chart(plots.pedal_force_vs_travel(curves, **marks), width="stretch")
st.plotly_chart(plots.volume_budget(
    result.normal.volume_budget,
    f"Volume budget at {s['volume_budget_pressure_bar']:.1f} bar: pedal travel taken by each loss"),
    width="stretch")
with st.expander("Characteristic curve as a table"):
    st.dataframe(pd.DataFrame(result.normal.curve), hide_index=True, width="stretch")
