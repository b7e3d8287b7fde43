"""Fixtures of the app tests: paths, and a rig-data template filled with the sample record."""

import sys
from pathlib import Path

import openpyxl
import pytest

from brakecalc.synthetic import SAMPLE_RIG_DATA
from brakecalc.fileio.rigdata import read_rig_data
from brakecalc.fileio.rigtemplate import write_rig_data_template

REPO = Path(__file__).resolve().parents[2]
APP = REPO / "app" / "streamlit_app.py"
PAGES = REPO / "app" / "app_pages"

# The pages import the app's helper modules from app/, which Streamlit puts on sys.path as the
# folder of the router script; AppTest runs a page on its own, so put it there for the tests.
if str(REPO / "app") not in sys.path:
    sys.path.insert(0, str(REPO / "app"))


@pytest.fixture
def filled_template(tmp_path) -> Path:
    """The rig-data template as an engineer fills it: the sample record in its data sheet."""
    path = write_rig_data_template(tmp_path / "rig_run.xlsx")
    record = read_rig_data(SAMPLE_RIG_DATA).data
    wb = openpyxl.load_workbook(path)
    ws = wb["data"]
    header = [c.value for c in ws[1]]
    for row in record.itertuples(index=False):
        values = row._asdict()
        ws.append([values.get(name) for name in header])
    wb["metadata"]["B2"] = "full"
    wb.save(path)
    return path
