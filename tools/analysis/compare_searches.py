#!/usr/bin/env python3
"""Where two runs of one method part, and which of the two the method's own score prefers there.

    python3 tools/analysis/compare_searches.py RUN_A RUN_B [METHOD] [--end-on DEG]

RUN_A and RUN_B are `velopose evaluate` or `evaluate-kitti` output folders over the same scans
(the same scenario and seed, or the same KITTI sequence), run with different parameters: the
defaults and the paper's search, say. Their objects.csv rows are paired by frame and object.
For METHOD (lfm unless given) it prints:
- how many of the vehicles are seen end-on (the box's axis within --end-on degrees, 15 unless
  given, of the line of sight); each run's estimates more than 5 degrees off, how many of them are
  end-on, and each one's yaw and the truth's;
- the estimates only one run gets more than 5 degrees off, and in how many of them the wrong
  answer has the higher score (Eq. 2's log-likelihood, objects.csv's `score`): where it does,
  the search found the model's maximum and the model is what is off; where it does not, the
  search lost the better mode;
- the same for position: the estimates one run places 5 cm or more further off than the other
  (the first 10 listed with their sizes);
- over all paired estimates, how often each run ended with the higher score.
"""
import argparse
import csv
import math
import sys


def load(run, method):
    rows = {}
    for r in csv.DictReader(open(run + "/objects.csv")):
        if r["method"] == method and r["status"] == "ok":
            rows[(r["frame"], r["object_id"])] = r
    if not rows:
        sys.exit("%s: no estimates of %s" % (run, method))
    return rows


def end_on(r, limit):
    sight = math.atan2(float(r["true_y"]), float(r["true_x"]))
    return abs(math.remainder(float(r["true_yaw"]) - sight, math.pi)) < limit


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run_a")
    ap.add_argument("run_b")
    ap.add_argument("method", nargs="?", default="lfm")
    ap.add_argument("--end-on", type=float, default=15.0)
    args = ap.parse_args()
    a, b = load(args.run_a, args.method), load(args.run_b, args.method)
    keys = sorted(set(a) & set(b), key=lambda k: (int(k[0]), k[1]))
    limit = math.radians(5)
    end_limit = math.radians(args.end_on)
    off = lambda r: float(r["orientation_error"]) > limit  # noqa: E731
    score = lambda r: float(r["score"])  # noqa: E731
    pos = lambda r: float(r["position_error"])  # noqa: E731
    print("%s: %d estimates in both runs" % (args.method, len(keys)))
    print("  seen end-on (within %.0f deg): %d" % (args.end_on, sum(end_on(a[k], end_limit) for k in keys)))
    for name, run in (("A", a), ("B", b)):
        miss = [k for k in keys if off(run[k])]
        print("  %s (%s): %d more than 5 deg off, %d of them end-on"
              % (name, args.run_a if name == "A" else args.run_b, len(miss), sum(end_on(run[k], end_limit) for k in miss)))
        for k in miss:
            r = run[k]
            print("    frame %s object %s at %.1f m: yaw %.3f, the truth's %.3f" % (k[0], k[1], float(r["range"]),
                                                                              float(r["est_yaw"]), float(r["true_yaw"])))
    for name, x, y in (("A", a, b), ("B", b, a)):
        only = [k for k in keys if off(x[k]) and not off(y[k])]
        higher = sum(score(x[k]) > score(y[k]) for k in only)
        print("  only %s more than 5 deg off: %d, its wrong answer scoring higher in %d" % (name, len(only), higher))
    for name, x, y in (("A", a, b), ("B", b, a)):
        worse = [k for k in keys if pos(x[k]) > pos(y[k]) + 0.05]
        higher = sum(score(x[k]) > score(y[k]) for k in worse)
        print("  %s 5 cm or more further off: %d, scoring higher in %d" % (name, len(worse), higher))
        for k in worse[:10]:
            r, s = x[k], y[k]
            print("    frame %s object %s: %s points at %.1f m, %s x %s m, %.2f m / %.1f deg off (score %.3f) against "
                  "%s x %s m, %.2f m / %.1f deg (%.3f)"
                  % (k[0], k[1], r["num_points"], float(r["range"]), r["est_length"], r["est_width"], pos(r),
                     math.degrees(float(r["orientation_error"])), score(r), s["est_length"], s["est_width"], pos(s),
                     math.degrees(float(s["orientation_error"])), score(s)))
    a_wins = sum(score(a[k]) > score(b[k]) + 1e-6 for k in keys)
    b_wins = sum(score(b[k]) > score(a[k]) + 1e-6 for k in keys)
    print("  higher score: A in %d, B in %d, the same in %d" % (a_wins, b_wins, len(keys) - a_wins - b_wins))
    print("  position error mean: A %.4f m, B %.4f m" % (sum(pos(a[k]) for k in keys) / len(keys),
                                                         sum(pos(b[k]) for k in keys) / len(keys)))


if __name__ == "__main__":
    main()
