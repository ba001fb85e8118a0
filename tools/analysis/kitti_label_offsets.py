#!/usr/bin/env python3
"""Where a real car's surface lies relative to its KITTI label box.

For every labelled Car and Van within --max-range of the sensor (every --step-th frame of a KITTI
tracking sequence), the points inside the label's box grown by 0.3 m are put in the box's frame;
the door panels (the middle half of the length, 0.35-0.85 m above the box's bottom) give the
side's offset |y| - width/2, the ends (the middle half of the width, same heights) the end's
offset |x| - length/2. Prints each sighting with 15+ such points and the medians: the figures
behind the shaped bodies' proportions (docs/sensor.md, "Vehicle bodies").

  python3 tools/analysis/kitti_label_offsets.py ../shared/data/kitti-tracking/training 0000
"""
import argparse
import collections
import math
import struct


def read_calib(path):
    cal = {}
    for line in open(path):
        if ':' in line:
            k, v = line.split(':', 1)
            cal[k.strip()] = [float(x) for x in v.split()]
    return cal


def inv3(m):
    a, b, c = m[0]
    d, e, f = m[1]
    g, h, i = m[2]
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    return [[(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det],
            [(f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det],
            [(d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det]]


def mv(m, v):
    return [sum(m[i][j] * v[j] for j in range(3)) for i in range(3)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('root', help='a KITTI tracking training folder (velodyne/, label_02/, calib/)')
    ap.add_argument('sequence', help='the sequence, e.g. 0000')
    ap.add_argument('--max-range', type=float, default=25.0)
    ap.add_argument('--step', type=int, default=3, help='every n-th labelled frame')
    a = ap.parse_args()
    cal = read_calib(f'{a.root}/calib/{a.sequence}.txt')
    r0 = [cal['R0_rect'][3 * i:3 * i + 3] for i in range(3)]
    tr = [cal['Tr_velo_to_cam'][4 * i:4 * i + 4] for i in range(3)]
    r0_inv, tr_inv, tr_t = inv3(r0), inv3([row[:3] for row in tr]), [row[3] for row in tr]

    def rect_to_velo(p):
        q = mv(r0_inv, p)
        return mv(tr_inv, [q[i] - tr_t[i] for i in range(3)])

    labels = collections.defaultdict(list)
    for line in open(f'{a.root}/label_02/{a.sequence}.txt'):
        f = line.split()
        if f[2] not in ('Car', 'Van'):
            continue
        h, w, length = map(float, f[10:13])
        centre = rect_to_velo(list(map(float, f[13:16])))
        labels[int(f[0])].append((int(f[1]), h, w, length, centre, -float(f[16]) - math.pi / 2))
    sides, ends = [], []
    for frame in sorted(labels)[::a.step]:
        data = open(f'{a.root}/velodyne/{a.sequence}/{frame:06d}.bin', 'rb').read()
        n = len(data) // 16
        pts = struct.unpack(f'{4 * n}f', data)
        for track, h, w, length, (cx, cy, cz), yaw in labels[frame]:
            rng = math.hypot(cx, cy)
            if rng > a.max_range:
                continue
            c, s = math.cos(yaw), math.sin(yaw)
            side, end = [], []
            for i in range(n):
                dx, dy = pts[4 * i] - cx, pts[4 * i + 1] - cy
                if abs(dx) > 4 or abs(dy) > 4:
                    continue
                lx, ly, lz = c * dx + s * dy, -s * dx + c * dy, pts[4 * i + 2] - cz
                if abs(lx) < length / 2 + 0.3 and abs(ly) < w / 2 + 0.3 and 0.35 < lz < 0.85:
                    if abs(lx) < length / 4:
                        side.append(abs(ly) - w / 2)
                    if abs(ly) < w / 4:
                        end.append(abs(lx) - length / 2)
            for name, offsets, out in (('side', side, sides), ('end', end, ends)):
                if len(offsets) >= 15:
                    offsets.sort()
                    out.append(offsets[len(offsets) // 2])
                    print(f'frame {frame} track {track} range {rng:.1f} m: {name} {out[-1]:+.3f} m ({len(offsets)} points)')
    for name, out in (('side', sides), ('end', ends)):
        out.sort()
        if out:
            print(f'{name}: median {out[len(out) // 2]:+.3f} m over {len(out)} sightings')


if __name__ == '__main__':
    main()
