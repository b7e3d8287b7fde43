"""The rig record of a page: upload or sample button, reading, column mapping (Compare, Diagnose).

Pages import this module from app/, the folder of the router script, which Streamlit puts on
``sys.path`` (the AppTest tests put it there too). Each page keeps its own record under its own
session keys, so that a record chosen on one page does not change another.
"""

from __future__ import annotations

import json
import tempfile
from dataclasses import dataclass
from pathlib import Path

import streamlit as st

from brakecalc.channels import CHANNELS, MODEL_STATES
from brakecalc.synthetic import SAMPLE_RIG_DATA
from brakecalc.configs import CONFIGS
from brakecalc.fileio.rigdata import RigData, config_from_metadata, read_rig_data
from failures import error_text  # app/, next to the router

IGNORE = "(ignore this column)"


@dataclass(frozen=True)
class Keys:
    """Session-state keys of one page's record."""

    path: str  # file path of the record (the sample button and tests put a path here)
    upload: str  # the file-uploader widget
    mapping: str  # the user's column mapping {header: channel or None}

    @property
    def upload_id(self) -> str:
        return f"{self.upload}_id"


@st.cache_data(show_spinner=False, max_entries=16)
def load(path: str, sha: str, mapping_json: str) -> RigData:
    """Read a record with the user's column mapping (JSON); `sha` (file size and time) makes a
    changed file a new cache entry."""
    return read_rig_data(path, columns=json.loads(mapping_json) or None)


def file_key(path: str) -> str:
    stat = Path(path).stat()
    return f"{path}:{stat.st_size}:{stat.st_mtime_ns}"


def record_key(keys: Keys) -> str:
    """Identifies the record as read: file, its size and time, and the column mapping."""
    path = st.session_state[keys.path]
    return f"{file_key(path)}:{json.dumps(st.session_state.get(keys.mapping, {}), sort_keys=True)}"


def rig_record(keys: Keys, purpose: str) -> tuple[RigData, str]:
    """Upload widget and sample button, then the record read and its column mapping shown.

    Returns the record and its file path; stops the page (after a plain-words message) while
    there is no record or it cannot be read, so the user can upload another or take the sample.
    ``purpose`` completes "press Use the sample data to try ...".
    """
    source_col, sample_col = st.columns([3, 1])
    with source_col:
        upload = st.file_uploader("Rig data (.xlsx, .csv or .txt; see the rig-data template)",
                                  type=["xlsx", "csv", "txt"], key=keys.upload)
    with sample_col:
        st.write("")
        if st.button("Use the sample data", help="A simulated record shipped with brakecalc"):
            st.session_state[keys.path] = str(SAMPLE_RIG_DATA)
            st.session_state.pop(keys.mapping, None)

    if upload is not None and st.session_state.get(keys.upload_id) != upload.file_id:
        # Keep the upload on disk for this session: the reader works on files, and never writes.
        root = st.session_state.setdefault("upload_dir", tempfile.mkdtemp(prefix="brakecalc_"))
        folder = Path(root) / keys.upload
        folder.mkdir(exist_ok=True)
        path = folder / Path(upload.name).name
        path.write_bytes(upload.getvalue())
        st.session_state[keys.upload_id] = upload.file_id
        st.session_state[keys.path] = str(path)
        st.session_state.pop(keys.mapping, None)

    path = st.session_state.get(keys.path)
    if not path:
        st.info(f"Upload a rig record, or press **Use the sample data** to try {purpose}.")
        st.stop()

    mapping = st.session_state.get(keys.mapping, {})
    try:
        with st.spinner("Reading the record…"):
            rig = load(path, file_key(path), json.dumps(mapping, sort_keys=True))
    except Exception as exc:  # noqa: BLE001 - every failure is an error box, never a traceback
        st.error(f"{Path(path).name} could not be read: "
                 f"{error_text(exc, f'reading {Path(path).name}')}")
        if mapping and st.button("Forget my column mapping"):
            st.session_state.pop(keys.mapping, None)
            st.rerun()
        st.stop()

    meta = rig.meta
    notes = str(meta.get("metadata", {}).get("notes", ""))
    st.success(f"Read **{Path(path).name}**, sheet {meta.get('sheet')!r}: {meta.get('n_rows')} "
               f"rows, channels {', '.join(c for c in rig.data.columns)}.")
    if "SIMULATED" in notes.upper():
        st.caption(f"ℹ️ {notes}")
    if meta.get("ignored_columns"):
        st.warning("Columns not read: " + ", ".join(map(repr, meta["ignored_columns"]))
                   + " — if one holds a channel, choose it under **Column mapping**.")
    _mapping_editor(keys, meta, mapping)
    return rig, path


def _mapping_editor(keys: Keys, meta: dict, mapping: dict) -> None:
    """The column mapping as read, open when uncertain; applying it re-reads the record."""
    uncertain = bool(meta.get("units_assumed") or meta.get("ignored_columns"))
    with st.expander("Column mapping" + (" — please check" if uncertain else ""),
                     expanded=uncertain):
        if meta.get("units_assumed"):
            st.warning("No unit in these headers; the channel's unit was assumed: "
                       + ", ".join(f"{h} → {u}" for h, u in meta["units_assumed"].items()))
        if meta.get("unit_conversions"):
            st.caption("Converted: " + ", ".join(f"{c['column']}: {c['from']} → {c['to']}"
                                                 for c in meta["unit_conversions"]))
        read_as = {**{h: None for h in meta.get("ignored_columns", [])},
                   **meta.get("columns", {})}
        # a simulation export's model states, under their own names, need no choosing
        states = [h for h, c in read_as.items() if c in MODEL_STATES and h == c]
        if states:
            st.caption("Model states of a brakecalc simulation, read under their own names "
                       "(no comparison uses them): " + ", ".join(states))
        with st.form(f"{keys.mapping}_form"):
            choices = list(CHANNELS) + [IGNORE]
            chosen = {}
            for header, channel in read_as.items():
                if header in states:
                    continue
                value = mapping.get(header, channel) or IGNORE
                options = choices if value in choices else [value, *choices]
                chosen[header] = st.selectbox(f"{header!r} is", options,
                                              index=options.index(value),
                                              key=f"{keys.mapping}_{header}")
            if st.form_submit_button("Apply the mapping"):
                st.session_state[keys.mapping] = {h: (None if c == IGNORE else c)
                                                  for h, c in chosen.items()}
                st.rerun()


def config_select(rig: RigData, where, label: str = "Configuration of the record") -> str:
    """Configuration selectbox, preset from the record's metadata (``rig_configuration``)."""
    names = list(CONFIGS)
    preset, _ = config_from_metadata(rig)
    return where.selectbox(label, names, index=names.index(preset),
                           format_func=lambda n: f"{n}: {CONFIGS[n].description}")
