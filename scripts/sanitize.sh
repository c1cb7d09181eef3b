#!/usr/bin/env bash
# Sanitizer builds: the unit tests under ASan + UBSan (build-asan), the server tests
# under TSan (build-tsan). Any report fails the run. Slow-labelled tests are left out
# so that both stay within a few minutes of a two-core CI machine's time.
# Usage: scripts/sanitize.sh [asan|tsan|all]   (default all)
set -euo pipefail
cd "$(dirname "$0")/.."
WHAT=${1:-all}
JOBS=${SANITIZE_BUILD_JOBS:-$(nproc)}

# Reports abort the test (and so fail ctest) instead of scrolling past.
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1}

if [ "$WHAT" = asan ] || [ "$WHAT" = all ]; then
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSHEARFLOW_SANITIZE=ON >/dev/null
  cmake --build build-asan -j"$JOBS" --target core_tests analysis_tests server_tests worker_tests
  (cd build-asan && ctest --output-on-failure -j"$JOBS" -L '^(core|analysis|server|worker)$' -LE slow --timeout 900)
fi
if [ "$WHAT" = tsan ] || [ "$WHAT" = all ]; then
  cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSHEARFLOW_TSAN=ON >/dev/null
  cmake --build build-tsan -j"$JOBS" --target server_tests worker_tests
  (cd build-tsan && ctest --output-on-failure -j"$JOBS" -L '^(server|worker)$' -LE slow --timeout 900)
fi
echo "sanitize: $WHAT clean"
