#!/usr/bin/env bash
# The project's test command: unit and integration tests, the strict executed book build, then
# checks of the built book in headless Chromium. Fails if any part fails.
#
# pytest and the book build are independent (pytest gets a cache of its own, never the book's), so
# they run side by side on the machine's cores, the browser checks as soon as the book is built;
# each part's exit status is checked and pytest's output is printed whole at the end.  First,
# once, the one measurement both need: the free robot's walk-then-reach table (minutes of
# PyBullet), into the book's cache; pytest's session robot cache starts from its rows (sound
# entries keyed by this checkout's robot code version, copied as if computed:
# replication.core.cache.share_robot_entries).  TEST_SERIAL=1 runs the parts one after another.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup-env.sh
export PYTHONHASHSEED=0 MPLBACKEND=Agg
start=$(date +%s)
cache="${REPLICATION_CACHE:-$PWD/.cache}"
pytest_cmd=(.venv/bin/python -m pytest -m "not browser and not book" -q --durations=12)
# The book build below calls every chapter's report function on the full run; pytest's 2-seed rerun
# of them (tests/test_report.py) would repeat that work (about 5 min): it is skipped here.
export REPLICATION_REPORTS_RUN_BY_BOOK=1

echo "== 0/3 the free robot's walk-then-reach tables, one per declared step length (read by pytest and the book)"
REPLICATION_CACHE="$cache" .venv/bin/python -c '
from replication.core.config import ReplicationConfig, override, plausible_values
from replication.study.experiments import walk_table
for step in plausible_values("body", "step_length_cm"):  # the sensitivity rows and the multiverse need each
    walk_table(override(ReplicationConfig(), **{"body.step_length_cm": step}))'
echo "   (done $(( $(date +%s) - start )) s after the start)"
export REPLICATION_ROBOT_CACHE_FROM="$cache"

browser_cmd=(.venv/bin/python -m pytest -m "book or browser" -q -p no:cacheprovider)  # no .pytest_cache: the pytest run beside it writes there
if [ "${TEST_SERIAL:-0}" = "1" ]; then
  echo "== 1/3 pytest (package, CLI, notebooks' contracts)"
  # The session's robot measurements go on to the book's cache, built next.
  REPLICATION_SHARE_ROBOT_CACHE="$cache" "${pytest_cmd[@]}"
  echo "== 2/3 strict executed book build"
  bash tools/book.sh
  echo "== 3/3 the built book in a real browser"
  bash tools/ensure-chromium.sh
  "${browser_cmd[@]}"
else
  log=$(mktemp "${TMPDIR:-/tmp}/replication-pytest.XXXXXX.log")
  own_cache=$(mktemp -d "${TMPDIR:-/tmp}/replication-pytest-cache.XXXXXX")  # never the book's, being built
  pytest_pid=
  trap '[ -n "$pytest_pid" ] && kill "$pytest_pid" 2>/dev/null; rm -rf "$log" "$own_cache"' EXIT
  echo "== 1/3 pytest (package, CLI, notebooks' contracts), in the background: its output follows the browser checks"
  REPLICATION_CACHE="$own_cache" "${pytest_cmd[@]}" >"$log" 2>&1 &
  pytest_pid=$!
  echo "== 2/3 strict executed book build"
  book_rc=0 browser_rc=0 pytest_rc=0
  bash tools/book.sh || book_rc=$?
  echo "   (book build done $(( $(date +%s) - start )) s after the start)"
  if [ "$book_rc" = 0 ]; then
    echo "== 3/3 the built book in a real browser"
    { bash tools/ensure-chromium.sh && "${browser_cmd[@]}"; } || browser_rc=$?
  else
    echo "== 3/3 the browser checks are skipped: the book build failed (exit status $book_rc)"
  fi
  if [ "$book_rc" = 0 ]; then echo "   (browser checks done $(( $(date +%s) - start )) s after the start)"; fi
  wait "$pytest_pid" || pytest_rc=$?
  pytest_pid=
  echo "== 1/3 pytest's output (exit status $pytest_rc)"
  cat "$log"
  if [ "$book_rc" != 0 ] || [ "$browser_rc" != 0 ] || [ "$pytest_rc" != 0 ]; then
    echo "test.sh: FAILED (exit status: pytest $pytest_rc, book build $book_rc, browser checks $browser_rc)" >&2
    exit 1
  fi
fi
echo "test.sh: all green in $(( $(date +%s) - start )) s"
