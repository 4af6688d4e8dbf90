"""Fake `vismap run --out R` folders with known figures, for the report tests (report_*_test.py).

write_run(root, name, ...) writes R/eval (metrics.json, errors.csv, aligned_estimate.tum,
config.json, manifest.json), R/keyframes (manifest.json, frames.csv), R/local_ba (manifest.json,
trajectory_frames.tum, trajectory_keyframes.tum, map.ply), R/features/manifest.json and, with
loops=True, R/loop_candidates (manifest.json, nn_matrix.png). The path is a circle in the world
frame; the aligned estimate is it moved by GT_FROM_WORLD, a known similarity, so the report's
recovered map frame can be checked against it.
"""
import json
import math
import os
import zlib
import struct

GT_YAW_DEG, GT_SCALE, GT_TRANSLATION = 30.0, 1.0, (5.0, -2.0, 0.0)
N_FRAMES = 40


def gt_from_world(p):
    c, s = math.cos(math.radians(GT_YAW_DEG)), math.sin(math.radians(GT_YAW_DEG))
    x, y, z = p
    return (GT_SCALE * (c * x - s * y) + GT_TRANSLATION[0], GT_SCALE * (s * x + c * y) + GT_TRANSLATION[1],
            GT_SCALE * z + GT_TRANSLATION[2])


def png_bytes(width, height, grey):
    """A tiny valid greyscale PNG (stdlib only)."""
    raw = b"".join(b"\0" + bytes([grey(x, y) for x in range(width)]) for y in range(height))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def _dump(path, doc):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)


def _write(path, text):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)


def write_run(root, name, ate=(0.0456, 0.0123), lengths=(12.3456, 12.6012), counts=None, loops=None,
              full_ba_points=None, wall=None, descriptor=None, segment=""):
    """A run folder ROOT/NAME with these figures; returns its absolute path.

    counts: keyframes manifest counts (frames, lost_frames, map_points, reinitializations);
    loops: None or (accepted, true, false); wall: stage -> seconds."""
    run = os.path.abspath(os.path.join(root, name))
    counts = dict({"frames": N_FRAMES, "lost_frames": 2, "map_points": 15509, "reinitializations": 1,
                   "keyframes": 8}, **(counts or {}))
    wall = dict({"features": 12.5, "track": 30.25, "loops": 4.0, "full_ba": 2.5, "eval": 0.5}, **(wall or {}))
    times = [100.0 + 0.2 * i for i in range(N_FRAMES)]
    world = [(3.0 * math.cos(i / N_FRAMES * 2 * math.pi), 3.0 * math.sin(i / N_FRAMES * 2 * math.pi), 0.1 * (i % 3))
             for i in range(N_FRAMES)]
    traj = "".join(f"{t:.6f} {p[0]:.9f} {p[1]:.9f} {p[2]:.9f} 0 0 0 1\n" for t, p in zip(times, world))
    _write(os.path.join(run, "local_ba", "trajectory_frames.tum"), traj)
    _write(os.path.join(run, "local_ba", "trajectory_keyframes.tum"),
           "".join(line + "\n" for line in traj.splitlines()[::5]))
    aligned = [gt_from_world(p) for p in world]
    _write(os.path.join(run, "eval", "aligned_estimate.tum"),
           "".join(f"{t:.6f} {p[0]:.9f} {p[1]:.9f} {p[2]:.9f} 0 0 0 1\n" for t, p in zip(times, aligned)))
    _write(os.path.join(run, "eval", "errors.csv"), "t,gt_x,gt_y,gt_z,est_x,est_y,est_z,error\n" + "".join(
        f"{t:.6f},{p[0] + 0.01:.6f},{p[1]:.6f},0,{p[0]:.6f},{p[1]:.6f},0,0.01\n" for t, p in zip(times, aligned)))
    points = [(4.0 * math.cos(a / 10), 4.0 * math.sin(a / 10), 1.0) for a in range(63)]
    _write(os.path.join(run, "local_ba", "map.ply"),
           f"ply\nformat ascii 1.0\nelement vertex {len(points)}\nproperty float x\nproperty float y\n"
           "property float z\nend_header\n" + "".join(f"{x:.6f} {y:.6f} {z:.6f}\n" for x, y, z in points))
    _dump(os.path.join(run, "eval", "metrics.json"), {
        "ate": {"mean": ate[0], "std": ate[1], "rmse": math.hypot(*ate), "median": ate[0], "min": 0.0,
                "max": 3 * ate[0]},
        "matched": N_FRAMES, "length": {"gt": lengths[0], "est": lengths[1], "ratio": lengths[1] / lengths[0]},
        "frame": "camera", "histogram": {"edges": [0.0, 0.02, 0.04, 0.06], "counts": [10, 20, 10]},
        "inputs": {"estimate": os.path.join(run, "local_ba", "trajectory_frames.tum")}})
    _dump(os.path.join(run, "eval", "config.json"), {"frame": "camera", "robot_from_est": None})
    _dump(os.path.join(run, "eval", "manifest.json"), {"stage": "eval", "timings_s": {"read": wall["eval"] / 2,
                                                                                     "evaluate": wall["eval"] / 2}})
    _dump(os.path.join(run, "features", "manifest.json"), {"stage": "features", "timings_s": {"total": wall["features"]}})
    extra = {"dataset": {"descriptor": descriptor or "", "name": name}, "config": {"segment": segment}}
    _dump(os.path.join(run, "keyframes", "manifest.json"), {"stage": "keyframes", "counts": counts, "extra": extra})
    _dump(os.path.join(run, "local_ba", "manifest.json"), {
        "stage": "local_ba", "counts": counts, "extra": extra,
        "timings_s": {"total": wall["track"], "load_images": 1.5, "corners": 2.0}})
    rows = ["index,timestamp,status,quality,keyframe,attempted,found,inliers,sigma_px,new_points,reobserved,"
            "predict_s,associate_s,refine_s,map_building_s,local_ba_s,note"]
    for i, t in enumerate(times):
        kf = int(i % 5 == 0)
        rows.append(f"{i},{t:.6f},tracked,good,{kf},100,90,80,0.800,{300 * kf},50,0.001,0.002,0.003,"
                    f"{0.05 * kf:.6f},{0.1 * kf:.6f},")
    _write(os.path.join(run, "keyframes", "frames.csv"), "\n".join(rows) + "\n")
    if loops is not None:
        _dump(os.path.join(run, "loop_candidates", "manifest.json"), {
            "stage": "loop_candidates", "timings_s": {"total": wall["loops"]},
            "counts": {"accepted_loops": loops[0], "true_accepted": loops[1], "false_accepted": loops[2]}})
        with open(os.path.join(run, "loop_candidates", "nn_matrix.png"), "wb") as f:
            f.write(png_bytes(8, 8, lambda x, y: 255 if x == y else 40))
    if full_ba_points is not None:
        _dump(os.path.join(run, "full_ba", "manifest.json"), {
            "stage": "full_ba", "counts": {"map_points": full_ba_points}, "timings_s": {"total": wall["full_ba"]}})
    return run


def write_runs_json(path, study, entries):
    """runs.json as `vismap study report` writes it; ENTRIES: dicts overriding the defaults."""
    runs = []
    for e in entries:
        runs.append(dict({"id": e["id"], "dataset": "tiny_seed1", "preset": "tiny", "seed": 1, "variant": "surf_ptam",
                          "overrides": {}, "run_dir": "", "status": "done", "error": None}, **e))
    _dump(path, {"study": study, "study_file": "/abs/study.json", "runs": runs})
    return path
