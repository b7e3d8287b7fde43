"""The validation result as tables: one verdict per row, counts per kind and per chapter, the
studies' changes against the thesis's, and the README's Markdown summary.

::

    from brakecalc.validation import run, counts
    result = run()
    counts.table(result)          # result, thesis and model value, unit, deviation, band, verdict
    counts.kind_table(result)     # per kind (measured, amesim, ...): passes, ±10 %, trends, ...
    counts.chapter_table(result)  # the same per thesis chapter
    counts.change_table(result)   # each trend row: thesis and model change, direction, share
    counts.study_change_table(result)  # the same per study and kind: reproduced or not
    print(counts.summary_markdown(result))

A row **passes** when its model value is within its pass band and, for a trend row, its change
against the baseline has the thesis's sign. A **change** reaches the thesis when its direction
is right and the model's change is at least :data:`MAGNITUDE_SHARE` of the thesis's (the goal
for the AMESim studies). The pass counts are reported, never asserted as goals.
"""

from __future__ import annotations

import re

import pandas as pd

from brakecalc.validation.suite import SOURCES

#: share of the thesis's change a model change must reach [-]
MAGNITUDE_SHARE = 0.7
#: the deviation the headline count uses [%]
HEADLINE_PERCENT = 10.0
VERDICTS = ("pass", "fail", "flagged: pass", "flagged: fail", "not reached", "run failed",
            "not expressible", "not evaluated", "not run")
#: the count columns of :func:`kind_table` and :func:`chapter_table`, with their meaning
COUNT_COLUMNS: dict[str, str] = {
    "rows": "rows of the suite",
    "not_expressible": "rows the models cannot express (a missing parameter or feature)",
    "evaluated": "rows with a model value",
    "passed": "rows within their pass band and, for a trend, of the thesis's sign (flagged too)",
    "banded": "rows with a model value and a pass band to hold it to",
    "within_band": "of these, within the band",
    "with_value": "rows with a thesis value other than 0 and a model value",
    "within_10_percent": "of these, within ±10 % of the thesis's value",
    "trends_right": "trend rows whose model change has the thesis's sign",
    "trends_wrong": "trend rows whose model change has the other sign, or none",
    "changes_with_values": "trend rows with a thesis value on the row and on its baseline",
    "changes_reaching_70_percent": "of these, right direction and ≥ 70 % of the thesis's change",
    "flagged": "rows flagged (contradiction, unreliable, read from a figure)",
}


def verdict(r) -> str:
    """One word for a :class:`~brakecalc.validation.RowResult`: see :data:`VERDICTS`."""
    if not r.expressible:
        return "not expressible"
    if r.status == "not run":
        return "not run"
    if r.model_value is None:
        return "not reached" if "not reached" in r.status else "run failed"
    checks = [c for c in (r.within_band, r.trend_right if r.trend else None) if c is not None]
    if not checks or (r.trend and r.trend_right is None and r.value is None):
        return "not evaluated"
    word = "pass" if all(checks) else "fail"
    return f"flagged: {word}" if r.flag else word


def chapter_of(section: str) -> str:
    """``chapter 4`` for ``4.5.4``, ``appendix C`` for ``App C-2``; the text otherwise."""
    if m := re.match(r"^(\d+)", section):
        return f"chapter {int(m.group(1))}"
    if m := re.match(r"^App(?:endix)?\.?\s*([A-Z])", section):
        return f"appendix {m.group(1)}"
    return section or "?"


def _chapter_order(label: str) -> tuple:
    m = re.match(r"^chapter (\d+)$", label)
    return (0, int(m.group(1)), "") if m else (1, 0, label)


def table(result) -> pd.DataFrame:
    """One line per row: result id, kind, thesis section, thesis and model value, unit,
    deviation [%], pass band, expected and model trend, verdict."""
    return pd.DataFrame([{
        "result": r.id, "study": r.study, "kind": r.source, "section": r.section,
        "thesis_value": r.value, "model_value": r.model_value, "unit": r.unit,
        "deviation_percent": r.deviation_percent, "band": r.band,
        "trend": f"{r.trend} / {r.trend_model or '?'}" if r.trend else "",
        "verdict": verdict(r), "flag": r.flag} for r in result.rows],
        columns=["result", "study", "kind", "section", "thesis_value", "model_value", "unit",
                 "deviation_percent", "band", "trend", "verdict", "flag"])


def change_table(result) -> pd.DataFrame:
    """Each trend row against its baseline: the thesis's and the model's change (in the row's
    unit), whether the direction is right, the model's share of the thesis's change [-] and
    whether it reaches :data:`MAGNITUDE_SHARE`."""
    by_id = {r.id: r for r in result.rows}
    lines = []
    for r in result.rows:
        base = by_id.get(r.baseline_id) if r.trend else None
        if base is None:
            continue
        thesis = (r.value - base.value) if None not in (r.value, base.value) else None
        model = (r.model_value - base.model_value) \
            if None not in (r.model_value, base.model_value) else None
        share = model / thesis if thesis not in (None, 0.0) and model is not None else None
        lines.append({"result": r.id, "study": r.study, "kind": r.source,
                      "baseline": r.baseline_id, "unit": r.unit, "thesis_change": thesis,
                      "model_change": model, "direction_right": r.trend_right,
                      "magnitude_share": share,
                      "reaches_70_percent": None if share is None else
                      bool(r.trend_right and share >= MAGNITUDE_SHARE)})
    return pd.DataFrame(lines, columns=["result", "study", "kind", "baseline", "unit",
                                        "thesis_change", "model_change", "direction_right",
                                        "magnitude_share", "reaches_70_percent"])


def study_change_table(result) -> pd.DataFrame:
    """The changes of :func:`change_table` per study and kind: how many, how many the right
    way, how many with thesis values and of these how many reach :data:`MAGNITUDE_SHARE`, the
    smallest and the median share [-], and whether the study is **reproduced**: False when a
    change goes the wrong way (or not at all), else whether every change with values reaches
    the share (None when no change has values and none is wrong)."""
    changes = change_table(result)
    lines = []
    for (study, kind), group in changes.groupby(["study", "kind"], sort=False):
        valued = group[group["reaches_70_percent"].notna()]
        shares = valued["magnitude_share"].astype(float)
        right = group["direction_right"].eq(True)
        lines.append({"study": study, "kind": kind, "changes": len(group),
                      "direction_right": int(right.sum()), "with_values": len(valued),
                      "reaching_70_percent": int(valued["reaches_70_percent"].astype(bool).sum()),
                      "share_min": float(shares.min()) if len(shares) else None,
                      "share_median": float(shares.median()) if len(shares) else None,
                      "reproduced": False if group["direction_right"].eq(False).any()
                      else None if valued.empty
                      else bool(valued["reaches_70_percent"].astype(bool).all())})
    return pd.DataFrame(lines, columns=["study", "kind", "changes", "direction_right",
                                        "with_values", "reaching_70_percent", "share_min",
                                        "share_median", "reproduced"])


def _counts(rows, changes: pd.DataFrame) -> dict:
    words = [verdict(r) for r in rows]
    banded = [r for r in rows if r.within_band is not None]
    valued = [r for r in rows if r.value not in (None, 0.0) and r.model_value is not None]
    trends = [r for r in rows if r.trend and r.trend_right is not None]
    ids = {r.id for r in rows}
    mine = changes[changes["result"].isin(ids) & changes["reaches_70_percent"].notna()]
    return {
        "rows": len(rows),
        "not_expressible": sum(not r.expressible for r in rows),
        "evaluated": sum(r.model_value is not None for r in rows),
        "passed": sum(w in ("pass", "flagged: pass") for w in words),
        "banded": len(banded),
        "within_band": sum(bool(r.within_band) for r in banded),
        "with_value": len(valued),
        "within_10_percent": sum(abs(r.deviation_percent) <= HEADLINE_PERCENT
                                 for r in valued if r.deviation_percent is not None),
        "trends_right": sum(r.trend_right is True for r in trends),
        "trends_wrong": sum(r.trend_right is False for r in trends),
        "changes_with_values": len(mine),
        "changes_reaching_70_percent": int(mine["reaches_70_percent"].astype(bool).sum()),
        "flagged": sum(bool(r.flag) for r in rows),
    }


def kind_table(result) -> pd.DataFrame:
    """The counts (:data:`COUNT_COLUMNS`) per kind of thesis result, and ``all``."""
    changes = change_table(result)
    lines = [{"kind": s, **_counts([r for r in result.rows if r.source == s], changes)}
             for s in SOURCES]
    lines.append({"kind": "all", **_counts(result.rows, changes)})
    return pd.DataFrame(lines, columns=["kind", *COUNT_COLUMNS])


def chapter_table(result) -> pd.DataFrame:
    """The counts (:data:`COUNT_COLUMNS`) per thesis chapter (appendices last), and ``all``."""
    changes = change_table(result)
    chapters = sorted({chapter_of(r.section) for r in result.rows}, key=_chapter_order)
    lines = [{"chapter": c, **_counts([r for r in result.rows if chapter_of(r.section) == c],
                                      changes)} for c in chapters]
    lines.append({"chapter": "all", **_counts(result.rows, changes)})
    return pd.DataFrame(lines, columns=["chapter", *COUNT_COLUMNS])


def _share(k: int, n: int) -> str:
    """``13 / 52 (25 %)``; ``–`` when there is nothing to count."""
    return f"{k} / {n} ({100.0 * k / n:.0f} %)" if n else "–"


#: the Markdown summary's columns: title, and the cell made from a line of counts
_MARKDOWN_COLUMNS = (
    ("rows", lambda c: f"{c['rows']}"),
    ("not expressible", lambda c: f"{c['not_expressible']}"),
    ("evaluated", lambda c: f"{c['evaluated']}"),
    ("pass", lambda c: _share(c["passed"], c["rows"] - c["not_expressible"])),
    ("within ±10 %", lambda c: _share(c["within_10_percent"], c["with_value"])),
    ("trends right / wrong", lambda c: f"{c['trends_right']} / {c['trends_wrong']}"),
    ("changes ≥ 70 %", lambda c: _share(c["changes_reaching_70_percent"],
                                        c["changes_with_values"])),
    ("flagged", lambda c: f"{c['flagged']}"),
)
MARKDOWN_START = "<!-- validation-summary:start (brakecalc validate --markdown) -->"
MARKDOWN_END = "<!-- validation-summary:end -->"


def formatted(frame: pd.DataFrame, first: str) -> pd.DataFrame:
    """A count table (:func:`kind_table`, :func:`chapter_table`) as the text cells the README
    and the terminal show: ``pass`` out of the expressible rows, ``within ±10 %`` out of the
    rows with a thesis value and a model value, ``changes ≥ 70 %`` out of the trend rows with
    values on both."""
    return pd.DataFrame([{first: c[first], **{title: cell(c) for title, cell in
                                               _MARKDOWN_COLUMNS}}
                         for c in frame.to_dict(orient="records")],
                        columns=[first, *(t for t, _ in _MARKDOWN_COLUMNS)])


def _markdown_table(frame: pd.DataFrame, first: str) -> list[str]:
    cells = formatted(frame, first)
    lines = ["| " + " | ".join(cells.columns) + " |", "|" + "---|" * len(cells.columns)]
    for values in cells.itertuples(index=False, name=None):
        label = f"**{values[0]}**" if values[0] == "all" else values[0]
        lines.append("| " + " | ".join([label, *values[1:]]) + " |")
    return lines


def headline(result) -> str:
    """One sentence: the measured rows within ±10 %, the trends, the studies not expressible."""
    s = result.summary()
    m = s["measured_within_10_percent"]
    dark = s["studies_not_expressible"]
    studies = f"{s['studies']} stud{'y' if s['studies'] == 1 else 'ies'}"
    amesim = study_change_table(result)
    amesim = amesim[(amesim["kind"] == "amesim") & amesim["reproduced"].notna()]
    return (f"{s['rows']} thesis results in {studies}: measured within ±10 % "
            f"{_share(m['within'], m['n'])}; trends right {s['trends']['right']}, wrong "
            f"{s['trends']['wrong']}; AMESim studies reproduced (direction and ≥ 70 % of each "
            f"change) {_share(int(amesim['reproduced'].astype(bool).sum()), len(amesim))}; "
            f"{len(dark)} of the {studies} not expressible"
            + (f" ({', '.join(dark)})" if dark else "") + ".")


def summary_markdown(result) -> str:
    """The README's summary block, markers included: :func:`headline`, then the counts per
    kind and per chapter (:func:`formatted`)."""
    lines = [MARKDOWN_START, "", headline(result), "",
             *_markdown_table(kind_table(result), "kind"), "",
             *_markdown_table(chapter_table(result), "chapter"), "", MARKDOWN_END]
    return "\n".join(lines) + "\n"
