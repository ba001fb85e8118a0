"""Iterating a scenario's frames from Python against `velopose simulate --format none` for the same frames.

/usr/bin/python3 tests/benchmarks/python_iterate.py [--frames 200] [--rounds 3] [--scenario scenarios/crossroads]

Both run the same scenario, seed and frames on every core, alternately, `rounds` times; prints each wall time and the
medians' ratio (Python / command line). The command line writes each frame's labels (--format none writes no
points); Python makes each frame's points array (the scan's own buffer, no copy) and reads its length. Needs
velopose importable (the README's main command writes velopose.pth) and the velopose executable (--cli, default
build/tools/velopose).
"""

import argparse
import pathlib
import shutil
import statistics
import subprocess
import tempfile
import time

import velopose

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "crossroads"))
    ap.add_argument("--cli", default=str(ROOT / "build" / "tools" / "velopose"))
    a = ap.parse_args()
    cli_times, py_times = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(a.rounds):
            out = pathlib.Path(tmp) / "sim"
            shutil.rmtree(out, ignore_errors=True)
            t = time.perf_counter()
            subprocess.run([a.cli, "simulate", a.scenario, "--frames", str(a.frames), "--format", "none", "--out",
                            str(out)], check=True, capture_output=True)
            cli_times.append(time.perf_counter() - t)
            t = time.perf_counter()
            points = 0
            with velopose.Scenario(a.scenario, frames=a.frames) as s:
                for f in s:
                    points += len(f.points)
            py_times.append(time.perf_counter() - t)
            print(f"round {r + 1}: velopose simulate --format none {cli_times[-1]:.2f} s, "
                  f"Python {py_times[-1]:.2f} s ({a.frames} frames, {points} points)", flush=True)
    c, p = statistics.median(cli_times), statistics.median(py_times)
    print(f"median: command line {c:.2f} s, Python {p:.2f} s, Python / command line {p / c:.3f}")


if __name__ == "__main__":
    main()
