#!/usr/bin/env bash
# Builds the libFuzzer targets (clang-14, -fsanitize=fuzzer,address,undefined; the library is
# instrumented too) and fuzzes each for a fixed time on its seed corpus.
#
#   scripts/ci-fuzz.sh [SECONDS]        SECONDS per target (default: $VFIX_FUZZ_SECONDS or 60)
#
# Environment: VFIX_FUZZ_BUILD_DIR (default build/fuzz), VFIX_FUZZ_TARGETS (default
# "urdf scenario qp_json"), VFIX_FUZZ_SEED (libFuzzer's -seed, default 1: CI starts from the
# same random state every time), VFIX_JOBS (default 2), CC/CXX (default clang-14/clang++-14).
# Needs clang-14 and libclang-rt-14-dev (scripts/install-deps.sh with VFIX_WITH_FUZZ=1).
#
# New inputs go to build/fuzz/work/<target>/ (the seed corpus fuzz/corpus/<target>/ is only
# read). A crash, leak, timeout or sanitizer report leaves an artifact in
# build/fuzz/artifacts/<target>/ (emptied at the start) and fuzzing goes on (fork mode); at
# the end each artifact is replayed alone, and the script exits 1 if one reproduces (one that
# does not is reported and kept). To keep it as a regression
# test: copy the artifact to fuzz/regressions/<target>/ (test_fuzz_corpus.cpp replays it in
# every build) and fix the bug.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${VFIX_FUZZ_BUILD_DIR:-$root/build/fuzz}
seconds=${1:-${VFIX_FUZZ_SECONDS:-60}}
targets=${VFIX_FUZZ_TARGETS:-urdf scenario qp_json}
jobs=${VFIX_JOBS:-2}
fuzz_seed=${VFIX_FUZZ_SEED:-1}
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
# Leaks inside third-party libraries that vfix cannot free (see the file for each entry).
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/fuzz/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
failed=()
for t in $targets; do
  work="$build/work/$t"
  artifacts="$build/artifacts/$t"
  rm -rf "$artifacts"
  mkdir -p "$work" "$artifacts"
  # Only directories that exist (git keeps no empty regressions/<target>/): libFuzzer exits
  # at once on a missing one.
  dirs=("$work")
  for d in "$root/fuzz/corpus/$t" "$root/fuzz/regressions/$t"; do
    if [[ -d "$d" ]]; then dirs+=("$d"); fi
  done
  dict=()
  [[ -f "$root/fuzz/$t.dict" ]] && dict=(-dict="$root/fuzz/$t.dict")
  echo "ci-fuzz: $t for $seconds s"
  # Fork mode with -ignore_crashes: a finding is saved and fuzzing goes on (so that one known
  # bug does not hide the others); findings are counted from the artifacts afterwards.
  "$build/fuzz/vfix_fuzz_$t" -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
      -max_total_time="$seconds" -seed="$fuzz_seed" -timeout=10 -rss_limit_mb=2048 -max_len=16384 \
      -print_final_stats=1 -artifact_prefix="$artifacts/" "${dict[@]}" \
      "${dirs[@]}" 2>"$build/fuzz-$t.log" || true
  found=$(find "$artifacts" -type f | wc -l)
  if [[ "$found" -gt 0 ]]; then
    echo "ci-fuzz: $t: $found finding(s) in $artifacts/ (log: $build/fuzz-$t.log)" >&2
    grep -hE "invariant broken|ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error|SUMMARY" \
      "$build/fuzz-$t.log" | sort | uniq -c | sed "s/^/ci-fuzz: $t /" >&2 || true
    # A finding fails the run when it reproduces alone (then it can become a regression
    # test); one that does not (it depended on the state left by earlier inputs of the same
    # fork job) is reported and kept, but cannot be acted on from the artifact alone.
    reproduced=0
    while IFS= read -r -d '' a; do
      if "$build/fuzz/vfix_fuzz_$t" -runs=3 "$a" >"$a.replay.log" 2>&1; then
        echo "ci-fuzz: $t: $(basename "$a") does not reproduce alone (kept; replay log $a.replay.log)" >&2
      else
        echo "ci-fuzz: $t: $(basename "$a") reproduces alone:" >&2
        grep -E "ERROR|SUMMARY|#[0-9]+ " "$a.replay.log" | head -12 | sed "s/^/ci-fuzz:   /" >&2 || true
        reproduced=$((reproduced + 1))
      fi
    done < <(find "$artifacts" -type f ! -name '*.replay.log' -print0)
    if [[ "$reproduced" -gt 0 ]]; then failed+=("$t"); fi
  fi
  if ! grep -qE "^#[0-9]+: cov: .* exec/s" "$build/fuzz-$t.log"; then
    echo "ci-fuzz: $t did not fuzz (log: $build/fuzz-$t.log):" >&2
    tail -3 "$build/fuzz-$t.log" | sed "s/^/ci-fuzz:   /" >&2
    failed+=("$t")
  fi
  grep -E "^#[0-9]+: cov: .* exec/s" "$build/fuzz-$t.log" | tail -1 | sed "s/^/ci-fuzz: $t last: /" || true
done
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "ci-fuzz: findings in: ${failed[*]}" >&2
  exit 1
fi
echo "ci-fuzz: no findings"
