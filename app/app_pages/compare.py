"""Compare: a rig record against the static and dynamic models, by region, with a report."""

from pathlib import Path

import streamlit as st

from brakecalc import plots
from brakecalc.channels import CHANNELS
from brakecalc.compare import compare
from brakecalc.fileio.reports import report_bytes
from brakecalc.params import BrakeSystem, default
from display import features_table, metrics_pivot  # app/, next to the router
from failures import error_text  # app/, next to the router
from rig_input import Keys, config_select, record_key, rig_record  # app/, next to the router
from warm_up import warm_up_dynamic_model

#: The record's session keys (tests put a file path under "compare_path").
KEYS = Keys(path="compare_path", upload="rig_upload", mapping="mapping")


@st.cache_data(show_spinner=False, max_entries=16)
def run_comparison(_rig, rig_key: str, params_json: str, config: str, model: str, align_on: str):
    return compare(_rig, BrakeSystem.model_validate_json(params_json), config, model, align_on)


@st.cache_data(show_spinner=False, max_entries=8)
def report(_result, key: str) -> bytes:
    return report_bytes(_result)


st.session_state.setdefault("params", default())
params: BrakeSystem = st.session_state["params"]

st.title("Compare with measurement")
st.caption(f"Parameter set: **{params.name}** (edit it on the Design page)")

rig, path = rig_record(KEYS, "the comparison")
meta = rig.meta

models = ["both", "static", "dynamic"]
left, middle, right = st.columns(3)
config = config_select(rig, left)
model = middle.radio("Models", models, horizontal=True)
align_on = right.radio("Align on", ["time", "pedal_force_N", "pedal_travel_mm"], horizontal=True,
                       help="time: sample by sample; force or travel: each curve on a common "
                            "grid, apply and release branches separately")

rig_key = record_key(KEYS)
if model != "static":
    warm_up_dynamic_model()
try:
    with st.spinner("Running the models and comparing…"):
        result = run_comparison(rig, rig_key, params.model_dump_json(), config, model, align_on)
except Exception as exc:  # noqa: BLE001 - an error box, never a traceback
    st.error(error_text(exc, "comparing the models with the record"))
    st.stop()

for model_name, channel in result.driven_by.items():
    st.caption(f"The {model_name} model is driven by the measured **{channel}**.")
for note in result.notes:
    st.caption(f"Note: {note}")

ref = next(c for c in CHANNELS if CHANNELS[c].kind == "pressure" and c in rig.data.columns)
st.subheader("Overlay")
left, right = st.columns(2)
left.plotly_chart(plots.overlay(result, "pedal_force_N", ref), width="stretch",
                  key="overlay_force")
right.plotly_chart(plots.overlay(result, "pedal_travel_mm", ref), width="stretch",
                   key="overlay_travel")
# drawn only when asked for: every channel of every source is the page's largest figure
if st.toggle("Show the time series of every channel", key="compare_time_series"):
    st.plotly_chart(plots.time_series({"measured": result.measured, **result.predictions}),
                    width="stretch", key="overlay_time")

st.subheader("Errors by region")
metrics = result.metrics_frame()
channel = st.selectbox("Channel", list(dict.fromkeys(metrics["channel"])),
                       index=list(dict.fromkeys(metrics["channel"])).index(ref)
                       if ref in set(metrics["channel"]) else 0, format_func=plots.axis_title)
st.plotly_chart(plots.metrics_by_region(metrics, channel), width="stretch", key="metrics_chart")
# static tables: every cell whole (a data frame cuts long cells and scrolls wide ones)
st.table(metrics_pivot(metrics, channel).set_index("region"))
st.caption("Error = model − measurement. Mean error: its bias; largest error: its largest "
           "absolute value. The report workbook has every channel.")
st.subheader("Features")
st.table(features_table(result.features_frame()).set_index("feature"))

report_key = f"{rig_key}:{params.model_dump_json()}:{config}:{model}:{align_on}"
# the workbook (seconds for a long record) is written when the button is pressed
st.download_button("Download the report workbook (.xlsx)", lambda: report(result, report_key),
                   file_name=f"{Path(path).stem}_comparison.xlsx",
                   mime="application/vnd.openxmlformats-officedocument.spreadsheetml.sheet")
with st.expander("Import provenance"):
    st.json({k: v for k, v in meta.items() if k != "metadata"} | {"metadata": meta.get("metadata")})
