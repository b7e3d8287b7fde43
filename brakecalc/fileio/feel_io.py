"""The pedal-feel report as one HTML file an engineer can send: plotly embedded, no network.

:func:`feel_html` makes the page (the features with units and definitions, the Brake Feel
Index item by item with its targets and their sources, the three-quadrant diagram, the
force-travel loop and, for the dynamic model, the step apply); :func:`write_feel_report`
writes it, or the JSON document, atomically.
"""

from __future__ import annotations

import html
import json
from pathlib import Path

from brakecalc.errors import InputFileError
from brakecalc.fileio.excel import atomic_write_text

FEEL_SUFFIXES = (".html", ".json")


def _number(value, digits: int = 4) -> str:
    return "—" if value is None else f"{value:.{digits}g}"


def feel_html(report) -> str:
    """The report as a self-contained HTML page (plotly.js inlined once)."""
    from brakecalc.features import FEATURES

    bfi = report.bfi
    index = ("{:.1f} / 100".format(bfi["index"]) if bfi["index"] is not None else
             f"{bfi['points_scored']:.1f} of {bfi['points_available']:g} points with a measure "
             f"(not scored: {', '.join(bfi['missing'])})")
    rows = "".join(
        f"<tr><td>{html.escape(i['description'])}</td><td>{_number(i['value'])}</td>"
        f"<td>{_number(i['target'])}</td><td>{i['weight']:g}</td>"
        f"<td>{html.escape(i['penalty'])}</td><td>{_number(i['score'], 3)}</td></tr>"
        for i in bfi["items"])
    sources = "".join(f"<tr><td>{html.escape(k)}</td><td>{_number(v)}</td>"
                      f"<td>{html.escape(bfi['targets']['sources'][k])}</td></tr>"
                      for k, v in bfi["targets"]["values"].items())
    feats = "".join(f"<tr><td><code>{name}</code></td><td>{_number(report.features.get(name))}"
                    f"</td><td>{html.escape(unit)}</td><td>{html.escape(text)}</td></tr>"
                    for name, (unit, text) in FEATURES.items())
    figures, first = [], True
    for title, fig in report.figures().items():
        figures.append(f"<h2>{html.escape(title)}</h2>" + fig.to_html(
            full_html=False, include_plotlyjs=True if first else False,
            config={"displaylogo": False}))
        first = False
    notes = "".join(f"<li>{html.escape(n)}</li>" for n in report.notes)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>Pedal feel: {html.escape(report.name)} ({report.source})</title>
<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}}
table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #ccc;padding:3px 8px;
text-align:left;font-size:90%}}th{{background:#f3f3f3}}</style></head><body>
<h1>Pedal feel: {html.escape(report.name)}</h1>
<p>Source: <b>{report.source}</b> model/record, brakecalc. Brake Feel Index (Ebert &amp; Kaatz
1994, thesis Table A1): <b>{index}</b>.</p><ul>{notes}</ul>
<h2>Brake Feel Index</h2><table><tr><th>item</th><th>value</th><th>target</th>
<th>weight [points]</th><th>penalty</th><th>score [points]</th></tr>{rows}</table>
<p>Units: forces in N, travels in mm, times in s.</p>
<table><tr><th>target</th><th>value</th><th>source</th></tr>{sources}</table>
{''.join(figures)}
<h2>Features</h2><table><tr><th>feature</th><th>value</th><th>unit</th><th>definition</th>
</tr>{feats}</table>
</body></html>
"""


def write_feel_report(path, report, refuse_overwrite_of=None) -> Path:
    """Write a :class:`~brakecalc.feel.FeelReport` as ``.html`` or ``.json``, atomically."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".html":
        return atomic_write_text(path, feel_html(report), refuse_overwrite_of=refuse_overwrite_of)
    if suffix == ".json":
        return atomic_write_text(path, json.dumps(report.to_dict(), indent=2) + "\n",
                                 refuse_overwrite_of=refuse_overwrite_of)
    raise InputFileError(f"cannot write a feel report to {str(path)!r}: use one of "
                         f"{', '.join(FEEL_SUFFIXES)}")
