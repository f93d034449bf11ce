#!/usr/bin/env bash
# The benchmark command (README): the full control cycle in one table with ratios
# (modes, facet count, DOF), the cycle's growth with the work (inactive fixtures, the demo's
# phases), then the QP solver alone against NLopt SLSQP.
# Run it on a quiet machine: other load shows up in p99 and max.
set -euo pipefail
build=${1:-build/release}
cd "$(dirname "$0")/.."
"$build/bench/vfix_bench_cycle" "${@:2}"
echo
"$build/bench/vfix_bench_cycle_growth"
echo
"$build/bench/vfix_bench_qp_active_set"
