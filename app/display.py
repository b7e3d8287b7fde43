"""How the pages show numbers: inputs without float noise, features and errors rounded to what
they mean, tables to read (checks, metrics, features), and how far a diagnosis has come.

Pages import this module from app/, the folder of the router script, which Streamlit puts on
``sys.path`` (the AppTest tests put it there too).
"""

from __future__ import annotations

import math

#: What a page shows for a figure that has no value (a feature the record does not reach)
MISSING = "—"


def tidy(value: float, digits: int = 6) -> float:
    """``value`` rounded to ``digits`` significant digits, for an input box's default: 6.4 × 0.8
    is 5.12, not 5.120000000000001.

    Examples
    --------
    >>> tidy(6.4 * 0.8)
    5.12
    >>> tidy(0.0), tidy(-1234567.891)
    (0.0, -1234570.0)
    """
    if value == 0 or not math.isfinite(value):
        return float(value)
    return float(f"{value:.{digits}g}")


def decimals_for(value: float, significant: int = 3) -> int:
    """Decimal places that show ``value`` to about ``significant`` digits, 0 to 4 of them.

    Examples
    --------
    >>> decimals_for(245.12), decimals_for(32.3), decimals_for(0.4678), decimals_for(0.0)
    (0, 1, 3, 0)
    """
    if value == 0 or not math.isfinite(value):
        return 0
    return int(min(max(significant - 1 - math.floor(math.log10(abs(value))), 0), 4))


def number(value, digits: int | None = None, missing: str = MISSING) -> str:
    """``value`` as text: ``digits`` decimals, or by default about three significant digits;
    ``missing`` for None or NaN.

    Examples
    --------
    >>> number(32.32370165570977), number(0.46782187708833195), number(None)
    ('32.3', '0.468', '—')
    >>> number(1234.6), number(2.0, 2)
    ('1235', '2.00')
    """
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return missing
    value = float(value)
    return f"{value:.{decimals_for(value) if digits is None else digits}f}"


#: Metrics of a comparison in words, in the order a table shows them
METRIC_WORDS = {"rmse": "RMS error", "max_error": "largest error", "bias": "mean error"}


def metrics_pivot(metrics, channel: str):
    """One channel's errors as a table to read: one row per region (in words), for each model
    its RMS, largest and mean error with the unit in the column name, and the samples.

    ``metrics`` is :meth:`brakecalc.compare.ComparisonResult.metrics_frame`. Numbers are text,
    about three significant digits; a region without samples shows ``—``.
    """
    import pandas as pd

    from brakecalc.plots import REGION_LABELS

    rows = metrics[metrics["channel"] == channel]
    unit = rows["unit"].iloc[0] if len(rows) else ""
    table = []
    for region in [r for r in REGION_LABELS if r in set(rows["region"])]:
        part = rows[rows["region"] == region]
        row = {"region": REGION_LABELS[region]}
        for _, r in part.iterrows():
            for key, words in METRIC_WORDS.items():
                row[f"{r['model']}: {words} [{unit}]"] = number(r[key])
        row["samples"] = str(int(part["n"].max()))
        table.append(row)
    return pd.DataFrame(table)


def features_table(features):
    """A comparison's features to read: the feature in words with its unit, each source's
    value rounded (``—`` where the record or model does not reach it), how it is extracted.

    ``features`` is :meth:`brakecalc.compare.ComparisonResult.features_frame`.
    """
    import re

    import pandas as pd

    sources = [c for c in features.columns if c not in ("feature", "unit", "extracted as")]
    rows = []
    for _, f in features.iterrows():
        words = re.sub(r"_(N|bar|mm|J|bar_per_N|bar_N|bar_mm)$", "", f["feature"])
        rows.append({"feature": f"{words.replace('_', ' ')} [{f['unit']}]",
                     **{s: number(f[s]) for s in sources},
                     "extracted as": f["extracted as"]})
    return pd.DataFrame(rows)


def checks_table(checks):
    """The checks to read (``result`` PASS, FAIL or n/a, then what, value against limit with
    the unit, margin, document and source), numbers as text to two decimals, ``—`` for none,
    ready for ``st.table`` (Markdown cells).

    ``checks`` is :func:`brakecalc.checks.evaluate`'s frame with a ``result`` column.
    """
    import pandas as pd

    # a static table's cells are Markdown: ">= 6.43" would be a quotation and "-" a bullet
    signs = {">=": "≥", "<=": "≤"}
    return pd.DataFrame([{
        "result": c["result"], "check": c["description"],
        "value": number(c["value"], 2),
        "limit": f"{signs.get(c['comparison'], c['comparison'])}\u00a0{number(c['limit'], 2)}",
        "unit": "–" if c["unit"] == "-" else c["unit"], "margin": number(c["margin"], 2),
        "document": f"{c['document']} ({c['status']})", "source": c["source"],
    } for _, c in checks.iterrows()])


def progress_fraction(info: dict, steps: int) -> float:
    """Share of the search done when ``info`` (a progress report of
    :func:`brakecalc.diagnose.diagnose`) arrives, out of ``steps`` steps that can be taken: the
    candidate fits of each step finished, the backward pass ending its step."""
    if info["stage"] == "done":
        return 1.0
    if info["stage"] == "fit":
        done = info["step"] - 1 + (info["index"] - 1) / max(info["total"], 1)
    elif info["stage"] == "backward":
        done = info["step"]
    else:
        done = 0.0
    return min(max(done / max(steps, 1), 0.0), 1.0)
