#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test: the quick ones first, then
# those labelled slow (skip them with SHEARFLOW_SKIP_SLOW=1).
# Usage: scripts/test.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${1:-${BUILD_DIR:-build}}
scripts/setup.sh "$BUILD_DIR"
cd "$BUILD_DIR"
ctest --output-on-failure -LE slow -j2 --timeout 600
if [ "${SHEARFLOW_SKIP_SLOW:-0}" != 1 ]; then
  ctest --output-on-failure -L slow --timeout 1200
fi
