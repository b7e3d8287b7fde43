"""``brakecalc diagnose``: which effect the model is missing to explain a rig record."""

from __future__ import annotations

import json
from pathlib import Path

import click

from brakecalc.cli.common import load_params, params_option, without_option
from brakecalc.effects import REGIONS



def _num(value, digits=2):
    if value is None or value != value:
        return "—"
    return f"{value:.{digits}g}" if abs(value) < 1e-2 and value != 0 else f"{value:.{digits}f}"


def _error_line(label: str, err: dict) -> str:
    rmse = ", ".join(f"{c} {_num(v['value'], 3)} {v['unit']}" for c, v in err["rmse"].items())
    return f"  {label:<22} score {_num(err['score'])}   RMSE: {rmse}"


def diagnosis_text(result) -> str:
    """The readable report ``brakecalc diagnose`` prints."""
    from brakecalc.diagnose import unidentifiable_text

    meta = result.provenance
    name = Path(str(meta.get("file"))).name if meta.get("file") else "record"
    lines = [f"brakecalc diagnosis: {name} ({len(result.record.time)} samples, driven by "
             f"{result.input_channel}), configuration {result.config!r}",
             "  noise estimate: " + ", ".join(
                 f"{c} {_num(v, 3)}" for c, v in result.noise.items()),
             "", "Where the model disagrees (score = RMS residual / noise; 1 is at noise):",
             _error_line("overall", result.initial_error)]
    for region in REGIONS:
        r = result.initial_error["regions"].get(region)
        if r and r["score"] is not None:
            lines.append(f"    {region:<20} score {_num(r['score'])}")
    for i, step in enumerate(result.steps, start=1):
        lines += ["", f"Step {i}: + {step.effect} — {step.description}"]
        if step.alternatives:
            lines.append(f"  ambiguous with {', '.join(step.alternatives)}: {step.separate_by} "
                         "would separate them")
        for path, p in step.parameters.items():
            flag = "  (at a fit bound)" if p["at_bound"] else ""
            lines.append(f"  {path} = {_num(p['value'], 4)} ± {_num(p['stderr'], 2)} "
                         f"{p['unit']}{flag}")
        lines.append(f"  fixed most: {step.region}; ΔBIC {step.delta_bic:.1f}")
        lines.append(_error_line("before", step.error_before))
        lines.append(_error_line("after", step.error_after))
    for r in result.removed:
        lines.append(f"  backward pass: removed {r['effect']} after step {r['after_step']} "
                     f"(ΔBIC {r['delta_bic']:.1f})")
    for u in result.not_identifiable:
        lines.append(f"  not identifiable from this record: {unidentifiable_text(u)}")
    lines += [f"  note: {note}" for note in result.notes]
    lines += ["", _error_line("final", result.final_error), "", f"Verdict: {result.verdict}",
              f"({result.n_evaluations} model evaluations, {result.wall_time_s:.1f} s)"]
    return "\n".join(lines)


@click.command("diagnose")
@click.option("--data", "data_file", required=True, type=click.Path(dir_okay=False),
              help="Rig record (.xlsx, .csv or .txt; see `brakecalc template`).")
@click.option("--sheet", default=None, help="Sheet of the workbook to read.")
@params_option
@click.option("--config", "config", default=None,
              help="Rig or car configuration the record was measured in (default: the "
                   "record's rig_configuration from its metadata sheet, else full).")
@without_option
@click.option("--max-steps", "max_steps", type=click.IntRange(0, 10), default=4,
              show_default=True, help="Most effects to add.")
@click.option("--workers", "workers", type=click.IntRange(1, 64), default=None,
              help="Threads fitting the candidates in parallel (default: the processor cores, "
                   "at most 4; the result does not depend on it).")
@click.option("--out", "out", type=click.Path(dir_okay=False),
              help="Report workbook (.xlsx): steps, errors by step and region, overlay data, "
                   "charts, parameters.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document to stdout.")
def diagnose(data_file, sheet, params_file, config, without, max_steps, workers, out, as_json):
    """Find the catalogue effect the model is missing to explain a rig record."""
    from brakecalc.diagnose import diagnose as run_diagnose
    from brakecalc.diagnose import write_report
    from brakecalc.fileio.rigdata import read_rig_data

    if out and Path(out).suffix.lower() != ".xlsx":
        from brakecalc.errors import InputFileError

        raise InputFileError(f"the diagnosis report is an .xlsx workbook, not {Path(out).name!r}")
    rig = read_rig_data(data_file, sheet=sheet)
    params = load_params(params_file, without)

    def progress(info):
        if info["stage"] in ("fit", "backward", "start"):
            click.echo(info["message"], err=True)

    result = run_diagnose(rig, params, config=config, max_steps=max_steps, progress=progress,
                          workers=workers)
    if out:
        write_report(result, out, refuse_overwrite_of=[p for p in (data_file, params_file) if p])
    if as_json:
        click.echo(json.dumps(result.to_dict(), ensure_ascii=False))
    else:
        click.echo(diagnosis_text(result))
        if out:
            click.echo(f"\nreport written to {out}")


COMMANDS = [diagnose]
