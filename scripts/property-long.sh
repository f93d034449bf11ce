#!/usr/bin/env bash
# The long mode of the randomized safety-property runner: ≥ 10^6 cycles.
#
#   scripts/property-long.sh [CASES]    CASES (default 1000000, about 7·10^6 cycles, ~2.5 min)
#
# Environment: VFIX_SEED (default 20181206), VFIX_BUILD_DIR (default build/release),
# VFIX_JOBS (default 2). Builds vfix_property_runner in Release, runs it at low priority,
# and keeps the summary in $VFIX_BUILD_DIR/property-long.txt. Exit status: the runner's
# (0: no violation; 1: violations, each printed with its replay command).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${VFIX_BUILD_DIR:-$root/build/release}
cases=${1:-1000000}
seed=${VFIX_SEED:-20181206}
jobs=${VFIX_JOBS:-2}
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --target vfix_property_runner -j "$jobs"
out="$build/property-long.txt"
echo "property-long: $cases cases, seed $seed -> $out"
status=0
nice -n 10 "$build/tests/reliability/vfix_property_runner" --seed "$seed" --count "$cases" --max-reports 50 | tee "$out" || status=${PIPESTATUS[0]}
exit "$status"
