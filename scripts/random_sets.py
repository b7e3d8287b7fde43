"""Random in-range parameter sets: how often the static, quasi-static and dynamic models disagree.

Draws ``--n`` sets with ``--seed`` (brakecalc.random_sets.draw: every field uniform in its
allowed range, a group its rules refuse drawn again), runs the three models on a 500 N force
ramp at 50 N/s with friction, damping and the booster's valve dead band out
(brakecalc.random_sets.compare) and prints, per set, the primary pressure of each at 100-500 N
pedal force and whether they agree (AGREEMENT below), then the rates. With ``--variants`` a
disagreeing set is run again with the line restrictions at 0 and the booster's valves fast
(a dynamic model that then agrees was only slower than the ramp), which classifies it.

    .venv/bin/python scripts/random_sets.py --seed 2 --n 60 [--variants] [--csv out.csv]
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter

import numpy as np

from brakecalc.fileio.excel import atomic_write_text
from brakecalc.random_sets import agree, compare, draw

#: the dynamic model's own rate effects switched off: no line lag, valves that fill at once
FAST = {"lines.front_restriction": 0.0, "lines.rear_restriction": 0.0,
        "booster.fill_time_constant": 0.001, "booster.exhaust_time_constant": 0.001,
        "booster.valve_opening_stroke": 0.01}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=2)
    ap.add_argument("--n", type=int, default=60)
    ap.add_argument("--variants", action="store_true")
    ap.add_argument("--csv", help="write one row per set and model here")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    refused: Counter = Counter()
    verdicts: Counter = Counter()
    lines = ["set,model,error," + ",".join(f"p_{int(F)}N_bar" for F in (100, 200, 300, 400, 500))]
    t0 = time.perf_counter()
    for i in range(args.n):
        params, ref = draw(rng)
        refused += ref
        r = compare(params)
        verdict = agree(r)
        if verdict != "agree" and args.variants:
            fast = agree(compare(params.with_values(FAST)))
            verdict += f" (fast dynamics: {fast})"
        verdicts[verdict] += 1
        print(f"{i:3d} {verdict:40s} S {np.round(r['static_bar'], 2)} "
              f"Q {np.round(r['quasi_static_bar'], 2)} D {np.round(r['dynamic_bar'], 2)}"
              + "".join(f"\n      {k}: {v[:160]}" for k, v in r["errors"].items()), flush=True)
        for model in ("static_bar", "quasi_static_bar", "dynamic_bar"):
            err = r["errors"].get(model, "").replace(",", ";")
            lines.append(f"{i},{model},{err}," + ",".join(f"{v:.6g}" for v in r[model]))
    print(f"\n{args.n} sets, seed {args.seed}, {time.perf_counter() - t0:.0f} s")
    for verdict, count in verdicts.most_common():
        print(f"  {count:3d} ({100 * count / args.n:4.1f} %) {verdict}")
    print("groups refused by their rules and drawn again:", dict(refused))
    if args.csv:
        atomic_write_text(args.csv, "\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
