#!/usr/bin/env bash
# Regenerates tests/server/data/heartbeats_v6.db: a database written by a server of
# schema 6 from before heartbeats were held in memory (its heartbeats are `heartbeat`
# events), killed with SIGKILL while two jobs are running, for
# tests/server/held_lease_migration_test.cpp. Build that server first (main at 9b84e9c:
# cmake ... --target shearflow-server), then:
#   scripts/make-heartbeat-fixture.sh /work/main/build/bin
# small_sweep of tests/server/server_test_support.hpp (4 jobs); job 1 leased by old-a
# and heartbeated (step 50); job 2 leased by old-b, heartbeated (25), released, leased
# again by old-c (attempt 2) and heartbeated (75); 600 s leases. Needs curl, python3, sqlite3.
set -euo pipefail
BIN=${1:?usage: make-heartbeat-fixture.sh BIN_DIR (of a server writing heartbeat events)}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
WORK=$(mktemp -d)
trap 'kill -9 "$SERVER_PID" 2>/dev/null || true; rm -rf "$WORK"' EXIT
export SHEARFLOW_ADMIN_TOKEN=fixture-admin SHEARFLOW_WORKER_TOKEN=fixture-worker

"$BIN/shearflow-server" --db "$WORK/old.db" --listen 127.0.0.1:0 --lease-seconds 600 \
  > "$WORK/server.log" 2>&1 &
SERVER_PID=$!
URL=""
for _ in $(seq 100); do
  URL=$(sed -n 's/^listening on \(http:[^ ]*\).*/\1/p' "$WORK/server.log" | head -n 1)
  [ -n "$URL" ] && break
  sleep 0.1
done
[ -n "$URL" ] || { cat "$WORK/server.log" >&2; exit 1; }

admin() { curl -sf -H "Authorization: Bearer $SHEARFLOW_ADMIN_TOKEN" -d "$2" "$URL$1"; }
worker() { curl -sf -H "Authorization: Bearer $SHEARFLOW_WORKER_TOKEN" -d "$2" "$URL$1"; }
job_of() { python3 -c 'import json, sys; print(json.load(sys.stdin)["job_id"])'; }

admin /api/v1/sweeps '{"name": "heartbeats", "base": {"phi": 0.85, "L_y": 8.0, "aspect": 1.0,
  "bin_height": 2.0, "t_end": 1.0, "sample_interval": 0.25}, "grid": {"u": [0.1, 0.2]},
  "seeds": 2}' > /dev/null
first=$(worker /api/v1/leases '{"worker": "old-a"}' | job_of)
worker "/api/v1/jobs/$first/heartbeat" '{"attempt": 1, "step": 50, "time": 0.5}' > /dev/null
second=$(worker /api/v1/leases '{"worker": "old-b"}' | job_of)
worker "/api/v1/jobs/$second/heartbeat" '{"attempt": 1, "step": 25, "time": 0.25}' > /dev/null
worker "/api/v1/jobs/$second/release" '{"attempt": 1}' > /dev/null
again=$(worker /api/v1/leases '{"worker": "old-c"}' | job_of)
[ "$again" = "$second" ] || { echo "expected $second leased again, got $again" >&2; exit 1; }
worker "/api/v1/jobs/$second/heartbeat" '{"attempt": 2, "step": 75, "time": 0.75}' > /dev/null
kill -9 "$SERVER_PID"
wait "$SERVER_PID" 2>/dev/null || true
# One small self-contained file (4 KiB pages, no WAL) for the repository.
sqlite3 "$WORK/old.db" "PRAGMA journal_mode=DELETE; PRAGMA page_size=4096; VACUUM;" > /dev/null
cp "$WORK/old.db" "$ROOT/tests/server/data/heartbeats_v6.db"
echo "wrote tests/server/data/heartbeats_v6.db (jobs $first, $second running)"
