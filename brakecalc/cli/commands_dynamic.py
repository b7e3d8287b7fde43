"""``brakecalc simulate`` and ``brakecalc effects``: the dynamic model from the terminal."""

from __future__ import annotations

import json
import textwrap

import click

from brakecalc.cli.common import (FiniteFloatRange, announce_compilation, load_params,
                                  params_option, without_option)
from brakecalc.dynamic.limits import MAX_DURATION_S, MAX_PEDAL_FORCE_N, MAX_PEDAL_TRAVEL_MM
from brakecalc.errors import ParameterError

DEFAULT_FORCE_PEAK_N = 150.0
DEFAULT_FORCE_RATE = 100.0
DEFAULT_TRAVEL_SPEED = 50.0


def _drive(force_ramp, rate, travel_ramp, speed, hold, input_file, sheet):
    from brakecalc.dynamic import inputs

    chosen = [name for name, value in (("--force-ramp", force_ramp), ("--travel-ramp", travel_ramp),
                                       ("--input", input_file)) if value is not None]
    if len(chosen) > 1:
        raise ParameterError(f"give only one of --force-ramp, --travel-ramp and --input "
                             f"(got {' and '.join(chosen)})")
    if rate is not None and force_ramp is None and chosen:
        raise ParameterError("--rate goes with --force-ramp")
    if speed is not None and travel_ramp is None:
        raise ParameterError("--speed goes with --travel-ramp")
    if input_file is not None:
        from brakecalc.fileio.rigdata import read_rig_data

        rig = read_rig_data(input_file, sheet=sheet)
        try:
            return inputs.from_frame(rig.data, rig.input_channel), rig
        except ParameterError as exc:
            raise ParameterError(f"{input_file}: {exc}") from None
    hold = 1.0 if hold is None else hold
    if travel_ramp is not None:
        return inputs.travel_ramp(travel_ramp, speed or DEFAULT_TRAVEL_SPEED, hold), None
    return inputs.force_ramp(force_ramp if force_ramp is not None else DEFAULT_FORCE_PEAK_N,
                             rate or DEFAULT_FORCE_RATE, hold), None


def _fmt(value, unit="", digits=1):
    return "not reached" if value is None else f"{value:.{digits}f} {unit}".rstrip()


def _not_applicable_lines(result) -> list[str]:
    """'not applicable here' with the effects of the set that the configuration lacks a part
    for, grouped by that part."""
    by_part: dict[str, list[str]] = {}
    for effect, part in result.effects_not_applicable.items():
        by_part.setdefault(part, []).append(effect)
    text = "; ".join(f"{', '.join(ids)} (no {part} in {result.config})"
                     for part, ids in by_part.items())
    return textwrap.wrap(text, 100, initial_indent="  not applicable here        ",
                         subsequent_indent=" " * 29) if text else []


def simulate_text(result) -> str:
    """The readable summary ``brakecalc simulate`` prints."""
    s, solver = result.summary(), result.solver
    notes = [line for note in result.notes
             for line in textwrap.wrap(note, 92, initial_indent="  note: ",
                                       subsequent_indent="        ")]
    return "\n".join([
        f"brakecalc dynamic simulation: configuration {result.config}",
        f"  drive                      {result.drive.description}",
        f"  effects in the model       {', '.join(result.effects) or 'none'}",
        *_not_applicable_lines(result),
        "",
        f"  peak pressure              {_fmt(s['peak_pressure_bar'], 'bar')} (secondary "
        f"{_fmt(s['peak_pressure_secondary_bar'], 'bar')})",
        f"  peak pedal force / travel  {_fmt(s['peak_pedal_force_N'], 'N')} / "
        f"{_fmt(s['peak_pedal_travel_mm'], 'mm')}",
        f"  threshold pedal force      {_fmt(s['threshold_force_N'], 'N')}",
        f"  jump-in pressure           {_fmt(s['jump_in_pressure_bar'], 'bar')}",
        f"  travel at 10 / 50 bar      {_fmt(s['travel_at_10_bar_mm'], 'mm')} / "
        f"{_fmt(s['travel_at_50_bar_mm'], 'mm')}",
        f"  hysteresis loop area       {_fmt(s['hysteresis_pressure_force_bar_N'], 'bar·N', 0)}"
        " (pressure-pedal force)",
        f"  peak deceleration          {_fmt(s['peak_deceleration_mps2'], 'm/s²', 2)}",
        "",
        f"  solver                     {solver.method}, {solver.n_steps} steps, "
        f"{solver.wall_time_s * 1e3:.1f} ms ({'compiled' if solver.compiled else 'pure Python'})",
        *([""] + notes if notes else []),
    ])


def write_simulation(result, params, path, refuse_overwrite_of=None):
    """Write a simulation: .xlsx (summary, channels, parameters), .csv (channels), .json."""
    from brakecalc.fileio.params_io import params_to_json_dict
    from brakecalc.fileio.results_io import TableColumns, write_tables

    frame = result.to_frame()
    document = result.to_dict()
    document["channels"] = TableColumns(frame)  # written column by column, in chunks
    document["parameters"] = params_to_json_dict(params)
    summary = {"config": result.config, "drive": result.drive.description,
               **result.summary(), "solver": result.solver.to_dict()}
    return write_tables(path, {"channels": frame}, summary=summary, params=params,
                        document=document, csv_table="channels",
                        refuse_overwrite_of=refuse_overwrite_of)


def _config_names():
    from brakecalc.configs import CONFIGS

    return list(CONFIGS)


@click.command("simulate")
@params_option
@click.option("--config", "config", default=None, type=click.Choice(_config_names()),
              help="Rig or car configuration (default: with --input the record's "
                   "rig_configuration from its metadata sheet, else full).")
@click.option("--force-ramp", "force_ramp",
              type=FiniteFloatRange(min=0, min_open=True, max=MAX_PEDAL_FORCE_N),
              metavar="PEAK_N", help="Pedal force ramp to PEAK_N newton (default 150 N; at most "
                                     f"{MAX_PEDAL_FORCE_N:g} N).")
@click.option("--rate", "rate", type=FiniteFloatRange(min=0, min_open=True), metavar="N_PER_S",
              help=f"Force ramp rate (default {DEFAULT_FORCE_RATE:g} N/s).")
@click.option("--travel-ramp", "travel_ramp",
              type=FiniteFloatRange(min=0, min_open=True, max=MAX_PEDAL_TRAVEL_MM),
              metavar="PEAK_MM", help="Pedal travel ramp to PEAK_MM (brake robot; at most "
                                      f"{MAX_PEDAL_TRAVEL_MM:g} mm).")
@click.option("--speed", "speed", type=FiniteFloatRange(min=0, min_open=True), metavar="MM_PER_S",
              help=f"Travel ramp speed (default {DEFAULT_TRAVEL_SPEED:g} mm/s).")
@click.option("--hold", "hold", type=FiniteFloatRange(min=0, max=MAX_DURATION_S), metavar="S",
              help=f"Hold time at the peak (default 1 s; the whole drive lasts at most "
                   f"{MAX_DURATION_S:g} s).")
@click.option("--input", "input_file", type=click.Path(dir_okay=False), metavar="RIG.xlsx",
              help="Drive the model with a rig record's own input channel (pedal travel if "
                   "measured, else pedal force).")
@click.option("--sheet", "sheet", default=None, help="Sheet of the --input workbook.")
@without_option
@click.option("--rate-hz", "rate_hz", default=1000.0, show_default=True,
              type=FiniteFloatRange(min=1, max=100000),
              help="Output sample rate (the integration step stays 1 ms; the summary is "
                   "computed from every step).")
@click.option("--quasi-static", "quasi", is_flag=True,
              help="The massless, rate-independent limit (fast; no damping or filling lag).")
@click.option("--out", "out", type=click.Path(dir_okay=False),
              help="Write results: .xlsx (summary, channels, parameters), .csv (channels) or "
                   ".json (summary, solver, channels, parameters).")
@click.option("--json", "as_json", is_flag=True,
              help="Print a JSON document (summary and solver block) to stdout.")
def simulate(params_file, config, force_ramp, rate, travel_ramp, speed, hold, input_file, sheet,
             without, rate_hz, quasi, out, as_json):
    """Simulate a pedal apply-hold-release with the dynamic model."""
    from brakecalc.dynamic import quasi_static
    from brakecalc.dynamic import simulate as run

    params = load_params(params_file, without)
    drive, rig = _drive(force_ramp, rate, travel_ramp, speed, hold, input_file, sheet)
    record_notes = []
    if rig is not None:
        from brakecalc.compare import record_context

        config, record_notes = record_context(rig, params, config)
    config = config or "full"
    announce_compilation()
    if quasi:
        result = quasi_static(params, config, drive, rate_hz=rate_hz)
    else:
        result = run(params, config, drive, rate_hz=rate_hz)
    result.notes[:0] = record_notes
    if out:
        refuse = [p for p in (params_file, input_file) if p]
        write_simulation(result, params, out, refuse_overwrite_of=refuse or None)
    if as_json:
        from brakecalc.jsonable import clean

        click.echo(json.dumps(clean(result.to_dict()), ensure_ascii=False))
    else:
        click.echo(simulate_text(result))
        if out:
            click.echo(f"\nresults written to {out}")


@click.command("effects")
@click.option("--json", "as_json", is_flag=True, help="Print the catalogue as JSON.")
def effects(as_json):
    """List the physical effects the models can switch off (--without)."""
    from brakecalc.effects import catalogue_table

    rows = catalogue_table()
    if as_json:
        click.echo(json.dumps({"effects": rows}, ensure_ascii=False))
        return
    lines = ["Effects of the brakecalc models (remove with --without ID[,ID...])", ""]
    for row in rows:
        lines.append(f"{row['id']}  ({row['title']}; acts on: {', '.join(row['regions'])})")
        lines += textwrap.wrap(row["description"], 92, initial_indent="    ",
                               subsequent_indent="    ")
        params = ", ".join(f"{p['path']} → {p['neutral']}" for p in row["parameters"])
        lines += textwrap.wrap(f"parameters (neutral value): {params}", 92,
                               initial_indent="    ", subsequent_indent="      ")
        lines.append("")
    click.echo("\n".join(lines).rstrip())
