#!/usr/bin/env bash
# Quick start, command 2: install what is missing, build, and run the whole test suite
# (every layer's Catch2 tests, the examples, the packaging test, the property runner).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${VFIX_BUILD_DIR:-$root/build/release}
jobs=${VFIX_JOBS:-$(nproc)}
VFIX_BUILD_DIR=$build VFIX_JOBS=$jobs "$root/scripts/build.sh"
exec ctest --test-dir "$build" --output-on-failure -j "$jobs"
