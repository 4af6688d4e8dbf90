"""The figures of one run (thesis Ch. 6) as PNG files in the report's figures/<run>/ folder.

topview.png (estimate over ground truth with keyframes and map points, over the floor plan
when the dataset has one: scripts/plot_eval.py's drawing), histogram.png (plot_eval's), the
nearest-neighbour matrix of Fig. 5.7 (the loops stage's own loop_candidates/nn_matrix.png,
copied), timing.png (Figs. 6.20/6.21: per-frame times of keyframes/frames.csv) and
map_points.png (map points over time, from frames.csv and local_ba/local_ba.csv).
Each function returns a Figure (file name, caption); a figure whose data is absent is
returned with file None and a caption saying why.
"""
import csv
import json
import os
import shutil

import matplotlib
import matplotlib.collections

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import plot_eval  # noqa: E402
from report import map_frame  # noqa: E402

DPI = 100
# Sub-steps of frames.csv: tracking (Fig. 6.20, local localization) and map building (Fig. 6.21).
TRACK_STEPS = [("predict_s", "prediction"), ("associate_s", "association"), ("refine_s", "pose refinement")]
MAP_STEPS = [("map_building_s", "map building"), ("local_ba_s", "local BA")]
MAX_MAP_POINTS_DRAWN = 60000  # beyond it every k-th point (a PNG of 100k dots looks the same)


class Figure:
    def __init__(self, key, title, file=None, caption=""):
        self.key, self.title, self.file, self.caption = key, title, file, caption


def _save(fig, path):
    fig.tight_layout()
    partial = path + ".partial.png"
    fig.savefig(partial, dpi=DPI, metadata={"Software": None})  # no version stamp: same bytes each time
    plt.close(fig)
    os.replace(partial, path)


def read_frames_csv(path):
    """Columns of keyframes/frames.csv as numpy arrays (status and note as strings)."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    cols = {}
    for key in rows[0].keys() if rows else []:
        values = [r[key] for r in rows]
        try:
            cols[key] = np.array([float(v) for v in values])
        except ValueError:
            cols[key] = np.array(values)
    return cols


def floorplan_of(descriptor):
    """The floor plan JSON a dataset descriptor names (extra_files.floorplan), or None."""
    if not descriptor or not os.path.isfile(descriptor):
        return None
    try:
        with open(descriptor) as f:
            rel = json.load(f).get("extra_files", {}).get("floorplan")
    except (OSError, ValueError, AttributeError):
        return None
    if not rel:
        return None
    rel = rel.replace("${VISMAP_DATA}", os.environ.get("VISMAP_DATA", "${VISMAP_DATA}"))
    path = rel if os.path.isabs(rel) else os.path.join(os.path.dirname(os.path.abspath(descriptor)), rel)
    return path if os.path.isfile(path) else None


def _estimate_path(run_dir, metrics):
    """The trajectory the eval read: metrics.json's inputs.estimate, or the same file inside RUN_DIR."""
    given = metrics.get("inputs", {}).get("estimate", "")
    if os.path.isabs(given) and os.path.isfile(given):
        return given
    inside = os.path.join(run_dir, os.path.basename(os.path.dirname(given)), os.path.basename(given))
    if os.path.isfile(inside):
        return inside
    raise FileNotFoundError(f"{run_dir}: the estimate {given} of eval/metrics.json is missing")


def view_axes(errors):
    """The two ground-truth coordinates of a top view: all but the one of least spread (the
    height: z of Rawseeds and the presets, y of KITTI's camera frame), in x, y, z order."""
    drop = int(np.argmin(np.ptp(errors[:, 1:4], axis=0)))
    return tuple(k for k in range(3) if k != drop)


def topview(run, out_path):
    metrics, errors = plot_eval.read_eval(run.eval_dir())
    plan = floorplan_of(run.descriptor)
    walls = plot_eval.wall_segments(plan) if plan else []
    a, b = view_axes(errors)
    # The view: the path and the floor plan, not map points far away (KITTI sees 60 m deep).
    xs = np.concatenate([errors[:, 1 + a], errors[:, 4 + a]] + [np.array([w[0], w[2]]) for w in walls])
    ys = np.concatenate([errors[:, 1 + b], errors[:, 4 + b]] + [np.array([w[1], w[3]]) for w in walls])
    pad = 0.05 * max(float(np.ptp(xs)), float(np.ptp(ys)), 1.0)
    width, height = float(np.ptp(xs)) + 2 * pad, float(np.ptp(ys)) + 2 * pad
    fig, ax = plt.subplots(figsize=(8, float(np.clip(8 * height / width + 1.8, 3.5, 9.0))))
    notes = []
    stage = "full_ba" if os.path.isfile(os.path.join(run.run_dir, "full_ba", "map.ply")) else "local_ba"
    try:
        est_path = _estimate_path(run.run_dir, metrics)
        world_to_gt = map_frame.recover(run.eval_dir(), dict(metrics, inputs={"estimate": est_path}), (a, b))
        # The recovered map must reproduce the aligned estimate in the view's plane; 1 % of the
        # path's extent is far above the residual measured (5e-5 m on tiny, 18 m of path; KITTI
        # slice 3-D) and far below a wrong map, which is off by metres.
        if world_to_gt.rms > 0.01 * max(width, height):
            raise ValueError(f"world -> ground truth fit residual {world_to_gt.rms:.3f} m")
        points = world_to_gt.apply(map_frame.read_ply_points(os.path.join(run.run_dir, stage, "map.ply")))
        step = max(1, len(points) // MAX_MAP_POINTS_DRAWN)
        size = float(np.clip(20000.0 / max(len(points), 1), 0.8, 4.0))  # dots stay visible on a small map
        ax.scatter(points[::step, a], points[::step, b], s=size, color="tab:green", alpha=0.5, linewidths=0,
                   label=f"map points ({stage}, {len(points):,})")
        kf_path = os.path.join(os.path.dirname(est_path), "trajectory_keyframes.tum")
        if os.path.isfile(kf_path):
            kf = map_frame.read_tum(kf_path)
            body = world_to_gt.apply(map_frame.compared_positions(kf, _eval_config(run), metrics.get("frame")))
            ax.plot(body[:, a], body[:, b], "s", ms=2.5, color="tab:orange", ls="none",
                    label=f"keyframes ({len(kf)})")
    except (OSError, ValueError, KeyError) as e:
        notes.append(f"no map points drawn: {e}")
    if not walls:
        notes.append("no floor plan for this dataset")
    plot_eval.draw_topview(ax, metrics, errors, walls, run.id, (a, b))
    if walls:
        ax.plot([], [], color="0.75", lw=2, label="floor plan")
    ax.set_xlim(xs.min() - pad, xs.max() + pad)
    ax.set_ylim(ys.min() - pad, ys.max() + pad)
    legend = ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=3, fontsize=8)
    for handle in legend.legendHandles:
        if isinstance(handle, matplotlib.collections.PathCollection):
            handle.set_sizes([12])
    _save(fig, out_path)
    caption = (f"Top view in the ground truth's frame (eval/errors.csv, axes {'xyz'[a]}, {'xyz'[b]}), keyframes "
               f"and map points of {stage}/ moved into it by the evaluator's plane fit and alignment"
               + (f", over {os.path.basename(plan)}" if plan else "") + ". " + "; ".join(notes))
    return caption.strip()


def _eval_config(run):
    with open(os.path.join(run.eval_dir(), "config.json")) as f:
        return json.load(f)


def histogram(run, out_path):
    metrics, _ = plot_eval.read_eval(run.eval_dir())
    fig, ax = plt.subplots(figsize=(7, 4))
    plot_eval.draw_histogram(ax, metrics, run.id)
    _save(fig, out_path)
    return "ATE histogram (eval/metrics.json)."


def nn_matrix(run, out_path):
    src = os.path.join(run.run_dir, "loop_candidates", "nn_matrix.png")
    if not os.path.isfile(src):
        return None
    shutil.copyfile(src, out_path)
    return ("Nearest-neighbour structure of the keyframes (Fig. 5.7), drawn by the loops stage "
            "(loop_candidates/nn_matrix.png).")


def timing(run, out_path):
    f = read_frames_csv(os.path.join(run.run_dir, "keyframes", "frames.csv"))
    idx = f["index"]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    bottom = np.zeros(len(idx))
    for key, label in TRACK_STEPS:
        ms = f[key] * 1e3
        a1.bar(idx, ms, bottom=bottom, width=1.0, label=f"{label} (mean {ms.mean():.1f} ms)", linewidth=0)
        bottom += ms
    a1.set_ylabel("tracking [ms / frame]")
    a1.legend(fontsize=8, loc="upper right")
    a1.set_title(f"{run.id}: time per frame (Fig. 6.20 local localization, 6.21 map extension)")
    kf = f["keyframe"] > 0
    bottom = np.zeros(int(kf.sum()))
    for key, label in MAP_STEPS:
        ms = f[key][kf] * 1e3
        a2.bar(idx[kf], ms, bottom=bottom, width=2.0, label=f"{label} (mean {ms.mean() if len(ms) else 0:.0f} ms "
                                                             f"per keyframe)", linewidth=0)
        bottom += ms
    a2.set_ylabel("map building [ms / keyframe]")
    a2.set_xlabel("frame")
    a2.legend(fontsize=8, loc="upper right")
    _save(fig, out_path)
    totals = _timings(run)
    untimed = ", ".join(f"{k} {totals[k]:.1f} s" for k in ("load_images", "corners") if k in totals)
    return ("Per-frame wall time of the track stage's sub-steps (keyframes/frames.csv). Image loading and "
            "corner detection are timed per stage only" + (f" ({untimed} in total)" if untimed else "") + ".")


def _timings(run):
    path = os.path.join(run.run_dir, "local_ba", "manifest.json")
    with open(path) as f:
        return json.load(f).get("timings_s", {})


def map_points(run, out_path):
    f = read_frames_csv(os.path.join(run.run_dir, "keyframes", "frames.csv"))
    idx = f["index"]
    created = np.cumsum(f["new_points"])
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(idx, created, color="tab:blue", label=f"created ({int(created[-1]):,})")
    # local_ba.csv has one row per local BA, in the order of the frames whose local_ba_s > 0.
    ba_path = os.path.join(run.run_dir, "local_ba", "local_ba.csv")
    ba_frames = np.flatnonzero(f["local_ba_s"] > 0)
    ba = read_frames_csv(ba_path) if os.path.isfile(ba_path) else {}
    net_note = ""
    if "points_removed" in ba and len(ba["points_removed"]) == len(ba_frames):
        removed = np.zeros(len(idx))
        removed[ba_frames] = ba["points_removed"]
        net = created - np.cumsum(removed)
        ax.plot(idx, net, color="tab:green", label=f"in the map after local BA ({int(net[-1]):,})")
        net_note = ", less the outliers each local BA removed (local_ba/local_ba.csv)"
    final = run.table62[4] if run.table62 else None  # table62.COLUMNS: map points
    if final is not None:
        ax.axhline(final, color="tab:red", ls="--", lw=1, label=f"in the final map ({final:,})")
    ax.set_xlabel("frame")
    ax.set_ylabel("map points")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left")
    ax.set_title(f"{run.id}: map points over time")
    _save(fig, out_path)
    return ("Map points created up to each frame (cumulative new_points of keyframes/frames.csv)" + net_note
            + ", and the number in the final map (table 6.2's: after loop correction's merge when there is one).")


def draw_run(run, fig_dir):
    """All figures of one finished run into FIG_DIR; returns [Figure]."""
    out = []
    for key, title, name, draw in [("topview", "Top view", "topview.png", topview),
                                   ("histogram", "ATE histogram", "histogram.png", histogram),
                                   ("nn_matrix", "Nearest-neighbour matrix (Fig. 5.7)", "nn_matrix.png", nn_matrix),
                                   ("timing", "Time per frame (Figs. 6.20, 6.21)", "timing.png", timing),
                                   ("map_points", "Map points over time", "map_points.png", map_points)]:
        path = os.path.join(fig_dir, name)
        try:
            caption = draw(run, path)
        except (OSError, ValueError, KeyError, IndexError) as e:
            plt.close("all")
            out.append(Figure(key, title, None, f"not drawn: {e}"))
            continue
        if caption is None:
            out.append(Figure(key, title, None, "not drawn: this run has no loops stage (loop_candidates/)"))
        else:
            out.append(Figure(key, title, name, caption))
    return out
