#!/usr/bin/env bash
# The main job: installs what is missing, builds, and estimates the bundled example clusters
# (tools/examples/clusters/, truth in truth.json), one JSON line per cluster.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup-debian.sh
bash tools/build.sh >/dev/null
echo "velopose estimate tools/examples/clusters/* (truth: tools/examples/clusters/truth.json)"
exec build/tools/velopose estimate tools/examples/clusters/*.pcd tools/examples/clusters/*.bin
