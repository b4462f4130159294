#!/usr/bin/env bash
# Headless Chromium for the browser checks, from Debian's packages (installed if missing).
set -euo pipefail
if command -v chromium >/dev/null 2>&1; then exit 0; fi
if [ "$(id -u)" = "0" ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >/dev/null
  apt-get install -y -qq --no-install-recommends chromium >/dev/null
else
  sudo -n apt-get update -qq && sudo -n apt-get install -y -qq --no-install-recommends chromium
fi
command -v chromium
