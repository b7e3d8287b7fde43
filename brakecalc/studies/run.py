"""Running a study: the designs in chunks, on local cores or a Dask cluster, resumable.

:func:`run_study` samples the designs (:mod:`brakecalc.studies.sampling`), splits them into
chunks and computes each chunk with :func:`compute_chunk`, the one function every backend
runs, so the same spec and seed give the same rows anywhere:

* ``local`` (default): a thread pool of ``workers`` threads (default: the cores this process
  may use). A static chunk is one vectorised call; a dynamic chunk runs its designs one
  simulation after the other, and the threads run chunks side by side: the numba kernels
  release the GIL (``nogil``), so they integrate on separate cores.
* ``dask``: with ``scheduler="tcp://host:port"``, each chunk is a task on a Dask distributed
  cluster (``dask.distributed``), whose workers need brakecalc installed.

With a checkpoint directory (``brakecalc study --out R.parquet`` keeps ``R.parquet.parts/``)
each finished chunk is written there at once; a run of the same study (same spec, parameter
set and chunking) finds them and computes only the chunks missing, and the directory is
removed once the results are written. A design whose simulation fails keeps NaN outputs and
the solver's message in the ``status`` column; the study goes on.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd

from brakecalc.errors import BrakecalcError, ParameterError, SolverError
from brakecalc.params import BrakeSystem
from brakecalc.studies.outputs import number, static_row
from brakecalc.studies.sampling import VARIED, check_designs, designs
from brakecalc.studies.spec import StudySpec

#: designs per chunk: a static chunk is one vectorised call (bounded temporaries), a dynamic
#: one a checkpoint's worth of simulations
STATIC_CHUNK_ROWS = 100_000
DYNAMIC_CHUNK_ROWS = 25
#: static studies are checkpointed from this many designs on: a chunk of 10⁵ computes in
#: about 0.4 s and writing it costs a third of that, worth paying only where a study runs long
STATIC_CHECKPOINT_RUNS = 2_000_000
STATUS = "status"
OK = "ok"
#: a Dask scheduler that does not answer within this is reported as unreachable [s]
DASK_CONNECT_TIMEOUT_S = 10


def wants_checkpoints(spec: StudySpec) -> bool:
    """Whether a study is long enough to keep its finished chunks: every dynamic one, a
    static one from :data:`STATIC_CHECKPOINT_RUNS` designs on."""
    from brakecalc.studies.sampling import run_count

    return spec.model == "dynamic" or run_count(spec) >= STATIC_CHECKPOINT_RUNS


def default_workers() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1


@dataclass(frozen=True)
class ChunkTask:
    """What one chunk needs, picklable for a Dask worker."""

    index: int
    spec: StudySpec
    params: BrakeSystem
    designs: pd.DataFrame


def _row_params(params: BrakeSystem, row: dict) -> BrakeSystem:
    return params.with_values(row)


def _plain(value):
    return value.item() if hasattr(value, "item") else value


def compute_chunk(task: ChunkTask, pool: ThreadPoolExecutor | None = None) -> pd.DataFrame:
    """The outputs of one chunk of designs (index as the designs'), with ``status``; a
    dynamic chunk's simulations run on ``pool``'s threads when one is given."""
    spec, params, table = task.spec, task.params, task.designs
    paths = list(spec.paths)
    outputs = list(spec.outputs)
    result = pd.DataFrame(index=table.index)
    status = np.full(len(table), OK, dtype=object)
    if spec.model == "static":
        from brakecalc.studies.static_batch import BATCH_OUTPUTS, batch_outputs

        batched = [o for o in outputs if o in BATCH_OUTPUTS]
        if batched:
            values = {p: table[p].to_numpy(dtype=float) for p in paths}
            for name, column in batch_outputs(params, values, batched, spec.mode).items():
                result[name] = column
        others = [o for o in outputs if o not in BATCH_OUTPUTS]
        if others:
            rows = [static_row(_row_params(params, r), others, spec.mode)
                    for r in _records(table, paths)]
            for name in others:
                result[name] = [number(r.get(name)) for r in rows]
    else:
        from brakecalc.dynamic import solver
        from brakecalc.studies.spec import parse_drive

        drive = parse_drive(spec.drive)

        def one(row: dict):
            # simulate()'s summary without its output frame: the channels the summary reads,
            # at every integration step, as simulate(...).summary() reads them
            design = _row_params(params, row)
            try:
                columns = solver.trajectory(design, spec.config, drive)
            except SolverError as exc:
                return str(exc)
            frame = pd.DataFrame({c: columns[c] for c in solver.SUMMARY_COLUMNS})
            return solver.summarize(frame, design)

        runs = list((pool.map if pool is not None else map)(one, _records(table, paths)))
        for name in outputs:
            result[name] = [number(r.get(name)) if isinstance(r, dict) else np.nan
                            for r in runs]
        status = np.array([OK if isinstance(r, dict) else r for r in runs], dtype=object)
    result[STATUS] = status
    return result


def _records(table: pd.DataFrame, paths: list[str]):
    for values in table[paths].itertuples(index=False):
        yield {p: _plain(v) for p, v in zip(paths, values)}


# ---- checkpoints --------------------------------------------------------------------------

def fingerprint(spec: StudySpec, params: BrakeSystem, chunk_rows: int) -> str:
    """What identifies a study's chunks: the spec, the parameter set and the chunking."""
    from brakecalc.fileio.params_io import params_to_json_dict

    doc = {"spec": spec.to_dict(), "params": params_to_json_dict(params),
           "chunk_rows": chunk_rows}
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()


class Checkpoints:
    """A directory of finished chunks (``chunk_NNNNNN.parquet``) and a manifest naming the
    study they belong to. A directory of another study's chunks is cleared, with a note."""

    MANIFEST = "manifest.json"

    def __init__(self, directory: Path, key: str, n_chunks: int):
        from brakecalc.fileio.study_io import atomic_write_json

        self.dir = Path(directory)
        self.notes: list[str] = []
        manifest = self.dir / self.MANIFEST
        if self.dir.exists():
            try:
                old = json.loads(manifest.read_text(encoding="utf-8")).get("study")
            except (OSError, ValueError, AttributeError):
                old = None
            if old != key:
                if not manifest.exists() and any(self.dir.iterdir()):
                    raise ParameterError(
                        f"{self.dir} exists and is not a brakecalc study's checkpoint "
                        f"directory; move it away or choose another --out")
                shutil.rmtree(self.dir)
                self.notes.append(f"{self.dir} held the chunks of another study (or another "
                                  f"parameter set): started afresh")
        self.dir.mkdir(parents=True, exist_ok=True)
        if not manifest.exists():
            atomic_write_json(manifest, {"study": key, "chunks": n_chunks})

    def path(self, index: int) -> Path:
        return self.dir / f"chunk_{index:06d}.parquet"

    def done(self, index: int) -> bool:
        return self.path(index).exists()

    def load(self, index: int) -> pd.DataFrame:
        from brakecalc.fileio.study_io import read_parquet

        return read_parquet(self.path(index))

    def save(self, index: int, frame: pd.DataFrame) -> None:
        from brakecalc.fileio.study_io import write_parquet

        write_parquet(self.path(index), frame)

    @classmethod
    def remove_dir(cls, directory) -> None:
        """Remove a study's checkpoint directory once its results are written (only one
        that holds a manifest: a study's own)."""
        directory = Path(directory)
        if (directory / cls.MANIFEST).exists():
            shutil.rmtree(directory, ignore_errors=True)


# ---- the result ---------------------------------------------------------------------------

@dataclass
class StudyResult:
    """The runs of a study: designs and outputs, one row per run, and how they were run."""

    spec: StudySpec
    params: BrakeSystem
    table: pd.DataFrame
    backend: str
    wall_time_s: float
    workers: int
    chunks_resumed: int = 0
    notes: list[str] = field(default_factory=list)

    def to_frame(self) -> pd.DataFrame:
        """One row per run: ``run``, the varied parameters (by path), the outputs, status."""
        return self.table

    def statistics(self) -> dict[str, dict]:
        """Per output: unit, mean, std (sample, ddof 1), min, max over the runs that have a
        value, and how many do (``n``)."""
        from brakecalc.studies.outputs import unit_of

        stats = {}
        for name in self.spec.outputs:
            x = self.table[name].to_numpy(dtype=float)
            x = x[np.isfinite(x)]
            stats[name] = {"unit": unit_of(name), "n": int(len(x)),
                           "mean": float(x.mean()) if len(x) else None,
                           "std": float(x.std(ddof=1)) if len(x) > 1 else None,
                           "min": float(x.min()) if len(x) else None,
                           "max": float(x.max()) if len(x) else None}
        return stats

    def tornado(self) -> dict[str, list[dict]]:
        """Sensitivity studies: per output, the parameters ranked by the swing of the output
        between the parameter's lowest and highest value (the others nominal)."""
        if self.spec.kind != "sensitivity":
            return {}
        return tornado(self.table, self.spec.paths, self.spec.outputs)

    def summary(self) -> dict:
        """What ``brakecalc study --json`` prints."""
        from brakecalc.jsonable import clean

        doc = {"format": "brakecalc-study-result/1", "name": self.spec.name,
               "kind": self.spec.kind, "model": self.spec.model,
               "n_runs": int(len(self.table)),
               "n_failed": int((self.table[STATUS] != OK).sum()),
               "backend": self.backend, "workers": self.workers,
               "wall_time_s": self.wall_time_s, "chunks_resumed": self.chunks_resumed,
               "parameters": list(self.spec.paths), "outputs": self.statistics()}
        if self.spec.kind == "sensitivity":
            doc["tornado"] = self.tornado()
        doc["notes"] = list(self.notes)
        return clean(doc)


def tornado(table: pd.DataFrame, paths, outputs) -> dict[str, list[dict]]:
    """Tornado ranking of a one-at-a-time table (column ``varied``; row 0 the nominal)."""
    ranking = {}
    for name in outputs:
        entries = []
        base = float(table[name].iloc[0])
        for path in paths:
            rows = table[table[VARIED] == path]
            if rows.empty:
                continue
            lo, hi = rows[path].idxmin(), rows[path].idxmax()
            y = rows[name].to_numpy(dtype=float)
            finite = y[np.isfinite(y)]
            swing = float(finite.max() - finite.min()) if len(finite) else math.nan
            entries.append({"parameter": path, "low": float(table.at[lo, path]),
                            "high": float(table.at[hi, path]),
                            "output_at_low": float(table.at[lo, name]),
                            "output_at_high": float(table.at[hi, name]),
                            "nominal_output": base, "swing": swing})
        entries.sort(key=lambda e: -e["swing"] if math.isfinite(e["swing"]) else math.inf)
        ranking[name] = entries
    return ranking


# ---- running ------------------------------------------------------------------------------

Progress = Callable[[int, int], None]


def run_study(spec: StudySpec, params: BrakeSystem, workers: int | None = None,
              scheduler: str | None = None, checkpoint_dir=None,
              progress: Progress | None = None, chunk_rows: int | None = None) -> StudyResult:
    """Run a study and return its rows.

    Parameters
    ----------
    spec : StudySpec
        From :func:`brakecalc.studies.spec.read_spec` or ``parse_spec``.
    params : BrakeSystem
        The nominal parameter set the varied parameters replace values of.
    workers : int, optional
        Local threads [-]; default every core this process may use.
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://host:port``): run there.
    checkpoint_dir : path, optional
        Keep finished chunks there and resume from those it holds.
    progress : callable, optional
        Called as ``progress(runs_done, runs_total)`` after each chunk.
    chunk_rows : int, optional
        Designs per chunk [-]; default :data:`STATIC_CHUNK_ROWS` or
        :data:`DYNAMIC_CHUNK_ROWS`.
    """
    t0 = time.perf_counter()
    workers = default_workers() if workers is None else int(workers)
    if workers < 1:
        raise ParameterError(f"workers must be at least 1, not {workers}")
    from brakecalc.studies.spec import nominal_params

    params = nominal_params(spec, params)
    table = designs(spec, params)
    check_designs(table, params, spec.where)
    if spec.model == "static":
        from brakecalc.studies.static_batch import batch_si

        batch_si(params, {p: table[p].to_numpy(dtype=float)[:1] for p in spec.paths})
    rows = chunk_rows or (STATIC_CHUNK_ROWS if spec.model == "static" else DYNAMIC_CHUNK_ROWS)
    n = len(table)
    starts = list(range(0, n, rows))
    tasks = [ChunkTask(i, spec, params, table.iloc[s:s + rows]) for i, s in enumerate(starts)]
    store = None
    if checkpoint_dir is not None:
        store = Checkpoints(Path(checkpoint_dir), fingerprint(spec, params, rows), len(tasks))
    parts: dict[int, pd.DataFrame] = {}
    resumed = 0
    if store is not None:
        for task in tasks:
            if store.done(task.index):
                frame = store.load(task.index)
                if len(frame) == len(task.designs) and list(frame.columns) == [
                        *spec.outputs, STATUS]:
                    frame.index = task.designs.index  # parquet keeps no index
                    parts[task.index] = frame
                    resumed += 1
    pending = [t for t in tasks if t.index not in parts]
    done_runs = sum(len(p) for p in parts.values())
    if progress:
        progress(done_runs, n)

    def finished(index: int, frame: pd.DataFrame) -> None:
        nonlocal done_runs
        parts[index] = frame
        if store is not None:
            store.save(index, frame)
        done_runs += len(frame)
        if progress:
            progress(done_runs, n)

    if scheduler:
        backend = "dask"
        _run_dask(pending, scheduler, finished)
    else:
        backend = "local"
        _run_local(pending, workers, finished)
    outputs = pd.concat([parts[t.index] for t in tasks]) if tasks else pd.DataFrame()
    frame = pd.concat([table, outputs], axis=1)
    frame.insert(0, "run", np.arange(n))
    result = StudyResult(spec, params, frame.reset_index(drop=True), backend,
                         time.perf_counter() - t0, workers, resumed,
                         list(store.notes) if store else [])
    if resumed:
        result.notes.append(f"{resumed} of {len(tasks)} chunks were read back from "
                            f"{store.dir} (finished before)")
    return result


def _run_local(tasks: list[ChunkTask], workers: int, finished) -> None:
    """Static chunks side by side on the threads; a dynamic chunk's simulations side by side,
    one chunk after the other (so that each finished chunk is checkpointed in order)."""
    if workers == 1:
        for task in tasks:
            finished(task.index, compute_chunk(task))
        return
    with ThreadPoolExecutor(max_workers=workers, thread_name_prefix="brakecalc-study") as pool:
        if tasks and tasks[0].spec.model == "dynamic":
            for task in tasks:
                finished(task.index, compute_chunk(task, pool))
            return
        futures = {pool.submit(compute_chunk, t): t.index for t in tasks}
        try:
            for future in as_completed(futures):
                finished(futures[future], future.result())
        except BaseException:
            for future in futures:
                future.cancel()
            raise


def _run_dask(tasks: list[ChunkTask], address: str, finished) -> None:
    try:
        from distributed import Client, as_completed as dask_completed
    except ImportError:  # pragma: no cover - a dependency
        raise ParameterError("--scheduler needs the dask distributed package "
                             "(pip install 'dask[distributed]')") from None
    try:
        client = Client(address, timeout=DASK_CONNECT_TIMEOUT_S, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise StudyBackendError(f"cannot reach the Dask scheduler at {address!r} "
                                f"({type(exc).__name__}: {exc}); start one with "
                                f"`dask scheduler` and workers with `dask worker {address}`, "
                                f"or leave out --scheduler to run on the local cores") from None
    try:
        futures = client.map(compute_chunk, tasks, pure=False)
        index = {f.key: t.index for f, t in zip(futures, tasks)}
        for future, frame in dask_completed(futures, loop=client.loop,
                                                 with_results=True):
            finished(index[future.key], frame)
    finally:
        client.close()


class StudyBackendError(BrakecalcError):
    """The backend a study was asked to run on is not there."""
