"""``brakecalc diagnose``: which effect the model is missing to explain a rig record."""

from __future__ import annotations

import json
from pathlib import Path

import click

from brakecalc.cli.commands_calibrate import (drive_option, free_option, load_tolerances,
                                               record_options)
from brakecalc.cli.common import announce_compilation, load_params, params_option, without_option


@click.command("diagnose")
@record_options
@without_option
@free_option
@drive_option
@click.option("--calibrate/--no-calibrate", "calibrate", default=True, show_default=True,
              help="Calibrate the base parameters within their tolerances and the sensor "
                   "terms first (as `brakecalc calibrate`), then search for effects.")
@click.option("--max-steps", "max_steps", type=click.IntRange(0, 10), default=4,
              show_default=True, help="Most effects to add.")
@click.option("--workers", "workers", type=click.IntRange(1, 64), default=None,
              help="Threads fitting the candidates in parallel (default: the processor cores, "
                   "at most 4; the result does not depend on it).")
@click.option("--out", "out", type=click.Path(dir_okay=False),
              help="Report workbook (.xlsx): steps, errors by step and region, overlay data, "
                   "charts, parameters.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document to stdout.")
def diagnose(data_file, sheet, params_file, config, without, free, drive, calibrate, max_steps,
             workers, out, as_json):
    """Find the catalogue effect the model is missing to explain a rig record."""
    from brakecalc.diagnose import diagnose as run_diagnose
    from brakecalc.diagnose import diagnosis_text
    from brakecalc.fileio.reports import write_report
    from brakecalc.fileio.rigdata import read_rig_data

    if out and Path(out).suffix.lower() != ".xlsx":
        from brakecalc.errors import InputFileError

        raise InputFileError(f"the report is an .xlsx workbook, not {Path(out).name!r}")
    rig = read_rig_data(data_file, sheet=sheet)
    params = load_params(params_file, without)
    announce_compilation()

    def progress(info):
        if info["stage"] in ("fit", "backward", "start", "calibrate"):
            click.echo(info["message"], err=True)

    calibration = ({"free": free, "tolerances": load_tolerances(params_file)} if calibrate
                   else None)
    if free and not calibrate:
        from brakecalc.errors import ParameterError

        raise ParameterError("--free names the base parameters to calibrate; it has no use "
                             "with --no-calibrate")
    result = run_diagnose(rig, params, config=config, max_steps=max_steps, progress=progress,
                          workers=workers, calibration=calibration, drive=drive)
    if out:
        write_report(result, out, refuse_overwrite_of=[p for p in (data_file, params_file) if p])
    if as_json:
        click.echo(json.dumps(result.to_dict(), ensure_ascii=False))
    else:
        click.echo(diagnosis_text(result))
        if out:
            click.echo(f"\nreport written to {out}")
