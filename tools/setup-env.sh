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
# This machine's pip config names local wheel folders that may not exist: drop those notices.
quiet() { "$@" 2> >(grep -v "is ignored: it is neither a file nor a directory" >&2); }
quiet .venv/bin/python -m pip install --quiet --disable-pip-version-check --require-hashes -r environment.lock >&2
quiet .venv/bin/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e . >&2
echo "$want" > "$stamp"
