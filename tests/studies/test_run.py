"""Running studies: local threads, a Dask cluster, checkpoints and resuming, failures."""

import numpy as np
import pandas as pd
import pytest

from brakecalc.params import default
from brakecalc.studies import parse_spec, run_study
from brakecalc.studies.run import STATUS, Checkpoints, StudyBackendError, compute_chunk
from brakecalc.studies.static_batch import batch_outputs

STATIC = {"format": "brakecalc-study/1", "kind": "monte_carlo", "model": "static",
          "parameters": {"master_cylinder.bore": {"distribution": "normal", "tolerance": 0.03},
                         "booster.boost_ratio": {"min": 5.0, "max": 8.0},
                         "front.piston_diameter": {"values": [54.0, 57.0, 60.0]}},
          "samples": 500, "seed": 11,
          "outputs": ["pedal_force_N_at_0_9g", "pedal_travel_mm_at_0_9g",
                      "checks.r13h_type0"]}

DYNAMIC = {"format": "brakecalc-study/1", "kind": "lhs", "model": "dynamic", "config": "full",
           "drive": {"force_ramp": {"peak_N": 120, "rate_N_per_s": 200}, "hold_s": 0.2,
                     "rest_s": 0.2},
           "parameters": {"master_cylinder.bore": {"min": 19.0, "max": 23.0},
                          "booster.boost_ratio": {"distribution": "normal", "tolerance": 0.1}},
           "samples": 6, "seed": 5,
           "outputs": ["peak_pressure_bar", "peak_pedal_travel_mm", "threshold_force_N"]}


def test_static_rows_are_the_vectorised_model_of_the_sampled_designs():
    spec = parse_spec(STATIC)
    result = run_study(spec, default(), workers=2, chunk_rows=128)
    table = result.to_frame()
    assert len(table) == 500 and list(table["run"]) == list(range(500))
    values = {p: table[p].to_numpy(float) for p in spec.paths}
    expected = batch_outputs(default(), values, spec.outputs)
    for name in spec.outputs:
        np.testing.assert_array_equal(table[name].to_numpy(float), expected[name])
    assert (table[STATUS] == "ok").all()
    summary = result.summary()
    assert summary["n_runs"] == 500 and summary["backend"] == "local"
    force = table["pedal_force_N_at_0_9g"]
    assert summary["outputs"]["pedal_force_N_at_0_9g"]["mean"] == pytest.approx(force.mean())
    assert summary["outputs"]["pedal_force_N_at_0_9g"]["max"] == pytest.approx(force.max())
    # a larger bore needs more pedal force for 0.9 g, a larger boost ratio less
    X = np.column_stack([np.ones(500), table["master_cylinder.bore"],
                         table["booster.boost_ratio"]])
    coef = np.linalg.lstsq(X, force.to_numpy(float), rcond=None)[0]
    assert coef[1] > 5.0 and coef[2] < -5.0  # [N/mm], [N per unit of boost ratio]


def test_same_seed_same_rows_whatever_the_workers_and_chunks():
    spec = parse_spec(STATIC)
    a = run_study(spec, default(), workers=1, chunk_rows=500).to_frame()
    b = run_study(spec, default(), workers=2, chunk_rows=37).to_frame()
    pd.testing.assert_frame_equal(a, b)
    other = run_study(parse_spec({**STATIC, "seed": 12}), default(), workers=1).to_frame()
    assert not np.allclose(other["master_cylinder.bore"], a["master_cylinder.bore"])


def test_dynamic_study_on_threads_equals_one_simulation_per_row():
    from brakecalc.dynamic.solver import simulate
    from brakecalc.studies.spec import parse_drive

    spec = parse_spec(DYNAMIC)
    table = run_study(spec, default(), workers=2).to_frame()
    drive = parse_drive(DYNAMIC["drive"])
    for i in (0, 5):
        design = default().with_values({p: float(table.at[i, p]) for p in spec.paths})
        summary = simulate(design, "full", drive).summary()
        for name in spec.outputs:
            assert table.at[i, name] == pytest.approx(summary[name], rel=1e-12)
    serial = run_study(spec, default(), workers=1).to_frame()
    pd.testing.assert_frame_equal(table, serial)


@pytest.fixture(scope="module")
def dask_scheduler():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                       protocol="tcp", host="127.0.0.1",
                                       dashboard_address=None)
    try:
        yield cluster.scheduler_address
    finally:
        cluster.close()


def test_dask_cluster_gives_the_local_rows(dask_scheduler):
    assert dask_scheduler.startswith("tcp://127.0.0.1:")
    for doc, rows in ((STATIC, 100), (DYNAMIC, 2)):
        spec = parse_spec(doc)
        local = run_study(spec, default(), workers=2, chunk_rows=rows)
        remote = run_study(spec, default(), scheduler=dask_scheduler, chunk_rows=rows)
        assert remote.backend == "dask" and remote.summary()["backend"] == "dask"
        pd.testing.assert_frame_equal(local.to_frame(), remote.to_frame())


def test_unreachable_scheduler_is_a_clear_error():
    with pytest.raises(StudyBackendError, match="cannot reach the Dask scheduler"):
        run_study(parse_spec({**STATIC, "samples": 3}), default(),
                  scheduler="tcp://127.0.0.1:9")


def test_resume_computes_only_the_missing_chunks(tmp_path, monkeypatch):
    spec = parse_spec(STATIC)
    parts = tmp_path / "r.parquet.parts"
    full = run_study(spec, default(), workers=1, chunk_rows=100).to_frame()
    # an interrupted run: the third chunk fails
    import brakecalc.studies.run as run_module

    calls = []

    def flaky(task, pool=None):
        calls.append(task.index)
        if task.index == 2:
            raise KeyboardInterrupt
        return compute_chunk(task, pool)

    monkeypatch.setattr(run_module, "compute_chunk", flaky)
    with pytest.raises(KeyboardInterrupt):
        run_study(spec, default(), workers=1, chunk_rows=100, checkpoint_dir=parts)
    assert sorted(p.name for p in parts.glob("chunk_*.parquet")) == [
        "chunk_000000.parquet", "chunk_000001.parquet"]
    calls.clear()
    monkeypatch.setattr(run_module, "compute_chunk", lambda t, pool=None: (
        calls.append(t.index), compute_chunk(t, pool))[1])
    resumed = run_study(spec, default(), workers=1, chunk_rows=100, checkpoint_dir=parts)
    assert calls == [2, 3, 4]
    assert resumed.chunks_resumed == 2
    pd.testing.assert_frame_equal(resumed.to_frame(), full)
    # another study's chunks are not taken: it starts afresh and says so
    calls.clear()
    other = run_study(parse_spec({**STATIC, "seed": 99}), default(), workers=1,
                      chunk_rows=100, checkpoint_dir=parts)
    assert calls == [0, 1, 2, 3, 4] and other.chunks_resumed == 0
    assert any("another study" in n for n in other.notes)
    Checkpoints.remove_dir(parts)
    assert not parts.exists()


def test_a_folder_that_is_not_a_checkpoint_is_left_alone(tmp_path):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "notes.txt").write_text("keep me")
    from brakecalc.errors import ParameterError

    with pytest.raises(ParameterError, match="not a brakecalc study's checkpoint"):
        run_study(parse_spec({**STATIC, "samples": 3}), default(), checkpoint_dir=folder)
    assert (folder / "notes.txt").read_text() == "keep me"


def test_a_failed_simulation_is_a_row_with_its_message(monkeypatch):
    import brakecalc.dynamic.solver as solver
    from brakecalc.errors import SolverError

    real = solver.trajectory

    def failing(params, config, drive, **kw):
        if params.master_cylinder.bore > 21.0:
            raise SolverError("the dynamic model did not converge (test)")
        return real(params, config, drive, **kw)

    monkeypatch.setattr(solver, "trajectory", failing)
    result = run_study(parse_spec(DYNAMIC), default(), workers=2)
    table = result.to_frame()
    bad = table["master_cylinder.bore"] > 21.0
    assert bad.any() and (~bad).any()
    assert (table.loc[bad, STATUS] == "the dynamic model did not converge (test)").all()
    assert table.loc[bad, "peak_pressure_bar"].isna().all()
    assert (table.loc[~bad, STATUS] == "ok").all()
    assert result.summary()["n_failed"] == int(bad.sum())
    assert result.summary()["outputs"]["peak_pressure_bar"]["n"] == int((~bad).sum())


def test_sensitivity_tornado_ranks_by_swing():
    doc = {"format": "brakecalc-study/1", "kind": "sensitivity", "model": "static",
           "parameters": {"master_cylinder.bore": {"values": [19.05, 22.22]},
                          "booster.boost_ratio": {"min": 5.0, "max": 8.0, "n": 3},
                          "fluid.entrained_air": {"values": [0.05, 0.15]}},
           "outputs": ["pedal_travel_mm_at_0_9g", "pedal_force_N_at_0_9g"]}
    result = run_study(parse_spec(doc), default(), workers=1)
    table = result.to_frame()
    assert list(table["varied"]) == ["nominal", *["master_cylinder.bore"] * 2,
                                     *["booster.boost_ratio"] * 3, *["fluid.entrained_air"] * 2]
    ranking = result.tornado()["pedal_force_N_at_0_9g"]
    swings = [e["swing"] for e in ranking]
    assert swings == sorted(swings, reverse=True)
    # the boost ratio moves the 0.9 g pedal force most, entrained air not at all (no spring)
    assert ranking[0]["parameter"] == "booster.boost_ratio"
    by_name = {e["parameter"]: e for e in ranking}
    bore = by_name["master_cylinder.bore"]
    rows = table[table["varied"] == "master_cylinder.bore"]
    assert bore["swing"] == pytest.approx(abs(rows["pedal_force_N_at_0_9g"].iloc[1]
                                              - rows["pedal_force_N_at_0_9g"].iloc[0]))
    assert bore["nominal_output"] == table["pedal_force_N_at_0_9g"].iloc[0]
    travel = {e["parameter"]: e for e in result.tornado()["pedal_travel_mm_at_0_9g"]}
    assert travel["fluid.entrained_air"]["swing"] > 0.1  # air takes travel [mm]
