#!/usr/bin/env bash
# Set up (scripts/setup.sh) and run the whole test suite, the browser test included.
# The browser test needs Debian's chromium (apt-get install chromium); without it the test
# is skipped locally and fails in CI (CI=true).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec .venv/bin/python -m pytest "$@"
