"""``brakecalc study``: a design study (sweep, tolerances, sensitivity) from a spec file."""

from __future__ import annotations

import json
import sys

import click

from brakecalc.cli.common import load_params, params_option


class _Progress:
    """Progress on stderr: one line rewritten in place on a terminal, else every 10 %."""

    def __init__(self, stream=None):
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.shown = -1

    def __call__(self, done: int, total: int) -> None:
        share = 100 * done // max(total, 1)
        if self.tty:
            self.stream.write(f"\rstudy: {done:,}/{total:,} runs ({share} %)")
            if done >= total:
                self.stream.write("\n")
        elif share // 10 > self.shown // 10 or done >= total:
            self.stream.write(f"study: {done:,}/{total:,} runs ({share} %)\n")
        self.shown = share
        self.stream.flush()


def _text(summary: dict) -> str:
    lines = [f"brakecalc study {summary['name']!r}: {summary['kind']} over the "
             f"{summary['model']} model, {summary['n_runs']:,} runs "
             f"({summary['n_failed']} failed) on {summary['backend']} "
             f"({summary['workers']} workers) in {summary['wall_time_s']:.2f} s", "",
             f"  {'output':<44} {'unit':>6} {'mean':>11} {'std':>10} {'min':>11} {'max':>11}"]
    fmt = lambda v: "—" if v is None else f"{v:.4g}"  # noqa: E731
    for name, s in summary["outputs"].items():
        lines.append(f"  {name:<44} {s['unit']:>6} {fmt(s['mean']):>11} {fmt(s['std']):>10} "
                     f"{fmt(s['min']):>11} {fmt(s['max']):>11}")
    for name, entries in (summary.get("tornado") or {}).items():
        lines += ["", f"Tornado of {name} (largest swing first)"]
        for e in entries:
            lines.append(f"  {e['parameter']:<40} {fmt(e['low'])} … {fmt(e['high'])}: "
                         f"{fmt(e['output_at_low'])} … {fmt(e['output_at_high'])} "
                         f"(swing {fmt(e['swing'])})")
    lines += [f"note: {n}" for n in summary.get("notes", [])]
    return "\n".join(lines)


@click.command("study")
@click.option("--spec", "spec_file", type=click.Path(dir_okay=False),
              help="Study spec (.json or .xlsx, format brakecalc-study/1; see the README).")
@params_option
@click.option("--workers", type=click.IntRange(1, 256), default=None,
              help="Local threads (default: every core this process may use).")
@click.option("--scheduler", metavar="ADDRESS",
              help="Run on a Dask distributed cluster at this scheduler (tcp://host:port).")
@click.option("--out", "out_file", type=click.Path(dir_okay=False),
              help="Write the runs to RESULTS.parquet, .xlsx or .csv; a long study (dynamic, "
                   "or from 2·10⁶ static designs) keeps its finished chunks in "
                   "RESULTS.<suffix>.parts/ and resumes from them.")
@click.option("--json", "as_json", is_flag=True,
              help="Print n_runs, backend, wall_time_s, per-output statistics (and the tornado "
                   "ranking) as JSON.")
@click.option("--list-outputs", type=click.Choice(["static", "dynamic"]), default=None,
              help="List the output names a static or dynamic study can read, and stop.")
@click.option("--list-specs", is_flag=True,
              help="List the ready specs of the thesis's design studies, and stop.")
def study(spec_file, params_file, workers, scheduler, out_file, as_json, list_outputs,
          list_specs):
    """Run a design study (sweep, Monte Carlo, LHS or sensitivity) over the static or dynamic
    model, on the local cores or a Dask cluster."""
    from pathlib import Path

    from brakecalc.errors import ParameterError

    if list_outputs:
        from brakecalc.studies.outputs import output_names, unit_of

        for name in output_names(list_outputs):
            click.echo(f"{name}  [{unit_of(name)}]")
        return
    if list_specs:
        from brakecalc.studies import thesis_specs

        for name, path in thesis_specs().items():
            doc = json.loads(path.read_text(encoding="utf-8"))
            click.echo(f"{name:<34} {doc.get('description', '')}  ({path})")
        return
    if not spec_file:
        raise ParameterError("brakecalc study needs --spec SPEC.json|.xlsx (see "
                             "`brakecalc study --list-specs` for ready ones)")
    from brakecalc.fileio.study_io import STUDY_SUFFIXES, write_study
    from brakecalc.studies import read_spec, run_study

    spec_path = Path(spec_file)
    if not spec_path.exists():
        ready = _ready_spec(spec_file)
        spec_path = ready or spec_path
    spec = read_spec(spec_path)
    params = load_params(params_file, None)
    checkpoint = None
    if out_file:
        out = Path(out_file)
        if out.suffix.lower() not in STUDY_SUFFIXES:
            raise ParameterError(f"--out {out_file!r}: use one of {', '.join(STUDY_SUFFIXES)}")
        from brakecalc.fileio.excel import refuse_overwrite

        refuse_overwrite(out, [p for p in (spec_path, params_file) if p])
        from brakecalc.studies.run import wants_checkpoints

        if wants_checkpoints(spec):
            checkpoint = out.with_name(out.name + ".parts")
    if spec.model == "dynamic":
        from brakecalc.cli.common import announce_compilation

        announce_compilation()
    result = run_study(spec, params, workers=workers, scheduler=scheduler,
                       checkpoint_dir=checkpoint, progress=_Progress())
    if out_file:
        write_study(out_file, result, refuse_overwrite_of=[p for p in (spec_path, params_file)
                                                            if p])
        if checkpoint is not None:
            from brakecalc.studies.run import Checkpoints

            Checkpoints.remove_dir(checkpoint)
    summary = result.summary()
    click.echo(json.dumps(summary, indent=2) if as_json else _text(summary))


def _ready_spec(name: str):
    """A ready spec named without its folder (``--spec boost_ratio``)."""
    from brakecalc.studies import thesis_specs

    return thesis_specs().get(name[:-5] if name.endswith(".json") else name)
