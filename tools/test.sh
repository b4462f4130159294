#!/usr/bin/env bash
# The project's test command: unit and integration tests, the strict executed book build, then
# checks of the built book in headless Chromium. Fails if any part fails.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup-env.sh
export PYTHONHASHSEED=0 MPLBACKEND=Agg
start=$(date +%s)
echo "== 1/3 pytest (package, CLI, notebooks' contracts)"
.venv/bin/python -m pytest -m "not browser and not book" -q --durations=12
echo "== 2/3 strict executed book build"
bash tools/book.sh
echo "== 3/3 the built book in a real browser"
bash tools/ensure-chromium.sh
.venv/bin/python -m pytest -m "book or browser" -q
echo "test.sh: all green in $(( $(date +%s) - start )) s"
