#!/usr/bin/env bash
# The main job: installs what is missing, builds, then
#  1. simulates 100 frames of the crossroads scenario (SUMO traffic scanned by the HDL-64E S2
#     model) into out/crossroads/ (scans, labels, run.json), and
#  2. estimates the bundled example clusters (tools/examples/clusters/, truth in truth.json).
# It becomes the closed-loop crossroads evaluation when `velopose evaluate` lands.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup-debian.sh
bash tools/build.sh >/dev/null
echo "== velopose simulate scenarios/crossroads --out out/crossroads --frames 100"
build/tools/velopose simulate scenarios/crossroads --out out/crossroads --frames 100 --overwrite
echo "== velopose estimate tools/examples/clusters/* (truth: tools/examples/clusters/truth.json)"
exec build/tools/velopose estimate tools/examples/clusters/*.pcd tools/examples/clusters/*.bin
