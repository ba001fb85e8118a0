#!/usr/bin/env python3
"""Where a track: method's velocity error lies, and two runs of it on the vehicle-frames both count.

    python3 tools/analysis/track_breakdown.py RUN_DIR [--against RUN_B] [--method track:lfm-sized]

RUN_DIR is an `evaluate` run with a track: method beside its birth method (as for
track_targets.py, whose "tracked for 1 s" it uses). Prints:
- the velocity error over the vehicle-frames tracked for 1 s, by what the vehicle does: its true
  speed's change over the second around the frame (the truth 5 frames before and after; more
  than +0.5 m/s speeding up, less than -0.5 slowing, else steady), below and from 2 m/s; per
  group the vehicle-frames, the mean error along the true motion (signed: negative is slow) and
  the mean and median error, and the three vehicles with the largest share of the group's error;
- the vehicle with the largest share of the velocity error (its sum over its vehicle-frames):
  its per-frame method's position error mean and the share of its frames more than 2 m off.
With --against RUN_B (the same scenario and seed under other parameters), the vehicle-frames both
runs count as tracked for 1 s, and on those each run's position and velocity error means and its
share of moving (> 2 m/s) vehicles' headings within 10 degrees modulo 2 pi; then how many
vehicle-frames only one of them counts.
"""
import argparse
import collections
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from track_targets import load, tracked  # noqa: E402


def velocity(r, prefix):
    if r[prefix + "vx"] == "" or r[prefix + "vy"] == "":
        return None
    return float(r[prefix + "vx"]), float(r[prefix + "vy"])


def breakdown(run, method):
    tr, pf, _, first = load(run, method)
    truth = {k: velocity(r, "true_") for k, r in pf.items()}
    groups = collections.defaultdict(list)
    per_vehicle = collections.defaultdict(list)
    for r in tr:
        if not tracked(r, first):
            continue
        f, obj = int(r["frame"]), r["object_id"]
        v, est = truth.get((r["frame"], obj)), velocity(r, "est_")
        if v is None or est is None:
            continue
        err = math.hypot(est[0] - v[0], est[1] - v[1])
        per_vehicle[obj].append(err)
        before, after = truth.get((str(f - 5), obj)), truth.get((str(f + 5), obj))
        if before is None or after is None:
            continue
        speed = math.hypot(*v)
        change = math.hypot(*after) - math.hypot(*before)
        along = (est[0] * v[0] + est[1] * v[1]) / speed - speed if speed > 0.3 else math.hypot(*est) - speed
        kind = "speeding up" if change > 0.5 else ("slowing" if change < -0.5 else "steady")
        groups[(kind, "below 2 m/s" if speed < 2.0 else "from 2 m/s")].append((along, err, obj))
    print("%s, tracked for 1 s, by the true speed's change over the second around the frame:" % run)
    for key in sorted(groups):
        g = groups[key]
        total = sum(e for _, e, _ in g)
        share = collections.Counter()
        for _, e, obj in g:
            share[obj] += e
        top = ", ".join("%s %.0f %%" % (o, 100.0 * e / total) for o, e in share.most_common(3))
        print("  %s, %s: %d vehicle-frames, along the motion %+.2f m/s, error mean %.2f, median %.2f m/s; "
              "largest shares: %s" % (key[0], key[1], len(g), statistics.mean(a for a, _, _ in g),
                                      total / len(g), statistics.median(e for _, e, _ in g), top))
    worst = max(per_vehicle, key=lambda o: sum(per_vehicle[o]))
    own = [float(r["position_error"]) for (f, o), r in pf.items() if o == worst and r["status"] == "ok"]
    print("  vehicle %s, the largest share of the velocity error (%.2f m/s over %d vehicle-frames): per frame %.2f m off on "
          "average, %.0f %% of its %d frames more than 2 m off"
          % (worst, statistics.mean(per_vehicle[worst]), len(per_vehicle[worst]), statistics.mean(own),
             100.0 * sum(e > 2.0 for e in own) / len(own), len(own)))


def against(run_a, run_b, method):
    def counted(run):
        tr, _, has_heading, first = load(run, method)
        return {(r["frame"], r["object_id"]): (r, (r["frame"], r["object_id"]) in has_heading)
                for r in tr if tracked(r, first)}

    a, b = counted(run_a), counted(run_b)
    common = set(a) & set(b)
    print("%d vehicle-frames both runs count as tracked for 1 s" % len(common))
    for name, run in ((run_a, a), (run_b, b)):
        pos, vel, moving, ok = [], [], 0, 0
        for k in common:
            r, known = run[k]
            pos.append(float(r["position_error"]))
            v, est = velocity(r, "true_"), velocity(r, "est_")
            if v is None or est is None:
                continue
            vel.append(math.hypot(est[0] - v[0], est[1] - v[1]))
            if math.hypot(*v) > 2.0:
                moving += 1
                d = abs((float(r["est_yaw"]) - float(r["true_yaw"]) + math.pi) % (2 * math.pi) - math.pi)
                ok += known and d < math.radians(10)
        print("  %s: position %.3f m, velocity %.3f m/s, moving headings within 10 deg %.1f %% of %d; "
              "%d vehicle-frames only it counts" % (name, statistics.mean(pos), statistics.mean(vel) if vel else math.nan,
                                                    100.0 * ok / max(1, moving), moving, len(set(run) - common)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("--against")
    ap.add_argument("--method", default="track:lfm-sized")
    args = ap.parse_args()
    if args.against:
        against(args.run, args.against, args.method)
    else:
        breakdown(args.run, args.method)


if __name__ == "__main__":
    main()
