#!/usr/bin/env bash
# The main job: the retinal surgery demo on the shipped robot.
set -euo pipefail
build=${1:-build/release}
cd "$(dirname "$0")/.."
scenario=data/scenarios/retinal_vein_cannulation.yaml
if [[ -f $scenario ]]; then
  exec "$build/vfix" run "$scenario" --out "$build/retinal_vein_cannulation.csv"
fi
# Until the scenario exists: the shipped robot's kinematics.
"$build/vfix" info data/urdf/retinal_robot.urdf --tip tool_tip
exec "$build/vfix" fk data/urdf/retinal_robot.urdf --tip tool_tip --q 0,0,0,0,0,0
