"""``brakecalc compare``: the static and dynamic models against a rig record."""

from __future__ import annotations

import json
from pathlib import Path

import click

from brakecalc.cli.common import announce_compilation, load_params, params_option, without_option


def _num(value, digits=2):
    if value is None or value != value:  # None or NaN: not reached
        return "—"
    return f"{value:.{digits}f}"


def _table(header, rows) -> list[str]:
    """Lines of a text table: the first column left-aligned, the others right-aligned, each as
    wide as its widest cell."""
    widths = [max(len(str(row[i])) for row in [header, *rows]) for i in range(len(header))]

    def line(cells):
        first, *rest = (str(c) for c in cells)
        return "  " + first.ljust(widths[0]) + "".join(
            "   " + cell.rjust(width) for cell, width in zip(rest, widths[1:]))

    return [line(header), *(line(row) for row in rows)]


def _source_text(meta, n_rows) -> str:
    """'sheet 'data', 1100 rows' for a workbook, 'CSV, 1100 rows' for a text file."""
    if meta.get("sheet") is not None:
        return f"sheet {meta['sheet']!r}, {n_rows} rows"
    if meta.get("file_type") == "csv":
        return f"CSV, {n_rows} rows"
    return f"{n_rows} rows"


def comparison_text(result) -> str:
    """The readable report ``brakecalc compare`` prints."""
    from brakecalc.effects import REGIONS

    region_order = ("overall", *REGIONS)
    meta = result.provenance
    lines = [f"brakecalc comparison: {Path(str(meta.get('file', 'record'))).name}"
             f" ({_source_text(meta, len(result.measured))})",
             f"configuration {result.config!r}, aligned on {result.align_on}"]
    for model, channel in result.driven_by.items():
        lines.append(f"  {model} model driven by the measured {channel}")
    for note in result.notes:
        lines.append(f"  note: {note}")
    frame = result.metrics_frame()
    for model in result.models:
        lines += ["", f"{model} model: RMS error / largest error by region"]
        part = frame[frame["model"] == model]
        rows = []
        for channel, group in part.groupby("channel", sort=False):
            by_region = {r.region: r for r in group.itertuples()}
            cells = [f"{channel} [{group['unit'].iloc[0]}]"]
            for region in region_order:
                r = by_region.get(region)
                cells.append(f"{_num(r.rmse)} / {_num(r.max_error)}" if r is not None and r.n
                             else "—")
            rows.append(cells)
        lines += _table(["channel", *region_order], rows)
    features = result.features_frame()
    rows = [[f"{row.feature} [{row.unit}]", *(_num(getattr(row, s)) for s in result.features)]
            for row in features.itertuples()]
    lines += ["", "Features"] + _table(["feature", *result.features], rows)
    return "\n".join(lines)


@click.command("compare")
@click.option("--data", "data_file", required=True, type=click.Path(dir_okay=False),
              help="Rig record (.xlsx, .csv or .txt; see `brakecalc template`).")
@click.option("--sheet", default=None, help="Sheet of the workbook to read (default: the first "
                                            "that holds rig data).")
@params_option
@click.option("--config", "config", default=None,
              help="Rig or car configuration the record was measured in (see the dynamic model's "
                   "configurations, e.g. full, no_booster, booster_failed). Default: the "
                   "record's rig_configuration (metadata sheet), else full.")
@without_option
@click.option("--model", "model", type=click.Choice(["both", "static", "dynamic"]), default="both",
              show_default=True, help="Which model to compare.")
@click.option("--align", "align_on", type=click.Choice(["time", "pedal_force_N", "pedal_travel_mm"]),
              default="time", show_default=True,
              help="Common independent variable of measured and predicted.")
@click.option("--out", "out", type=click.Path(dir_okay=False),
              help="Report workbook (.xlsx): aligned data, metrics, features, charts, parameters.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document to stdout.")
def compare(data_file, sheet, params_file, config, without, model, align_on, out, as_json):
    """Compare the static and dynamic models with a rig record."""
    from brakecalc.compare import compare as run_compare
    from brakecalc.fileio.reports import write_report
    from brakecalc.fileio.rigdata import read_rig_data

    rig = read_rig_data(data_file, sheet=sheet)
    params = load_params(params_file, without)
    if model != "static":
        announce_compilation()
    result = run_compare(rig, params, config=config, model=model, align_on=align_on)
    if out:
        write_report(result, out, refuse_overwrite_of=[p for p in (data_file, params_file) if p])
    if as_json:
        click.echo(json.dumps(result.to_dict(), ensure_ascii=False))
    else:
        click.echo(comparison_text(result))
        if out:
            click.echo(f"\nreport written to {out}")
