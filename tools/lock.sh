#!/usr/bin/env bash
# Regenerate environment.lock from requirements.in (needs uv from PyPI; ~1 s).
set -euo pipefail
cd "$(dirname "$0")/.."
command -v uv >/dev/null 2>&1 || python3 -m pip install --quiet uv
uv pip compile --quiet --generate-hashes --python-version 3.11.7 -o environment.lock requirements.in
