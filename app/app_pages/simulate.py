"""Simulate: a pedal apply over time, its hysteresis loops, and two parameter sets side by side."""

import streamlit as st

from brakecalc import plots
from brakecalc.compare import simulate_drive
from brakecalc.configs import CONFIGS
from brakecalc.dynamic.inputs import force_ramp, travel_ramp
from brakecalc.features import extract_features
from brakecalc.params import BrakeSystem, default, field_specs
from brakecalc.plausible import result_notes
from display import number, tidy  # app/, next to the router
from failures import error_text  # app/, next to the router
from warm_up import warm_up_dynamic_model  # app/, next to the router

PROFILES = {"Force ramp (foot or dead weights)": "force",
            "Travel ramp (brake robot)": "travel"}


@st.cache_data(show_spinner=False, max_entries=32)
def run(params_json: str, config: str, model: str, kind: str, peak: float, rate: float,
        hold: float):
    params = BrakeSystem.model_validate_json(params_json)
    drive = (force_ramp(peak, rate, hold) if kind == "force" else travel_ramp(peak, rate, hold))
    return simulate_drive(params, drive, config, model)


st.session_state.setdefault("params", default())
params: BrakeSystem = st.session_state["params"]

st.title("Simulate")
st.caption(f"Parameter set: **{params.name}** (edit it on the Design page)")

models = ["dynamic", "static"]
# outside the form: choosing the profile at once changes the fields to the profile's own
profile = st.radio("Input profile", list(PROFILES), horizontal=True)
kind = PROFILES[profile]
with st.form("simulate_setup"):
    left, right = st.columns(2)
    with left:
        config = st.selectbox("Configuration", list(CONFIGS), index=list(CONFIGS).index("full"),
                              format_func=lambda n: f"{n}: {CONFIGS[n].description}")
        model = st.radio("Model", models, horizontal=True,
                         help="dynamic: the time-domain model with friction, damping and valve "
                              "hysteresis; static: the closed-form model at every instant "
                              "(no hysteresis)")
    with right:
        if kind == "force":
            peak = st.number_input("Peak pedal force [N]", value=300.0, min_value=1.0,
                                   key="force_peak")
            rate = st.number_input("Apply rate [N/s]", value=200.0, min_value=1.0,
                                   key="force_rate")
        else:
            peak = st.number_input("Peak pedal travel [mm]", value=60.0, min_value=0.5,
                                   key="travel_peak")
            rate = st.number_input("Pedal speed [mm/s]", value=50.0, min_value=0.5,
                                   key="travel_rate")
        hold = st.number_input("Hold at the peak [s]", value=1.0, min_value=0.0)
    st.form_submit_button("Simulate")

if model == "dynamic":
    warm_up_dynamic_model()
with st.spinner("Simulating…"):
    try:
        frame = run(params.model_dump_json(), config, model, kind, peak, rate, hold)
    except Exception as exc:  # noqa: BLE001 - an error box, never a traceback
        st.error(error_text(exc, "simulating"))
        st.stop()

for note in result_notes(frame):  # a result no car shows, though each value is in its range
    st.warning(f"Note: {note}")

tab_time, tab_loops = st.tabs(["Time series", "Hysteresis loops"])
with tab_time:
    channels = st.multiselect(
        "Channels", [c for c in frame.columns if c != "time_s"],
        default=["pedal_force_N", "pedal_travel_mm", "pressure_primary_bar", "deceleration_mps2"])
    if channels:
        st.plotly_chart(plots.time_series(frame, channels), width="stretch")
with tab_loops:
    left, right = st.columns(2)
    # apply solid, release dotted, split by the input the profile drives
    loops = dict(branches="pedal_travel_mm" if kind == "travel" else "pedal_force_N")
    left.plotly_chart(plots.pedal_force_vs_travel(frame, **loops), width="stretch")
    right.plotly_chart(plots.pressure_vs_pedal_travel(frame, **loops), width="stretch")

st.subheader("Compare two parameter sets")
st.caption("The current set against a copy with one parameter changed, same input profile.")
specs = {p: s for p, s in field_specs().items() if s.kind in ("float", "int")}
left, right = st.columns(2)
path = left.selectbox("Parameter to change", list(specs), index=list(specs).index(
    "booster.boost_ratio"), format_func=lambda p: f"{p} [{specs[p].unit}]")
spec = specs[path]
value = right.number_input(f"New value [{spec.unit}]", value=tidy(float(params.get(path)) * 0.8),
                           format="%g", help=f"{spec.description}. Allowed: {spec.allowed}",
                           key=f"changed_value_{path}")
try:
    changed = params.with_values({path: int(value) if spec.kind == "int" else value})
except Exception as exc:  # noqa: BLE001 - an error box, never a traceback
    st.error(error_text(exc, f"changing {path}"))
    st.stop()

with st.spinner("Simulating the changed set…"):
    try:
        frame_b = run(changed.model_dump_json(), config, model, kind, peak, rate, hold)
    except Exception as exc:  # noqa: BLE001 - an error box, never a traceback
        st.error(error_text(exc, "simulating the changed set"))
        st.stop()

label_a = f"current ({path} = {params.get(path):g})"
label_b = f"changed ({path} = {value:g})"
both = {label_a: frame, label_b: frame_b}
left, right = st.columns(2)
left.plotly_chart(plots.pressure_vs_pedal_force(both, **loops), width="stretch")
right.plotly_chart(plots.pedal_force_vs_travel(both, **loops), width="stretch")

feature_rows = {label: extract_features(f, "pedal_travel_mm" if kind == "travel" else
                                        "pedal_force_N", p)
                for (label, f), p in zip(both.items(), (params, changed))}
col_a, col_b = st.columns(2)
for col, (label, feats), f in zip((col_a, col_b), feature_rows.items(), both.values()):
    with col:
        st.markdown(f"**{label}**")
        st.metric("Peak pressure [bar]", number(f["pressure_primary_bar"].max(), 1))
        st.metric("Peak pedal travel [mm]", number(f["pedal_travel_mm"].max(), 1))
        st.metric("Pedal travel at 50 bar [mm]",
                  number(feats["travel_at_50_bar_mm"], 1, missing="not reached"))
        st.metric("Force-travel loop area [J]", number(feats["hysteresis_force_travel_J"], 2))
