#!/usr/bin/python3
"""Find the part of Rawseeds Bicocca 2009-02-25b that the thesis evaluated (Table 6.1).

The thesis (§6.2, §6.6) evaluates a ~190 m part (ground-truth length 186.17 m) but never
gives its times. This script searches every window [t0, t1] of -GT-extended.csv whose
ground-truth length lies in 170..205 m, evaluates the two published solutions on it with the
Rawseeds method (solution interpolated at GT times, 2-D rigid least-squares alignment of the
positions, mean and N-1 std of the position errors), and ranks windows by the relative
squared distance to the thesis's figures: CI-Stereo Graph 1.12 +- 0.51 m, H-Trinocular
2.55 +- 1.14 m, GT length 186.17 m.

Usage: scripts/find_thesis_segment.py [DATA_DIR] [--step N]
DATA_DIR defaults to $VISMAP_DATA/rawseeds/Bicocca_2009-02-25b.
"""
import argparse
import os
import sys

import numpy as np

TARGETS = {"CI-GRAPH_Stereo": (1.12, 0.51), "H-SLAM_Trinocular": (2.55, 1.14)}
TARGET_LENGTH = 186.17


def ate_se2(x, y):
    """Rawseeds ATE: Umeyama 2-D rigid alignment of x onto y; mean and N-1 std of errors."""
    mx, my = x.mean(0), y.mean(0)
    u, _, vt = np.linalg.svd((y - my).T @ (x - mx))
    s = np.eye(2)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        s[1, 1] = -1
    r = u @ s @ vt
    e = np.linalg.norm(y - (x @ r.T + (my - r @ mx)), axis=1)
    return e.mean(), e.std(ddof=1)


def main():
    default = os.path.join(os.environ.get("VISMAP_DATA", "../shared/datasets"), "rawseeds/Bicocca_2009-02-25b")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("data", nargs="?", default=default)
    ap.add_argument("--step", type=int, default=5, help="window start/end step in GT samples (coarse pass)")
    args = ap.parse_args()
    gt_path = os.path.join(args.data, "Bicocca_2009-02-25b-GT-extended.csv")
    if not os.path.exists(gt_path):
        sys.exit(f"{gt_path}: missing (set VISMAP_DATA)")
    gt = np.loadtxt(gt_path, delimiter=",")
    t = gt[:, 0]
    dist = np.r_[0, np.cumsum(np.hypot(np.diff(gt[:, 1]), np.diff(gt[:, 2])))]
    est = {}
    for name in TARGETS:
        s = np.loadtxt(os.path.join(args.data, "solutions", name + ".csv"), delimiter=",")
        est[name] = (np.c_[np.interp(t, s[:, 0], s[:, 1]), np.interp(t, s[:, 0], s[:, 2])], s[0, 0], s[-1, 0])

    def score(i, j):
        length = dist[j] - dist[i]
        cost, row = ((length - TARGET_LENGTH) / TARGET_LENGTH) ** 2, [length]
        for name, (tm, ts) in TARGETS.items():
            m, sd = ate_se2(est[name][0][i:j + 1], gt[i:j + 1, 1:3])
            cost += ((m - tm) / tm) ** 2 + ((sd - ts) / ts) ** 2
            row += [m, sd]
        return cost, row

    def search(i_range, j_lo, step):
        out = []
        for i in i_range:
            for j in range(i + 50, len(t), step):
                length = dist[j] - dist[i]
                if length < 170:
                    continue
                if length > 205 or j >= j_lo[1]:
                    break
                if j < j_lo[0]:
                    continue
                c, row = score(i, j)
                out.append((c, i, j, row))
        return sorted(out)

    coarse = search(range(0, len(t), args.step), (0, len(t)), args.step)
    buckets = {}
    for c, i, j, row in coarse:
        buckets.setdefault(int((t[i] - t[0]) // 60), (c, i, j, row))
    print("best window per minute of start time (coarse):")
    for c, i, j, row in sorted(buckets.values())[:5]:
        print(f"  cost {c:.4f}  {t[i] - t[0]:7.1f}..{t[j] - t[0]:7.1f} s  L {row[0]:6.2f}  "
              f"CI {row[1]:.3f}+-{row[2]:.3f}  H {row[3]:.3f}+-{row[4]:.3f}")
    _, bi, bj, _ = coarse[0]
    fine = search(range(max(0, bi - args.step), bi + args.step + 1), (bj - args.step, bj + args.step + 1), 1)
    c, i, j, row = fine[0]
    print(f"thesis segment: t_start {t[i]:.6f} t_end {t[j]:.6f} ({t[i] - t[0]:.1f}..{t[j] - t[0]:.1f} s after start)")
    print(f"  cost {c:.5f}  GT length {row[0]:.2f} m  CI-GRAPH {row[1]:.3f} +- {row[2]:.3f}  "
          f"H-SLAM {row[3]:.3f} +- {row[4]:.3f}")


if __name__ == "__main__":
    main()
