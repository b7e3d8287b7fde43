"""Report workbooks of a comparison, a diagnosis and a validation run: tables, native Excel
charts, parameters.

:func:`write_report` writes any of these results as an ``.xlsx`` workbook atomically, never over
the measured record or another input file; :func:`report_bytes` gives the same workbook as bytes
for a download button. The workbooks hold the result's tables (sheets built by
:func:`brakecalc.fileio.results_io.build_workbook`), a ``charts`` sheet with scatter charts of
measurement and models, and the parameters, so that the file reopens as a parameter file.

Usage::

    from brakecalc.fileio.reports import write_report
    write_report(compare(rig, params), "report.xlsx", refuse_overwrite_of=["params.xlsx"])
"""

from __future__ import annotations

import io
from pathlib import Path

import pandas as pd

from brakecalc.channels import CHANNELS
from brakecalc.effects import REGIONS
from brakecalc.jsonable import clean, jsonable_meta

__all__ = ["write_report", "report_bytes", "report_workbook", "validation_workbook"]

#: Height and width of a chart in the charts sheet, and the rows one chart takes [cm, cm, -]
CHART_HEIGHT, CHART_WIDTH, CHART_ROWS = 9, 16, 19


def axis_title(channel: str) -> str:
    """``pressure_primary [bar]`` for a canonical channel; the name itself otherwise."""
    chan = CHANNELS.get(channel)
    if chan is None:
        return channel
    suffix = "_" + chan.unit.replace("/", "p").replace("²", "2")
    return f"{channel.removesuffix(suffix)} [{chan.unit}]"


def _scatter(ws, title: str, x: str, y: str, columns: list[tuple[int, int]], n_rows: int):
    """A line scatter chart of ``ws``'s columns: (x column, y column) pairs, series titled by
    the y column's header; None when no pair is given."""
    from openpyxl.chart import Reference, ScatterChart, Series

    if not columns:
        return None
    chart = ScatterChart()
    chart.title = title
    chart.style = 13
    chart.x_axis.title = axis_title(x)
    chart.y_axis.title = axis_title(y)
    chart.height, chart.width = CHART_HEIGHT, CHART_WIDTH
    for xc, yc in columns:
        series = Series(Reference(ws, min_col=yc, min_row=1, max_row=n_rows),
                        Reference(ws, min_col=xc, min_row=2, max_row=n_rows),
                        title_from_data=True)
        series.marker.symbol = "none"
        series.smooth = False
        chart.series.append(series)
    # openpyxl scatter charts hide their axes unless told otherwise
    chart.x_axis.delete = False
    chart.y_axis.delete = False
    return chart


def _column_chart(title: str, x: str, y: str, width: float):
    """An empty column chart with its title and axis titles (units in them), 10 cm high."""
    from openpyxl.chart import BarChart

    chart = BarChart()
    chart.type = "col"
    chart.title = title
    chart.y_axis.title = y
    chart.x_axis.title = x
    chart.height, chart.width = 10, width
    return chart


def comparison_workbook(result):
    """Summary, provenance, charts, metrics, features, aligned data and parameters of a
    :class:`~brakecalc.compare.ComparisonResult`."""
    from brakecalc.features import reference_pressure
    from brakecalc.fileio.excel import write_cell
    from brakecalc.fileio.results_io import build_workbook

    summary = {**result.summary(), "notes": "; ".join(result.notes) or "-"}
    tables = {"metrics": result.metrics_frame(), "features": result.features_frame(),
              "aligned": result.aligned}
    wb = build_workbook(tables, summary, result.params)
    ws = wb.create_sheet("provenance", 1)
    write_cell(ws, 1, 1, "key")
    write_cell(ws, 1, 2, "value")
    for r, (key, value) in enumerate(jsonable_meta(result.provenance).items(), start=2):
        write_cell(ws, r, 1, key)
        write_cell(ws, r, 2, value if isinstance(value, (str, int, float, type(None)))
                   else str(value))
    ws.column_dimensions["A"].width = 22
    ws.column_dimensions["B"].width = 90

    data_ws = wb["aligned"]
    cols = {str(c): i + 1 for i, c in enumerate(result.aligned.columns)}
    charts = wb.create_sheet("charts", 1)
    ref = reference_pressure(result.measured.columns)
    plots = [("Pressure against pedal force", "pedal_force_N", ref),
             ("Pressure against pedal travel", "pedal_travel_mm", ref),
             ("Pressure against time", "time_s", ref),
             ("Pedal force against pedal travel", "pedal_travel_mm", "pedal_force_N")]
    row = 1
    for title, x, y in plots:
        if y is None:
            continue
        pairs = []
        for source in ["measured", *result.models]:
            xc = cols.get(f"{source}_{x}") or cols.get(x)
            yc = cols.get(f"{source}_{y}")
            if xc and yc and xc != yc:
                pairs.append((xc, yc))
        chart = _scatter(data_ws, title, x, y, pairs, len(result.aligned) + 1)
        if chart is not None:
            charts.add_chart(chart, f"A{row}")
            row += CHART_ROWS
    return wb


def diagnosis_workbook(result):
    """Summary, charts, steps, errors by step and region, candidates, overlay data and the
    final parameters of a :class:`~brakecalc.diagnose.DiagnosisResult`."""
    from openpyxl.chart import Reference

    from brakecalc.fileio.results_io import build_workbook

    overlay = result.overlay_frame()
    errors = result.errors_frame()
    tables = {"steps": result.steps_frame(), "errors": errors,
              "candidates": pd.DataFrame([{"step": i, **c.to_dict()} for i, s in
                                          enumerate(result.steps, start=1) for c in s.candidates],
                                         columns=["step", "effect", "delta_bic", "score"]),
              "overlay": overlay}
    cal = getattr(result, "calibration", None)
    if cal is not None:
        tables["calibrated_parameters"] = cal.parameters_frame()
        tables["sensors"] = cal.sensors_frame()
    summary = {**result.summary(), "removed": "; ".join(
        f"{r.effect} after step {r.after_step}" for r in result.removed) or "-"}
    wb = build_workbook(tables, summary, result.final_params)
    charts = wb.create_sheet("charts", 1)
    ws = wb["overlay"]
    cols = {str(c): i + 1 for i, c in enumerate(overlay.columns)}
    rec = result.record
    sources = ["measured", "original"] + [f"step{i}" for i in range(1, len(result.steps) + 1)]
    row = 1
    for y in rec.channels:
        for x in (rec.input_channel, "time_s"):
            pairs = [(cols[x], cols[f"{src}_{y}"]) for src in sources if f"{src}_{y}" in cols]
            chart = _scatter(ws, f"{y} against {x}: measurement, original model, each step",
                             x, y, pairs, len(overlay) + 1)
            if chart is not None:
                charts.add_chart(chart, f"A{row}" if x == "time_s" else f"K{row}")
        row += CHART_ROWS
    # error per step and region: a pivot of the score, one bar series per model
    pivot = errors.pivot(index="region", columns="model", values="score")
    pivot = pivot.reindex([r for r in ("overall", *REGIONS) if r in pivot.index])
    pivot = pivot[[m for m in dict.fromkeys(errors["model"]) if m in pivot.columns]]
    pws = wb.create_sheet("error_by_region", 2)
    pws.append(["region", *pivot.columns])
    for region, values in pivot.iterrows():
        pws.append([region, *[clean(v) for v in values.to_list()]])
    bar = _column_chart("Error score (RMS residual / noise) per region, original model and each "
                        "step", "region", "score [-] (1 = at noise)", 24)
    data = Reference(pws, min_col=2, max_col=1 + len(pivot.columns), min_row=1,
                     max_row=1 + len(pivot))
    bar.add_data(data, titles_from_data=True)
    bar.set_categories(Reference(pws, min_col=1, min_row=2, max_row=1 + len(pivot)))
    bar.x_axis.delete = False
    bar.y_axis.delete = False
    charts.add_chart(bar, f"A{row}")
    return wb


def validation_workbook(result):
    """Summary, counts per kind and per chapter, a chart of them, one row per thesis result,
    the changes against the thesis's (per row and per study), and the default parameter set
    the suite changes, of a
    :class:`~brakecalc.validation.ValidationResult`. Every cell is a value, none a formula."""
    from openpyxl.chart import Reference

    from brakecalc.fileio.results_io import build_workbook, flatten
    from brakecalc.params import default
    from brakecalc.validation import counts

    summary = {key: "; ".join(map(str, value)) or "-" if isinstance(value, list) else value
               for key, value in result.summary().items()}
    summary["wall_time_s"] = result.wall_time_s
    rows = result.to_frame()
    results = counts.table(result).merge(
        rows[["id", "measure", "model", "config", "static_value", "dynamic_value", "status",
              "missing", "figure"]].rename(columns={"id": "result"}), on="result", how="left")
    by_kind = counts.kind_table(result)
    # the summary's keys name counts and shares, not units: no unit column
    tables = {"summary": pd.DataFrame(flatten(summary), columns=["key", "value"]),
              "by_kind": by_kind, "by_chapter": counts.chapter_table(result),
              "results": results, "changes": counts.change_table(result),
              "study_changes": counts.study_change_table(result),
              "count_columns": pd.DataFrame(list(counts.COUNT_COLUMNS.items()),
                                            columns=["column", "meaning"])}
    wb = build_workbook(tables, None, default())
    wb["summary"].column_dimensions["A"].width = 48
    ws = wb["by_kind"]
    n = len(by_kind)  # the kinds and "all"
    header = list(by_kind.columns)
    chart = _column_chart("Thesis results per kind: rows, expressible rows passed, within ±10 %",
                          "kind of thesis result", "rows [-]", 22)
    for column in ("rows", "passed", "within_10_percent"):
        c = header.index(column) + 1
        chart.add_data(Reference(ws, min_col=c, max_col=c, min_row=1, max_row=n),
                       titles_from_data=True)
    chart.set_categories(Reference(ws, min_col=1, min_row=2, max_row=n))
    chart.x_axis.delete = False
    chart.y_axis.delete = False
    wb.create_sheet("charts", 1).add_chart(chart, "A1")
    return wb


def report_workbook(result):
    """The report workbook of a comparison, a diagnosis or a validation result."""
    from brakecalc.compare import ComparisonResult
    from brakecalc.validation import ValidationResult

    if isinstance(result, ComparisonResult):
        return comparison_workbook(result)
    if isinstance(result, ValidationResult):
        return validation_workbook(result)
    return diagnosis_workbook(result)


def write_report(result, path, refuse_overwrite_of=None) -> Path:
    """Write the report workbook of a comparison, diagnosis or validation atomically.

    Parameters
    ----------
    result : ComparisonResult, DiagnosisResult or ValidationResult
    path : str or os.PathLike
        Destination ``.xlsx`` [-]
    refuse_overwrite_of : path or list of paths, optional
        Input files to protect besides the measured record (the parameter file) [-]

    Returns
    -------
    pathlib.Path
        The file written

    Raises
    ------
    InputFileError
        The destination is not an ``.xlsx`` file, or is one of the input files.
    """
    from brakecalc.errors import InputFileError
    from brakecalc.fileio.excel import atomic_save_workbook

    if Path(path).suffix.lower() != ".xlsx":
        raise InputFileError(f"the report is an .xlsx workbook, not {Path(path).name!r}")
    refuse = [p for p in [getattr(result, "provenance", {}).get("file")] if p]
    if refuse_overwrite_of:
        refuse += [refuse_overwrite_of] if isinstance(refuse_overwrite_of, (str, Path)) \
            else list(refuse_overwrite_of)
    return atomic_save_workbook(report_workbook(result), path, refuse_overwrite_of=refuse)


def report_bytes(result) -> bytes:
    """The report workbook of a comparison, diagnosis or validation as bytes (for a download
    button)."""
    buffer = io.BytesIO()
    report_workbook(result).save(buffer)
    return buffer.getvalue()
