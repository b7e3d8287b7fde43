"""Validation: the thesis's results held against the models (the validation suite).

The suite and its runner are :mod:`brakecalc.validation`; this page runs it when asked (the
whole suite takes seconds), keeps each result for every session of the server until the suite
file changes, and shows the table, the counts and, per study, the model's curves against the
thesis's values.
"""

import json

import pandas as pd
import streamlit as st

from brakecalc import plots
from brakecalc.fileio.reports import report_bytes
from brakecalc.validation import (SUITE_PATH, ValidationResult, counts, load_suite, run,
                                  unevaluated)
from brakecalc.validation.suite import SOURCES
from failures import error_text  # app/, next to the router
from warm_up import warm_up_dynamic_model

#: results kept for the server's sessions, the oldest going first (a whole-suite result with its
#: runs' records is about 50 MB) [-]
KEEP_RESULTS = 4
NUMBER = st.column_config.NumberColumn(format="%.4g")
TABLE_COLUMNS = {"result": "result", "study": "study", "kind": "kind", "section": "section",
                 "thesis_value": "thesis value", "model_value": "model value", "unit": "unit",
                 "deviation_percent": "deviation [%]", "band": "pass band",
                 "trend": "trend thesis / model", "verdict": "verdict", "flag": "flag"}


@st.cache_resource(show_spinner=False)
def results_store() -> dict:
    """Validation results by (studies, kinds, suite file version), shared by the sessions."""
    return {}


@st.cache_resource(show_spinner=False)
def thesis_suite(version: int):
    return load_suite()


def result_table(result) -> pd.DataFrame:
    return counts.table(result)[list(TABLE_COLUMNS)].rename(columns=TABLE_COLUMNS)


def show_table(frame: pd.DataFrame) -> None:
    st.dataframe(frame, hide_index=True, width="stretch",
                 column_config={c: NUMBER for c in ("thesis value", "model value",
                                                    "deviation [%]")})


def run_suite(suite, studies, kinds) -> dict | None:
    """The suite run with a progress bar; None (after a message) when it cannot run."""
    warm_up_dynamic_model()
    bar = st.progress(0.0, text="Starting the validation suite")

    def progress(done: int, total: int, label: str) -> None:
        bar.progress(done / max(total, 1), text=f"{done}/{total}: {label}")

    try:
        result = run(suite, studies=studies or None, sources=kinds or None, progress=progress)
        entry = {"result": result, "report": report_bytes(result),
                 "json": json.dumps(result.to_dict(), ensure_ascii=False, indent=1)}
    except Exception as exc:  # noqa: BLE001 - an error box, never a traceback
        bar.empty()
        st.error(f"The validation suite could not run: "
                 f"{error_text(exc, 'running the validation suite')}")
        return None
    bar.empty()
    return entry


def show_headline(result) -> None:
    s = result.summary()
    measured = s["measured_within_10_percent"]
    cols = st.columns(5)
    cols[0].metric("Measured within ±10 %",
                   f"{measured['within']} / {measured['n']}" if measured["n"] else "–",
                   help="Measured thesis values the model reproduces within ±10 %")
    cols[1].metric("Trends right / wrong", f"{s['trends']['right']} / {s['trends']['wrong']}",
                   help="Trend rows whose model change has the thesis's sign / does not")
    studies = counts.study_change_table(result)
    amesim = studies[(studies["kind"] == "amesim") & studies["reproduced"].notna()]
    cols[2].metric("AMESim studies reproduced",
                   f"{int(amesim['reproduced'].astype(bool).sum())} / {len(amesim)}"
                   if len(amesim) else "–",
                   help="AMESim studies whose every change against its baseline goes the "
                        "thesis's way and reaches at least 70 % of the thesis's change")
    cols[3].metric("Studies not expressible", f"{len(s['studies_not_expressible'])} / "
                                              f"{s['studies']}",
                   help=", ".join(s["studies_not_expressible"]) or "none")
    cols[4].metric("Wall time [s]", f"{result.wall_time_s:.1f}")


def show_study(result, study: str) -> None:
    rows = [r for r in result.rows if r.study == study]
    show_table(result_table(ValidationResult(rows)))
    missing = [f"**{r.id}**: {r.missing}" for r in rows if not r.expressible]
    if missing:
        st.markdown("Not expressible:\n\n" + "\n".join(f"- {m}" for m in missing))
    figures = plots.validation_study(result, study)
    if not any(r.expressible for r in rows):
        st.info("The models cannot express this study yet: nothing to draw.")
    for i, fig in enumerate(figures):
        st.plotly_chart(fig, width="stretch", key=f"validation_study_{study}_{i}")


def show_result(entry: dict) -> None:
    result = entry["result"]
    show_headline(result)
    st.caption(counts.headline(result))

    st.subheader("Counts per kind of thesis result")
    st.dataframe(counts.formatted(counts.kind_table(result), "kind"), hide_index=True,
                 width="stretch")
    left, _ = st.columns([3, 2])
    left.plotly_chart(plots.validation_counts(counts.kind_table(result)), width="stretch",
                      key="validation_counts")
    st.subheader("Counts per thesis chapter")
    st.dataframe(counts.formatted(counts.chapter_table(result), "chapter"), hide_index=True,
                 width="stretch")
    st.caption("A row passes when the model value is inside its pass band and, for a trend, "
               "the model changes the way the thesis does. Pass is out of the expressible rows; "
               "within ±10 % out of the rows with a thesis and a model value; changes ≥ 70 % "
               "out of the trend rows with thesis values on the row and its baseline.")

    changes = counts.study_change_table(result)
    if len(changes):
        st.subheader("Changes against the baseline, per study")
        st.dataframe(changes, hide_index=True, width="stretch",
                     column_config={"share_min": NUMBER, "share_median": NUMBER})
        st.caption("Share: the model's change over the thesis's [-]. Reproduced: every change "
                   "the thesis's way and at least 70 % of it (empty: no change with thesis "
                   "values, none the wrong way).")

    st.subheader("Per study: the model against the thesis")
    studies = list(dict.fromkeys(r.study for r in result.rows))
    study = st.selectbox("Study", studies, key="validation_study")
    show_study(result, study)

    st.subheader("Every thesis result")
    verdicts = st.multiselect("Show only these verdicts (empty: all)", list(counts.VERDICTS),
                              key="validation_verdicts")
    table = result_table(result)
    show_table(table[table["verdict"].isin(verdicts)] if verdicts else table)

    left, right = st.columns(2)
    left.download_button("Download the report workbook (.xlsx)", entry["report"],
                         file_name="brakecalc_validation.xlsx",
                         mime="application/vnd.openxmlformats-officedocument.spreadsheetml.sheet")
    right.download_button("Download the result (.json)", entry["json"],
                          file_name="brakecalc_validation.json", mime="application/json")


st.title("Validation")
st.caption("Every quantitative result of the thesis (measured, AMESim, spreadsheet, FEA, "
           "statements) held against the models: the default parameter set (the thesis car), "
           "changed only where each study changed something. The Design page's set is not "
           "used here. What each study is: docs/validation/thesis_studies.md.")

try:
    version = SUITE_PATH.stat().st_mtime_ns
    suite = thesis_suite(version)
except Exception as exc:  # noqa: BLE001 - an error box, never a traceback
    st.error(f"The validation suite could not be read: "
             f"{error_text(exc, 'reading the validation suite')}")
    st.stop()

left, right = st.columns([3, 2])
studies = left.multiselect("Studies (empty: all)", suite.studies(), key="validation_studies")
kinds = right.multiselect("Kinds of thesis result (empty: all)", list(SOURCES),
                          key="validation_kinds")
key = (tuple(sorted(studies)), tuple(sorted(kinds)), version)
store = results_store()

if st.button("Run the validation suite", type="primary"):
    entry = run_suite(suite, studies, kinds)
    if entry is not None:
        store[key] = entry
        while len(store) > KEEP_RESULTS:
            store.pop(next(iter(store)))

entry = store.get(key)
if entry is None:
    st.info("Press **Run the validation suite** to run the models on these rows (the whole "
            "suite takes from a few seconds to half a minute). The thesis's values:")
    blank = unevaluated(suite)
    chosen = [r for r in blank.rows if (not studies or r.study in studies)
              and (not kinds or r.source in kinds)]
    show_table(result_table(ValidationResult(chosen)))
    st.stop()
show_result(entry)
