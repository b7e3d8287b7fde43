"""Compare: a rig record against the static and dynamic models, by region, with a report."""

import json
import tempfile
from pathlib import Path

import streamlit as st

from brakecalc import plots
from brakecalc.channels import CHANNELS
from brakecalc.compare import SAMPLE_RIG_DATA, compare, dynamic_available, report_bytes
from brakecalc.dynamic.configs import CONFIGS
from brakecalc.errors import BrakecalcError
from brakecalc.fileio.rigdata import read_rig_data
from brakecalc.params import BrakeSystem, default

#: Tests (AppTest cannot upload) and the sample button put a file path here.
PATH_KEY = "compare_path"
IGNORE = "(ignore this column)"


@st.cache_data(show_spinner=False, max_entries=16)
def load(path: str, sha: str, mapping_json: str):
    """Read a record with the user's column mapping (JSON); `sha` (file size and time) makes a
    changed file a new cache entry."""
    return read_rig_data(path, columns=json.loads(mapping_json) or None)


@st.cache_data(show_spinner=False, max_entries=16)
def run_comparison(_rig, rig_key: str, params_json: str, config: str, model: str, align_on: str):
    return compare(_rig, BrakeSystem.model_validate_json(params_json), config, model, align_on)


@st.cache_data(show_spinner=False, max_entries=8)
def report(_result, key: str) -> bytes:
    return report_bytes(_result)


def file_key(path: str) -> str:
    stat = Path(path).stat()
    return f"{path}:{stat.st_size}:{stat.st_mtime_ns}"


st.session_state.setdefault("params", default())
params: BrakeSystem = st.session_state["params"]

st.title("Compare with measurement")
st.caption(f"Parameter set: **{params.name}** (edit it on the Design page)")

source_col, sample_col = st.columns([3, 1])
with source_col:
    upload = st.file_uploader("Rig data (.xlsx, .csv or .txt; see the rig-data template)",
                              type=["xlsx", "csv", "txt"], key="rig_upload")
with sample_col:
    st.write("")
    if st.button("Use the sample data", help="A simulated record shipped with brakecalc"):
        st.session_state[PATH_KEY] = str(SAMPLE_RIG_DATA)
        st.session_state.pop("mapping", None)

if upload is not None and st.session_state.get("rig_upload_id") != upload.file_id:
    # Keep the upload on disk for this session: the reader works on files, and never writes.
    folder = Path(st.session_state.setdefault("upload_dir", tempfile.mkdtemp(prefix="brakecalc_")))
    path = folder / Path(upload.name).name
    path.write_bytes(upload.getvalue())
    st.session_state["rig_upload_id"] = upload.file_id
    st.session_state[PATH_KEY] = str(path)
    st.session_state.pop("mapping", None)

path = st.session_state.get(PATH_KEY)
if not path:
    st.info("Upload a rig record, or press **Use the sample data** to try the comparison.")
    st.stop()

mapping = st.session_state.get("mapping", {})
try:
    with st.spinner("Reading the record…"):
        rig = load(path, file_key(path), json.dumps(mapping, sort_keys=True))
except (BrakecalcError, OSError) as exc:
    st.error(f"{Path(path).name} could not be read: {exc}")
    if mapping and st.button("Forget my column mapping"):
        st.session_state.pop("mapping", None)
        st.rerun()
    st.stop()

meta = rig.meta
notes = str(meta.get("metadata", {}).get("notes", ""))
st.success(f"Read **{Path(path).name}**, sheet {meta.get('sheet')!r}: {meta.get('n_rows')} rows, "
           f"channels {', '.join(c for c in rig.data.columns)}.")
if "SIMULATED" in notes.upper():
    st.caption(f"ℹ️ {notes}")

uncertain = bool(meta.get("units_assumed") or meta.get("ignored_columns"))
with st.expander("Column mapping" + (" — please check" if uncertain else ""), expanded=uncertain):
    if meta.get("units_assumed"):
        st.warning("No unit in these headers; the channel's unit was assumed: "
                   + ", ".join(f"{h} → {u}" for h, u in meta["units_assumed"].items()))
    if meta.get("ignored_columns"):
        st.caption("Columns not recognised (ignored): " + ", ".join(meta["ignored_columns"]))
    if meta.get("unit_conversions"):
        st.caption("Converted: " + ", ".join(f"{c['column']}: {c['from']} → {c['to']}"
                                             for c in meta["unit_conversions"]))
    with st.form("mapping_form"):
        choices = list(CHANNELS) + [IGNORE]
        chosen = {}
        read_as = {**{h: None for h in meta.get("ignored_columns", [])}, **meta.get("columns", {})}
        for header, channel in read_as.items():
            value = mapping.get(header, channel) or IGNORE
            chosen[header] = st.selectbox(f"{header!r} is", choices, index=choices.index(value),
                                          key=f"map_{header}")
        if st.form_submit_button("Apply the mapping"):
            st.session_state["mapping"] = {h: (None if c == IGNORE else c) for h, c in chosen.items()}
            st.rerun()

models = ["both", "static", "dynamic"] if dynamic_available() else ["static"]
left, middle, right = st.columns(3)
config_default = str(meta.get("metadata", {}).get("rig_configuration", "full"))
config = left.selectbox("Configuration of the record", list(CONFIGS),
                        index=list(CONFIGS).index(config_default) if config_default in CONFIGS
                        else list(CONFIGS).index("full"),
                        format_func=lambda n: f"{n}: {CONFIGS[n].description}")
model = middle.radio("Models", models, horizontal=True)
align_on = right.radio("Align on", ["time", "pedal_force_N", "pedal_travel_mm"], horizontal=True,
                       help="time: sample by sample; force or travel: each curve on a common "
                            "grid, apply and release branches separately")

rig_key = f"{file_key(path)}:{mapping}"
try:
    with st.spinner("Running the models and comparing…"):
        result = run_comparison(rig, rig_key, params.model_dump_json(), config, model, align_on)
except BrakecalcError as exc:
    st.error(str(exc))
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
with st.expander("Time series"):
    st.plotly_chart(plots.time_series({"measured": result.measured, **result.predictions}),
                    width="stretch", key="overlay_time")

st.subheader("Errors by region")
metrics = result.metrics_frame()
channel = st.selectbox("Channel", list(dict.fromkeys(metrics["channel"])),
                       index=list(dict.fromkeys(metrics["channel"])).index(ref)
                       if ref in set(metrics["channel"]) else 0)
st.plotly_chart(plots.metrics_by_region(metrics, channel), width="stretch", key="metrics_chart")
st.dataframe(metrics, hide_index=True, width="stretch",
             column_config={c: st.column_config.NumberColumn(format="%.3g")
                            for c in ("rmse", "max_error", "bias")})
st.subheader("Features")
st.dataframe(result.features_frame(), hide_index=True, width="stretch")

st.download_button("Download the report workbook (.xlsx)",
                   report(result, f"{rig_key}:{params.model_dump_json()}:{config}:{model}:{align_on}"),
                   file_name=f"{Path(path).stem}_comparison.xlsx",
                   mime="application/vnd.openxmlformats-officedocument.spreadsheetml.sheet")
with st.expander("Import provenance"):
    st.json({k: v for k, v in meta.items() if k != "metadata"} | {"metadata": meta.get("metadata")})
