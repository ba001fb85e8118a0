#!/usr/bin/env python3
"""`velopose track`'s output against KITTI's labels, which the command never reads.

    python3 tools/analysis/track_against_labels.py TRACKS.jsonl KITTI_RUN_DIR [FIRST_SCANS]

TRACKS.jsonl is `velopose track`'s output on a KITTI tracking sequence's scans; KITTI_RUN_DIR an
`evaluate-kitti` run on the same sequence, whose objects.csv gives each labelled sighting (with
the run's --types and --min-points) and its label's centre in the scan's sensor frame. A sighting
counts as found when a track that is not tentative lies within 1 m of that centre in the same
scan (the nearest one's distance is its offset). Prints the share found and the mean offset over
every scan (a track is confirmed on its third hit, so none is found in the first two), and the
same over the first FIRST_SCANS scans (30 unless given). Then the tracks that came within 1 m of
two or more labelled vehicles in their life, and of the one that came near most, how far it and
the sensor moved in the world. With --against OTHER.jsonl (the same scans tracked under other
parameters or another seed), the sightings one output finds and the other does not, and how far
the other's nearest track was from them.
"""
import argparse
import collections
import csv
import json
import math
import sys


def read_tracks(tracks_file):
    """Per scan, the tracks past tentative: (x, y, the track's line)."""
    tracks = {}
    for line in open(tracks_file):
        t = json.loads(line)
        if t["state"] != "tentative":
            tracks.setdefault(int(t["frame"]), []).append((t["x"], t["y"], t))
    return tracks


def nearest(tracks, f, x, y):
    """The nearest track past tentative to (x, y) in scan f: (distance, its line), or (inf, None)."""
    return min(((math.hypot(tx - x, ty - y), t) for tx, ty, t in tracks.get(f, [])),
               key=lambda d: d[0], default=(math.inf, None))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("tracks_file")
    ap.add_argument("run")
    ap.add_argument("first_scans", nargs="?", type=int, default=30)
    ap.add_argument("--against")
    args = ap.parse_args()
    run, first_scans = args.run, args.first_scans
    tracks = read_tracks(args.tracks_file)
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
            best = min(nearest(tracks, f, x, y)[0], 1.0)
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

    # Tracks near several labelled vehicles: one track taking car after car.
    near = collections.defaultdict(set)
    for (f, obj), (x, y) in sightings.items():
        for tx, ty, t in tracks.get(f, []):
            if math.hypot(tx - x, ty - y) <= 1.0:
                near[t["track"]].add(obj)
    several = {k: v for k, v in near.items() if len(v) >= 2}
    print(f"tracks within 1 m of two or more labelled vehicles: {len(several)}")
    if several:
        most = max(several, key=lambda k: (len(several[k]), -k))
        life = sorted((f, t) for f, ts in tracks.items() for _, _, t in ts if t["track"] == most)
        (f0, a), (f1, b) = life[0], life[-1]
        moved = math.hypot(b["world"]["x"] - a["world"]["x"], b["world"]["y"] - a["world"]["y"])
        sensor = math.hypot(b["sensor_world"]["x"] - a["sensor_world"]["x"],
                            b["sensor_world"]["y"] - a["sensor_world"]["y"])
        speeds = [t["speed"] for _, t in life]
        print(f"  track {most}, near vehicles {', '.join(sorted(several[most], key=int))}: scans {f0}-{f1}, "
              f"{moved:.0f} m in the world (the sensor {sensor:.0f} m), reported speed {min(speeds):.1f}-"
              f"{max(speeds):.1f} m/s")
    if args.against:
        other = read_tracks(args.against)
        for name, a, b in (("only here", tracks, other), ("only in " + args.against, other, tracks)):
            only = [(f, obj) for (f, obj), (x, y) in sightings.items()
                    if nearest(a, f, x, y)[0] < 1.0 <= nearest(b, f, x, y)[0]]
            gaps = sorted(nearest(b, f, *sightings[(f, obj)])[0] for f, obj in only)
            span = f", the other's nearest track {gaps[0]:.1f}-{gaps[-1]:.1f} m off" if gaps else ""
            print(f"  found {name}: {len(only)}{span}")


if __name__ == "__main__":
    main()
