"""Responsiveness of the app: a parameter change on Design, a rig upload on Compare (AppTest).

Run: ``python benchmarks/bench_app.py [--repeats 5] [--samples 2000]``

Each figure is the wall time of one ``AppTest.run()`` (and the processor time it took), the
whole page script as Streamlit runs it (every calculation, figure and table of the page, the
server's work; not the browser's drawing), median of ``--repeats`` runs:

1. **Design, parameter change**: the page already shown, a new master-cylinder bore typed and
   *Apply* pressed; each repeat a bore not seen before, so no cache holds its result. Goal
   ≤ 0.5 s.
2. **Compare, rig upload**: the page already shown with the sample record, a new record of
   ``--samples`` rows uploaded (the sample record resampled, a different file each repeat);
   static and dynamic models, aligned on time. Goal ≤ 2 s.

The dynamic model is compiled (or loaded from numba's cache) before the first timed run.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
# this checkout's package and the app's helpers (the pages import them from app/)
sys.path[:0] = [str(ROOT), str(ROOT / "app")]

from streamlit.testing.v1 import AppTest  # noqa: E402

from brakecalc.dynamic import compile as compilation  # noqa: E402
from brakecalc.fileio.rigdata import read_rig_data  # noqa: E402
from brakecalc.synthetic import SAMPLE_RIG_DATA  # noqa: E402

PAGES = ROOT / "app" / "app_pages"
GOALS_S = {"design_parameter_change": 0.5, "compare_rig_upload": 2.0}


#: processor time of each timed run [s] (AppTest runs the page in a thread of this process,
#: so it counts the page's work alone however loaded the machine is)
CPU: dict[str, list[float]] = {}


def timed_run(at: AppTest, name: str = "") -> float:
    t0, c0 = time.perf_counter(), time.process_time()
    at.run()
    elapsed = time.perf_counter() - t0
    CPU.setdefault(name, []).append(time.process_time() - c0)
    if at.exception or at.error:
        raise SystemExit(f"the page failed: {[e.value for e in [*at.exception, *at.error]]}")
    return elapsed


def design_parameter_change(repeats: int) -> list[float]:
    at = AppTest.from_file(str(PAGES / "design.py"), default_timeout=120)
    timed_run(at)
    times = []
    for i in range(repeats):
        bore = next(n for n in at.number_input if n.label == "bore [mm]")
        bore.set_value(21.0 + 0.37 * (i + 1))
        next(b for b in at.button if b.label == "Apply master cylinder values").click()
        times.append(timed_run(at, "design_parameter_change"))
    return times


def rig_csv(samples: int, variant: int) -> bytes:
    """The sample record resampled to ``samples`` rows, a little scaled per variant (a new
    file for every cache)."""
    data = read_rig_data(SAMPLE_RIG_DATA).data
    t = np.linspace(data["time_s"].iloc[0], data["time_s"].iloc[-1], samples)
    columns = {c: np.interp(t, data["time_s"], data[c]) for c in data.columns if c != "time_s"}
    scale = 1.0 + 1e-3 * variant
    lines = [",".join(["time_s", *columns])]
    lines += [",".join([f"{t[k]:.5f}", *(f"{columns[c][k] * scale:.5f}" for c in columns)])
              for k in range(samples)]
    return ("\n".join(lines) + "\n").encode()


def compare_rig_upload(repeats: int, samples: int) -> list[float]:
    at = AppTest.from_file(str(PAGES / "compare.py"), default_timeout=120)
    at.session_state["compare_path"] = str(SAMPLE_RIG_DATA)
    timed_run(at)
    times = []
    for i in range(repeats):
        at.file_uploader(key="rig_upload").set_value(
            (f"rig_{i}.csv", rig_csv(samples, i + 1), "text/csv"))
        times.append(timed_run(at, "compare_rig_upload"))
    return times


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--samples", type=int, default=2000)
    args = parser.parse_args(argv)
    if compilation.compilation_pending():
        compilation.warm_up()
    results = {"design_parameter_change": design_parameter_change(args.repeats),
               "compare_rig_upload": compare_rig_upload(args.repeats, args.samples)}
    for name, times in results.items():
        median = statistics.median(times)
        verdict = "meets" if median <= GOALS_S[name] else "misses"
        cpu = statistics.median(CPU[name])
        print(f"{name:28s} median {median:6.3f} s wall, {cpu:6.3f} s processor (runs "
              f"{', '.join(f'{x:.3f}' for x in times)}); {verdict} the {GOALS_S[name]:g} s goal")
    if os.getloadavg()[0] > os.cpu_count():
        print(f"note: load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores: the wall "
              "times are stretched by other work; the processor times are the page's own")
    return 0


if __name__ == "__main__":
    sys.exit(main())
