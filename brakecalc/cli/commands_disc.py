"""``brakecalc disc-law``: fit the reaction disc's power law to a force-deformation table."""

from __future__ import annotations

import json

import click

from brakecalc.cli.common import load_params, params_option


@click.command("disc-law")
@click.argument("table", type=click.Path(dir_okay=False))
@params_option
@click.option("--out", "out", type=click.Path(dir_okay=False),
              help="Parameter file to write (.xlsx or .json): the set given with --params (or "
                   "the default) with reaction_disc_law 'power' and the fitted law.")
@click.option("--json", "as_json", is_flag=True, help="Print the fit as JSON.")
def disc_law(table, params_file, out, as_json):
    """Fit the reaction disc's force-deformation law to a table (Excel or CSV).

    TABLE (.xlsx/.csv) has a force column and a bulge column with units in brackets, e.g.
    'force [N]', 'bulge [mm]'; the law is b = b_ref (F / 4000 N)^n. Shows the fit and the
    jump-in it gives."""
    from brakecalc.fileio.disc_table import read_disc_table
    from brakecalc.fileio.params_io import write_params
    from brakecalc.params import default
    from brakecalc.reaction_disc import F_REF, fit_power_law, power_law
    from brakecalc.static import StaticModel

    F, b = read_disc_table(table)
    try:
        b_ref, n, deviation = fit_power_law(F, b)
    except ValueError as exc:
        raise click.UsageError(f"{table}: {exc}") from None
    base = load_params(params_file, None) if params_file else default()
    values = {"booster.reaction_disc_law": "power",
              "booster.reaction_disc_bulge_ref": round(b_ref, 4),
              "booster.reaction_disc_exponent": round(n, 4)}
    try:
        fitted = base.with_values(values)
    except Exception as exc:  # the fitted law outside the parameters' ranges
        raise click.UsageError(f"{table}: the fitted law b_ref = {b_ref:.3g} mm, n = {n:.3g} "
                               f"is outside the allowed ranges: {exc}") from None
    jump = {name: StaticModel(p).jump_in_pressure() / 1e5
            for name, p in (("before", base), ("fitted", fitted))}
    if out:
        write_params(fitted, out, refuse_overwrite_of=params_file)
    doc = {"format": "brakecalc-disc-law/1", "table": str(table), "points": len(F),
           "bulge_ref_mm": b_ref, "reference_force_N": F_REF, "exponent": n,
           "largest_deviation_mm": deviation,
           "jump_in_pressure_bar": jump, "parameters": values, "out": out}
    if as_json:
        click.echo(json.dumps(doc))
        return
    click.echo(f"reaction disc: b = {b_ref:.4g} mm × (F / {F_REF:.0f} N)^{n:.4g} fitted to "
               f"{len(F)} points of {table} (largest deviation {deviation:.3g} mm)")
    click.echo(f"{'force [N]':>12} {'bulge [mm]':>12} {'fitted [mm]':>12}")
    for f, x in zip(F, b):
        click.echo(f"{f:12.1f} {x:12.4g} {float(power_law(f, b_ref, n)):12.4g}")
    click.echo(f"jump-in (static model): {jump['before']:.2f} bar with the set's law, "
               f"{jump['fitted']:.2f} bar with the fitted one")
    if out:
        click.echo(f"parameters written to {out}")
    else:
        click.echo("set booster.reaction_disc_law = power, reaction_disc_bulge_ref = "
                   f"{b_ref:.4g} mm, reaction_disc_exponent = {n:.4g} (or use --out)")
