#!/usr/bin/env bash
# Create (or refresh) .venv from environment.lock. Idempotent: the venv records the sha256 of
# the lock it was built from and is rebuilt only when the lock changes.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
want=$(sha256sum environment.lock | cut -d' ' -f1)
stamp=.venv/.lock-sha256
if [ -x .venv/bin/python ] && [ "$(cat "$stamp" 2>/dev/null)" = "$want" ]; then
  exit 0
fi
echo "setup-env: installing the locked environment into .venv (lock $want)" >&2
rm -rf .venv
"$PY" -m venv .venv
.venv/bin/python -m pip install --quiet --disable-pip-version-check --require-hashes -r environment.lock >&2
.venv/bin/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e . >&2
echo "$want" > "$stamp"
