#!/usr/bin/env python3
"""The tracking issue's figures from an evaluate run with a track: method beside its birth method.

    python3 tools/analysis/track_targets.py RUN_DIR [track:lfm-sized]

Reads RUN_DIR/objects.csv and RUN_DIR/records/ (which say whether a heading's sign is known). A vehicle-frame counts as tracked for 1 s or more when the track that
gave its estimate had first given one at least 10 frames (1 s at 10 Hz) before. Prints, on those
vehicle-frames, the track's and the per-frame method's position error means (the same
vehicle-frames), the share of moving vehicles' (> 2 m/s) estimates with the heading within 10
degrees modulo 2 pi (an estimate whose sign is unknown counts as a miss), the velocity error
mean and median, and the three vehicles of the largest mean velocity error; over every vehicle-frame, identity switches per 1000 and the xy-occluded vehicles' share
within 0.5 m and 10 degrees for both methods; then both methods' CLEAR MOT, time-to-good and
re-acquisition figures from RUN_DIR/summary.json.
"""
import csv
import glob
import json
import math
import sys


def load(run, track):
    """RUN_DIR's rows of `track` (objects.csv), its per-frame method's by (frame, object), the
    (frame, object) pairs whose heading's sign the track knew, and each track's first frame."""
    per_frame = track.split(":", 1)[1]
    rows = list(csv.DictReader(open(run + "/objects.csv")))
    pf = {(r["frame"], r["object_id"]): r for r in rows if r["method"] == per_frame}
    has_heading = set()
    for f in glob.glob(run + "/records/0*.json"):
        for rec in json.load(open(f))["records"]:
            if rec["method"] == track and rec.get("has_heading"):
                has_heading.add((str(rec["frame"]), str(rec["object_id"])))
    tr = [r for r in rows if r["method"] == track]
    if not tr or not pf:
        sys.exit("%s: no rows of %s and %s" % (run, track, per_frame))
    first = {}
    for r in sorted(tr, key=lambda r: int(r["frame"])):
        if r["status"] == "ok":
            first.setdefault(r["track_id"], int(r["frame"]))
    return tr, pf, has_heading, first


def tracked(r, first):
    """Whether a track's row is of a vehicle-frame tracked for 1 s or more (10 frames at 10 Hz)."""
    return r["status"] == "ok" and int(r["frame"]) - first[r["track_id"]] >= 10


def main():
    run = sys.argv[1]
    track = sys.argv[2] if len(sys.argv) > 2 else "track:lfm-sized"
    per_frame = track.split(":", 1)[1]
    tr, pf, has_heading, first = load(run, track)
    n = pos_t = pos_p = vel = n_vel = 0.0
    vel_of = {}  # per vehicle: its velocity errors
    moving = heading_ok = 0
    for r in tr:
        if not tracked(r, first):
            continue
        p = pf[(r["frame"], r["object_id"])]
        if p["status"] != "ok":
            continue
        n += 1
        pos_t += float(r["position_error"])
        pos_p += float(p["position_error"])
        if r["true_vx"] == "" or r["true_vy"] == "":
            continue  # the truth has no velocity (KITTI's labels)
        tvx, tvy = float(r["true_vx"]), float(r["true_vy"])
        ve = math.hypot(float(r["est_vx"]) - tvx, float(r["est_vy"]) - tvy)
        vel += ve
        n_vel += 1
        vel_of.setdefault((r["object_id"], r["type"]), []).append(ve)
        if math.hypot(tvx, tvy) > 2.0:
            moving += 1
            # The heading modulo 2 pi where its sign is known; unknown, a miss.
            d = abs((float(r["est_yaw"]) - float(r["true_yaw"]) + math.pi) % (2 * math.pi) - math.pi)
            heading_ok += (r["frame"], r["object_id"]) in has_heading and d < math.radians(10)
    # Identity switches over all vehicle-frames.
    seen = {}
    switches = frames = 0
    for r in sorted(tr, key=lambda r: int(r["frame"])):
        if r["status"] != "ok":
            continue
        frames += 1
        last = seen.get(r["object_id"])
        switches += last is not None and last != r["track_id"]
        seen[r["object_id"]] = r["track_id"]

    def occluded(method_rows):
        v = [r for r in method_rows if r["xy_occluded"] == "1"]
        ok = [r for r in v if r["status"] == "ok" and float(r["position_error"]) <= 0.5
              and float(r["orientation_error"]) <= math.radians(10)]
        return len(ok), len(v)

    print("vehicle-frames tracked for 1 s or more: %d" % n)
    print("  position error mean: %s %.3f m, %s %.3f m on the same vehicle-frames (ratio %.2f)"
          % (track, pos_t / n, per_frame, pos_p / n, pos_t / pos_p))
    print("  moving faster than 2 m/s: %d, heading within 10 deg modulo 2 pi: %.1f %%"
          % (moving, 100.0 * heading_ok / max(1, moving)))
    everything = sorted(e for v in vel_of.values() for e in v)
    if not everything:
        print("  velocity error: the truth has no velocity")
    else:
        print("  velocity error mean: %.2f m/s, median %.2f m/s" % (vel / n_vel, everything[len(everything) // 2]))
    worst = sorted(((sum(v) / len(v), len(v), k) for k, v in vel_of.items()), reverse=True)[:3]
    for mean, count, (obj, kind) in worst:
        rest = (vel - mean * count) / max(1, n_vel - count)
        print("    vehicle %s (%s): %.2f m/s mean over %d vehicle-frames; the mean without it %.2f m/s"
              % (obj, kind, mean, count, rest))
    print("identity switches: %d in %d vehicle-frames (%.1f per 1000)" % (switches, frames, 1000.0 * switches / frames))
    for m, rs in ((track, tr), (per_frame, list(pf.values()))):
        k, v = occluded(rs)
        print("xy-occluded within 0.5 m and 10 deg, %s: %.1f %% (%d of %d)" % (m, 100.0 * k / max(1, v), k, v))
    # summary.json's CLEAR MOT, time-to-good and re-acquisition figures (docs/usage.md, "tracking").
    summary = json.load(open(run + "/summary.json"))["methods"]
    for m in (track, per_frame):
        t = summary[m]["tracking"]
        print("%s: MOTA %.3f, MOTP %.3f m, %d misses, %d fragmentations; frames to within 0.5 m and 10 deg mean %.2f, "
              "median %.0f of %d vehicles (%d never); out of the scored set 0.5 s or more: %d, the same track after "
              "it %d" % (m, t["mota"], t["motp"], t["misses"], t["fragmentations"], t["frames_to_good_mean"],
                         t["frames_to_good_median"], t["vehicles"], t["never_good"], t["hidden_gaps"],
                         t["reacquired_same_track"]))


if __name__ == "__main__":
    main()
