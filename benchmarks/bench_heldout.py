"""The held-out suite: the diagnosis (calibrating first) on records it was not tuned on.

Run: ``python benchmarks/bench_heldout.py [--cases NAME,...] [--jsonl results.jsonl]``

Every case of :data:`brakecalc.heldout.CASES` (effects by laws that are not the catalogue's,
base parameters off within and beyond tolerance, sensor offsets, gains and delays, two effects
at once, force- and travel-driven, 100 Hz-2 kHz) is made (:func:`brakecalc.heldout.make_record`)
and diagnosed with ``calibration=True`` from the design car without the case's effect and
its look-alikes; :func:`brakecalc.heldout.score_case` grades it. One JSON line per case is
appended to ``--jsonl`` as it finishes (a long run keeps what it did), and the confusion
matrix (right / in the alternatives / wrong / nothing) and the share of the excess score
removed are printed in Markdown at the end, with each case's row.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

from brakecalc.diagnose import diagnose
from brakecalc.heldout import CASES, make_record, score_case, start_model


def _table(rows: list[dict]) -> str:
    grades = ["right", "alternatives", "wrong", "nothing"]
    effect = [r for r in rows if r["expected"]]
    null = [r for r in rows if not r["expected"]]
    lines = ["| cases | " + " | ".join(grades) + " |", "|---|" + "---|" * len(grades)]
    for label, group in (("effect in the record", effect), ("nothing missing", null),
                         ("all", rows)):
        lines.append(f"| {label} ({len(group)}) | "
                     + " | ".join(str(sum(r["grade"] == g for r in group)) for g in grades)
                     + " |")
    shares = [r["excess_removed"] for r in effect if r["excess_removed"] is not None]
    ok = sum(r["grade"] in ("right", "alternatives") for r in rows)
    lines += ["", f"named right or in the alternatives: {ok}/{len(rows)} "
              f"({ok / max(len(rows), 1):.0%}); nothing added on a record with nothing "
              f"missing: {sum(r['grade'] == 'right' for r in null)}/{len(null)}"]
    if shares:
        lines.append(f"share of the excess score removed (s0 - s1)/(s0 - 1), effect cases: "
                     f"median {statistics.median(shares):.2f}, min {min(shares):.2f}")
    lines += ["", "| case | grade | expected | named | alternatives | score before → after | "
              "calibration findings | s |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['case']} | {r['grade']} | {', '.join(r['expected']) or '-'} | "
                     f"{', '.join(r['named']) or '-'} | {', '.join(r['alternatives']) or '-'} | "
                     f"{r['score_before']:.2f} → {r['score_after']:.2f} | "
                     f"{len(r['findings'])} | {r['wall_time_s']:.0f} |")
    return "\n".join(lines)


def _interleaved(cases: list) -> list:
    """The cases round-robin over their kinds (the first word of the name), so that a run cut
    short has tried every kind."""
    kinds: dict[str, list] = {}
    for case in cases:
        kinds.setdefault(case.name.split("_")[0].split("+")[0], []).append(case)
    out = []
    while any(kinds.values()):
        for queue in kinds.values():
            if queue:
                out.append(queue.pop(0))
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", default=None, help="comma-separated case names")
    parser.add_argument("--jsonl", default=None, help="append one JSON line per case here")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--summary", default=None,
                        help="only print the tables of a --jsonl file written before")
    args = parser.parse_args(argv)
    if args.summary:
        rows = [json.loads(line) for line in Path(args.summary).read_text().splitlines()
                if line.strip()]
        print(_table(rows))
        return 0
    names = set(args.cases.split(",")) if args.cases else None
    rows = []
    for case in _interleaved([c for c in CASES if not names or c.name in names]):
        rig, _ = make_record(case)
        t0 = time.perf_counter()
        try:
            # a travel case is driven as diagnose drives by default: by the travel, by the
            # force where the model cannot follow it
            drive = None if case.drive == "travel" else "force"
            result = diagnose(rig, start_model(case), calibration=True, drive=drive,
                              workers=args.workers)
            row = score_case(case, result)
        except Exception as exc:  # a failure is a result of the suite, not its end
            row = {"case": case.name, "grade": "error", "expected": sorted(case.expected),
                   "named": [], "alternatives": [], "score_before": float("nan"),
                   "score_after": float("nan"), "excess_removed": None, "findings": [],
                   "error": f"{type(exc).__name__}: {exc}"}
        row["wall_time_s"] = time.perf_counter() - t0
        row["n_samples"] = len(rig.data)
        rows.append(row)
        print(f"{case.name}: {row['grade']} ({row['wall_time_s']:.0f} s)", flush=True)
        if args.jsonl:
            with open(args.jsonl, "a", encoding="utf-8") as fh:
                fh.write(json.dumps(row) + "\n")
    print(_table(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
