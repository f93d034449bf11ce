#!/usr/bin/env bash
# Runs the viewer test scenarios and writes, for each, OUT/NAME.csv (vfix run) and
# OUT/NAME.html (vfix view).   make_pages.sh VFIX_TOOL SOURCE_DIR OUT_DIR
set -euo pipefail
tool="$1" root="$2" out="$3"
mkdir -p "$out"
declare -A scenario=(
  [demo]=data/scenarios/retinal_vein_cannulation.yaml
  [hostile]=tests/viewer/data/hostile.yaml
  [events]=tests/viewer/data/events.yaml
)
for p in dot direction line spin plane sphere rcm_cone port_rcm; do scenario[$p]=data/scenarios/$p.yaml; done
for name in "${!scenario[@]}"; do
  s="$root/${scenario[$name]}"
  "$tool" run "$s" --out "$out/$name.csv" --quiet
  "$tool" view "$out/$name.csv" --scenario "$s" --html "$out/$name.html"
done
echo "make_pages: ${#scenario[@]} pages in $out"
