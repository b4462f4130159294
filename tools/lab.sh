#!/usr/bin/env bash
# `make lab`: the chapters as notebooks. Installs the optional locked extra (JupyterLab + jupytext,
# environment-lab.lock, hashes checked) into .venv-lab, then opens JupyterLab on book/ -- open a
# chapter with "Open With > Jupytext Notebook". As root (every container) it passes --allow-root;
# without a display (no $DISPLAY / $WAYLAND_DISPLAY, or LAB_HEADLESS=1) --no-browser: open the URL
# it prints. Extra arguments go to `jupyter lab` (e.g. --port=8899). tests/test_lab.py starts it.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
want=$(sha256sum environment-lab.lock | cut -d' ' -f1)
if [ "$(cat .venv-lab/.lock-sha256 2>/dev/null)" != "$want" ]; then
  rm -rf .venv-lab
  "$PY" -m venv .venv-lab
  .venv-lab/bin/python -m pip install --quiet --disable-pip-version-check --require-hashes -r environment-lab.lock
  .venv-lab/bin/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
  echo "$want" > .venv-lab/.lock-sha256
fi
export MPLBACKEND=Agg
args=(--notebook-dir=book)
[ "$(id -u)" = 0 ] && args+=(--allow-root)
if [ "${LAB_HEADLESS:-}" = 1 ] || { [ -z "${DISPLAY:-}" ] && [ -z "${WAYLAND_DISPLAY:-}" ]; }; then
  args+=(--no-browser)
fi
exec .venv-lab/bin/jupyter lab "${args[@]}" "$@"
