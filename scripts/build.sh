#!/usr/bin/env bash
# Installs the missing Debian packages, configures and builds vfix in Release.
#   scripts/build.sh            (environment: VFIX_BUILD_DIR, default build/release;
#                                VFIX_JOBS, default the number of CPUs)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${VFIX_BUILD_DIR:-$root/build/release}
jobs=${VFIX_JOBS:-$(nproc)}
"$root/scripts/install-deps.sh"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j "$jobs"
