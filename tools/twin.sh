#!/usr/bin/env bash
# The twin check on the shared real data, as docs/results.md reports it: replay-kitti over the two KITTI object
# frames and over the 54 scans of the KITTI tracking sequence, every car estimated by every method on its real
# points and on its simulated replica's. Results in out/twin-object/ and out/twin-tracking/ (report.md, twin.json,
# replay.txt, plots/); the tables are printed with each run's wall time. Any further arguments go to both runs
# (e.g. --body box, --return-model ideal). Needs a build (tools/build.sh).
#   bash tools/twin.sh [replay-kitti options]
set -euo pipefail
cd "$(dirname "$0")/.."
data="${VELOPOSE_DATA:-../shared/data}"
velopose="${VELOPOSE:-build/tools/velopose}"
for set in object:kitti tracking:kitti-tracking; do
  name="${set%%:*}"
  root="$data/${set#*:}/training"
  if [ ! -d "$root" ]; then
    echo "== $root is absent: skipped" >&2
    continue
  fi
  echo "== velopose replay-kitti $root --out out/twin-$name $*"
  SECONDS=0
  "$velopose" replay-kitti "$root" --out "out/twin-$name" --overwrite "$@"
  echo "(wall time ${SECONDS} s)"
done
