#!/usr/bin/python3
"""Independent check of an HDF5 export (h5py + numpy, no project code).

usage: check_h5.py FILE.h5 SPEC.json

SPEC describes what the recording contained (from the test deployment), and this script
recomputes every expected value from the logger_test_source formulas
(tests/integration/logger/logger_test_source.hpp), keyed by each row's own capture stamp:

  {"episodes": [{"index": 0, "first_tick": 100, "last_tick": 1900, "tags": {...},
                 "health": "ok", "wrench_skip": 10, "eta_pause": [500, 700],
                 "cameras": ["left", "right"], "image_bytes": 300, "camera_fps": 30}]}

Exit status 0 when everything matches, 1 with a list of problems otherwise.
"""
import json
import math
import sys

import h5py
import numpy as np

problems = []


def check(cond, what):
    if not cond:
        problems.append(what)
    return cond


def close(name, got, want, tol=1e-12):
    got = np.asarray(got)
    want = np.asarray(want)
    if not check(got.shape == want.shape, f"{name}: shape {got.shape}, expected {want.shape}"):
        return
    if want.size:
        err = np.max(np.abs(got - want))
        check(err <= tol, f"{name}: max error {err:g} > {tol:g}")


def follower(k):
    a = 0.001 * k[:, None] + np.arange(7)[None, :]
    return np.sin(a), np.cos(a), 0.01 * k[:, None] - np.arange(7)[None, :]


def leader(k):
    return (np.sin(0.001 * k[:, None] + np.arange(7)[None, :]) + 0.01,
            2.0 * np.cos(0.002 * k[:, None] + np.arange(7)[None, :]))


def pose(k):
    a = 1e-4 * k
    z = np.zeros_like(a)
    pos = np.stack([0.1 + 1e-6 * k, z + 0.2, 0.3 - 1e-6 * k], axis=1)
    quat = np.stack([z, z, np.sin(a / 2), np.cos(a / 2)], axis=1)
    vel = np.tile(np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5]), (len(k), 1))
    return pos, quat, vel


def wrench(k):
    z = np.zeros_like(k, dtype=float)
    return np.stack([1e-3 * k, z + 2.0, z + 3.0, z + 0.1, z + 0.2, -1e-3 * k], axis=1)


def fff(k):
    z = np.zeros_like(k, dtype=float)
    return np.stack([z, z, -0.001 * k, np.sin(0.01 * k), np.cos(0.01 * k), z], axis=1)


def phase(k):
    return (k // 500) % 6


def dtype_is(name, ds, kind):
    check(ds.dtype == np.dtype(kind), f"{name}: dtype {ds.dtype}, expected {kind}")


def align_expected(ticks, stamps):
    return np.searchsorted(stamps, ticks, side="right") - 1


def check_episode(f, ep):
    g = f.get(f"episode_{ep['index']}")
    if not check(g is not None, f"episode_{ep['index']} missing"):
        return
    name = f"episode_{ep['index']}"
    ticks = np.arange(ep["first_tick"], ep["last_tick"] + 1, dtype=np.int64)
    ms = 1_000_000

    # Attributes: tags and health, numbers where numbers belong.
    for k, v in ep["tags"].items():
        check(str(g.attrs.get(k)) == v, f"{name}.attrs[{k}] = {g.attrs.get(k)!r}, expected {v!r}")
    check(str(g.attrs.get("health")) == ep["health"], f"{name}.attrs[health] = {g.attrs.get('health')!r}")
    check(int(g.attrs.get("index")) == ep["index"], f"{name}.attrs[index]")
    check(isinstance(g.attrs.get("index"), (np.integer, int)), f"{name}.attrs[index] is not an integer")
    check(abs(float(g.attrs.get("duration_s")) - (ep["last_tick"] - ep["first_tick"]) / 1000.0) < 1e-9,
          f"{name}.attrs[duration_s] = {g.attrs.get('duration_s')}")
    check(int(g.attrs.get("num_control_ticks")) == len(ticks), f"{name}.attrs[num_control_ticks]")

    obs = g["observations"]
    ts = obs["timestamps_ns"]
    dtype_is(f"{name}/observations/timestamps_ns", ts, "int64")
    check(np.array_equal(ts[()], ticks * ms), f"{name}: control timestamps are not the episode's ticks")
    q, dq, tau = follower(ticks.astype(float))
    for key, want in (("joint_positions", q), ("joint_velocities", dq), ("tau_ext", tau)):
        dtype_is(f"{name}/observations/{key}", obs[key], "float64")
        close(f"{name}/observations/{key}", obs[key][()], want)
        check(obs[key].attrs.get("units") in ("rad", "rad/s", "Nm"), f"{key} has no units attribute")
    p, qu, v = pose(ticks.astype(float))
    close(f"{name}/observations/ee_position", obs["ee_position"][()], p)
    close(f"{name}/observations/ee_quaternion_xyzw", obs["ee_quaternion_xyzw"][()], qu)
    close(f"{name}/observations/ee_velocity", obs["ee_velocity"][()], v)
    check(np.array_equal(obs["ee_pose_timestamps_ns"][()], ticks * ms), f"{name}: ee_pose stamps")
    check(obs["ee_position"].attrs.get("frame") == "O", f"{name}: ee_position frame attribute")

    # The wrench skipped every Nth tick: its own stamps, never the nominal clock.
    skip = ep["wrench_skip"]
    wt = ticks[ticks % skip != skip - 1]
    check(np.array_equal(obs["ee_wrench_timestamps_ns"][()], wt * ms), f"{name}: ee_wrench stamps")
    close(f"{name}/observations/ee_wrench", obs["ee_wrench"][()], wrench(wt.astype(float)))
    check(obs["ee_wrench"].shape == (len(wt), 6), f"{name}: ee_wrench shape {obs['ee_wrench'].shape}")

    act = g["actions"]
    lq, ldq = leader(ticks.astype(float))
    close(f"{name}/actions/joint_positions", act["joint_positions"][()], lq)
    close(f"{name}/actions/joint_velocities", act["joint_velocities"][()], ldq)
    check(np.array_equal(act["timestamps_ns"][()], ticks * ms), f"{name}: action stamps")

    sa = g["shared_autonomy"]
    a, b = ep["eta_pause"]
    et = ticks[(ticks < a) | (ticks >= b)]
    check(np.array_equal(sa["eta_timestamps_ns"][()], et * ms), f"{name}: eta stamps")
    close(f"{name}/shared_autonomy/eta", sa["eta"][()], (et % 1000) / 1000.0)
    check(sa["eta"].shape == (len(et),), f"{name}: eta shape {sa['eta'].shape}")
    skills = [s for s in sa["skill"].asstr()[()]]
    want_skill = ["wiggle" if k % 2000 < 1000 else "none" for k in et]
    check(skills == want_skill, f"{name}: skill names")
    close(f"{name}/shared_autonomy/f_ff", sa["f_ff"][()], fff(ticks.astype(float)))
    check(np.array_equal(sa["f_ff_timestamps_ns"][()], ticks * ms), f"{name}: f_ff stamps")
    dtype_is(f"{name}/shared_autonomy/phase", sa["phase"], "int32")
    check(np.array_equal(sa["phase"][()], phase(ticks)), f"{name}: phase values")
    close(f"{name}/shared_autonomy/lateral_force", sa["lateral_force"][()], 0.5 * phase(ticks))
    close(f"{name}/shared_autonomy/axial_force", sa["axial_force"][()], 1.0 + 1e-3 * ticks)
    close(f"{name}/shared_autonomy/depth", sa["depth"][()], -1e-5 * ticks)

    al = g["align"]
    for key, stamps in (("ee_pose", ticks * ms), ("ee_wrench", wt * ms), ("actions", ticks * ms),
                        ("eta", et * ms), ("f_ff", ticks * ms), ("phase", ticks * ms)):
        dtype_is(f"{name}/align/{key}", al[key], "int64")
        check(np.array_equal(al[key][()], align_expected(ticks * ms, stamps)), f"{name}: align/{key}")
    # During the eta pause the aligned row stays at the last sample before it.
    if a > ticks[0] and b <= ticks[-1]:
        k_in = np.where(ticks == a + 50)[0][0]
        check(et[al["eta"][k_in]] == a - 1, f"{name}: align/eta inside the pause")

    # Cameras: frames on the source's 30 fps clock that fall in the episode.
    period = 1e9 / ep["camera_fps"]
    frames = []
    t = 0.0
    while t <= ticks[-1] * ms:
        tick = int(math.ceil(t / ms))  # the first tick at or after the frame time
        if tick >= ticks[0]:
            frames.append(tick)
        t += int(period)
    frames = np.array(sorted(set(frames)), dtype=np.int64)
    for cam in ep["cameras"]:
        c = obs["images"].get(cam) if "images" in obs else None
        if not check(c is not None, f"{name}: no images for camera {cam}"):
            continue
        check(np.array_equal(c["timestamps_ns"][()], frames * ms), f"{name}: {cam} frame stamps")
        data = c["data"][()]
        check(len(data) == len(frames), f"{name}: {cam} has {len(data)} frames, expected {len(frames)}")
        for i, k in enumerate(frames[: len(data)]):
            want = ((k + 7 * np.arange(ep["image_bytes"])) & 0xFF).astype(np.uint8)
            if not check(data[i].dtype == np.uint8 and np.array_equal(data[i], want), f"{name}: {cam} frame {i} bytes"):
                break
        check(list(c["format"].asstr()[()]) == ["jpeg"] * len(frames), f"{name}: {cam} formats")
        check(int(c.attrs["width"]) == 640 and int(c.attrs["height"]) == 480, f"{name}: {cam} size attributes")
        check(np.array_equal(al[f"image_{cam}"][()], align_expected(ticks * ms, frames * ms)), f"{name}: align/image_{cam}")


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    spec = json.load(open(sys.argv[2]))
    with h5py.File(sys.argv[1], "r") as f:
        for key in ("format", "units", "frames", "time", "quaternion_convention", "clock"):
            check(key in f.attrs, f"root attribute {key} missing")
        check(f.attrs.get("format") == "SharedAssembly episodes", "root format attribute")
        check("joint_positions: rad" in str(f.attrs.get("units")), "units do not name joint_positions")
        check("O: follower robot base frame" in str(f.attrs.get("frames")), "frames do not define O")
        check(f.attrs.get("clock") == "simulated", f"clock attribute {f.attrs.get('clock')!r}")
        want = [f"episode_{e['index']}" for e in spec["episodes"]]
        check(list(f.keys()) == want, f"groups {list(f.keys())}, expected {want}")
        for ep in spec["episodes"]:
            check_episode(f, ep)
    print(json.dumps({"problems": problems}, indent=1))
    return 0 if not problems else 1


if __name__ == "__main__":
    sys.exit(main())
