#!/usr/bin/env bash
# Runs the dashboard's browser test after installing what it needs (only what is
# missing). Usage: tests/web/run_dashboard_test.sh [--bin-dir DIR] [--out DIR]
set -euo pipefail
repo="$(cd "$(dirname "$0")/../.." && pwd)"
"$repo/scripts/web-setup.sh" --browser
exec node "$repo/tests/web/dashboard.test.mjs" "$@"
