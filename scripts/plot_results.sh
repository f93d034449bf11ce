#!/usr/bin/env bash
# Regenerates the figures of docs/results.md: runs the paper-reproduction examples
# (examples/NN_*.cpp) of a Release build, which write their CSVs, and plots them with
# scripts/plot_results.py into docs/img/NN_*.png; runs the port RCM scenario and the demo with
# the build's vfix and plots them with scripts/plot_run.py (docs/img/08_port_rcm.png,
# docs/img/09_demo.png).
#
#   scripts/plot_results.sh [BUILD_DIR]      (default: build/release)
#
# The build must have the examples: cmake --build BUILD_DIR --target vfix_example_01_dot_vf …
# and vfix_tool (or the default target). Needs Debian's python3-matplotlib and python3-yaml.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build/release}"
[[ "$build" = /* ]] || build="$root/$build"
out="$root/docs/img"
csv="$build/examples/results"
mkdir -p "$out" "$csv"

examples=(01_dot_vf 02_direction_vf 03_line_vf 04_spin_vf 05_plane_vf 06_sphere_vf 07_rcm_vf)
for e in "${examples[@]}"; do
  exe="$build/examples/vfix_example_$e"
  if [[ ! -x "$exe" ]]; then
    echo "plot_results.sh: $exe not built (cmake --build $build --target vfix_example_$e)" >&2
    exit 2
  fi
  echo "== $e"
  "$exe" "$csv/$e.csv"
done

py=/usr/bin/python3  # Debian's, where python3-matplotlib is installed
"$py" "$root/scripts/plot_results.py" "$csv" "$out"

vfix="$build/vfix"
[[ -x "$vfix" ]] || { echo "plot_results.sh: $vfix not built (cmake --build $build --target vfix_tool)" >&2; exit 2; }
run_and_plot() {  # NAME SCENARIO TITLE
  "$vfix" run "$root/data/scenarios/$2" --out "$csv/$1.csv" --html "$csv/$1.html" --quiet
  "$py" "$root/scripts/plot_run.py" "$csv/$1.csv" "$out/$1.png" --scenario "$root/data/scenarios/$2" \
    --page "$csv/$1.html" --title "$3"
}
run_and_plot 08_port_rcm port_rcm.yaml "08 port RCM: the shaft kept through the port (data/scenarios/port_rcm.yaml)"
run_and_plot 09_demo retinal_vein_cannulation.yaml \
  "09 demo: retinal vein cannulation, six phases (data/scenarios/retinal_vein_cannulation.yaml)"
echo "figures written to $out"
