#!/usr/bin/env bash
# The project's test command: unit and integration tests, the strict executed book build, then
# checks of the built book in headless Chromium. Fails if any part fails.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup-env.sh
export PYTHONHASHSEED=0 MPLBACKEND=Agg
start=$(date +%s)
echo "== 1/3 pytest (package, CLI, notebooks' contracts)"
# The tests' robot measurements (keyed by the robot's code version) go on to the book's cache.
REPLICATION_SHARE_ROBOT_CACHE="${REPLICATION_CACHE:-$PWD/.cache}" .venv/bin/python -m pytest -m "not browser and not book" -q --durations=12
echo "== 2/3 strict executed book build"
bash tools/book.sh
echo "== 3/3 the built book in a real browser"
bash tools/ensure-chromium.sh
.venv/bin/python -m pytest -m "book or browser" -q
echo "test.sh: all green in $(( $(date +%s) - start )) s"
