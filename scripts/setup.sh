#!/usr/bin/env bash
# Create .venv (if missing), install brakecalc with its test and speed extras into it, and
# compile the dynamic model's numba kernels once.
# The install is skipped while .venv/.brakecalc-installed holds the hash of pyproject.toml and
# of this script, written after the last install that succeeded from this checkout; change
# either (or delete .venv) and the next run installs again.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON="${PYTHON:-python3}"
STAMP=.venv/.brakecalc-installed
if [ ! -x .venv/bin/python ]; then
    rm -f "$STAMP"
    "$PYTHON" -m venv .venv
fi
wanted="$(.venv/bin/python - <<'EOF'
import hashlib, pathlib
digest = hashlib.sha256()
for name in ("pyproject.toml", "scripts/setup.sh"):
    digest.update(pathlib.Path(name).read_bytes())
print(digest.hexdigest(), pathlib.Path.cwd())
EOF
)"
if [ "$(cat "$STAMP" 2>/dev/null)" != "$wanted" ]; then
    .venv/bin/python -m pip install --quiet --upgrade pip
    .venv/bin/python -m pip install --quiet -e ".[test,fast]"
    echo "$wanted" > "$STAMP"
fi
.venv/bin/python -m brakecalc.dynamic.compile
