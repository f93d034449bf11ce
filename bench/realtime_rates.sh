#!/usr/bin/env bash
# The wall-clock runs of docs/performance.md: bench/realtime_10s.yaml (10 s) at 1, 2 and 4 kHz
# with `vfix run --realtime` (SCHED_FIFO 80 and mlockall when permitted), one line per rate:
# the load before the run, then the loop's timing from the JSON summary.
#
# Environment: VFIX (the vfix binary; default build/release/vfix), RATES (default "1000 2000 4000").
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
vfix=${VFIX:-$root/build/release/vfix}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for rate in ${RATES:-1000 2000 4000}; do
  sed -e "s|rate_hz: 1000|rate_hz: $rate|" -e "s|urdf: ../data|urdf: $root/data|" \
    "$root/bench/realtime_10s.yaml" >"$tmp/rt_$rate.yaml"
  echo "rate $rate Hz; $(uptime)"
  "$vfix" run "$tmp/rt_$rate.yaml" --realtime --json --out "$tmp/rt_$rate.csv" |
    jq -c '{cycles, wall_s, period_us, wakeup_latency_us, deadline_misses, input_misses, telemetry_dropped,
            held_cycles, cycle_us: {median: .cycle_us.median, p99: .cycle_us.p99}}'
done
