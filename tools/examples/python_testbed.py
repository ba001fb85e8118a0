"""The testbed from Python: a scenario's scans into a NumPy file, then a method of your own scored beside the
paper's.

    /usr/bin/python3 tools/examples/python_testbed.py [--frames 20] [--out scans.npz]

1. Plays scenarios/crowded-crossroads for --frames scans and saves every frame's points (the PCD's fields, one
   structured array per frame) and each vehicle's true box into one .npz file.
2. Registers `centroid_box` (the points' centroid, the heading of their principal axis) as a method and evaluates
   it against lfm-sized and lshape on the same frames, printing the table the command line prints.
"""

import argparse
import math
import pathlib

import numpy as np

import velopose

SCENARIO = pathlib.Path(__file__).resolve().parents[2] / "scenarios" / "crowded-crossroads"


def centroid_box(points, info):
    """A method of your own: the cluster's centroid and principal axis. `points` is (N, 3) float32 in the sensor
    frame; return x, y [m], yaw [rad] (and optionally length, width), or None when there is nothing to fit."""
    if len(points) < 3:
        return None
    xy = points[:, :2].astype(np.float64)
    centre = xy.mean(axis=0)
    cov = np.cov((xy - centre).T)
    w, v = np.linalg.eigh(cov)
    axis = v[:, np.argmax(w)]
    yaw = math.atan2(axis[1], axis[0])
    along = (xy - centre) @ axis
    across = (xy - centre) @ np.array([-axis[1], axis[0]])
    return {"x": float(centre[0]), "y": float(centre[1]), "yaw": yaw,
            "length": float(np.ptp(along)), "width": float(np.ptp(across))}


def save_scans(frames, out):
    arrays = {}
    with velopose.Scenario(SCENARIO, frames=frames) as scenario:
        for f in scenario:
            arrays[f"points_{f.index:06d}"] = f.points
            boxes = [(o["id"], o["pose"]["x"], o["pose"]["y"], o["pose"]["yaw"], o["length"], o["width"])
                     for o in f.labels["objects"]]
            arrays[f"boxes_{f.index:06d}"] = np.array(boxes, dtype=np.float64).reshape(-1, 6)
            print(f"\rframe {f.index + 1}/{len(scenario)}: {len(f.points)} points, {len(boxes)} vehicles", end="")
    print()
    np.savez_compressed(out, **arrays)
    print(f"{out}: {len(arrays) // 2} frames (points_NNNNNN: x y z intensity ring time label; "
          "boxes_NNNNNN: id x y yaw length width, sensor frame)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--out", default="scans.npz")
    a = ap.parse_args()
    save_scans(a.frames, a.out)
    velopose.register_method("centroid-box", centroid_box)
    summary = velopose.evaluate(SCENARIO, methods=["lfm-sized", "lshape", "centroid-box"], frames=a.frames)
    print("\n| method | estimates | position error mean (m) | orientation error mean (deg) | under 5 deg |")
    print("| --- | ---: | ---: | ---: | ---: |")
    for name, m in summary["methods"].items():
        print(f"| {name} | {m['count']} | {m['position_error_mean']:.3f} | "
              f"{math.degrees(m['orientation_error_mean']):.1f} | {100 * m['orientation_under_5deg']:.1f} % |")


if __name__ == "__main__":
    main()
