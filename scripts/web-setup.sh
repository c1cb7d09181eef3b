#!/usr/bin/env bash
# Installs what the dashboard needs, only what is missing: Node.js and npm (Debian's,
# used at setup and test time only: the page itself is static files), then web/'s npm
# packages with `npm ci`, whose postinstall copies uPlot into web/public/vendor/, the
# folder that `shearflow-server --web-root web/public` serves. With --browser it also
# installs Debian's chromium for the browser test (tests/web); never a downloaded one.
# Usage: scripts/web-setup.sh [--browser]   (run as root or with sudo)
set -euo pipefail
cd "$(dirname "$0")/.."

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
missing=()
command -v node >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)
if [ "${1:-}" = "--browser" ] && [ ! -x /usr/bin/chromium ]; then missing+=(chromium); fi
if [ ${#missing[@]} -gt 0 ]; then
  echo "web-setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}"
fi

# npm ci again only when package-lock.json changed since the last install.
if [ ! -f web/node_modules/.package-lock.json ] || [ web/package-lock.json -nt web/node_modules/.package-lock.json ] ||
   [ ! -f web/public/vendor/uPlot.iife.min.js ]; then
  (cd web && npm ci --no-audit --no-fund)
fi
echo "web-setup: dashboard files in web/public (serve them with shearflow-server --web-root web/public)"
