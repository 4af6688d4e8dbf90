#!/usr/bin/python3
"""Draws the figures of an eval/ folder (thesis Figs. 6.8-6.19 style):
top view of the aligned estimate over the ground truth, and the ATE histogram.

Usage: scripts/plot_eval.py EVAL_DIR [--title T] [--floorplan floorplan.json]
Writes EVAL_DIR/topview.png and EVAL_DIR/histogram.png.
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("eval_dir")
    ap.add_argument("--title", default="")
    ap.add_argument("--floorplan", help="floor plan JSON with 'walls': [[x0, y0, x1, y1], ...]")
    args = ap.parse_args()
    metrics_path = os.path.join(args.eval_dir, "metrics.json")
    errors_path = os.path.join(args.eval_dir, "errors.csv")
    for p in (metrics_path, errors_path):
        if not os.path.exists(p):
            sys.exit(f"plot_eval: {p}: missing (run vismap eval first)")
    metrics = json.load(open(metrics_path))
    e = np.loadtxt(errors_path, delimiter=",", skiprows=1, ndmin=2)
    ate = metrics["ate"]

    fig, ax = plt.subplots(figsize=(7, 7))
    if args.floorplan:
        for w in json.load(open(args.floorplan)).get("walls", []):
            ax.plot([w[0], w[2]], [w[1], w[3]], color="0.75", lw=2)
    ax.plot(e[:, 1], e[:, 2], color="k", lw=1.2, label="ground truth")
    ax.plot(e[:, 4], e[:, 5], color="tab:red", lw=1.0, label="estimate (aligned)")
    ax.plot(e[0, 1], e[0, 2], marker="^", color="tab:blue", ms=9, ls="none", label="start")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="best")
    ax.set_title(f"{args.title}\nATE {ate['mean']:.3f} ± {ate['std']:.3f} m, "
                 f"GT {metrics['length']['gt']:.1f} m, est {metrics['length']['est']:.1f} m")
    fig.tight_layout()
    fig.savefig(os.path.join(args.eval_dir, "topview.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4))
    h = metrics["histogram"]
    edges = np.array(h["edges"])
    ax.bar(edges[:-1], h["counts"], width=np.diff(edges), align="edge", color="tab:gray", edgecolor="k")
    ax.axvline(ate["mean"], color="tab:red", label=f"mean {ate['mean']:.3f} m")
    ax.axvline(ate["mean"] + 3 * ate["std"], color="tab:red", ls="--", label="mean + 3σ")
    ax.set_xlabel("ATE [m]")
    ax.set_ylabel("samples")
    ax.legend()
    ax.set_title(f"{args.title}: error distribution ({metrics['matched']} samples)")
    fig.tight_layout()
    fig.savefig(os.path.join(args.eval_dir, "histogram.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
