#!/usr/bin/env python3
"""`velopose track`'s output against KITTI's labels, which the command never reads.

    python3 tools/analysis/track_against_labels.py TRACKS.jsonl KITTI_RUN_DIR [FIRST_SCANS]

TRACKS.jsonl is `velopose track`'s output on a KITTI tracking sequence's scans; KITTI_RUN_DIR an
`evaluate-kitti` run on the same sequence, whose objects.csv gives each labelled sighting (with
the run's --types and --min-points) and its label's centre in the scan's sensor frame. A sighting
counts as found when a track that is not tentative lies within 1 m of that centre in the same
scan (the nearest one's distance is its offset). Prints the share found and the mean offset over
every scan (a track is confirmed on its third hit, so none is found in the first two), and the
same over the first FIRST_SCANS scans (30 unless given).
"""
import csv
import json
import math
import sys


def main():
    tracks_file, run = sys.argv[1], sys.argv[2]
    first_scans = int(sys.argv[3]) if len(sys.argv) > 3 else 30
    tracks = {}
    for line in open(tracks_file):
        t = json.loads(line)
        if t["state"] != "tentative":
            tracks.setdefault(int(t["frame"]), []).append((t["x"], t["y"]))
    sightings = {}
    for r in csv.DictReader(open(run + "/objects.csv")):
        sightings[(int(r["frame"]), r["object_id"])] = (float(r["true_x"]), float(r["true_y"]))
    if not sightings:
        sys.exit(run + "/objects.csv: no sightings")
    frames = sorted({f for f, _ in sightings})
    start = frames[0]

    def score(last):
        n = found = 0
        off = 0.0
        for (f, _), (x, y) in sightings.items():
            if f < start or f > last:
                continue
            n += 1
            best = min([math.hypot(tx - x, ty - y) for tx, ty in tracks.get(f, [])] + [1.0])
            if best < 1.0:
                found += 1
                off += best
        return n, found, off / found if found else float("nan")

    n, found, off = score(frames[-1])
    print(f"scans {start}-{frames[-1]}: {found} of {n} sightings within 1 m of a confirmed track "
          f"({100.0 * found / n:.1f} %), {off:.3f} m off on average")
    n, found, off = score(frames[0] + first_scans - 1)
    print(f"scans {start}-{frames[0] + first_scans - 1}: {found} of {n} ({100.0 * found / n:.1f} %), "
          f"{off:.3f} m off on average")


if __name__ == "__main__":
    main()
