"""velopose.Scenario, velopose.evaluate and velopose.register_method against the command line.

Run by ctest (python_testbed) with PYTHONPATH=build/python, VELOPOSE_CLI=the velopose executable and
VELOPOSE_SCENARIOS=the repository's scenarios/. libsumo runs one simulation per process: each test closes its
scenario (a `with` block) before the next opens one.
"""

import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

import velopose

SCENARIOS = pathlib.Path(os.environ.get("VELOPOSE_SCENARIOS", pathlib.Path(__file__).parents[2] / "scenarios"))
CROWDED = SCENARIOS / "crowded-crossroads"

# The PCD's binary record (docs/formats.md): packed, little-endian.
PCD_DTYPE = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("intensity", "<f4"), ("ring", "<u2"),
                      ("time", "<f4"), ("label", "<u4")])


def cli(*args):
    path = os.environ.get("VELOPOSE_CLI")
    assert path, "VELOPOSE_CLI must name the velopose executable (ctest sets it)"
    return subprocess.run([path, *map(str, args)], capture_output=True, text=True)


def read_pcd(path):
    data = pathlib.Path(path).read_bytes()
    end = data.index(b"DATA binary\n") + len(b"DATA binary\n")
    header = data[:end].decode()
    assert "FIELDS x y z intensity ring time label" in header
    return np.frombuffer(data[end:], dtype=PCD_DTYPE)


def test_frames_are_the_scans_simulate_writes(tmp_path):
    out = tmp_path / "sim"
    r = cli("simulate", CROWDED, "--frames", 2, "--seed", 3, "--return-model", "calibrated", "--out", out)
    assert r.returncode == 0, r.stderr
    with velopose.Scenario(CROWDED, seed=3, frames=2, return_model="calibrated") as s:
        assert len(s) == 2 and s.seed == 3 and s.name == "crowded-crossroads"
        frames = list(s)
    assert [f.index for f in frames] == [0, 1]
    for f in frames:
        pcd = read_pcd(out / "scans" / f"{f.index:06d}.pcd")
        assert f.points.shape == pcd.shape and len(pcd) > 50000
        assert f.points.dtype.names == PCD_DTYPE.names
        for name in PCD_DTYPE.names:  # byte for byte, field by field
            assert np.ascontiguousarray(f.points[name]).tobytes() == pcd[name].tobytes(), name
        assert (f.points["label"] > 0).sum() > 1000  # vehicles in view
        labels = json.loads((out / "labels" / f"{f.index:06d}.json").read_text())
        assert f.labels == labels
        assert f.ego_pose == labels["sensor_pose_world"]
        assert f.time == pytest.approx(labels["time_start"])
    # The scenario is closed: a new one can be opened, and it gives the same bytes.
    with velopose.Scenario(CROWDED, seed=3, frames=1, return_model="calibrated", threads=1) as s:
        again = next(iter(s))
        assert again.points.tobytes() == frames[0].points.tobytes()
        with pytest.raises(StopIteration):
            next(s)


def test_one_sumo_scenario_at_a_time():
    with velopose.Scenario(CROWDED, frames=1):
        with pytest.raises(velopose.SumoError, match="another SUMO simulation is running in this process"):
            velopose.Scenario(CROWDED, frames=1)
    s = velopose.Scenario(CROWDED, frames=1)
    s.close()
    with pytest.raises(ValueError, match="the scenario is closed"):
        next(s)


def test_evaluate_gives_the_summary_the_cli_writes(tmp_path):
    out = tmp_path / "cli"
    r = cli("evaluate", CROWDED, "--frames", 3, "--methods", "lfm,lshape", "--no-timing", "--out", out)
    assert r.returncode == 0, r.stderr
    expected = json.loads((out / "summary.json").read_text())
    seen = []
    mem = velopose.evaluate(CROWDED, methods=["lfm", "lshape"], frames=3, timing=False,
                            progress=lambda k, n, estimates: seen.append((k, n)))
    assert seen == [(0, 3), (1, 3), (2, 3)]
    assert mem["methods"] == expected["methods"]
    assert mem["methods"]["lfm"]["count"] > 80
    folder = velopose.evaluate(CROWDED, methods=["lfm", "lshape"], frames=3, timing=False, out=tmp_path / "py")
    assert folder["methods"] == expected["methods"]
    assert (tmp_path / "py" / "objects.csv").read_text() == (out / "objects.csv").read_text()


def lshape_in_python(points, info):
    """The built-in lshape, called from Python: the same answers as the built-in method in the same run."""
    e = velopose.estimate(points, method="lshape", seed=info["seed"])
    if e["status"] != "ok":
        return None
    return {k: e[k] for k in ("x", "y", "yaw", "length", "width", "score")}


def test_a_python_method_is_scored_beside_the_built_in_ones():
    velopose.register_method("py-lshape", lshape_in_python)
    assert "py-lshape" in velopose.methods()
    s = velopose.evaluate(CROWDED, methods=["lshape", "py-lshape"], frames=2, timing=False)["methods"]
    ours, builtin = s["py-lshape"], s["lshape"]
    assert ours["count"] == builtin["count"] > 50
    for key in ("position_error_mean", "orientation_error_mean", "orientation_under_5deg", "failures"):
        assert ours[key] == builtin[key], key

    # Registered again, the name runs the new function; one that raises fails its estimates with its message.
    def broken(points, info):
        raise RuntimeError("no pose today")

    velopose.register_method("py-lshape", broken)
    s = velopose.evaluate(CROWDED, methods=["py-lshape"], frames=1, timing=False)["methods"]["py-lshape"]
    assert s["count"] > 20 and s["ok"] == 0 and s["failures"] == s["count"]
    cluster = np.array([[10.0, 0.0, -1.0], [10.0, 1.0, -1.0], [11.0, 1.0, -1.0]] * 5)
    e = velopose.estimate(cluster, method="py-lshape")
    assert e["status"] == "error" and "no pose today" in e["reason"]

    velopose.register_method("py-centroid", lambda p, info: {"x": float(p[:, 0].mean()), "y": float(p[:, 1].mean()),
                                                             "yaw": math.atan2(1, 1)})
    e = velopose.estimate(cluster, method="py-centroid")
    assert e["status"] == "ok" and e["x"] == pytest.approx(10 + 1 / 3, abs=1e-6) and e["yaw"] == pytest.approx(math.pi / 4)
    with pytest.raises(ValueError, match="built-in"):
        velopose.register_method("lfm", lshape_in_python)
    with pytest.raises(TypeError):
        velopose.register_method("py-x", 3)


def test_bad_arguments_give_the_cli_messages(tmp_path):
    missing = tmp_path / "nowhere"
    r = cli("simulate", missing, "--out", tmp_path / "o")
    assert r.returncode == 2
    cli_message = r.stderr.strip().removeprefix("velopose simulate: ")
    with pytest.raises(velopose.InputError) as e:
        velopose.Scenario(missing)
    assert str(e.value) == cli_message
    r = cli("evaluate", CROWDED, "--out", tmp_path / "o", "--methods", "lfm,nope")
    assert r.returncode == 2
    with pytest.raises(ValueError) as e:
        velopose.evaluate(CROWDED, methods=["lfm", "nope"], frames=1)
    known = velopose.methods()
    assert str(e.value) == "unknown method 'nope' (known: " + ", ".join(known) + ", exec:PROGRAM, track:METHOD)"
    # The command line knows the same methods but those this process registered (register_method above).
    builtin = [m for m in known if not m.startswith("py-")]
    assert "unknown method 'nope' (known: " + ", ".join(builtin) + ", exec:PROGRAM, track:METHOD)" in r.stderr
    with pytest.raises(velopose.InputError, match="^return_model: expected ideal or calibrated, got 'perfect'$"):
        velopose.Scenario(CROWDED, return_model="perfect")
    with pytest.raises(velopose.InputError, match="^segmentation: expected oracle or clusters, got 'magic'$"):
        velopose.evaluate(CROWDED, segmentation="magic")
    with pytest.raises(velopose.InputError, match="^frames: must be >= 1, got 0$"):
        velopose.Scenario(CROWDED, frames=0)


def test_the_example_saves_scans_and_scores_its_method(tmp_path):
    import sys
    example = pathlib.Path(__file__).parents[2] / "tools" / "examples" / "python_testbed.py"
    r = subprocess.run([sys.executable, str(example), "--frames", "2", "--out", str(tmp_path / "scans.npz")],
                       capture_output=True, text=True, env=os.environ.copy())
    assert r.returncode == 0, r.stderr
    scans = np.load(tmp_path / "scans.npz")
    assert sorted(scans.files) == ["boxes_000000", "boxes_000001", "points_000000", "points_000001"]
    assert scans["points_000001"].dtype.names == PCD_DTYPE.names and len(scans["points_000001"]) > 50000
    assert scans["boxes_000000"].shape[1] == 6 and len(scans["boxes_000000"]) > 50
    rows = {line.split("|")[1].strip(): line for line in r.stdout.splitlines() if line.startswith("| ")}
    assert {"centroid-box", "lfm-sized", "lshape"} <= set(rows)
