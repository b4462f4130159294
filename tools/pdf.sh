#!/usr/bin/env bash
# The book as one PDF (offline): the strict executed build as a single HTML page, printed by
# headless Chromium. Not part of CI (it executes the book a second time); its conversion step is
# tested on a throw-away mini-book (tests/test_book_build.py, browser stage).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup-env.sh
bash tools/ensure-chromium.sh >/dev/null
export PYTHONHASHSEED=0 MPLBACKEND=Agg
rm -rf _build/singlehtml
.venv/bin/jupyter-book build . --builder singlehtml -n -W --keep-going
.venv/bin/python -m replication.publish.pdf _build/singlehtml _build/pdf/reachable-by-walking.pdf
