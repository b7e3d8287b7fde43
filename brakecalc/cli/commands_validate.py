"""``brakecalc validate``: the thesis's results held against the models (the validation suite)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from brakecalc.cli.common import announce_compilation

#: the kinds of thesis result (``brakecalc.validation.suite.SOURCES``, which a test holds this
#: to; written out so that ``--help`` needs click alone)
KINDS = ("measured", "amesim", "spreadsheet", "fea", "statement")
#: columns of the printed table
TABLE_COLUMNS = ["result", "kind", "section", "thesis_value", "model_value", "unit",
                 "deviation_percent", "band", "trend", "verdict"]


def progress_printer(stream=None):
    """A ``progress(done, total, label)`` that shows the runs on stderr: one line rewritten in
    a terminal, a line per tenth of the work otherwise (a log, a CI job)."""
    stream = stream or sys.stderr
    tty = stream.isatty()
    shown = [-1]

    def progress(done: int, total: int, label: str) -> None:
        text = f"validating: {done}/{total} ({label})"
        if tty:
            stream.write("\r" + text[:79].ljust(79) + ("\n" if done == total else ""))
            stream.flush()
            return
        tenth = done * 10 // max(total, 1)
        if tenth != shown[0]:
            shown[0] = tenth
            stream.write(text + "\n")
            stream.flush()

    return progress


def table_text(result) -> str:
    """The table, one line per thesis result, as the terminal shows it."""
    import pandas as pd

    from brakecalc.validation import counts

    frame = counts.table(result)[TABLE_COLUMNS].rename(columns={
        "thesis_value": "thesis", "model_value": "model", "deviation_percent": "deviation [%]",
        "band": "pass band", "trend": "trend thesis/model"})
    with pd.option_context("display.max_rows", None, "display.width", 250,
                           "display.max_colwidth", 48, "display.float_format", "{:.4g}".format):
        return frame.astype(object).where(frame.notna(), "").to_string(index=False)


def counts_text(result) -> str:
    """The counts per kind and per chapter, and the headline, as the terminal shows them."""
    from brakecalc.validation import counts

    parts = [counts.formatted(counts.kind_table(result), "kind").to_string(index=False),
             counts.formatted(counts.chapter_table(result), "chapter").to_string(index=False)]
    studies = counts.study_change_table(result)
    if len(studies):
        shown = studies.astype(object).where(studies.notna(), "–")
        parts.append("Changes against the baseline per study (share: model change / thesis "
                      "change [-]; reproduced: every change the right way and ≥ 70 %)\n"
                      + shown.to_string(index=False, float_format="{:.2f}".format))
    parts.append(counts.headline(result))
    if result.wall_time_s is not None:
        parts[-1] += f" Wall time {result.wall_time_s:.1f} s."
    return "\n\n".join(parts)


@click.command("validate")
@click.option("--study", "studies", multiple=True, metavar="NAME",
              help="Only the rows of this study (repeatable; the list is in "
                   "docs/validation/thesis_studies.md).")
@click.option("--kind", "kinds", multiple=True, type=click.Choice(KINDS),
              help="Only thesis results of this kind (repeatable).")
@click.option("--id", "ids", multiple=True, metavar="ID", help="Only this row (repeatable).")
@click.option("--suite", "suite_file", type=click.Path(dir_okay=False),
              help="Another suite CSV with the columns of the thesis suite.")
@click.option("--workers", type=click.IntRange(1, 64), default=None,
              help="Threads running the simulations (default: the local cores, at most 8; the "
                   "result does not depend on it).")
@click.option("--out", "out", type=click.Path(dir_okay=False),
              help="Report workbook (.xlsx): counts, chart, one row per result, changes, "
                   "parameters.")
@click.option("--json", "as_json", is_flag=True,
              help='Print one JSON document ("format": "brakecalc-validate/1") to stdout.')
@click.option("--markdown", "as_markdown", is_flag=True,
              help="Print the README's summary block (counts per kind and per chapter).")
def validate(studies, kinds, ids, suite_file, workers, out, as_json, as_markdown):
    """Run the thesis validation suite and print each result against the model, and the counts.

    A row passes when the model value is inside its pass band and, for a trend, changes the
    way the thesis's does. The counts are reported as they are; they are not goals this
    command checks.
    """
    from brakecalc.errors import InputFileError
    from brakecalc.fileio.reports import write_report
    from brakecalc.validation import counts, load_suite, run

    if as_json and as_markdown:
        raise click.UsageError("--json and --markdown both print to stdout: choose one")
    if out and Path(out).suffix.lower() != ".xlsx":
        raise InputFileError(f"the report is an .xlsx workbook, not {Path(out).name!r}")
    suite = load_suite(suite_file)
    announce_compilation()
    result = run(suite, ids=ids or None, studies=studies or None, sources=kinds or None,
                 workers=workers, progress=progress_printer())
    if out:
        write_report(result, out, refuse_overwrite_of=[suite.path])
    if as_json:
        click.echo(json.dumps(result.to_dict(), ensure_ascii=False))
    elif as_markdown:
        click.echo(counts.summary_markdown(result), nl=False)
    else:
        click.echo(table_text(result))
        click.echo("")
        click.echo(counts_text(result))
    if out:
        click.echo(f"report written to {out}", err=as_json or as_markdown)
