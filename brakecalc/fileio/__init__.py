"""Reading and writing brakecalc's files: workbooks, CSV and rig data.

``excel``        low-level, safe workbook I/O shared by every reader and writer
``rigdata``      :func:`read_rig_data` for measured rig data (.xlsx, .csv, .txt)
``rigtemplate``  the rig-data template workbook and :func:`write_rig_data`

The names below are imported lazily, so ``import brakecalc.fileio.excel`` does not load pandas.
"""

_EXPORTS = {
    "read_rig_data": "brakecalc.fileio.rigdata",
    "RigData": "brakecalc.fileio.rigdata",
    "write_rig_data": "brakecalc.fileio.rigtemplate",
    "write_rig_data_template": "brakecalc.fileio.rigtemplate",
}

__all__ = list(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        import importlib

        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'brakecalc.fileio' has no attribute {name!r}")
