"""brakecalc in the browser: the router. Run with `brakecalc app` or `streamlit run app/streamlit_app.py`.

Each page is a script in app_pages/; every calculation lives in the brakecalc package.
"""

import streamlit as st

st.set_page_config(page_title="brakecalc", page_icon=":material/speed:", layout="wide")
# the pages turn every failure into an error box (app/failures.py); should one slip past them,
# Streamlit shows a generic message and logs the traceback on the server, never to the user
st.set_option("client.showErrorDetails", "none")

pages = st.navigation([
    st.Page("app_pages/design.py", title="Design", icon=":material/architecture:", default=True),
    st.Page("app_pages/simulate.py", title="Simulate", icon=":material/timeline:"),
    st.Page("app_pages/compare.py", title="Compare", icon=":material/compare_arrows:"),
    st.Page("app_pages/diagnose.py", title="Diagnose", icon=":material/troubleshoot:"),
    st.Page("app_pages/feel.py", title="Pedal feel", icon=":material/sports_motorsports:"),
    st.Page("app_pages/studies.py", title="Studies", icon=":material/query_stats:"),
    st.Page("app_pages/validation.py", title="Validation", icon=":material/fact_check:"),
])
st.sidebar.caption("brakecalc: hydraulic brake sizing and pedal feel. "
                   "The parameter set of the Design page is used on every page.")
pages.run()
