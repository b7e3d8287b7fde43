"""Studies: vary parameters of the current set, run the static or dynamic model over the
designs, and see the spread: statistics, tornado, scatter, parallel coordinates, histogram
with the regulation limits, and the runs to download."""

import io
import json

import pandas as pd
import streamlit as st

from brakecalc import plots
from brakecalc.configs import CONFIGS
from brakecalc.params import BrakeSystem, default, field_specs
from brakecalc.studies import parse_spec, run_study, thesis_specs
from brakecalc.studies.outputs import (default_outputs, limits_of, output_names, pass_share,
                                       unit_of)
from brakecalc.studies.sampling import nominal_value
from brakecalc.studies.spec import KINDS
from failures import error_text  # app/, next to the router
from warm_up import warm_up_dynamic_model  # app/, next to the router

KIND_WORDS = {"sweep": "Sweep (full grid)", "monte_carlo": "Monte Carlo (tolerances)",
              "lhs": "Latin hypercube", "sensitivity": "Sensitivity (one at a time, tornado)"}
START_PATHS = ("master_cylinder.bore", "booster.boost_ratio")

st.session_state.setdefault("params", default())
params: BrakeSystem = st.session_state["params"]

st.title("Studies")
st.caption(f"Nominal parameter set: **{params.name}** (edit it on the Design page). "
           "Ready specs of the thesis's studies: `brakecalc study --list-specs`.")

specs = {p: s for p, s in field_specs().items() if s.kind in ("float", "int", "optional_float")}
left, middle, right = st.columns(3)
with left:
    model = st.radio("Model", ["static", "dynamic"], horizontal=True,
                     help="static: the closed-form model, vectorised over the designs; "
                          "dynamic: one simulation per design on every core")
    kind = st.selectbox("Kind", KINDS, format_func=KIND_WORDS.get)
with middle:
    samples = st.number_input("Samples (Monte Carlo, LHS)", value=1000 if model == "static"
                              else 40, min_value=1, max_value=1_000_000, step=100)
    seed = st.number_input("Seed", value=1, min_value=0, step=1)
with right:
    if model == "dynamic":
        config = st.selectbox("Configuration", list(CONFIGS), index=list(CONFIGS).index("full"))
        peak = st.number_input("Peak pedal force [N]", value=150.0, min_value=1.0)
        rate = st.number_input("Apply rate [N/s]", value=100.0, min_value=1.0)
        hold = st.number_input("Hold [s]", value=0.5, min_value=0.0)

paths = st.multiselect("Parameters to vary", list(specs), default=list(START_PATHS),
                       format_func=lambda p: f"{p} [{specs[p].unit}]")
rows = []
for path in paths:
    nominal = nominal_value(params, path)
    rows.append({"path": path, "unit": specs[path].unit, "nominal": nominal,
                 "min": round(nominal * 0.9, 6), "max": round(nominal * 1.1, 6), "n": 3,
                 "distribution": "range", "tolerance": 0.05})
editor = st.data_editor(
    pd.DataFrame(rows, columns=["path", "unit", "nominal", "min", "max", "n", "distribution",
                                "tolerance"]),
    key=f"ranges_{'_'.join(paths)}", hide_index=True, disabled=["path", "unit", "nominal"],
    column_config={
        "min": st.column_config.NumberColumn("min", help="lowest value (engineering unit)"),
        "max": st.column_config.NumberColumn("max"),
        "n": st.column_config.NumberColumn("n", help="points from min to max (sweep, "
                                                     "sensitivity)", min_value=2, step=1),
        "distribution": st.column_config.SelectboxColumn(
            "distribution", options=["range", "normal", "uniform"],
            help="range: min … max; normal/uniform: around the nominal value with the tolerance "
                 "(±3σ for normal)"),
        "tolerance": st.column_config.NumberColumn("tolerance", help="share of the nominal "
                                                   "value, 0.05 = ±5 %", min_value=0.0)})
outputs = st.multiselect("Outputs", list(output_names(model)), default=default_outputs(model),
                         format_func=lambda o: f"{o} [{unit_of(o)}]")


def spec_document() -> dict:
    parameters = {}
    for row in editor.itertuples(index=False):
        if row.distribution == "range" or kind == "sweep":
            entry = {"min": float(row.min), "max": float(row.max)}
            if kind in ("sweep", "sensitivity"):
                entry["n"] = int(row.n)
        else:
            entry = {"distribution": row.distribution, "tolerance": float(row.tolerance)}
        parameters[row.path] = entry
    doc = {"format": "brakecalc-study/1", "name": "app study", "kind": kind, "model": model,
           "parameters": parameters, "seed": int(seed), "outputs": outputs}
    if kind in ("monte_carlo", "lhs"):
        doc["samples"] = int(samples)
    if model == "dynamic":
        doc["config"] = config
        doc["drive"] = {"force_ramp": {"peak_N": peak, "rate_N_per_s": rate}, "hold_s": hold}
    return doc


if st.button("Run the study", type="primary"):
    try:
        spec = parse_spec(spec_document(), "study")
        if model == "dynamic":
            warm_up_dynamic_model()
        bar = st.progress(0.0, text="starting…")
        result = run_study(spec, params, progress=lambda done, total: bar.progress(
            done / max(total, 1), text=f"{done:,} of {total:,} runs"))
        st.session_state["study_result"] = result
    except Exception as exc:  # noqa: BLE001 - an error box, never a traceback
        st.error(error_text(exc, "running the study"))

result = st.session_state.get("study_result")
if result is None:
    st.info("Choose parameters, their ranges and the outputs, then run the study. "
            f"Ready specs: {', '.join(thesis_specs())}.")
    st.stop()

summary = result.summary()
table = result.to_frame()
outs = list(result.spec.outputs)
units = {**{o: unit_of(o) for o in outs},
         **{p: field_specs()[p].unit for p in result.spec.paths}}
a, b, c, d = st.columns(4)
a.metric("Runs", f"{summary['n_runs']:,}")
b.metric("Failed", summary["n_failed"])
c.metric("Wall time [s]", f"{summary['wall_time_s']:.2f}")
d.metric("Backend", summary["backend"], help=f"{summary['workers']} workers")
stats = pd.DataFrame([{"output": k, **v} for k, v in summary["outputs"].items()])
stats["meets its limit [%]"] = [None if (s := pass_share(table[o], o)) is None else 100 * s
                                for o in stats["output"]]
st.dataframe(stats, hide_index=True)

tabs = st.tabs(["Histogram", "Scatter", "Parallel coordinates", "Tornado", "Runs"])
with tabs[0]:
    out = st.selectbox("Output", outs, key="hist_output")
    st.plotly_chart(plots.study_histogram(table[out], out, units[out], limits_of(out)),
                    width="stretch")
with tabs[1]:
    columns = [*result.spec.paths, *outs]
    x = st.selectbox("x", columns, index=0, key="scatter_x")
    y = st.selectbox("y", columns, index=len(result.spec.paths), key="scatter_y")
    st.plotly_chart(plots.study_scatter(table, x, y, units[x], units[y]), width="stretch")
with tabs[2]:
    st.plotly_chart(plots.study_parallel(table, [*result.spec.paths, *outs], units,
                                         color_by=outs[0]), width="stretch")
with tabs[3]:
    if result.spec.kind != "sensitivity":
        st.info("The tornado needs a sensitivity study (one parameter at a time).")
    else:
        for out, ranking in result.tornado().items():
            st.plotly_chart(plots.study_tornado(ranking, out, units[out]), width="stretch")
with tabs[4]:
    st.dataframe(table.head(10_000), hide_index=True)
    buffer = io.BytesIO()
    table.to_parquet(buffer, index=False)
    left, middle, right = st.columns(3)
    left.download_button("Download the runs (.csv)", table.to_csv(index=False).encode(),
                         "study_runs.csv", "text/csv")
    middle.download_button("Download the runs (.parquet)", buffer.getvalue(),
                           "study_runs.parquet", "application/octet-stream")
    right.download_button("Download the spec (.json)",
                          json.dumps(result.spec.to_dict(), indent=2).encode(),
                          "study_spec.json", "application/json")
