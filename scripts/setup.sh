#!/usr/bin/env bash
# Installs the Debian packages shearflow needs (only those missing) and builds it.
# Usage: scripts/setup.sh [BUILD_DIR]   (default: build; run as root or with sudo)
#   SHEARFLOW_TARGETS  the targets to build (default: all of them, tests included)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${1:-${BUILD_DIR:-build}}

# Why each package is here: see README.md, "Dependencies".
PACKAGES=(
  cmake g++ make pkg-config      # the build
  libeigen3-dev                  # core: small fixed-size vector algebra in the analysis fits
  libsqlite3-dev sqlite3         # server: the embedded event store (sqlite3 CLI for tests)
  libgoogle-perftools-dev        # server: tcmalloc, its allocator (hundreds of connection threads)
  nlohmann-json3-dev             # JSON at the edges (specs, samples, HTTP bodies)
  libsimdjson-dev                # server: the sample uploads, its hottest input, read fast
  libcpp-httplib-dev             # HTTP server and client (server, worker, CLI)
  libssl-dev openssl             # HTTPS between hosts (OpenSSL); the CLI makes certificates (tests)
  libgtest-dev libgmock-dev      # unit and integration tests
  libbenchmark-dev               # micro-benchmarks
  lammps                         # the peer that `shearflow bench` runs against
  curl gnuplot-nox               # scripts/plot-paper.sh: the paper's figures as PNG
  slurm-wlm munge                # tests/slurm: workers as a real Slurm job array
  prometheus                     # promtool: a test checks /metrics with Prometheus' own linter
)

missing=()
for package in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" ||
    missing+=("$package")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}"
fi

# The dashboard's static files and its chart library (Node and npm at setup time only).
scripts/web-setup.sh

cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DSHEARFLOW_WERROR="${SHEARFLOW_WERROR:-OFF}" >/dev/null
if [ -n "${SHEARFLOW_TARGETS:-}" ]; then
  read -ra TARGETS <<< "$SHEARFLOW_TARGETS"
  cmake --build "$BUILD_DIR" -j"$(nproc)" --target "${TARGETS[@]}"
else
  cmake --build "$BUILD_DIR" -j"$(nproc)"
fi
echo "setup: built into $BUILD_DIR/bin"
