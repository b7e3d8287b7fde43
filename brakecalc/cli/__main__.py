"""``python -m brakecalc.cli``: the brakecalc command."""

import sys

from brakecalc.cli import main

sys.exit(main())
