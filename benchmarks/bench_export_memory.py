"""Peak memory of writing a long simulation: ``simulate --out`` to .xlsx, .json and .csv.

Run: ``python benchmarks/bench_export_memory.py [--hold 596] [--rate-hz 1000]
[--formats xlsx,json,csv] [--checkout PATH] [--limit-gb 10]``

Each export runs in a fresh process: the simulation (a 150 N force ramp at 100 N/s, held for
``--hold`` seconds, 599.2 s in all by default: about the longest run allowed), then
:func:`brakecalc.cli.commands_dynamic.write_simulation` to a temporary folder. Reported per
format: the peak resident memory after the run (``ru_maxrss``: the run's own need), the peak
after the export, their difference (what the export added), the file's size and the export's
wall time. ``--checkout`` runs another copy of brakecalc (e.g. the main branch's checkout)
with this interpreter, to compare before and after a change (its bytecode and numba caches go
to the system's temporary folder); ``--limit-gb`` caps each process's address space, so that an
export that would take the machine's memory fails instead (reported as such, with any files it
left). ``--rate-hz 100000 --hold 2.7`` is the other large case: 590 000 output samples of a
5.9 s drive.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

CHILD = r"""
import json, os, resource, sys, time
from pathlib import Path
hold, rate_hz, fmt, folder = float(sys.argv[1]), float(sys.argv[2]), sys.argv[3], sys.argv[4]
from brakecalc.cli.commands_dynamic import write_simulation
from brakecalc.dynamic import simulate
from brakecalc.dynamic.inputs import force_ramp
from brakecalc.params import default
params = default()
result = simulate(params, "full", force_ramp(150.0, 100.0, hold), rate_hz=rate_hz)
rows = len(result.to_frame())
run_peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
t0 = time.perf_counter()
path = write_simulation(result, params, Path(folder) / f"run.{fmt}")
seconds = time.perf_counter() - t0
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"rows": rows, "run_peak_kib": run_peak, "export_peak_kib": peak,
                  "seconds": seconds, "bytes": os.path.getsize(path),
                  "left": sorted(os.listdir(folder))}))
"""


def _limit(gigabytes):
    def set_limit():
        import resource

        cap = int(gigabytes * 1024 ** 3)
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
    return set_limit


def run(fmt, hold, rate_hz, checkout, limit_gb):
    env = dict(os.environ)
    if checkout:  # its bytecode and numba caches go to a temporary folder, not into it
        env["PYTHONPATH"] = os.path.abspath(checkout)
        cache = os.path.join(tempfile.gettempdir(), "brakecalc_bench_export_cache")
        env["PYTHONPYCACHEPREFIX"] = cache
        env["NUMBA_CACHE_DIR"] = cache
    with tempfile.TemporaryDirectory() as folder:
        proc = subprocess.run([sys.executable, "-c", CHILD, str(hold), str(rate_hz), fmt, folder],
                              capture_output=True, text=True, env=env,
                              preexec_fn=_limit(limit_gb) if limit_gb else None)
        left = sorted(os.listdir(folder))
    if proc.returncode != 0:
        last = (proc.stderr.strip().splitlines() or ["?"])[-1]
        return {"failed": last[:160], "left": left}
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hold", type=float, default=596.0)
    parser.add_argument("--rate-hz", type=float, default=1000.0)
    parser.add_argument("--formats", default="xlsx,json,csv")
    parser.add_argument("--checkout", default=None, help="a brakecalc checkout to measure instead")
    parser.add_argument("--limit-gb", type=float, default=10.0)
    args = parser.parse_args(argv)
    where = args.checkout or "this checkout"
    print(f"brakecalc of {where}; hold {args.hold:g} s at {args.rate_hz:g} Hz output; "
          f"address space capped at {args.limit_gb:g} GB")
    print(f"{'format':<7}{'rows':>9}{'run peak':>11}{'export peak':>13}{'added':>9}"
          f"{'file':>10}{'time':>9}")
    for fmt in args.formats.split(","):
        r = run(fmt, args.hold, args.rate_hz, args.checkout, args.limit_gb)
        if "failed" in r:
            print(f"{fmt:<7} failed: {r['failed']}; files left behind: {r['left'] or 'none'}")
            continue
        mib = lambda kib: f"{kib / 1024:.0f} MiB"  # noqa: E731
        print(f"{fmt:<7}{r['rows']:>9}{mib(r['run_peak_kib']):>11}{mib(r['export_peak_kib']):>13}"
              f"{mib(r['export_peak_kib'] - r['run_peak_kib']):>9}"
              f"{r['bytes'] / 1024 ** 2:>7.0f} MB{r['seconds']:>8.1f}s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
