"""``python -m brakecalc.validation [options]``: the same as ``brakecalc validate [options]``
(run the thesis suite, print the table and the counts; ``--json``, ``--markdown``, ``--out``,
``--study``, ``--kind``, ``--id``, ``--suite``, ``--workers``)."""

from __future__ import annotations

import sys

from brakecalc.cli import main as cli_main


def main(argv: list[str] | None = None) -> int:
    return cli_main(["validate", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    sys.exit(main())
