"""Start-up time of the ``brakecalc`` command against a bare ``import click``.

Run: ``python benchmarks/bench_startup.py [--repeats 15]``

Each of these runs in a new interpreter of the same Python (the one running this script), as
many times as ``--repeats``, interleaved so that a change in the machine's load falls on all
three alike:

1. ``python -c "import click"`` — what any click command pays;
2. ``brakecalc --help`` — the command group and its help, no sub-command loaded;
3. ``brakecalc calc`` — the static calculation of the default vehicle, printed.

Printed are the medians of wall-clock time and the ratios to ``import click``; the goal for
``--help`` is at most 3×. ``brakecalc`` is the console script next to that Python (as in
``.venv/bin``), else ``python -m brakecalc``.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

SCRIPT = Path(sys.executable).with_name("brakecalc")
BRAKECALC = [str(SCRIPT)] if SCRIPT.is_file() else [sys.executable, "-m", "brakecalc"]
RUNS = {
    "import click": [sys.executable, "-c", "import click"],
    "brakecalc --help": [*BRAKECALC, "--help"],
    "brakecalc calc": [*BRAKECALC, "calc"],
}


def _wall_time(command: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args(argv)
    for command in RUNS.values():  # the first run of each fills the OS's file cache
        _wall_time(command)
    times: dict[str, list[float]] = {name: [] for name in RUNS}
    for _ in range(args.repeats):
        for name, command in RUNS.items():
            times[name].append(_wall_time(command))
    medians = {name: statistics.median(values) for name, values in times.items()}
    base = medians["import click"]
    print(f"medians of {args.repeats} runs; {' '.join(BRAKECALC)}")
    for name, median in medians.items():
        print(f"  {name:<18} {median * 1e3:7.0f} ms   {median / base:5.1f}× import click")
    return 0


if __name__ == "__main__":
    sys.exit(main())
