"""Speed of the diagnosis: a 2000-sample rig record searched with the whole effect catalogue.

Run: ``python benchmarks/bench_diagnose.py [--repeats 3] [--samples 2000]``

The record is the brake robot's drive (travel ramps to 60 mm at 50 and 100 mm/s, each with a
hold) simulated by the dynamic model with the thesis car, pad running clearance at its
realistic size hidden in it, and sensor noise of 0.1 bar, 0.05 mm and 1 N
(``tests/diagnose_cases.py``), sampled so that it holds about ``--samples`` rows, and
written to an .xlsx rig file. The diagnosis reads the file and starts from the car with
every catalogue effect out of the model (``--start-without all``, the default) or with the
six look-alikes of the hidden one out (``--start-without six``: the low-pressure group pad
clearance, residual air, seal deformation and the hysteresis group seal friction, viscous
damping, booster hysteresis), and searches every catalogue effect not in the model, with the
default number of steps. The goal: ≤ 30 s median on a 2-core machine.

With every effect out, the car's lines are rigid and the 0.05 mm travel noise that the
de-noised input keeps becomes pressure noise: the true parameters themselves score 2.15 on this
record, and so does the diagnosis's final model ("a residual above noise remains").

``--calibrate`` also times :func:`brakecalc.calibrate.calibrate` alone and
``diagnose(calibration=True)`` (what ``brakecalc diagnose`` runs by default) on the same file.

Timings are medians of ``--repeats`` runs of ``time.perf_counter`` around reading the file
and ``diagnose()`` (the numba kernels are compiled or loaded from the cache before the first
timed run). ``--workers 1`` fits the candidates one after the other (default: in parallel
threads, one per core).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from diagnose_cases import LOOK_ALIKES, hidden_truth, rig, robot_drive, start_params  # noqa: E402

from brakecalc import diagnose as D  # noqa: E402
from brakecalc.diagnose import evaluation  # noqa: E402
from brakecalc.effects import CATALOGUE  # noqa: E402
from brakecalc.dynamic import simulate  # noqa: E402
from brakecalc.fileio.rigdata import read_rig_data  # noqa: E402
from brakecalc.fileio.rigtemplate import write_rig_data  # noqa: E402

HIDDEN = "pad_clearance"
STARTS = {"all": tuple(CATALOGUE),
          "six": tuple(dict.fromkeys(LOOK_ALIKES["pad_clearance"] + LOOK_ALIKES["seal_friction"]))}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--samples", type=int, default=2000)
    parser.add_argument("--start-without", choices=list(STARTS), default="all")
    parser.add_argument("--calibrate", action="store_true",
                        help="also time calibrate alone and diagnose(calibration=True), as "
                             "`brakecalc diagnose` runs by default")
    parser.add_argument("--workers", type=int, default=None,
                        help="threads fitting candidates (default: diagnose's, the cores)")
    args = parser.parse_args(argv)
    start_without = STARTS[args.start_without]

    # to 60 mm: with every effect out the lines are rigid, and 70 mm would need > 2500 N
    drive = robot_drive(peak_mm=60.0)
    rate_hz = (args.samples - 1) / drive.duration
    truth = hidden_truth((HIDDEN,), off=start_without)
    record = rig(truth, rate_hz=rate_hz, seed=11, drive=drive)
    start = start_params(start_without)
    simulate(start, "full", drive, rate_hz=100.0)      # compile / load the kernels
    with tempfile.TemporaryDirectory() as folder:
        path = write_rig_data(record.data, Path(folder) / "rig.xlsx")
        print(f"cpu count {os.cpu_count()}, workers {args.workers or evaluation.default_workers()}; rig file of {len(record.data)} samples at "
              f"{rate_hz:.0f} Hz; hidden {HIDDEN}; start without {', '.join(start_without)}")
        times, result = [], None
        for i in range(args.repeats):
            t0 = time.perf_counter()
            result = D.diagnose(read_rig_data(path), start, workers=args.workers)
            times.append(time.perf_counter() - t0)
            print(f"  run {i + 1}: {times[-1]:.1f} s, {result.n_evaluations} model "
                  f"evaluations, found {result.found or 'nothing'}")
        print(f"diagnosis median {statistics.median(times):.1f} s over {args.repeats} runs "
              f"(min {min(times):.1f} s, max {max(times):.1f} s); goal ≤ 30 s")
        print(f"verdict: {result.verdict}")
        if args.calibrate:
            from brakecalc.calibrate import calibrate

            for label, job in (
                    ("calibrate", lambda: calibrate(read_rig_data(path), start,
                                                    workers=args.workers)),
                    ("calibrate + diagnose", lambda: D.diagnose(
                        read_rig_data(path), start, workers=args.workers, calibration=True))):
                times = []
                for i in range(args.repeats):
                    t0 = time.perf_counter()
                    out = job()
                    times.append(time.perf_counter() - t0)
                    print(f"  {label} run {i + 1}: {times[-1]:.1f} s, {out.n_evaluations} "
                          "model evaluations")
                print(f"{label} median {statistics.median(times):.1f} s over {args.repeats} "
                      f"runs (min {min(times):.1f} s, max {max(times):.1f} s); goal ≤ 30 s")
            print(f"verdict: {out.verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
