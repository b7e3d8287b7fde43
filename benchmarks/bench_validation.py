"""The validation suite's pass counts and wall time: the figures issue-level goals are read from.

Run: ``python benchmarks/bench_validation.py [--workers 1 2] [--repeats 3]``

Runs the whole thesis suite (:func:`brakecalc.validation.run`) once per repeat for each number
of worker threads, after one small run that loads (or compiles) the dynamic model's kernels,
and prints the median wall time per worker count and the counts: measured rows within ±10 %,
trends right and wrong, the changes reaching 70 % of the thesis's per kind, and the studies the
models cannot express. The counts are the same for every worker count (checked here).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from brakecalc.validation import counts, run


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, nargs="+", default=[1, os.cpu_count() or 1])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    run(ids=["rig_threshold_25N"], workers=1)
    print(f"cpu count {os.cpu_count()}; first run (kernel load or compilation) "
          f"{time.perf_counter() - t0:.2f} s")
    results = {}
    for workers in dict.fromkeys(args.workers):
        times = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            result = run(workers=workers)
            times.append(time.perf_counter() - t0)
        results[workers] = result
        print(f"whole suite, {workers} worker(s): median {statistics.median(times):.2f} s "
              f"(min {min(times):.2f}, max {max(times):.2f}, {args.repeats} runs)")
    tables = [counts.kind_table(r).to_dict(orient="records") for r in results.values()]
    if any(t != tables[0] for t in tables):
        raise SystemExit("the counts differ between worker counts: a fault in the runner")
    result = next(iter(results.values()))
    print()
    print(counts.headline(result))
    print()
    print(counts.formatted(counts.kind_table(result), "kind").to_string(index=False))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
