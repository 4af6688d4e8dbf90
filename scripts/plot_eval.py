#!/usr/bin/python3
"""Draws the figures of an eval/ folder (thesis Figs. 6.8-6.19 style):
top view of the aligned estimate over the ground truth, and the ATE histogram.

Usage: scripts/plot_eval.py EVAL_DIR [--title T] [--floorplan floorplan.json]
Writes EVAL_DIR/topview.png and EVAL_DIR/histogram.png.
The functions draw_topview and draw_histogram are also used by scripts/report.py.
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_eval(eval_dir):
    """metrics.json and errors.csv (t, gt_x, gt_y, gt_z, est_x, est_y, est_z, error) of EVAL_DIR."""
    metrics_path = os.path.join(eval_dir, "metrics.json")
    errors_path = os.path.join(eval_dir, "errors.csv")
    for p in (metrics_path, errors_path):
        if not os.path.exists(p):
            raise FileNotFoundError(f"{p}: missing (run vismap eval first)")
    with open(metrics_path) as f:
        metrics = json.load(f)
    return metrics, np.loadtxt(errors_path, delimiter=",", skiprows=1, ndmin=2)


def wall_segments(floorplan_path):
    """[[x0, y0, x1, y1], ...] of a floor plan JSON: lists, or the objects of `vismap synth`."""
    with open(floorplan_path) as f:
        walls = json.load(f).get("walls", [])
    return [[w["x0"], w["y0"], w["x1"], w["y1"]] if isinstance(w, dict) else list(w[:4]) for w in walls]


def draw_topview(ax, metrics, errors, walls=(), title="", axes=(0, 1)):
    """Ground truth, aligned estimate and start over the walls, equal axes, in the ground truth's
    frame; AXES: the two coordinates drawn (x, y; KITTI's camera frame: x, z)."""
    a, b = axes
    for w in walls:
        ax.plot([w[0], w[2]], [w[1], w[3]], color="0.75", lw=2)
    ax.plot(errors[:, 1 + a], errors[:, 1 + b], color="k", lw=1.2, label="ground truth")
    ax.plot(errors[:, 4 + a], errors[:, 4 + b], color="tab:red", lw=1.0, label="estimate (aligned)")
    ax.plot(errors[0, 1 + a], errors[0, 1 + b], marker="^", color="tab:blue", ms=9, ls="none", label="start")
    ax.set_aspect("equal")
    ax.set_xlabel(f"{'xyz'[a]} [m]")
    ax.set_ylabel(f"{'xyz'[b]} [m]")
    ax.grid(alpha=0.3)
    ate = metrics["ate"]
    ax.set_title(f"{title}\nATE {ate['mean']:.3f} ± {ate['std']:.3f} m, "
                 f"GT {metrics['length']['gt']:.1f} m, est {metrics['length']['est']:.1f} m")


def draw_histogram(ax, metrics, title=""):
    """metrics.json's ATE histogram with the mean and mean + 3 sigma."""
    ate = metrics["ate"]
    h = metrics["histogram"]
    edges = np.array(h["edges"])
    ax.bar(edges[:-1], h["counts"], width=np.diff(edges), align="edge", color="tab:gray", edgecolor="k")
    ax.axvline(ate["mean"], color="tab:red", label=f"mean {ate['mean']:.3f} m")
    ax.axvline(ate["mean"] + 3 * ate["std"], color="tab:red", ls="--", label="mean + 3σ")
    ax.set_xlabel("ATE [m]")
    ax.set_ylabel("samples")
    ax.legend()
    ax.set_title(f"{title}: error distribution ({metrics['matched']} samples)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("eval_dir")
    ap.add_argument("--title", default="")
    ap.add_argument("--floorplan", help="floor plan JSON with 'walls': [[x0, y0, x1, y1], ...] or "
                                        "[{\"x0\", \"y0\", \"x1\", \"y1\"}, ...] (vismap synth)")
    args = ap.parse_args()
    try:
        metrics, e = read_eval(args.eval_dir)
    except FileNotFoundError as err:
        sys.exit(f"plot_eval: {err}")

    fig, ax = plt.subplots(figsize=(7, 7))
    draw_topview(ax, metrics, e, wall_segments(args.floorplan) if args.floorplan else (), args.title)
    ax.legend(loc="best")
    fig.tight_layout()
    fig.savefig(os.path.join(args.eval_dir, "topview.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4))
    draw_histogram(ax, metrics, args.title)
    fig.tight_layout()
    fig.savefig(os.path.join(args.eval_dir, "histogram.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
