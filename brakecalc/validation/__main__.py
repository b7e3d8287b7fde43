"""``python -m brakecalc.validation [--study S ...] [--id ID ...] [--json]``: run the thesis
suite and print one line per row, then the counts."""

from __future__ import annotations

import argparse
import json
import sys

import pandas as pd

from brakecalc.errors import BrakecalcError
from brakecalc.validation import load_suite, run

COLUMNS = ["id", "source", "model", "value", "unit", "model_value", "deviation_percent",
           "within_band", "trend", "trend_model", "flag", "status"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m brakecalc.validation",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--study", action="append", help="only this study (repeatable)")
    parser.add_argument("--id", action="append", help="only this row (repeatable)")
    parser.add_argument("--suite", help="another suite CSV")
    parser.add_argument("--json", action="store_true", help="print the JSON document")
    args = parser.parse_args(argv)
    try:
        result = run(load_suite(args.suite), ids=args.id, studies=args.study)
    except BrakecalcError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(result.to_dict(), indent=1, ensure_ascii=False))
        return 0
    frame = result.to_frame()[COLUMNS]
    with pd.option_context("display.max_rows", None, "display.width", 250,
                           "display.max_colwidth", 40, "display.float_format", "{:.4g}".format):
        print(frame.to_string(index=False))
    print(json.dumps(result.summary(), indent=1, ensure_ascii=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
