"""The committed templates match what the code writes."""

from pathlib import Path

import openpyxl

from brakecalc.cli import main

TEMPLATES = Path(__file__).resolve().parents[1] / "templates"


def test_committed_templates_match_the_code(tmp_path, capsys):
    assert main(["template", "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    for name in ("parameters_template.xlsx", "rig_data_template.xlsx"):
        committed = openpyxl.load_workbook(TEMPLATES / name)
        fresh = openpyxl.load_workbook(tmp_path / name)
        assert committed.sheetnames == fresh.sheetnames, name
        for sheet in fresh.sheetnames:
            assert list(committed[sheet].values) == list(fresh[sheet].values), (
                f"templates/{name} sheet {sheet!r} is stale: run `brakecalc template --out templates`")
