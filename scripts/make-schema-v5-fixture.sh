#!/usr/bin/env bash
# Regenerates tests/server/data/schema_v5.db: a database written by the server of schema
# version 5 (the last whose samples_stored events carry their samples inline), for
# tests/server/schema_v5_migration_test.cpp. Build that server first, e.g. from the
# commit before schema/0006 (git worktree add /tmp/v5 63fa3ff; cmake ... --target
# shearflow shearflow-server shearflow-worker), then:
#   scripts/make-schema-v5-fixture.sh /tmp/v5/build/bin
# It runs the sweep of tests/server/server_test_support.hpp (small_sweep: 4 jobs of 4
# samples), a real worker to completion, then extends the sweep to t_end = 1.5 (event
# job_extended) and runs the worker again; a few seconds on one core.
set -euo pipefail
BIN=${1:?usage: make-schema-v5-fixture.sh BIN_DIR (of a schema-5 build)}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
WORK=$(mktemp -d)
trap 'kill "$SERVER_PID" 2>/dev/null || true; rm -rf "$WORK"' EXIT
export SHEARFLOW_ADMIN_TOKEN=fixture-admin SHEARFLOW_WORKER_TOKEN=fixture-worker

"$BIN/shearflow-server" --db "$WORK/v5.db" --listen 127.0.0.1:0 > "$WORK/server.log" 2>&1 &
SERVER_PID=$!
URL=""
for _ in $(seq 100); do
  URL=$(sed -n 's/^listening on \(http:[^ ]*\).*/\1/p' "$WORK/server.log" | head -n 1)
  [ -n "$URL" ] && break
  sleep 0.1
done
[ -n "$URL" ] || { cat "$WORK/server.log" >&2; exit 1; }

sweep() {
  cat > "$WORK/sweep.json" <<JSON
{"name": "small", "base": {"phi": 0.85, "L_y": 8.0, "aspect": 1.0, "bin_height": 2.0,
 "t_end": $1, "sample_interval": 0.25}, "grid": {"u": [0.1, 0.2]}, "seeds": 2}
JSON
  "$BIN/shearflow" submit --server "$URL" "$WORK/sweep.json"
  nice -n 15 "$BIN/shearflow-worker" --server "$URL" --spool "$WORK/spool" --name fixture \
    --checkpoint-interval 0.01 --upload-interval 0.01 --exit-when-idle 2 >> "$WORK/worker.log" 2>&1 \
    || { cat "$WORK/worker.log" >&2; exit 1; }
}
sweep 1.0
sweep 1.5

kill -TERM "$SERVER_PID"
wait "$SERVER_PID" || true
sqlite3 "$WORK/v5.db" "PRAGMA wal_checkpoint(TRUNCATE); PRAGMA journal_mode = DELETE; VACUUM;" > /dev/null
[ "$(sqlite3 "$WORK/v5.db" "PRAGMA user_version")" = 5 ] || { echo "not a schema-5 server" >&2; exit 1; }
cp "$WORK/v5.db" "$ROOT/tests/server/data/schema_v5.db"
echo "wrote tests/server/data/schema_v5.db: $(sqlite3 "$WORK/v5.db" \
  "SELECT COUNT(*) || ' events, ' || (SELECT COUNT(*) FROM samples) || ' samples' FROM events")"
