"""Speed of the dynamic model: an 8 s apply-hold-release at 1 kHz, a run inside a fit, and the
quasi-static evaluation.

Run: ``python benchmarks/bench_dynamic.py [--repeats 7] [--python]``

For the configurations ``full`` and ``no_booster``:

1. ``simulate(params, config, drive)`` end to end (model set-up, integration, result frame),
   and the integration alone (``result.solver.wall_time_s``), with the real-time factor
   (simulated seconds per wall-clock second of the integration);
2. one run inside a fit: a prebuilt :class:`~brakecalc.dynamic.model.Model` (what a fit loop
   keeps between parameter updates is the vector ``model.q``), integration only;
3. ``quasi_static`` along the same drive at 400 points.

The drive is 3 s apply, 2 s hold, 3 s release (full: to 150 N pedal force; no_booster: to
600 N). The first call compiles the numba kernels (cached on disk afterwards); its time is
reported separately. ``--python`` also times the pure-Python fallback once (a subprocess with
BRAKECALC_NO_NUMBA=1). Timings are medians of ``--repeats`` runs of ``time.perf_counter``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

from brakecalc.dynamic import _kernels, build_model, force_ramp, quasi_static, simulate
from brakecalc.params import default

DRIVES = {
    "full": force_ramp(150.0, 50.0, 2.0, rest_s=0.0),
    "no_booster": force_ramp(600.0, 200.0, 2.0, rest_s=0.0),
}


def _median(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), value


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--python", action="store_true", help="also time the pure-Python kernel")
    args = parser.parse_args(argv)
    params = default()
    print(f"numba compiled kernels: {_kernels.HAVE_NUMBA}; cpu count {os.cpu_count()}")
    t0 = time.perf_counter()
    simulate(params, "full", force_ramp(50.0, 500.0, 0.01))
    print(f"first call (compilation or cache load): {time.perf_counter() - t0:.2f} s\n")
    for config, drive in DRIVES.items():
        duration = drive.duration
        end_to_end, result = _median(lambda: simulate(params, config, drive), args.repeats)
        integ = statistics.median(
            simulate(params, config, drive).solver.wall_time_s for _ in range(args.repeats))
        model = build_model(params, config)
        in_fit, _ = _median(lambda: simulate(model, None, drive).solver.wall_time_s, args.repeats)
        qs, qres = _median(lambda: quasi_static(model, None, drive, n_points=400), args.repeats)
        print(f"{config}: {duration:.1f} s apply-hold-release, {len(result.to_frame())} samples "
              f"at 1 kHz, {result.solver.n_steps} steps, {result.solver.n_newton_iterations} "
              f"Newton iterations")
        print(f"  simulate end to end        {end_to_end * 1e3:8.1f} ms")
        print(f"  integration alone          {integ * 1e3:8.1f} ms   real-time factor "
              f"{duration / integ:6.0f}x")
        print(f"  one run inside a fit       {in_fit * 1e3:8.1f} ms   (prebuilt model)")
        print(f"  quasi-static, 400 points   {qs * 1e3:8.1f} ms   "
              f"(integration {qres.solver.wall_time_s * 1e3:.1f} ms)\n")
    if args.python:
        code = ("import time; from brakecalc.dynamic import simulate, force_ramp;"
                "from brakecalc.params import default;"
                "d = force_ramp(150.0, 50.0, 2.0, rest_s=0.0);"
                "r = simulate(default(), 'full', d); print(r.solver.wall_time_s)")
        env = {**os.environ, "BRAKECALC_NO_NUMBA": "1"}
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                             text=True, check=True).stdout.strip()
        print(f"pure-Python fallback, full, 8 s: integration {float(out):.2f} s "
              f"(real-time factor {8.0 / float(out):.1f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
