#!/usr/bin/env bash
# Build the executed book into _build/html (strict: any warning or failing cell fails).
# --draft: cache mode for local drafting only (may show stale results after package changes).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup-env.sh
export PYTHONHASHSEED=0 MPLBACKEND=Agg
if [ "${1:-}" = "--draft" ]; then
  sed 's/execute_notebooks: force/execute_notebooks: cache/' _config.yml > _build_draft_config.yml
  trap 'rm -f _build_draft_config.yml' EXIT
  .venv/bin/jupyter-book build . -n --keep-going --config _build_draft_config.yml
  exit 0
fi
rm -rf _build
.venv/bin/jupyter-book build . -n -W --keep-going
test -f _build/html/index.html
echo "book: open _build/html/index.html"
