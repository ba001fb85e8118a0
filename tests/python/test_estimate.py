"""velopose.estimate and friends against `velopose estimate` and against the truth of a synthetic cluster.

Run by ctest (python_estimate) with PYTHONPATH=build/python and VELOPOSE_CLI=the velopose executable.
"""

import json
import math
import os
import pathlib
import re
import subprocess
import threading
import time

import numpy as np
import pytest

import velopose

# The box the synthetic cluster is sampled from: centre [m], yaw [rad], size [m]; sensor at the origin.
TRUTH = {"x": 12.0, "y": 4.0, "yaw": 1.1, "length": 4.5, "width": 1.8}


def l_shaped_cluster(x, y, yaw, length, width, seed=0):
    """The two sides of the box that face the sensor, sampled every 5 cm on 6 rings from z = -1.4 to -0.4 m,
    with 1 cm of noise: an (N, 3) float64 array."""
    rng = np.random.default_rng(seed)
    c, s = math.cos(yaw), math.sin(yaw)
    centre = np.array([x, y])
    along, across = np.array([c, s]), np.array([-s, c])
    sides = []  # (first corner, last corner, outward normal)
    for sign in (1, -1):
        mid = centre + sign * along * length / 2
        sides.append((mid - across * width / 2, mid + across * width / 2, sign * along))
        mid = centre + sign * across * width / 2
        sides.append((mid - along * length / 2, mid + along * length / 2, sign * across))
    points = []
    for a, b, normal in sides:
        if np.dot(normal, -(a + b) / 2) <= 0:  # faces away from the sensor
            continue
        n = int(np.linalg.norm(b - a) / 0.05) + 1
        for t in np.linspace(0.0, 1.0, n):
            xy = a + t * (b - a)
            for z in np.linspace(-1.4, -0.4, 6):
                points.append([xy[0], xy[1], z])
    points = np.array(points)
    return points + rng.normal(0.0, 0.01, points.shape)


POINTS = l_shaped_cluster(**TRUTH)


def cli():
    path = os.environ.get("VELOPOSE_CLI")
    assert path, "VELOPOSE_CLI must name the velopose executable (ctest sets it)"
    return path


def write_pcd(path, points):
    """`points` as an ascii PCD v0.7 (float32 x y z), each value written so that it reads back to the same float32."""
    pts = np.asarray(points, dtype=np.float32)
    header = (
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
        f"COUNT 1 1 1\nWIDTH {len(pts)}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {len(pts)}\nDATA ascii\n"
    )
    body = "".join(f"{p[0]:.9g} {p[1]:.9g} {p[2]:.9g}\n" for p in pts)
    pathlib.Path(path).write_text(header + body)
    return str(path)


def run_cli(*args):
    return subprocess.run([cli(), "estimate", *map(str, args)], capture_output=True, text=True, check=False)


def cli_estimate(*args):
    r = run_cli(*args)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert len(lines) == 1, r.stdout
    return json.loads(lines[0])


def without_time(line):
    return {k: v for k, v in line.items() if k not in ("elapsed_ms", "file")}


@pytest.fixture(scope="module")
def cluster_pcd(tmp_path_factory):
    return write_pcd(tmp_path_factory.mktemp("cluster") / "l_shape.pcd", POINTS)


def test_module_imports_and_lists_the_methods():
    names = velopose.methods()
    assert "lfm" in names and "lfm-sized" in names and "lshape" in names
    assert all(isinstance(n, str) for n in names)
    r = subprocess.run([cli(), "--version"], capture_output=True, text=True, check=True)
    assert r.stdout.splitlines()[0] == "velopose " + velopose.__version__


def test_default_params_are_the_clis():
    r = run_cli("--print-params")
    assert r.returncode == 0, r.stderr
    assert velopose.default_params() == r.stdout
    assert "model:" in velopose.default_params()


@pytest.mark.parametrize("method", ["lfm", "lfm-sized", "lshape"])
def test_estimate_equals_the_cli(method, cluster_pcd):
    got = velopose.estimate(POINTS, method=method)
    want = cli_estimate("--method", method, "--seed", 1, cluster_pcd)
    assert set(got) == set(want) - {"file"}
    assert without_time(got) == without_time(want)
    assert isinstance(got["elapsed_ms"], float) and got["elapsed_ms"] >= 0
    assert got["status"] == "ok" and got["num_points"] == len(POINTS)


@pytest.mark.parametrize("seed", [0, 7])
def test_other_seeds_equal_the_cli(seed, cluster_pcd):
    got = velopose.estimate(POINTS, method="lfm", seed=seed)
    assert without_time(got) == without_time(cli_estimate("--method", "lfm", "--seed", seed, cluster_pcd))


@pytest.mark.parametrize("method", ["lfm", "lfm-sized", "lshape"])
def test_estimate_is_near_the_truth(method):
    e = velopose.estimate(POINTS, method=method)
    assert e["status"] == "ok", e["reason"]
    assert math.hypot(e["x"] - TRUTH["x"], e["y"] - TRUTH["y"]) < 0.3, e
    turn = abs(e["yaw"] - TRUTH["yaw"]) % math.pi
    assert min(turn, math.pi - turn) < math.radians(3), e


def test_sized_methods_report_a_size_and_lfm_none():
    assert "length" not in velopose.estimate(POINTS, method="lfm")
    e = velopose.estimate(POINTS, method="lshape")
    assert abs(e["length"] - TRUTH["length"]) < 0.2 and abs(e["width"] - TRUTH["width"]) < 0.2, e


def test_given_size_equals_the_cli_and_needs_the_size(cluster_pcd):
    got = velopose.estimate(POINTS, method="lfm-given-size", size=(4.5, 1.8))
    want = cli_estimate(cluster_pcd, "--method", "lfm-given-size", "--size", 4.5, 1.8)
    assert without_time(got) == without_time(want)
    assert (got["length"], got["width"]) == (4.5, 1.8)
    with pytest.raises(ValueError, match=r"lfm-given-size needs the vehicle's size"):
        velopose.estimate(POINTS, method="lfm-given-size")
    with pytest.raises(ValueError, match=r"size: expected \(length, width\)"):
        velopose.estimate(POINTS, method="lfm-given-size", size=(4.5,))
    with pytest.raises(ValueError, match=r"size: expected \(length, width\)"):
        velopose.estimate(POINTS, method="lfm-given-size", size=(60.0, 1.8))


def test_any_float_dtype_and_layout_gives_the_same_answer():
    want = without_time(velopose.estimate(POINTS))
    wide = np.zeros((len(POINTS), 6))
    wide[:, ::2] = POINTS  # a view with a stride of two columns
    for pts in (POINTS.astype(np.float32), np.asfortranarray(POINTS), wide[:, ::2], POINTS.tolist()):
        assert without_time(velopose.estimate(pts)) == want


def test_points_of_another_shape_raise_value_error():
    message = "points: expected an (N, 3) array of x, y, z [m], got shape (10, 2)"
    with pytest.raises(ValueError, match=re.escape(message)):
        velopose.estimate(np.zeros((10, 2)))
    with pytest.raises(ValueError, match=re.escape("got shape (30,)")):
        velopose.estimate(np.zeros(30))
    with pytest.raises(ValueError, match="real numbers"):
        velopose.estimate(np.array([["a", "b", "c"]]))


def test_a_point_no_sensor_returns_raises_input_error_as_the_cli_refuses_the_file(tmp_path):
    bad = POINTS.copy()
    bad[5] = [2000.0, 0.0, 0.0]
    r = run_cli(write_pcd(tmp_path / "far.pcd", bad))
    reason = json.loads(r.stdout)["reason"]
    with pytest.raises(velopose.InputError) as info:
        velopose.estimate(bad)
    assert str(info.value) == reason.replace(str(tmp_path / "far.pcd"), "points")
    assert "point 5 (2000, 0, 0) is farther than 1000 m" in str(info.value)
    bad[5] = [np.nan, 0.0, 0.0]
    with pytest.raises(velopose.InputError, match=r"^virtual_scan: point 5 \(nan, 0, 0\) is not finite"):
        velopose.estimate(POINTS, virtual_scan=bad)


def test_too_few_points_is_a_status_not_an_exception(tmp_path):
    got = velopose.estimate(POINTS[:2], method="lfm")
    want = cli_estimate("--method", "lfm", write_pcd(tmp_path / "two.pcd", POINTS[:2]))
    assert without_time(got) == without_time(want)
    assert got["status"] == "error" and got["reason"].startswith("too")


def test_unknown_method_raises_value_error_as_the_cli_refuses_it(cluster_pcd):
    with pytest.raises(ValueError) as info:
        velopose.estimate(POINTS, method="nope")
    assert str(info.value) == "unknown method 'nope' (known: " + " ".join(velopose.methods()) + ")"
    # The command line refuses the same name at parsing and lists the same methods.
    r = run_cli("--method", "nope", cluster_pcd)
    assert r.returncode == 2
    listed = re.search(r"--method: nope not in \{(.*)\}", r.stderr)
    assert listed, r.stderr
    assert listed.group(1).split(",") == velopose.methods()


def test_params_dict_changes_the_result_as_the_clis_file_does(cluster_pcd, tmp_path):
    default = velopose.estimate(POINTS, method="lfm")
    short = velopose.estimate(POINTS, method="lfm", params={"model": {"length": 3.0}})
    assert math.hypot(short["x"] - default["x"], short["y"] - default["y"]) > 0.2
    yaml = tmp_path / "short.yaml"
    yaml.write_text("model:\n  length: 3.0\n")
    want = without_time(cli_estimate("--method", "lfm", "--params", yaml, cluster_pcd))
    assert without_time(short) == want
    assert without_time(velopose.estimate(POINTS, method="lfm", params=str(yaml))) == want
    assert without_time(velopose.estimate(POINTS, method="lfm", params=yaml)) == want
    # numpy scalars and whole numbers for a real field read as the same value.
    assert without_time(velopose.estimate(POINTS, method="lfm", params={"model": {"length": np.float32(3)}})) == want
    assert without_time(velopose.estimate(POINTS, method="lfm", params={"model": {"length": 3}})) == want


def test_unknown_key_raises_input_error_naming_it(cluster_pcd, tmp_path):
    assert issubclass(velopose.InputError, ValueError)
    with pytest.raises(velopose.InputError) as info:
        velopose.estimate(POINTS, params={"model": {"lenght": 3.0}})
    assert str(info.value) == "params: key 'model.lenght': unknown key"
    with pytest.raises(velopose.InputError, match=r"params: key 'search.iterations': expected a value of the field"):
        velopose.estimate(POINTS, params={"search": {"iterations": 2.5}})
    # A file: the command line's message, without its "velopose estimate: " prefix.
    yaml = tmp_path / "typo.yaml"
    yaml.write_text("model:\n  lenght: 3.0\n")
    r = run_cli("--params", yaml, cluster_pcd)
    assert r.returncode == 2
    with pytest.raises(velopose.InputError) as info:
        velopose.estimate(POINTS, params=str(yaml))
    assert r.stderr == "velopose estimate: " + str(info.value) + "\n"
    assert "model.lenght" in str(info.value)


def test_invalid_value_raises_input_error(tmp_path):
    with pytest.raises(velopose.InputError, match=r"^params: "):
        velopose.estimate(POINTS, params={"model": {"length": -1.0}})
    with pytest.raises(TypeError, match=r"params\['model'\]\['length'\]"):
        velopose.estimate(POINTS, params={"model": {"length": object()}})


def test_virtual_scan_of_the_cluster_alone_is_the_default_and_an_occluder_matters():
    assert without_time(velopose.estimate(POINTS, method="petrovskaya", virtual_scan=POINTS)) == without_time(
        velopose.estimate(POINTS, method="petrovskaya")
    )
    # A wall between the sensor and the car: the virtual scan's rays end on it, none on the car.
    bearing = np.linspace(-0.2, 0.7, 400)
    wall = np.stack([6.0 * np.cos(bearing), 6.0 * np.sin(bearing), np.full_like(bearing, -1.0)], axis=1)
    hidden = velopose.estimate(POINTS, method="petrovskaya", virtual_scan=np.vstack([POINTS, wall]))
    assert without_time(hidden) != without_time(velopose.estimate(POINTS, method="petrovskaya"))
    with pytest.raises(ValueError, match=re.escape("virtual_scan: expected an (N, 3) array")):
        velopose.estimate(POINTS, virtual_scan=np.zeros((4, 4)))


def test_the_gil_is_released_while_estimating():
    # An estimate of a second or so (lfm-sized makes a likelihood field per size class first) in a thread, while this
    # thread runs Python code: if the estimate held the GIL, this thread would stand still for all of it.
    took = []

    def work():
        t0 = time.perf_counter()
        # Parameters no other call uses: the method is made here, not taken from estimate's cache.
        velopose.estimate(POINTS, method="lfm-sized", params={"search": {"iterations": 30}, "voxel_size": 0.0999})
        took.append(time.perf_counter() - t0)

    worker = threading.Thread(target=work)
    longest_pause, last = 0.0, time.perf_counter()
    worker.start()
    while worker.is_alive():
        now = time.perf_counter()
        longest_pause, last = max(longest_pause, now - last), now
    worker.join()
    assert longest_pause < took[0] / 2, (longest_pause, took[0])


def test_a_method_is_made_once_per_parameters_and_answers_alike():
    params = {"model": {"sigma": 0.0999}}  # no other test's
    t0 = time.perf_counter()
    first = velopose.estimate(POINTS, method="lfm-sized", params=params)
    made = time.perf_counter() - t0
    t0 = time.perf_counter()
    again = velopose.estimate(POINTS, method="lfm-sized", params=params)
    kept = time.perf_counter() - t0
    for key in first:
        if key != "elapsed_ms":
            assert again[key] == first[key], key
    # lfm-sized builds a likelihood field per size class when it is made: the second call skips that.
    assert kept < made / 3, (made, kept)
