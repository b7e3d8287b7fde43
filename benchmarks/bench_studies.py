"""Speed of design studies: 10^6 static designs against one ``brakecalc calc``, and 1000
dynamic runs of an 8 s apply-hold-release on the local cores.

Run: ``python benchmarks/bench_studies.py [--static-designs 1000000] [--dynamic-runs 1000]
[--repeats 3] [--skip-dynamic]``

1. Processes, each in a new interpreter (``python -m brakecalc``), interleaved, median of
   ``--repeats``: ``brakecalc calc`` on the thesis car, and ``brakecalc study`` of a Monte-Carlo
   spec of ``--static-designs`` designs (8 parameters within their tolerances) reading the
   default static outputs (pressure, pedal force and travel at 0.9 g, deceleration at 500 N,
   knee pressure), its results written to parquet. Target: the study ≤ 3 × the calc.
2. In this process, after one warm-up run: ``run_study`` of ``--dynamic-runs`` Latin-hypercube
   designs over the dynamic model (MC bore, boost ratio, air-valve spring, hose expansion),
   a force ramp to 150 N at 100 N/s held 4.8 s and released at 100 N/s with a 0.2 s rest
   (8.0 s), on every core this process may use. Target: ≤ 60 s.

Not a test: it asserts only that every run gave its outputs.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

STATIC_SPEC = {
    "format": "brakecalc-study/1", "name": "bench_static", "kind": "monte_carlo",
    "model": "static",
    "parameters": {
        "master_cylinder.bore": {"distribution": "normal", "tolerance": 0.005},
        "booster.boost_ratio": {"distribution": "normal", "tolerance": 0.1},
        "booster.threshold_force": {"distribution": "normal", "tolerance": 0.15},
        "front.pad_compressibility": {"distribution": "normal", "tolerance": 0.3},
        "rear.pad_compressibility": {"distribution": "normal", "tolerance": 0.3},
        "lines.hose_expansion": {"distribution": "normal", "tolerance": 0.3},
        "front.pad_friction": {"distribution": "normal", "tolerance": 0.1},
        "rear.pad_friction": {"distribution": "normal", "tolerance": 0.1}},
    "seed": 1,
}

DYNAMIC_SPEC = {
    "format": "brakecalc-study/1", "name": "bench_dynamic", "kind": "lhs", "model": "dynamic",
    "config": "full",
    "drive": {"force_ramp": {"peak_N": 150, "rate_N_per_s": 100}, "hold_s": 4.8,
              "rest_s": 0.2},
    "parameters": {"master_cylinder.bore": {"min": 19.0, "max": 23.0},
                   "booster.boost_ratio": {"min": 5.0, "max": 8.0},
                   "booster.air_valve_spring_rate": {"min": 1000, "max": 1800},
                   "lines.hose_expansion": {"min": 8, "max": 25}},
    "seed": 1,
}


def _process_time(args: list[str]) -> tuple[float, float]:
    """Wall time [s] and CPU time (user + system, all threads) [s] of one new process."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "brakecalc", *args], check=True, env=env,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def _load() -> str:
    one, five, _ = os.getloadavg()
    return f"load average {one:.1f} (1 min), {five:.1f} (5 min) on {os.cpu_count()} cores"


def bench_static(n: int, repeats: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "static.json"
        spec.write_text(json.dumps({**STATIC_SPEC, "samples": n}))
        out = Path(tmp) / "runs.parquet"
        calc, study, calc_cpu, study_cpu = [], [], [], []
        print(f"before: {_load()}")
        for _ in range(repeats):
            wall, cpu = _process_time(["calc", "--json"])
            calc.append(wall)
            calc_cpu.append(cpu)
            out.unlink(missing_ok=True)
            wall, cpu = _process_time(["study", "--spec", str(spec), "--out", str(out),
                                       "--json"])
            study.append(wall)
            study_cpu.append(cpu)
        import pandas as pd

        rows = pd.read_parquet(out)
        assert len(rows) == n and rows["pedal_force_N_at_0_9g"].notna().all()
    t_calc, t_study = statistics.median(calc), statistics.median(study)
    print(f"brakecalc calc (one process):                 {t_calc:7.2f} s (median of {repeats})")
    print(f"brakecalc study, {n:,} static designs:     {t_study:7.2f} s (median of {repeats})"
          f" = {t_study / n * 1e6:.2f} µs per design, all in")
    ratio = t_study / t_calc
    print(f"ratio study / calc:                           {ratio:7.2f}  (target ≤ 3: "
          f"{'met' if ratio <= 3 else 'NOT met'})")
    c_calc, c_study = statistics.median(calc_cpu), statistics.median(study_cpu)
    print(f"CPU time (all threads): calc {c_calc:.2f} s, study {c_study:.2f} s "
          f"(medians); after: {_load()}")
    return {"calc_s": t_calc, "study_s": t_study, "ratio": ratio, "calc_cpu_s": c_calc,
            "study_cpu_s": c_study}


def bench_dynamic(n: int) -> dict:
    from brakecalc.params import default
    from brakecalc.studies import parse_spec, run_study
    from brakecalc.studies.run import default_workers

    warm = parse_spec({**DYNAMIC_SPEC, "samples": 2})
    run_study(warm, default(), workers=1)  # the numba cache loaded, the first call made
    spec = parse_spec({**DYNAMIC_SPEC, "samples": n})
    print(f"before: {_load()}")
    cpu0 = time.process_time()
    result = run_study(spec, default())
    cpu = time.process_time() - cpu0
    assert result.summary()["n_failed"] == 0
    t = result.wall_time_s
    print(f"{n} dynamic runs (8.0 s apply-hold-release), {default_workers()} threads: "
          f"{t:7.2f} s = {t / n * 1e3:.1f} ms per run  (target for 1000 runs ≤ 60 s: "
          f"{'met' if t / n * 1000 <= 60 else 'NOT met'})")
    print(f"CPU time (all threads): {cpu:.1f} s = {cpu / n * 1e3:.1f} ms per run; on "
          f"{default_workers()} otherwise idle cores at least {cpu / default_workers():.1f} s; "
          f"after: {_load()}")
    return {"dynamic_s": t, "per_run_ms": t / n * 1e3, "cpu_s": cpu}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--static-designs", type=int, default=1_000_000)
    ap.add_argument("--dynamic-runs", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--skip-dynamic", action="store_true")
    ap.add_argument("--skip-static", action="store_true")
    args = ap.parse_args(argv)
    out = {}
    if not args.skip_static:
        out.update(bench_static(args.static_designs, args.repeats))
    if not args.skip_dynamic:
        out.update(bench_dynamic(args.dynamic_runs))
    return out


if __name__ == "__main__":
    main()
