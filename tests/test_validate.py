"""``brakecalc validate``: the suite end to end, its table, counts, JSON and report workbook.

The counts are checked for being reported and consistent with the rows they count, never
against goal numbers: the pass counts are the benchmark's (benchmarks/bench_validation.py).
"""

import io
import json
import math

import openpyxl
import pytest

from brakecalc.cli import main
from brakecalc.cli.commands_validate import KINDS, progress_printer
from brakecalc.fileio.excel import check_xlsx_safe
from brakecalc.fileio.params_io import read_params
from brakecalc.params import default
from brakecalc.validation import load_suite
from brakecalc.validation.counts import COUNT_COLUMNS, VERDICTS
from brakecalc.validation.suite import SOURCES

STUDY = "mc_seal_friction"  # seven rows, four mc_only runs: about a second


@pytest.fixture(scope="module")
def suite():
    return load_suite()


def run_json(capsys, *args):
    assert main(["validate", "--json", *args]) == 0
    captured = capsys.readouterr()
    return json.loads(captured.out), captured.err


def test_the_kinds_offered_are_the_suite_s():
    assert KINDS == SOURCES


def test_one_study_prints_its_rows_the_counts_and_a_progress_line(capsys, suite):
    assert main(["validate", "--study", STUDY, "--workers", "1"]) == 0
    out, err = capsys.readouterr()
    header = out.splitlines()[0].split()
    assert header[:5] == ["result", "kind", "section", "thesis", "model"]
    assert {"unit", "deviation", "band", "verdict"} <= set(header)
    ids = [r.id for r in suite if r.study == STUDY]
    for row_id in ids:
        assert any(line.split()[0] == row_id for line in out.splitlines() if line.strip())
    assert "kind rows not expressible evaluated" in " ".join(out.split())
    assert "chapter 5" in out and f"{len(ids)} thesis results in 1 study" in out
    assert "Wall time" in out
    assert "validating:" in err and err.strip().splitlines()[-1].startswith("validating: ")
    done, total = err.strip().splitlines()[-1].split()[1].split("/")
    assert done == total


def test_json_counts_are_those_of_its_rows(capsys, suite):
    doc, _ = run_json(capsys, "--study", STUDY, "--kind", "amesim")
    assert doc["format"] == "brakecalc-validate/1"
    rows = doc["rows"]
    assert {r["id"] for r in rows} == {r.id for r in suite if r.study == STUDY}
    assert {r["verdict"] for r in rows} <= set(VERDICTS)
    by_kind = {line["kind"]: line for line in doc["by_kind"]}
    assert set(by_kind) == {*SOURCES, "all"} and set(COUNT_COLUMNS) <= set(by_kind["all"])
    amesim = [r for r in rows if r["source"] == "amesim"]
    assert by_kind["amesim"]["rows"] == len(amesim) == by_kind["all"]["rows"]
    assert by_kind["amesim"]["passed"] == sum(r["verdict"] in ("pass", "flagged: pass")
                                              for r in amesim)
    valued = [r for r in amesim if r["value"] and r["model_value"] is not None]
    assert by_kind["amesim"]["with_value"] == len(valued)
    assert by_kind["amesim"]["within_10_percent"] == sum(abs(r["deviation_percent"]) <= 10
                                                         for r in valued)
    # the breakaway study changes stiction 10 → 120 N: the thesis's breakaway goes 90 → 210 N
    change = next(c for c in doc["trend_changes"]
                  if c["result"] == "seal_friction_120_118_breakaway")
    assert change["thesis_change"] == pytest.approx(120.0)
    model = {r["id"]: r["model_value"] for r in rows}
    assert change["model_change"] == pytest.approx(model["seal_friction_120_118_breakaway"]
                                                   - model["seal_friction_10_8_breakaway"])
    assert change["magnitude_share"] == pytest.approx(change["model_change"] / 120.0)


def test_the_workers_do_not_change_the_result(capsys):
    one, _ = run_json(capsys, "--study", STUDY, "--workers", "1")
    two, _ = run_json(capsys, "--study", STUDY, "--workers", "2")
    assert one.pop("wall_time_s") > 0 and two.pop("wall_time_s") > 0
    assert one == two


def test_the_report_workbook_reopens_cleanly_with_values_only(tmp_path, capsys, suite):
    out = tmp_path / "report.xlsx"
    assert main(["validate", "--study", STUDY, "--out", str(out)]) == 0
    assert f"report written to {out}" in capsys.readouterr().out
    check_xlsx_safe(out)
    wb = openpyxl.load_workbook(out)
    assert {"summary", "charts", "by_kind", "by_chapter", "results", "changes",
            "study_changes", "parameters"} <= set(wb.sheetnames)
    assert not [c.coordinate for ws in wb for row in ws.iter_rows() for c in row
                if c.data_type == "f"]
    results = list(wb["results"].values)
    assert len(results) - 1 == sum(r.study == STUDY for r in suite)
    header = list(results[0])
    assert {"thesis_value", "model_value", "unit", "deviation_percent", "band",
            "verdict"} <= set(header)
    assert len(wb["charts"]._charts) == 1
    assert read_params(out).model_dump() == default().model_dump()
    assert not list(tmp_path.glob(".*.tmp"))  # written atomically: no temporary file left


def test_bad_requests_are_refused_in_plain_words_before_running(capsys, tmp_path):
    assert main(["validate", "--out", str(tmp_path / "report.csv")]) == 2
    assert "the report is an .xlsx workbook" in capsys.readouterr().err
    assert main(["validate", "--study", "no_such_study"]) == 2
    err = capsys.readouterr().err
    assert "unknown study" in err and STUDY in err and "Traceback" not in err
    assert main(["validate", "--json", "--markdown"]) == 2
    assert "choose one" in capsys.readouterr().err
    assert main(["validate", "--kind", "rumour"]) == 2
    assert "'rumour' is not one of" in capsys.readouterr().err


def test_progress_goes_to_a_log_a_line_per_tenth():
    stream = io.StringIO()
    show = progress_printer(stream)
    for i in range(1, 201):
        show(i, 200, f"row{i}")
    lines = stream.getvalue().splitlines()
    # the first line, then one at each tenth
    assert len(lines) == 11 and lines[0] == "validating: 1/200 (row1)"
    assert lines[-1] == "validating: 200/200 (row200)"


@pytest.mark.slow
def test_the_whole_suite_runs_end_to_end_and_reports_its_numbers(capsys, suite, request):
    doc, err = run_json(capsys)
    rows = {r["id"]: r for r in doc["rows"]}
    assert list(rows) == [r.id for r in suite]
    s = doc["summary"]
    assert s["rows"] == len(suite) and doc["by_kind"][-1]["rows"] == len(suite)
    assert sum(line["rows"] for line in doc["by_kind"][:-1]) == len(suite)
    assert sum(line["rows"] for line in doc["by_chapter"][:-1]) == len(suite)
    for r in rows.values():
        if r["verdict"] in ("not reached", "run failed"):
            assert r["status"] and r["status"] != "evaluated"
        elif r["expressible"]:
            assert r["model_value"] is not None and math.isfinite(r["model_value"]), r["id"]
    measured = s["measured_within_10_percent"]
    assert measured["within"] == sum(
        abs(r["deviation_percent"]) <= 10 for r in rows.values()
        if r["source"] == "measured" and r["value"] and r["model_value"] is not None)
    assert s["trends"]["right"] + s["trends"]["wrong"] + s["trends"]["not_evaluated"] == sum(
        bool(r["trend"]) for r in rows.values())
    assert doc["wall_time_s"] > 0
    # the numbers, at the end of the pytest run (conftest.py's terminal summary)
    by_kind = {line["kind"]: line for line in doc["by_kind"]}
    request.config.brakecalc_validation_report = [
        f"measured within ±10 %: {measured['within']} / {measured['n']}; trends right "
        f"{s['trends']['right']}, wrong {s['trends']['wrong']}; studies not expressible "
        f"{len(s['studies_not_expressible'])} / {s['studies']}; wall time "
        f"{doc['wall_time_s']:.1f} s",
        "AMESim studies reproduced (direction and ≥ 70 % of each change): "
        + ", ".join(f"{c['study']} {'yes' if c['reproduced'] else 'no'}"
                    for c in doc["study_changes"]
                    if c["kind"] == "amesim" and c["reproduced"] is not None),
        *(f"{kind}: passed {line['passed']} / {line['rows'] - line['not_expressible']}, "
          f"within ±10 % {line['within_10_percent']} / {line['with_value']}, changes ≥ 70 % "
          f"{line['changes_reaching_70_percent']} / {line['changes_with_values']}"
          for kind, line in by_kind.items())]


def test_markdown_is_the_readme_block_and_json_stays_clean_with_a_report(capsys, tmp_path):
    from brakecalc.validation.counts import MARKDOWN_END, MARKDOWN_START

    assert main(["validate", "--study", STUDY, "--markdown"]) == 0
    out = capsys.readouterr().out
    assert out.startswith(MARKDOWN_START) and out.rstrip().endswith(MARKDOWN_END)
    assert "| **all** | 7 |" in out
    doc, err = run_json(capsys, "--study", STUDY, "--out", str(tmp_path / "r.xlsx"))
    assert doc["format"] == "brakecalc-validate/1" and "report written to" in err
