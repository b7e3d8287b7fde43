"""``brakecalc calibrate``: the base parameters and sensor terms of a rig record, fitted."""

from __future__ import annotations

import json
from pathlib import Path

import click

from brakecalc.cli.common import announce_compilation, load_params, params_option, without_option

drive_option = click.option(
    "--drive", "drive", type=click.Choice(["travel", "force"]), default=None,
    help="Channel the model is driven with (default: the record's travel, and its force "
         "where the model cannot follow the travel, with a note).")

def record_options(command):
    """The rig record, its sheet, the parameter set and the configuration: the options
    ``calibrate`` and ``diagnose`` share."""
    for option in reversed((
            click.option("--data", "data_file", required=True,
                         type=click.Path(dir_okay=False),
                         help="Rig record (.xlsx, .csv or .txt; see `brakecalc template`)."),
            click.option("--sheet", default=None, help="Sheet of the workbook to read."),
            params_option,
            click.option("--config", "config", default=None,
                         help="Rig or car configuration the record was measured in (default: "
                              "the record's rig_configuration from its metadata sheet, else "
                              "full).")),):
        command = option(command)
    return command


free_option = click.option(
    "--free", "free", metavar="PATH[,PATH...]", default=None,
    help="Base parameters to calibrate (each needs a tolerance: the defaults or the parameter "
         "file's 'tolerance' column); default: the tolerance table's default set.")


def load_tolerances(params_file: str | None) -> dict:
    """The tolerances a parameter file gives (none without one)."""
    if not params_file:
        return {}
    from brakecalc.fileio.params_io import read_tolerances

    return read_tolerances(params_file)


@click.command("calibrate")
@record_options
@without_option
@free_option
@drive_option
@click.option("--workers", "workers", type=click.IntRange(1, 64), default=None,
              help="Threads for the model runs (default: the processor cores, at most 4).")
@click.option("--out", "out", type=click.Path(dir_okay=False),
              help="Calibrated parameter file (.xlsx or .json), usable with --params; the "
                   "sensor terms in its 'sensors' sheet or key.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document to stdout.")
def calibrate(data_file, sheet, params_file, config, without, free, drive, workers, out,
              as_json):
    """Fit the base parameters within their tolerances and the sensor terms to a rig record."""
    from brakecalc.calibrate import calibrate as run_calibrate
    from brakecalc.calibrate import calibration_text
    from brakecalc.fileio.rigdata import read_rig_data

    if out and Path(out).suffix.lower() not in (".xlsx", ".json"):
        from brakecalc.errors import InputFileError

        raise InputFileError(f"the calibrated parameter file is .xlsx or .json, not "
                             f"{Path(out).name!r}")
    rig = read_rig_data(data_file, sheet=sheet)
    params = load_params(params_file, without)
    tolerances = load_tolerances(params_file)
    announce_compilation()

    def progress(info):
        if info["stage"] in ("start", "fit"):
            click.echo(info["message"], err=True)

    result = run_calibrate(rig, params, config=config, free=free, tolerances=tolerances,
                           workers=workers, progress=progress, drive=drive)
    if out:
        result.write(out, refuse_overwrite_of=[p for p in (data_file, params_file) if p])
    if as_json:
        click.echo(json.dumps(result.to_dict(), ensure_ascii=False))
    else:
        click.echo(calibration_text(result))
        if out:
            click.echo(f"\ncalibrated parameters written to {out}")
