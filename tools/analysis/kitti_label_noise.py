#!/usr/bin/env python3
"""How noisy KITTI's tracking labels are: the floor under any estimator's error on them.

A vehicle's position relative to the sensor changes smoothly over 0.1 s: for three consecutive
labels of one track the second difference p(t+1) - 2 p(t) + p(t-1) is the relative acceleration
times 0.01 s^2 (3 cm at 3 m/s^2) plus the labels' own noise, whose variance it carries six times
(independent noise of standard deviation s per label: var = (1 + 4 + 1) s^2). So
s = rms(second difference) / sqrt(6), along the vehicle's length and across it, and likewise for
the yaw (modulo pi); real accelerations make it an upper bound of the jitter between frames. An
offset a track keeps in every frame (its box placed or sized off by the annotator, or smoothed
along the track) does not show here: this is a floor, not the labels' whole error. Prints per
track and overall,
the mean 2D distance a perfect estimator would be scored with against such labels, and whether
a track's labelled size changes between frames.

  python3 tools/analysis/kitti_label_noise.py ../shared/data/kitti-tracking/training 0000
"""
import argparse
import collections
import math
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from kitti_label_offsets import inv3, mv, read_calib  # noqa: E402


def wrap_half_pi(a):
    return (a + math.pi / 2) % math.pi - math.pi / 2


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('root', help='a KITTI tracking training folder (label_02/, calib/)')
    ap.add_argument('sequence', help='the sequence, e.g. 0000')
    ap.add_argument('--types', default='Car,Van', help='label types, comma-separated')
    a = ap.parse_args()
    types = set(a.types.split(','))
    cal = read_calib(f'{a.root}/calib/{a.sequence}.txt')
    r0 = [cal['R0_rect'][3 * i:3 * i + 3] for i in range(3)]
    tr = [cal['Tr_velo_to_cam'][4 * i:4 * i + 4] for i in range(3)]
    r0_inv, tr_inv, tr_t = inv3(r0), inv3([row[:3] for row in tr]), [row[3] for row in tr]

    tracks = collections.defaultdict(dict)  # track -> frame -> (x, y, yaw, length, width)
    for line in open(f'{a.root}/label_02/{a.sequence}.txt'):
        f = line.split()
        if f[2] not in types:
            continue
        h, w, length = map(float, f[10:13])
        q = mv(r0_inv, list(map(float, f[13:16])))
        x, y, _ = mv(tr_inv, [q[i] - tr_t[i] for i in range(3)])
        tracks[int(f[1])][int(f[0])] = (x, y, -float(f[16]) - math.pi / 2, length, w)

    along_all, across_all, yaw_all = [], [], []
    for track in sorted(tracks):
        frames = tracks[track]
        along, across, yaw = [], [], []
        for t in sorted(frames):
            if t - 1 not in frames or t + 1 not in frames:
                continue
            (x0, y0, a0, _, _), (x1, y1, a1, _, _), (x2, y2, a2, _, _) = frames[t - 1], frames[t], frames[t + 1]
            dx, dy = x2 - 2 * x1 + x0, y2 - 2 * y1 + y0
            c, s = math.cos(a1), math.sin(a1)
            along.append(c * dx + s * dy)
            across.append(-s * dx + c * dy)
            yaw.append(wrap_half_pi(a2 - a1) - wrap_half_pi(a1 - a0))
        sizes = {(round(v[3], 3), round(v[4], 3)) for v in frames.values()}
        if along:
            rms = lambda v: math.sqrt(sum(e * e for e in v) / len(v) / 6)  # noqa: E731
            print(f'track {track}: {len(frames)} labels, {len(along)} triples: along {rms(along):.3f} m, '
                  f'across {rms(across):.3f} m, yaw {math.degrees(rms(yaw)):.2f} deg; '
                  f'{len(sizes)} labelled size{"s" if len(sizes) > 1 else ""}')
        along_all += along
        across_all += across
        yaw_all += yaw
    if not along_all:
        sys.exit('no track has three consecutive labels')
    n = len(along_all)
    s_along = math.sqrt(sum(e * e for e in along_all) / n / 6)
    s_across = math.sqrt(sum(e * e for e in across_all) / n / 6)
    s_yaw = math.sqrt(sum(e * e for e in yaw_all) / n / 6)
    rng = random.Random(1)
    floor = sum(math.hypot(rng.gauss(0, s_along), rng.gauss(0, s_across)) for _ in range(100000)) / 100000
    print(f'all tracks, {n} triples: label noise along {s_along:.3f} m, across {s_across:.3f} m, '
          f'yaw {math.degrees(s_yaw):.2f} deg (upper bounds of the jitter between frames); a perfect '
          f'estimator would be scored {floor:.3f} m mean position error against this jitter alone')


if __name__ == '__main__':
    main()
