"""``brakecalc stop``: a vehicle stop from a speed with the dynamic model."""

from __future__ import annotations

import json

import click

from brakecalc.cli.common import (FiniteFloatRange, announce_compilation, load_params,
                                  params_option, without_option)


def stop_text(result) -> str:
    f = result.summary()
    num = lambda v, d=1: "not reached" if v is None else f"{v:.{d}f}"  # noqa: E731
    lines = [f"brakecalc vehicle stop from {result.v0_kmh:g} km/h ({result.config}; "
             f"{result.drive})", "",
             f"  stopping distance       {num(f['stopping_distance_m'])} m",
             f"  stopping time           {num(f['stopping_time_s'], 2)} s",
             f"  MFDD (0.8-0.1 v0)       {num(f['mfdd_mps2'], 2)} m/s²",
             f"  build-up time           {num(f['build_up_time_s'], 3)} s",
             f"  peak deceleration       {num(f['peak_deceleration_mps2'], 2)} m/s²",
             f"  peak pedal force        {num(f['peak_pedal_force_N'])} N",
             f"  peak pedal travel       {num(f['peak_pedal_travel_mm'])} mm",
             f"  peak line pressure      {num(f['peak_pressure_bar'])} bar", "", "Checks"]
    for row in result.checks().itertuples():
        verdict = {True: "PASS", False: "FAIL", None: "n/a "}[row.passed]
        value = "—" if row.value is None else f"{row.value:.2f}"
        sign = "≥" if row.comparison == ">=" else "≤"
        lines.append(f"  {verdict}  {row.description}: {value} {row.unit} "
                     f"(limit {sign} {row.limit:.2f} {row.unit}; {row.document})")
    lines += [f"note: {n}" for n in result.notes]
    return "\n".join(lines)


@click.command("stop")
@params_option
@without_option
@click.option("--v0", "v0_kmh", type=FiniteFloatRange(0, 300, min_open=True), default=100.0,
              show_default=True, help="Initial speed [km/h].")
@click.option("--config", type=click.Choice(["full", "booster_failed", "circuit_failed"]),
              default="full", show_default=True, help="Normal, booster failed or one circuit "
                                                      "failed (the R13-H limit follows).")
@click.option("--force-ramp", "peak_N", type=FiniteFloatRange(0, 2500, min_open=True),
              help="Human drive: pedal force to reach [N], then held.")
@click.option("--rate", "rate_N_per_s", type=FiniteFloatRange(0, 1e6, min_open=True),
              default=1000.0, show_default=True, help="Force rate of --force-ramp [N/s].")
@click.option("--travel-ramp", "peak_mm", type=FiniteFloatRange(0, 250, min_open=True),
              help="Robot drive: pedal travel to reach [mm], then held.")
@click.option("--pedal-speed", "speed_mm_per_s", type=FiniteFloatRange(0, 1e4, min_open=True),
              default=50.0, show_default=True, help="Pedal speed of --travel-ramp [mm/s].")
@click.option("--example", type=click.Choice(["thesis_robot_50kmh", "thesis_robot_80kmh",
                                              "thesis_human_50kmh", "thesis_human_80kmh"]),
              help="A thesis car test (drive, speed and the car's measured axle loads).")
@click.option("--out", "out_file", type=click.Path(dir_okay=False),
              help="Write the stop (channels against time, figures, checks) to .xlsx, .csv or "
                   ".json.")
@click.option("--json", "as_json", is_flag=True, help="Print the stop as JSON.")
def stop(params_file, without, v0_kmh, config, peak_N, rate_N_per_s, peak_mm, speed_mm_per_s,
         example, out_file, as_json):
    """Vehicle stop from a speed: stopping distance, MFDD and build-up time of the dynamic
    model's deceleration, with the UN R13-H checks."""
    from brakecalc.errors import ParameterError
    from brakecalc.stop import thesis_car_test, vehicle_stop

    params = load_params(params_file, without)
    announce_compilation()
    if example:
        if peak_N or peak_mm:
            raise ParameterError("--example brings its own drive; leave out --force-ramp and "
                                 "--travel-ramp")
        result = thesis_car_test(example, params)
    else:
        if (peak_N is None) == (peak_mm is None):
            raise ParameterError("brakecalc stop needs one drive: --force-ramp PEAK_N [--rate] "
                                 "(a driver) or --travel-ramp PEAK_MM [--pedal-speed] (a robot)")
        drive = ({"force_ramp": {"peak_N": peak_N, "rate_N_per_s": rate_N_per_s}}
                 if peak_N is not None else
                 {"travel_ramp": {"peak_mm": peak_mm, "speed_mm_per_s": speed_mm_per_s}})
        result = vehicle_stop(params, v0_kmh, config, **drive)
    if out_file:
        from brakecalc.fileio.results_io import write_tables
        from brakecalc.fileio.results_io import TableColumns

        doc = {**result.to_dict(), "channels": TableColumns(result.to_frame())}
        write_tables(out_file, {"stop": result.to_frame(), "checks": result.checks()},
                     result.summary(), params, document=doc,
                     refuse_overwrite_of=[params_file] if params_file else None)
    click.echo(json.dumps(result.to_dict(), indent=2, ensure_ascii=False) if as_json
               else stop_text(result))
