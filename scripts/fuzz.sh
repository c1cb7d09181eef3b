#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) and runs each for a bounded
# time. A crash leaves its input in BUILD_DIR/fuzz-artifacts/ and fails the script.
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET] [BUILD_DIR]   (defaults: 60, build-fuzz)
# Needs the Debian packages clang and libclang-rt-14-dev (libFuzzer's runtime).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-${FUZZ_SECONDS:-60}}
BUILD_DIR=${2:-build-fuzz}
JOBS=${FUZZ_BUILD_JOBS:-2}

command -v clang++ >/dev/null || { echo "fuzz: clang++ not found (apt-get install clang libclang-rt-14-dev)"; exit 1; }
SANITIZERS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g"
# Only the core, its JSON layer and the fuzz targets are built; the service is off
# (the sweep expansion is compiled into its target directly).
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_FLAGS="$SANITIZERS" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DSHEARFLOW_SERVICE=OFF -DSHEARFLOW_FUZZ=ON >/dev/null
cmake --build "$BUILD_DIR" -j"$JOBS" --target fuzz_spec_json fuzz_checkpoint fuzz_sample_upload make_checkpoint_seed

BIN="$BUILD_DIR/bin"
WORK="$BUILD_DIR/fuzz-work"
ARTIFACTS="$BUILD_DIR/fuzz-artifacts"
mkdir -p "$WORK/spec" "$WORK/checkpoint" "$WORK/sample_upload" "$ARTIFACTS"
cp tests/fuzz/corpus/spec/* "$WORK/spec/"
cp tests/fuzz/corpus/sample_upload/* "$WORK/sample_upload/"
ls "$WORK/checkpoint" | grep -q . || "$BIN/make_checkpoint_seed" "$WORK/checkpoint"

status=0
run() {  # target corpus extra-flags...
  local target=$1 corpus=$2
  shift 2
  echo "fuzz: $target for ${SECONDS_PER_TARGET}s"
  if ! "$BIN/$target" "$corpus" -max_total_time="$SECONDS_PER_TARGET" -timeout=10 \
      -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$ARTIFACTS/$target-" "$@" \
      >"$WORK/$target.log" 2>&1; then
    echo "fuzz: $target FAILED; see $WORK/$target.log and $ARTIFACTS/"
    grep -m5 -E "ERROR|SUMMARY|runtime error" "$WORK/$target.log" || tail -20 "$WORK/$target.log"
    status=1
  fi
  grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb" "$WORK/$target.log" | sed "s/^/fuzz: $target /" || true
}
run fuzz_spec_json "$WORK/spec" -dict=tests/fuzz/spec.dict -max_len=4096
run fuzz_checkpoint "$WORK/checkpoint" -max_len=65536
run fuzz_sample_upload "$WORK/sample_upload" -max_len=16384
exit $status
