#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer run of the whole test suite.
# Configures the `sanitize` preset of CMakePresets.json (-O1 -g1: a quarter less compile time
# than RelWithDebInfo's -O2 -g, and line numbers are all a report needs; -fsanitize=address,
# undefined, -fno-sanitize-recover=all, VFIX_SANITIZED=ON: the counting operator new is off and
# the allocation tests skip), builds it, and runs ctest.
#
# Environment (all optional):
#   VFIX_SANITIZE_BUILD_DIR  build directory             (default: build/sanitize, the preset's)
#   VFIX_JOBS                parallel jobs               (default: 2)
#   VFIX_SANITIZE_TIMEOUT    per-test timeout [s]        (default: 900)
#   VFIX_SANITIZE_EXCLUDE    ctest -E regex of tests to skip (default: none)
#   VFIX_PROPERTY_COUNT      cases of the property test  (default here: 2000, instead of 10^4)
#   VFIX_CC / VFIX_CXX       compilers                   (default: the system's, gcc)
# The run time is dominated by the property test and the randomized tests of each layer;
# under the sanitizers everything runs about 3-5 times slower than in Release.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${VFIX_SANITIZE_BUILD_DIR:-$root/build/sanitize}
jobs=${VFIX_JOBS:-2}
timeout=${VFIX_SANITIZE_TIMEOUT:-900}
exclude=${VFIX_SANITIZE_EXCLUDE:-}

cd "$root"
compilers=()
[[ -n "${VFIX_CC:-}" ]] && compilers+=("-DCMAKE_C_COMPILER=$VFIX_CC")
[[ -n "${VFIX_CXX:-}" ]] && compilers+=("-DCMAKE_CXX_COMPILER=$VFIX_CXX")
cmake --preset sanitize -B "$build" "${compilers[@]}"
cmake --build "$build" -j "$jobs"

# Leak checking needs ptrace-free execution; it is on unless the environment says otherwise.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1:strict_string_checks=1:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# Leaks inside third-party libraries that vfix cannot free (see the file for each entry).
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/fuzz/lsan.supp:print_suppressions=0}
export VFIX_PROPERTY_COUNT=${VFIX_PROPERTY_COUNT:-2000}

args=(--test-dir "$build" --output-on-failure -j "$jobs" --timeout "$timeout")
[[ -n "$exclude" ]] && args+=(-E "$exclude")
start=$(date +%s)
status=0
ctest "${args[@]}" || status=$?
echo "ci-sanitize: ctest finished in $(( $(date +%s) - start )) s with status $status"
exit "$status"
