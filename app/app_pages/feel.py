"""Pedal feel: forces and travels at 0.3/0.5/0.8 g, response time, hysteresis, the Brake Feel
Index against targets, the three-quadrant diagram, and the one-file report to download."""

import streamlit as st

from brakecalc import plots
from brakecalc.feel import BFI_ITEMS, FeelTargets, feel_report
from brakecalc.features import FEATURES
from brakecalc.fileio.feel_io import feel_html
from brakecalc.params import BrakeSystem, default
from failures import error_text  # app/, next to the router
from warm_up import warm_up_dynamic_model  # app/, next to the router

st.session_state.setdefault("params", default())
params: BrakeSystem = st.session_state["params"]

st.title("Pedal feel")
st.caption(f"Parameter set: **{params.name}** (edit it on the Design page)")

source = st.radio("Model", ["dynamic", "static"], horizontal=True,
                  help="dynamic: a 150 N apply at 100 N/s for the curves and loops and a "
                       "150 N step for the response time; static: the closed-form curve "
                       "(no time, so no response time)")
defaults = FeelTargets()
with st.expander("Brake Feel Index targets (Ebert & Kaatz 1994, thesis Table A1)"):
    columns = st.columns(4)
    units = {"N": "N", "mm": "mm", "s": "s"}
    given = {}
    for i, item in enumerate(BFI_ITEMS):
        unit = item.target.rsplit("_", 1)[-1]
        given[item.target] = columns[i % 4].number_input(
            f"{item.description} [{units[unit]}]", value=float(getattr(defaults, item.target)),
            min_value=0.001, format="%.3f" if unit == "s" else "%.1f",
            help=f"default from {defaults.sources[item.target]}")

try:
    targets = FeelTargets.from_dict({k: v for k, v in given.items()
                                     if v != getattr(defaults, k)})
    if source == "dynamic":
        warm_up_dynamic_model()
    with st.spinner("Computing the pedal feel…"):
        report = feel_report(params, source, targets=targets)
except Exception as exc:  # noqa: BLE001 - an error box, never a traceback
    st.error(error_text(exc, "computing the pedal feel"))
    st.stop()

bfi = report.bfi
a, b, c, d = st.columns(4)
a.metric("Brake Feel Index [points]", "—" if bfi["index"] is None else f"{bfi['index']:.1f}",
         help=None if bfi["index"] is not None else
         f"not complete: {bfi['points_scored']:.1f} of {bfi['points_available']:g} points "
         f"with a measure (no {', '.join(bfi['missing'])})")
f = report.features
fmt = lambda v, digits=1: "—" if v is None else f"{v:.{digits}f}"  # noqa: E731
b.metric("Pedal force at 0.8 g [N]", fmt(f.get("pedal_force_at_0_8g_N")))
c.metric("Pedal travel at 0.5 g [mm]", fmt(f.get("pedal_travel_at_0_5g_mm")))
d.metric("Response time [s]", fmt(f.get("response_time_s"), 3))
for note in report.notes:
    st.caption(note)

left, right = st.columns([1, 1])
left.plotly_chart(plots.three_quadrant(report.curve), width="stretch")
right.plotly_chart(plots.feel_index(bfi), width="stretch")
st.dataframe([{k: i[k] for k in ("description", "value", "target", "weight", "penalty", "score")}
              for i in bfi["items"]], hide_index=True)
left, right = st.columns(2)
left.plotly_chart(plots.pedal_force_vs_travel(report.curve), width="stretch")
rows = [{"level [g]": g, "pedal force [N]": f.get(f"pedal_force_at_{str(g).replace('.', '_')}g_N"),
         "pedal travel [mm]": f.get(f"pedal_travel_at_{str(g).replace('.', '_')}g_mm")}
        for g in (0.3, 0.5, 0.8)]
right.dataframe(rows, hide_index=True)
right.dataframe([{"loop": FEATURES[k][1], "area": f.get(k), "unit": FEATURES[k][0]}
                 for k in ("hysteresis_force_travel_J", "hysteresis_pressure_force_bar_N",
                           "hysteresis_pressure_travel_bar_mm")], hide_index=True)

st.download_button("Download the report (.html, works offline)", feel_html(report).encode(),
                   f"pedal_feel_{report.source}.html", "text/html")
