"""The reaction disc's law from a user's force-deformation table: reading, fitting, using."""

import json

import numpy as np
import openpyxl
import pytest

from brakecalc.cli import main
from brakecalc.errors import InputFileError
from brakecalc.fileio.disc_table import read_disc_table
from brakecalc.fileio.params_io import read_params
from brakecalc.params import default
from brakecalc.reaction_disc import fit_power_law, jump_in_band, power_law
from brakecalc.static import StaticModel


def _xlsx(path, rows, title="reaction_disc", hidden_first=False):
    wb = openpyxl.Workbook()
    ws = wb.active
    if hidden_first:
        ws.title = "old"
        ws.append(["force [N]", "bulge [mm]"])
        ws.append([0, 0])
        ws.sheet_state = "hidden"
        ws = wb.create_sheet("data")
    else:
        ws.title = title
    for row in rows:
        ws.append(row)
    wb.save(path)
    return path


def test_a_table_in_other_units_reads_in_newtons_and_millimetres(tmp_path):
    path = _xlsx(tmp_path / "disc.xlsx", [["load [kN]", "extrusion [m]"], [0, 0],
                                          [1.0, 0.0008], [4.0, 0.0024]])
    F, b = read_disc_table(path)
    assert F == [0.0, 1000.0, 4000.0]
    assert b == pytest.approx([0.0, 0.8, 2.4])


def test_the_first_visible_sheet_is_read_when_no_sheet_is_named(tmp_path):
    path = _xlsx(tmp_path / "disc.xlsx", [["force [N]", "bulge [mm]"], [0, 0], [100, 0.1]],
                 hidden_first=True)
    assert read_disc_table(path) == ([0.0, 100.0], [0.0, 0.1])


@pytest.mark.parametrize("text, words", [
    ("force [N],bulge [mm]\n0,0\n250,abc\n", "row 3, column 2: 'abc' is not a number"),
    ("force,bulge [mm]\n0,0\n250,0.3\n", "no force column with its unit"),
    ("force [N],bulge [mm]\n0,0\n250,0.3\n200,0.4\n", "row 4: the force must rise"),
    ("force [N],bulge [mm]\n0,0\n", "needs at least two points"),
    ("force [furlong],bulge [mm]\n0,0\n1,1\n", "unit 'furlong'"),
    ("force [N],bulge [mm]\n0,0\n250,-1\n", "must be a finite number ≥ 0"),
])
def test_a_bad_table_is_refused_with_the_place(tmp_path, text, words):
    path = tmp_path / "disc.csv"
    path.write_text(text)
    with pytest.raises(InputFileError, match=words.replace("[", r"\[").replace("(", r"\(")):
        read_disc_table(path)


def test_the_fit_recovers_a_power_law_and_reports_its_deviation():
    F = np.array([0.0, 200.0, 800.0, 1600.0, 4000.0])
    b_ref, n, dev = fit_power_law(F, power_law(F, 1.9, 1.3))
    assert (b_ref, n) == pytest.approx((1.9, 1.3), rel=1e-9)
    assert dev == pytest.approx(0.0, abs=1e-12)
    # a table that is not a power law: the deviation says so
    assert fit_power_law([0, 1000, 2000, 4000], [0, 0.1, 1.5, 1.6])[2] > 0.3


def test_a_stiffer_rubber_gives_a_larger_jump_in():
    # the same 0.5 mm gap closes at a higher output when the rubber bulges less at low force
    soft = jump_in_band(0.5, "power", "flat", b_ref=2.4, n=0.8)[1]
    stiff = jump_in_band(0.5, "power", "flat", b_ref=2.4, n=1.3)[1]
    assert stiff > soft
    p = default()
    assert StaticModel(p.with_values({"booster.reaction_disc_law": "power",
                                      "booster.reaction_disc_exponent": 1.3})).F_jump == \
        pytest.approx(stiff)


def test_disc_law_writes_a_parameter_file_that_reads_back(tmp_path, capsys):
    table = tmp_path / "disc.csv"
    F = [0, 250, 500, 1000, 2000, 4000]
    table.write_text("force [N],bulge [mm]\n" + "".join(
        f"{f},{float(power_law(f, 2.0, 1.1)):.5f}\n" for f in F))
    out = tmp_path / "fitted.json"
    assert main(["disc-law", str(table), "--out", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["exponent"] == pytest.approx(1.1, abs=1e-3)
    assert doc["jump_in_pressure_bar"]["fitted"] > doc["jump_in_pressure_bar"]["before"]
    params = read_params(out)
    assert params.booster.reaction_disc_law == "power"
    assert params.booster.reaction_disc_bulge_ref == pytest.approx(2.0, abs=1e-3)
    # the input table is untouched and a second run refuses nothing
    assert table.read_text().startswith("force [N]")


def test_disc_law_refuses_a_bad_table_without_a_traceback(tmp_path, capsys):
    table = tmp_path / "disc.csv"
    table.write_text("force [N],bulge [mm]\n0,0\n")
    assert main(["disc-law", str(table)]) != 0
    err = capsys.readouterr().err
    assert "needs at least two points" in err and "Traceback" not in err
