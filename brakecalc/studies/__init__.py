"""Design studies: sweeps, tolerances (Monte Carlo, Latin hypercube) and one-at-a-time
sensitivity over the static or the dynamic model, on local cores or a Dask cluster.

Use::

    from brakecalc.studies import read_spec, run_study
    from brakecalc.params import default
    result = run_study(read_spec("bore_tolerance.json"), default())
    result.to_frame()     # one row per run: parameters by path, outputs, status
    result.summary()      # n_runs, backend, wall time, per-output statistics, tornado

``spec`` reads and validates a spec, ``sampling`` makes the designs, ``static_batch`` runs the
static model on arrays of designs, ``run`` the backends and checkpoints, ``outputs`` names
what a run gives; ``specs/`` holds the thesis's design studies as ready specs
(:func:`thesis_specs`). Results are written by :mod:`brakecalc.fileio.study_io`.
"""

from __future__ import annotations

from pathlib import Path

from brakecalc.studies.run import StudyResult, run_study
from brakecalc.studies.spec import StudySpec, parse_spec, read_spec

__all__ = ["StudyResult", "StudySpec", "parse_spec", "read_spec", "run_study", "thesis_specs",
           "SPECS_DIR"]

SPECS_DIR = Path(__file__).parent / "specs"


def thesis_specs() -> dict[str, Path]:
    """The ready specs of the thesis's design studies: name → file."""
    return {p.stem: p for p in sorted(SPECS_DIR.glob("*.json"))}
