"""Diagnose: placeholder until the missing-effect search lands; shows the effect catalogue."""

import pandas as pd
import streamlit as st

from brakecalc.effects import active, catalogue_table
from brakecalc.params import default

st.session_state.setdefault("params", default())
params = st.session_state["params"]

st.title("Diagnose")
st.info("The diagnosis is coming: it will take a comparison from the Compare page and search "
        "for the physical effects that explain the differences, fitting the parameters each "
        "effect owns. Until then, here is the catalogue of effects it will search.")

in_model = set(active(params))
rows = [{"effect": e["id"], "in the model": "yes" if e["id"] in in_model else "no",
         "title": e["title"], "regions": ", ".join(e["regions"]),
         "parameters": ", ".join(p["path"] for p in e["parameters"]),
         "description": e["description"]} for e in catalogue_table()]
st.subheader("Effect catalogue")
st.dataframe(pd.DataFrame(rows), hide_index=True, width="stretch")
st.caption("Switch effects on or off on the Design page (Effects tab).")
