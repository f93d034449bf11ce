#!/usr/bin/env bash
# Builds the libFuzzer targets (clang-14, -fsanitize=fuzzer,address,undefined; the library is
# instrumented too) and fuzzes each for a fixed time on its seed corpus (issue 7).
#
#   scripts/ci-fuzz.sh [SECONDS]        SECONDS per target (default: $VFIX_FUZZ_SECONDS or 60)
#
# Environment: VFIX_FUZZ_BUILD_DIR (default build/fuzz), VFIX_FUZZ_TARGETS (default
# "urdf scenario qp_json"), VFIX_JOBS (default 2), CC/CXX (default clang-14/clang++-14).
# Needs clang-14 and libclang-rt-14-dev (scripts/install-deps.sh with VFIX_WITH_FUZZ=1).
#
# New inputs go to build/fuzz/work/<target>/ (the seed corpus fuzz/corpus/<target>/ is only
# read). A crash, leak, timeout or sanitizer report leaves an artifact in
# build/fuzz/artifacts/<target>/ and makes the script exit 1. To keep it as a regression
# test: copy the artifact to fuzz/regressions/<target>/ (test_fuzz_corpus.cpp replays it in
# every build) and fix the bug.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${VFIX_FUZZ_BUILD_DIR:-$root/build/fuzz}
seconds=${1:-${VFIX_FUZZ_SECONDS:-60}}
targets=${VFIX_FUZZ_TARGETS:-urdf scenario qp_json}
jobs=${VFIX_JOBS:-2}
export CC=${CC:-clang-14} CXX=${CXX:-clang++-14}

if ! command -v "$CXX" >/dev/null; then
  echo "ci-fuzz: $CXX not found (install with VFIX_WITH_FUZZ=1 scripts/install-deps.sh)" >&2
  exit 2
fi
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVFIX_BUILD_FUZZ=ON \
  -DVFIX_BUILD_TESTS=ON -DVFIX_BUILD_EXAMPLES=OFF -DVFIX_BUILD_BENCH=OFF -DVFIX_BUILD_TOOL=OFF \
  -DVFIX_SANITIZED=ON \
  -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
build_targets=()
for t in $targets; do build_targets+=("vfix_fuzz_$t"); done
cmake --build "$build" --target "${build_targets[@]}" -j "$jobs"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
failed=()
for t in $targets; do
  work="$build/work/$t"
  artifacts="$build/artifacts/$t"
  mkdir -p "$work" "$artifacts"
  dict=()
  [[ -f "$root/fuzz/$t.dict" ]] && dict=(-dict="$root/fuzz/$t.dict")
  echo "ci-fuzz: $t for $seconds s"
  if ! "$build/fuzz/vfix_fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -max_len=16384 -print_final_stats=1 -artifact_prefix="$artifacts/" "${dict[@]}" \
      "$work" "$root/fuzz/corpus/$t" "$root/fuzz/regressions/$t" 2>"$build/fuzz-$t.log"; then
    failed+=("$t")
    echo "ci-fuzz: $t FAILED; see $build/fuzz-$t.log and $artifacts/" >&2
  fi
  grep -E "^stat::number_of_executed_units|^stat::new_units_added|^stat::peak_rss_mb" "$build/fuzz-$t.log" | sed "s/^/ci-fuzz: $t /" || true
done
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "ci-fuzz: findings in: ${failed[*]}" >&2
  exit 1
fi
echo "ci-fuzz: no findings"
