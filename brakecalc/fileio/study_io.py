"""Writing and reading a design study's results: parquet, workbook or CSV, always atomically.

:func:`write_study` writes the runs table (one row per run, a column per varied parameter and
per output) to ``.parquet`` (with the spec and the statistics in the file's metadata under
``brakecalc``), ``.xlsx`` (sheets ``runs``, ``statistics``, ``tornado`` for a sensitivity
study, and the parameter sheet of the nominal set) or ``.csv`` (the runs). The chunk files of
a running study are parquet too (:func:`write_parquet`, :func:`read_parquet`).
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from brakecalc.errors import InputFileError
from brakecalc.fileio.excel import atomic_open, atomic_write_text, open_regular_file

STUDY_SUFFIXES = (".parquet", ".xlsx", ".csv")
#: rows a worksheet holds below its header
XLSX_MAX_RUNS = 1_048_575
METADATA_KEY = b"brakecalc"


def atomic_write_json(path, document) -> Path:
    return atomic_write_text(path, json.dumps(document, indent=2) + "\n")


def write_parquet(path, frame: pd.DataFrame, metadata: dict | None = None,
                  refuse_overwrite_of=None) -> Path:
    """Write a table as parquet atomically; ``metadata`` (JSON-able) under ``brakecalc``."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pandas(frame, preserve_index=False)
    if metadata is not None:
        meta = dict(table.schema.metadata or {})
        meta[METADATA_KEY] = json.dumps(metadata, default=str).encode()
        table = table.replace_schema_metadata(meta)
    # dictionary-encode the text columns only: tried on numbers it costs most of the time
    text = [f.name for f in table.schema if pa.types.is_string(f.type)
            or pa.types.is_large_string(f.type) or pa.types.is_dictionary(f.type)]
    with atomic_open(path, "wb", refuse_overwrite_of) as fh:
        pq.write_table(table, fh, use_dictionary=text)
    return Path(path)


def read_parquet(path) -> pd.DataFrame:
    """A parquet table (a study's results or one of its chunks)."""
    import pyarrow.parquet as pq

    try:
        with open_regular_file(path) as fh:
            return pq.read_table(fh).to_pandas()
    except (OSError, ValueError) as exc:
        raise InputFileError(f"{path}: cannot be read as a parquet table ({exc})") from None


def read_study_metadata(path) -> dict:
    """The ``brakecalc`` metadata of a results parquet file (spec, statistics)."""
    import pyarrow.parquet as pq

    meta = pq.read_schema(path).metadata or {}
    if METADATA_KEY not in meta:
        raise InputFileError(f"{path}: not a brakecalc study's results (no brakecalc metadata)")
    return json.loads(meta[METADATA_KEY])


def write_study(path, result, refuse_overwrite_of=None) -> Path:
    """Write a :class:`~brakecalc.studies.run.StudyResult` to ``.parquet``, ``.xlsx`` or
    ``.csv`` (see the module doc), atomically."""
    from brakecalc.fileio.results_io import write_csv, write_tables

    path = Path(path)
    suffix = path.suffix.lower()
    table = result.to_frame()
    summary = result.summary()
    if suffix == ".parquet":
        return write_parquet(path, table, {"spec": result.spec.to_dict(), "summary": summary},
                             refuse_overwrite_of)
    if suffix == ".csv":
        return write_csv(path, table, refuse_overwrite_of)
    if suffix == ".xlsx":
        if len(table) > XLSX_MAX_RUNS:
            raise InputFileError(f"cannot write {len(table):,} runs to {str(path)!r}: a "
                                 f"worksheet holds {XLSX_MAX_RUNS:,}; use .parquet or .csv")
        stats = pd.DataFrame([{"output": k, **v} for k, v in summary["outputs"].items()])
        tables = {"runs": table, "statistics": stats}
        if summary.get("tornado"):
            tables["tornado"] = pd.DataFrame([{"output": k, "rank": i + 1, **e}
                                              for k, entries in summary["tornado"].items()
                                              for i, e in enumerate(entries)])
        key_figures = {k: summary[k] for k in ("name", "kind", "model", "n_runs", "n_failed",
                                               "backend", "workers", "wall_time_s")}
        return write_tables(path, tables, key_figures, result.params,
                            refuse_overwrite_of=refuse_overwrite_of)
    raise InputFileError(f"cannot write study results to {str(path)!r}: use one of "
                         f"{', '.join(STUDY_SUFFIXES)}")
