#!/usr/bin/env bash
# Quick start, command 1: install what is missing, build, and run the retinal vein
# cannulation demo on the shipped 6-DOF retinal robot (the trajectory goes to
# build/release/retinal_vein_cannulation.csv).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${VFIX_BUILD_DIR:-$root/build/release}
VFIX_BUILD_DIR=$build "$root/scripts/build.sh"
exec "$root/scripts/run-demo.sh" "$build"
