#!/usr/bin/env bash
# The benchmark command (README): the full control cycle in one table with ratios
# (modes, facet count, DOF), the cycle's growth with the work (inactive fixtures, the demo's
# phases), then the QP solver alone against NLopt SLSQP.
# Run it on a quiet machine: other load shows up in p99 and max. Every benchmark runs on one
# CPU, VFIX_BENCH_CPU (default 0; "none" leaves the choice to the scheduler): the vCPUs of a
# virtual machine can differ in speed by a third for minutes (docs/performance.md, "Which CPU").
set -euo pipefail
build=${1:-build/release}
cd "$(dirname "$0")/.."
cpu=${VFIX_BENCH_CPU:-0}
pin=()
if [[ "$cpu" != none ]] && command -v taskset > /dev/null; then pin=(taskset -c "$cpu"); fi
"${pin[@]}" "$build/bench/vfix_bench_cycle" "${@:2}"
echo
"${pin[@]}" "$build/bench/vfix_bench_cycle_growth"
echo
"${pin[@]}" "$build/bench/vfix_bench_qp_active_set"
