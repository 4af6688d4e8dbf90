#!/usr/bin/python3
"""Why stereo methods measure the KITTI 01 slice ~11 % longer than its ground truth.

Independent of vismap's own code (OpenCV SIFT + PnP, Debian's python3-opencv): for every
frame pair, stereo SIFT matches on the same row give 3-D points z = f b / (d + d0); PnP
RANSAC on the next left image gives the motion; its length is compared with poses.txt.
Run once with all points, then with near points (d > 25 px) and far points (d < 12 px)
separately, for disparity offsets d0. A wrong baseline or a scaled ground truth scales
near and far alike; a disparity bias does not (it matters more the smaller d is).

Usage: scripts/kitti_scale_check.py [SLICE_DIR]
"""
import os
import sys

import numpy as np

try:
    import cv2
except ImportError:
    sys.exit("kitti_scale_check: needs Debian's python3-opencv (make deps installs it)")


def main():
    default = os.path.join(os.environ.get("VISMAP_DATA", "../shared/datasets"),
                           "kitti/sequences/01_frames_000000-000050")
    d = sys.argv[1] if len(sys.argv) > 1 else default
    if not os.path.exists(os.path.join(d, "calib.txt")):
        sys.exit(f"kitti_scale_check: {d}/calib.txt missing (set VISMAP_DATA)")
    p = {}
    for line in open(os.path.join(d, "calib.txt")):
        k, v = line.split(":", 1)
        p[k] = np.array(v.split(), float).reshape(3, 4)
    f, cx, cy = p["P0"][0, 0], p["P0"][0, 2], p["P0"][1, 2]
    b = -p["P1"][0, 3] / p["P1"][0, 0]
    gt = np.loadtxt(os.path.join(d, "poses.txt")).reshape(-1, 3, 4)
    n = len(gt)
    k_mat = np.array([[f, 0, cx], [0, f, cy], [0, 0, 1]])
    sift = cv2.SIFT_create(3000)
    bf = cv2.BFMatcher(cv2.NORM_L2)
    feats = []
    for i in range(n):
        li = cv2.imread(os.path.join(d, "image_0/%06d.png" % i), 0)
        ri = cv2.imread(os.path.join(d, "image_1/%06d.png" % i), 0)
        feats.append((sift.detectAndCompute(li, None), sift.detectAndCompute(ri, None)))

    dy = []
    stereo = []
    for (kl, dl), (kr, dr) in feats:
        disp = {}
        for a, c in bf.knnMatch(dl, dr, k=2):
            if a.distance < 0.8 * c.distance:
                pl, pr = kl[a.queryIdx].pt, kr[a.trainIdx].pt
                if abs(pl[1] - pr[1]) < 1.0 and pl[0] - pr[0] > 1.0:
                    disp[a.queryIdx] = pl[0] - pr[0]
                    dy.append(pl[1] - pr[1])
        stereo.append(disp)
    temporal = []
    for i in range(n - 1):
        (kl, dl), _ = feats[i]
        (kn, dn), _ = feats[i + 1]
        pairs = [(a.queryIdx, a.trainIdx) for a, c in bf.knnMatch(dl, dn, k=2)
                 if a.distance < 0.8 * c.distance and a.queryIdx in stereo[i]]
        temporal.append(pairs)

    def gt_step(i):
        a, bm = np.eye(4), np.eye(4)
        a[:3], bm[:3] = gt[i], gt[i + 1]
        return np.linalg.norm((np.linalg.inv(bm) @ a)[:3, 3])

    def ratio(d0, keep):
        est, ref = 0.0, 0.0
        for i in range(n - 1):
            (kl, _), _ = feats[i]
            (kn, _), _ = feats[i + 1]
            obj, img = [], []
            for qi, ti in temporal[i]:
                disp = stereo[i][qi]
                if not keep(disp) or disp + d0 <= 0.5:
                    continue
                z = f * b / (disp + d0)
                u, v = kl[qi].pt
                obj.append([(u - cx) * z / f, (v - cy) * z / f, z])
                img.append(kn[ti].pt)
            if len(obj) < 8:
                continue
            ok, _, tv, _ = cv2.solvePnPRansac(np.array(obj), np.array(img), k_mat, None, reprojectionError=1.0,
                                              iterationsCount=500, confidence=0.999)
            if ok:
                est += np.linalg.norm(tv)
                ref += gt_step(i)
        return est / ref

    print(f"calibration: f {f:.3f} px, baseline {b:.4f} m; stereo row offset yl - yr: median {np.median(dy):+.3f} px")
    print(f"length ratio stereo/ground truth, all points: {ratio(0.0, lambda x: True):.4f}")
    print("  d0 [px]   near (d > 25 px)   far (d < 12 px)")
    for d0 in (0.0, 0.5, 1.0, 1.25, 1.5):
        print(f"  {d0:+6.2f}   {ratio(d0, lambda x: x > 25):16.4f}   {ratio(d0, lambda x: x < 12):15.4f}")


if __name__ == "__main__":
    main()
