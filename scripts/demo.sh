#!/usr/bin/env bash
# The main job: a shearflow server on the embedded SQLite file demo/shearflow.db, two
# workers, the demo sweep (examples/demo-sweep.json) submitted and followed until it
# is done; the server is left running and its URL printed.
# Usage: scripts/demo.sh [SWEEP.json]
#   BUILD_DIR             build directory (default: build)
#   SHEARFLOW_PORT        loopback port (default 8080; a free one if 8080 is taken)
#   SHEARFLOW_SKIP_SETUP  1: do not install packages or build, use BUILD_DIR/bin as is
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD_DIR=${BUILD_DIR:-build}
SWEEP=${1:-examples/demo-sweep.json}
DEMO_DIR=$ROOT/demo
BIN=$ROOT/$BUILD_DIR/bin
[ "${BUILD_DIR#/}" != "$BUILD_DIR" ] && BIN=$BUILD_DIR/bin

if [ "${SHEARFLOW_SKIP_SETUP:-0}" != 1 ]; then
  # Only the three programs the demo runs; scripts/test.sh builds the tests.
  SHEARFLOW_TARGETS="shearflow shearflow-server shearflow-worker" scripts/setup.sh "$BUILD_DIR"
fi
for program in shearflow shearflow-server shearflow-worker; do
  [ -x "$BIN/$program" ] || { echo "demo: $BIN/$program is missing; build first" >&2; exit 1; }
done

mkdir -p "$DEMO_DIR"
chmod 700 "$DEMO_DIR"

# A demo server left from an earlier run is stopped first (its database is kept).
if [ -f "$DEMO_DIR/server.pid" ] && kill -0 "$(cat "$DEMO_DIR/server.pid")" 2>/dev/null; then
  echo "demo: stopping the earlier demo server (pid $(cat "$DEMO_DIR/server.pid"))"
  kill "$(cat "$DEMO_DIR/server.pid")"
  for _ in $(seq 50); do kill -0 "$(cat "$DEMO_DIR/server.pid")" 2>/dev/null || break; sleep 0.1; done
fi

# Tokens: generated once, kept in files only the owner can read.
new_token() { head -c 24 /dev/urandom | od -An -tx1 | tr -d ' \n'; }
for scope in admin worker; do
  if [ ! -s "$DEMO_DIR/$scope.token" ]; then
    (umask 077; new_token > "$DEMO_DIR/$scope.token")
  fi
done
export SHEARFLOW_ADMIN_TOKEN SHEARFLOW_WORKER_TOKEN
SHEARFLOW_ADMIN_TOKEN=$(cat "$DEMO_DIR/admin.token")
SHEARFLOW_WORKER_TOKEN=$(cat "$DEMO_DIR/worker.token")

port_in_use() { (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
PORT=${SHEARFLOW_PORT:-8080}
if port_in_use "$PORT"; then
  echo "demo: port $PORT is taken; the server picks a free one"
  PORT=0
fi

# The dashboard's static files, when the tree has them.
WEB_FLAGS=()
for web_root in "$ROOT/web/public" "$ROOT/web"; do
  if [ -f "$web_root/index.html" ]; then WEB_FLAGS=(--web-root "$web_root"); break; fi
done
: > "$DEMO_DIR/server.log"
setsid "$BIN/shearflow-server" --db "$DEMO_DIR/shearflow.db" --listen "127.0.0.1:$PORT" \
  --admin-token-file "$DEMO_DIR/admin.token" --worker-token-file "$DEMO_DIR/worker.token" \
  "${WEB_FLAGS[@]}" >> "$DEMO_DIR/server.log" 2>&1 < /dev/null &
SERVER_PID=$!
echo "$SERVER_PID" > "$DEMO_DIR/server.pid"

URL=""
for _ in $(seq 100); do
  URL=$(sed -n 's/^listening on \(http:[^ ]*\).*/\1/p' "$DEMO_DIR/server.log" | head -n 1)
  [ -n "$URL" ] && break
  kill -0 "$SERVER_PID" 2>/dev/null || { cat "$DEMO_DIR/server.log" >&2; exit 1; }
  sleep 0.1
done
[ -n "$URL" ] || { echo "demo: the server did not start" >&2; cat "$DEMO_DIR/server.log" >&2; exit 1; }
export SHEARFLOW_SERVER=$URL
echo "demo: server $URL (pid $SERVER_PID), database $DEMO_DIR/shearflow.db"
echo "demo: dashboard $URL/  (paste the admin token from $DEMO_DIR/admin.token into the page to submit)"

WORKER_PIDS=()
stop_workers() {
  # SIGTERM: each worker checkpoints its job, releases the lease and exits.
  for pid in "${WORKER_PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${WORKER_PIDS[@]}"; do wait "$pid" 2>/dev/null || true; done
  WORKER_PIDS=()
}
on_interrupt() {
  echo; echo "demo: interrupted; stopping the workers (the server keeps running at $URL)"
  stop_workers
  exit 130
}
trap on_interrupt INT TERM

for n in 1 2; do
  "$BIN/shearflow-worker" --server "$URL" --spool "$DEMO_DIR/spool-$n" --name "demo-worker-$n" \
    --checkpoint-interval 20 >> "$DEMO_DIR/worker-$n.log" 2>&1 < /dev/null &
  WORKER_PIDS+=($!)
done
echo "demo: workers ${WORKER_PIDS[*]} (logs in $DEMO_DIR/worker-*.log)"

"$BIN/shearflow" submit --server "$URL" "$SWEEP"

# Follow the whole server's queue until nothing is queued or running.
while true; do
  STATUS=$("$BIN/shearflow" status --server "$URL")
  if [ -t 1 ]; then clear; else echo "---"; fi
  echo "$STATUS"
  echo
  tail -n 1 "$DEMO_DIR/worker-1.log" "$DEMO_DIR/worker-2.log" 2>/dev/null | grep -v '^$' || true
  echo
  echo "t_l(u) of the demo sweep so far (phi = 0.90, L_y = 20; fills in as seeds finish):"
  "$BIN/shearflow" table tl --server "$URL" --phi 0.9 --L_y 20 --aspect 1 2>&1 || true
  line=$(echo "$STATUS" | head -n 1)
  queued=$(echo "$line" | sed -n 's/.* \([0-9][0-9]*\) queued.*/\1/p')
  running=$(echo "$line" | sed -n 's/.* \([0-9][0-9]*\) running.*/\1/p')
  if [ "${queued:-1}" = 0 ] && [ "${running:-1}" = 0 ]; then break; fi
  sleep 3
done
stop_workers
trap - INT TERM

echo
"$BIN/shearflow" jobs --server "$URL"
echo
echo "t_l(u), final:"
"$BIN/shearflow" table tl --server "$URL" --phi 0.9 --L_y 20 --aspect 1 || true
echo
echo "demo: done. The server keeps running at $URL (pid $SERVER_PID)."
echo "  dashboard and API:  $URL/   $URL/api/v1/status"
echo "  admin token:        $DEMO_DIR/admin.token"
echo "  stop it:            kill \$(cat $DEMO_DIR/server.pid)"
