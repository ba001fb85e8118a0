#!/usr/bin/env python3
"""The xy-occluded vehicles of an evaluate run by method and type, and its vans by the end seen.

    python3 tools/analysis/occluded_by_type.py RUN_DIR [MIN_POINTS]

Reads RUN_DIR/objects.csv. Over the xy-occluded vehicles with MIN_POINTS (20) or more points,
prints per method, overall and per type, the estimates, the share within 0.5 m and 10 degrees,
the share "not visible" and the share of estimates that ran the front check (docs/estimator.md,
"A van seen from the front"; from RUN_DIR/records/). Then per method the vans split by the end
the sensor sees (the front when the vector from the van to the sensor lies within 72.5 degrees
of its heading, the rear when within 72.5 degrees of its back, else the side): their number,
the share within 0.5 m and 10 degrees, and the median error along the van's length, positive
when the estimate lies towards the end seen.
"""
import collections
import csv
import glob
import json
import math
import sys


def main():
    run = sys.argv[1]
    min_points = int(sys.argv[2]) if len(sys.argv) > 2 else 20
    front_ran = set()
    for f in glob.glob(run + "/records/0*.json"):
        for rec in json.load(open(f))["records"]:
            if "front" in rec.get("checks", []):
                front_ran.add((str(rec["frame"]), str(rec["object_id"]), rec["method"]))
    count, within, not_visible, front = (collections.Counter() for _ in range(4))
    ends = collections.defaultdict(list)
    for r in csv.DictReader(open(run + "/objects.csv")):
        if r["xy_occluded"] not in ("1", "true") or int(r["num_points"]) < min_points:
            continue
        ok = (r["status"] == "ok" and float(r["position_error"]) <= 0.5
              and float(r["orientation_error"]) <= 10 * math.pi / 180)
        ran = (r["frame"], r["object_id"], r["method"]) in front_ran
        for key in ((r["method"], "all"), (r["method"], r["type"])):
            count[key] += 1
            within[key] += ok
            not_visible[key] += r["status"] == "not_visible"
            front[key] += ran
        if r["type"] != "van" or r["status"] != "ok":
            continue
        tx, ty, yaw = float(r["true_x"]), float(r["true_y"]), float(r["true_yaw"])
        c, s = math.cos(yaw), math.sin(yaw)
        towards = (-tx * c - ty * s) / math.hypot(tx, ty)  # cos of the sensor's bearing from the heading
        end = "front" if towards > 0.3 else "rear" if towards < -0.3 else "side"
        sign = 1.0 if towards >= 0 else -1.0
        along = sign * ((float(r["est_x"]) - tx) * c + (float(r["est_y"]) - ty) * s)
        ends[(r["method"], end)].append((along, ok))
    for key in sorted(count):
        n = count[key]
        print("%-16s %-10s %5d estimates  within 0.5 m, 10 deg %5.1f %%  not visible %5.1f %%  front check %5.1f %%" %
              (key[0], key[1], n, 100.0 * within[key] / n, 100.0 * not_visible[key] / n, 100.0 * front[key] / n))
    for key in sorted(ends):
        v = ends[key]
        along = sorted(a for a, _ in v)
        print("%-16s vans seen from the %-5s %4d  within %5.1f %%  along-length error median %+.2f m" %
              (key[0], key[1], len(v), 100.0 * sum(ok for _, ok in v) / len(v), along[len(along) // 2]))


if __name__ == "__main__":
    main()
