#!/usr/bin/env bash
# ThreadSanitizer run of the lock-free mailbox, the telemetry ring, the wall-clock loop and the
# input hand-over (tests/control/test_mailbox*.cpp, test_realtime*.cpp): clang-14 -fsanitize=thread in its own
# build directory, only the library and that one test binary, then the binary (its stress tests
# pass 10^6 messages between a producer and a consumer thread). Any reported race fails the run.
#
# Environment (all optional):
#   VFIX_TSAN_BUILD_DIR  build directory   (default: build/tsan)
#   VFIX_JOBS            parallel jobs     (default: 2)
#   VFIX_TSAN_CXX        compiler          (default: clang++-14)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${VFIX_TSAN_BUILD_DIR:-$root/build/tsan}
jobs=${VFIX_JOBS:-2}
cxx=${VFIX_TSAN_CXX:-clang++-14}

start=$(date +%s)
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_CXX_FLAGS="-fsanitize=thread -fno-omit-frame-pointer" -DVFIX_SANITIZED=ON \
  -DVFIX_BUILD_TOOL=OFF -DVFIX_BUILD_EXAMPLES=OFF -DVFIX_BUILD_BENCH=OFF
cmake --build "$build" -j "$jobs" --target vfix_tests_realtime
built=$(date +%s)

export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1}
status=0
"$build/tests/vfix_tests_realtime" || status=$?
echo "ci-tsan: built in $((built - start)) s, ran in $(( $(date +%s) - built )) s, status $status"
exit "$status"
