"""``brakecalc calc``, ``brakecalc params`` and ``brakecalc template``."""

from __future__ import annotations

import json
import math
import textwrap
from pathlib import Path
from typing import TYPE_CHECKING

import click

from brakecalc.cli.common import load_params, params_option, without_option

if TYPE_CHECKING:
    from brakecalc.calc import CalcResult

#: how the text output writes a check's comparison
COMPARISON_SIGNS = {">=": "≥", "<=": "≤"}
#: budget rows that only a degraded mode fills: left out of the text while they are empty
DEGRADED_ONLY = ("failed_chamber",)

PARAMS_TEMPLATE = "parameters_template.xlsx"
RIG_TEMPLATE = "rig_data_template.xlsx"


def _fmt(value, unit: str = "", digits: int = 1) -> str:
    if value is None:
        return "not reached"
    return f"{value:.{digits}f} {unit}".rstrip()


def summary_text(result: CalcResult) -> str:
    """The readable summary ``brakecalc calc`` prints."""
    from brakecalc.static import STROKES

    s = result.summary()
    knee = s["knee_point"]
    lines = [
        f"brakecalc static calculation: {s['name']}",
        "",
        "Key figures (normal operation)",
        f"  pedal ratio                    {s['pedal_ratio']:.3f}",
        f"  boost ratio                    {s['boost_ratio']:.2f}",
        f"  boost starts at pedal force    {_fmt(s['boost_start_pedal_force_N'], 'N')}",
        f"  jump-in pressure               {_fmt(s['jump_in_pressure_bar'], 'bar')}",
        f"  maximum assist force           {_fmt(s['max_assist_force_N'], 'N', 0)}",
        f"  knee point                     {_fmt(knee['pressure_bar'], 'bar')} at "
        f"{_fmt(knee['pedal_force_N'], 'N')} pedal / {_fmt(knee['pushrod_force_N'], 'N', 0)} "
        f"pushrod, {_fmt(knee['deceleration_mps2'], 'm/s²', 2)}",
        f"  brake gain front / rear        {s['brake_gain_front_N_per_bar']:.1f} / "
        f"{s['brake_gain_rear_N_per_bar']:.1f} N/bar",
        f"  at 0.9 g: pressure             {_fmt(s['pressure_bar_at_0_9g'], 'bar')}",
        f"            pedal force          {_fmt(s['pedal_force_N_at_0_9g'], 'N')}",
        f"            pedal travel         {_fmt(s['pedal_travel_mm_at_0_9g'], 'mm')}",
        f"  system compliance              {s['system_compliance_mm3_per_bar']:.1f} mm³/bar "
        f"(at {s['volume_budget_pressure_bar']:.1f} bar)",
        "",
        f"Volume budget at {s['volume_budget_pressure_bar']:.1f} bar",
    ]
    for row in result.normal.volume_budget.itertuples():
        if row.loss in DEGRADED_ONLY and row.volume_cm3 == 0.0:
            continue  # a row of a degraded mode only, empty in normal operation
        # the pushrod-side strokes take travel, not fluid
        volume = f"{'—':>6}    " if row.loss in STROKES else f"{row.volume_cm3:6.3f} cm³"
        lines.append(f"  {row.description:<38} {volume}  "
                     f"{row.pedal_travel_mm:5.1f} mm pedal  {row.share_percent:5.1f} %")
    lines += ["", "Checks"]
    for row in result.checks.itertuples():
        verdict = {True: "PASS", False: "FAIL", None: "n/a "}[row.passed]
        value = ("—" if row.value is None or math.isnan(row.value)
                 else "unbounded" if math.isinf(row.value) else f"{row.value:.2f}")
        unit = "" if row.unit == "-" else f" {row.unit}"  # a ratio has no unit to print
        lines.append(f"  {verdict}  {row.description}: {value}{unit} "
                     f"(limit {COMPARISON_SIGNS[row.comparison]} {row.limit:g}{unit}; "
                     f"{row.document}, {row.status})")
    return "\n".join(lines)


def write_calc_results(result: CalcResult, path, refuse_overwrite_of=None) -> Path:
    """Results as .xlsx (summary, curve, volume_budget, checks, parameters), .json or .csv."""
    from brakecalc.fileio.params_io import params_to_json_dict
    from brakecalc.fileio.results_io import write_tables

    tables = {"curve": result.normal.curve, "volume_budget": result.normal.volume_budget,
              "checks": result.checks}
    document = result.to_dict()
    document["parameters"] = params_to_json_dict(result.params)
    return write_tables(path, tables, summary=result.summary(), params=result.params,
                        document=document, csv_table="curve",
                        refuse_overwrite_of=refuse_overwrite_of)


@click.command("calc")
@params_option
@without_option
@click.option("--out", "out", type=click.Path(dir_okay=False),
              help="Write results: .xlsx (summary, curve, volume_budget, checks, parameters), "
                   ".json (the --json document) or .csv (the curve).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document to stdout.")
@click.option("--points", default=201, show_default=True, type=click.IntRange(11, 100000),
              help="Points of the characteristic curve.")
def calc(params_file, without, out, as_json, points):
    """Static characteristic and design/regulation checks (default: the thesis car)."""
    from brakecalc.calc import calculate

    params = load_params(params_file, without)
    result = calculate(params, n_points=points)
    if out:
        write_calc_results(result, out, refuse_overwrite_of=params_file)
    if as_json:
        click.echo(json.dumps(result.to_dict(), ensure_ascii=False))
    else:
        click.echo(summary_text(result))
        for note in result.notes:
            click.echo("\n" + textwrap.fill(note, 92, initial_indent="note: ",
                                            subsequent_indent="      "))
        if out:
            click.echo(f"\nresults written to {out}")


@click.command("params")
@click.option("--out", "out", required=True, type=click.Path(dir_okay=False),
              help="Parameter file to write: .xlsx or .json.")
@params_option
def params_cmd(out, params_file):
    """Write the default parameter set (or the one given with --params) to a file."""
    from brakecalc.fileio.params_io import write_params
    from brakecalc.params import default

    params = load_params(params_file, None) if params_file else default()
    write_params(params, out, refuse_overwrite_of=params_file)
    click.echo(f"parameters written to {out}")


@click.command("template")
@click.option("--out", "out_dir", required=True,
              type=click.Path(file_okay=False), help="Folder for the templates (created if needed).")
def template(out_dir):
    """Write the parameter workbook and the rig-data workbook templates."""
    from brakecalc.fileio.params_io import write_params
    from brakecalc.fileio.rigtemplate import write_rig_data_template
    from brakecalc.params import default

    folder = Path(out_dir)
    folder.mkdir(parents=True, exist_ok=True)
    write_params(default(), folder / PARAMS_TEMPLATE)
    write_rig_data_template(folder / RIG_TEMPLATE)
    click.echo(f"templates written: {folder / PARAMS_TEMPLATE}, {folder / RIG_TEMPLATE}")
