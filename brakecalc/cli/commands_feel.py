"""``brakecalc feel``: the pedal-feel report (features, Brake Feel Index, diagrams)."""

from __future__ import annotations

import json

import click

from brakecalc.cli.common import announce_compilation, load_params, params_option, without_option


def feel_text(report) -> str:
    """The readable report ``brakecalc feel`` prints."""
    bfi = report.bfi
    head = (f"Brake Feel Index {bfi['index']:.1f} / 100" if bfi["index"] is not None else
            f"Brake Feel Index not complete: {bfi['points_scored']:.1f} of the "
            f"{bfi['points_available']:g} points with a measure (no {', '.join(bfi['missing'])})")
    lines = [f"brakecalc pedal feel: {report.name} ({report.source})", "", head, ""]
    for item in bfi["items"]:
        value = "—" if item["value"] is None else f"{item['value']:.3g}"
        score = "—" if item["score"] is None else f"{item['score']:.1f}"
        lines.append(f"  {item['description']:<58} {value:>8} (target {item['target']:g}) "
                     f"{score:>5} / {item['weight']:g}")
    lines.append("  (forces N, travels mm, times s)")
    lines.append("")
    for key in ("hysteresis_force_travel_J", "hysteresis_pressure_force_bar_N",
                "hysteresis_pressure_travel_bar_mm"):
        value = report.features.get(key)
        lines.append(f"  {key:<40} {'—' if value is None else f'{value:.4g}'}")
    lines += [f"note: {n}" for n in report.notes]
    return "\n".join(lines)


@click.command("feel")
@params_option
@without_option
@click.option("--model", "source", type=click.Choice(["static", "dynamic"]), default="dynamic",
              show_default=True, help="The model whose pedal feel is reported (with --data: "
                                      "the rig record's instead).")
@click.option("--data", "data_file", type=click.Path(dir_okay=False),
              help="Report a rig record's pedal feel (.xlsx or .csv).")
@click.option("--config", default="full", show_default=True,
              help="Configuration of the dynamic model.")
@click.option("--targets", "targets_file", type=click.Path(dir_okay=False),
              help="Brake Feel Index targets as JSON ({\"preload_force_N\": 25, ...}).")
@click.option("--out", "out_file", type=click.Path(dir_okay=False),
              help="Write the report to REPORT.html (one file, plotly embedded, works offline) "
                   "or .json.")
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON.")
def feel(params_file, without, source, data_file, config, targets_file, out_file, as_json):
    """Pedal-feel report: forces and travels at 0.3/0.5/0.8 g, response time, hysteresis,
    Brake Feel Index and the three-quadrant diagram."""
    from brakecalc.feel import FeelTargets, feel_report

    params = load_params(params_file, without)
    targets = None
    if targets_file:
        from brakecalc.errors import InputFileError
        from brakecalc.fileio.params_io import load_json_document

        doc = load_json_document(targets_file, "a targets file")
        if not isinstance(doc, dict):
            raise InputFileError(f"{targets_file}: the targets must be a JSON object")
        targets = FeelTargets.from_dict(doc, targets_file)
    rig = None
    if data_file:
        from brakecalc.fileio.rigdata import read_rig_data

        rig, source = read_rig_data(data_file), "rig"
    elif source == "dynamic":
        announce_compilation()
    report = feel_report(params, source, rig=rig, config=config, targets=targets)
    if out_file:
        from brakecalc.fileio.feel_io import write_feel_report

        write_feel_report(out_file, report,
                          refuse_overwrite_of=[p for p in (params_file, data_file,
                                                           targets_file) if p])
    click.echo(json.dumps(report.to_dict(), indent=2) if as_json else feel_text(report))
