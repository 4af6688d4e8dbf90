"""Map points and keyframes into the frame of the ground truth, where the eval's top view is drawn.

The evaluator reports its alignment but not the plane it fitted (metrics.json has the normal
only), so the whole world -> ground-truth map is recovered from the run's own poses: the
positions of the body the evaluator compared (the estimate's left camera, or the robot centre
through eval/config.json's robot_from_est) in the world frame, paired by time with the same
poses in eval/aligned_estimate.tum, give one similarity by Umeyama's closed form (Umeyama 1991,
Eqs. 38-43) -- the composition of the plane fit's rotation and the SE(2)/SE(3)/Sim(3)
alignment. Its in-plane residual says whether the recovered map is right (tiny, seed 1:
5e-5 m RMS for SURF and Stereo PTAM); a large one means the figure is drawn without the map
(the caller says so).
"""
import json
import os

import numpy as np


def read_tum(path):
    """N x 8 array: t tx ty tz qx qy qz qw (world_from_body)."""
    return np.loadtxt(path, ndmin=2, comments="#")


def quat_to_matrix(q):
    """Rotation matrices of N x 4 unit quaternions (x, y, z, w)."""
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=-1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=-1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=-1)], axis=1)


def umeyama(src, dst):
    """s, R, t minimising sum |dst - (s R src + t)|^2 (Umeyama 1991, Eqs. 38-43); src, dst N x 3."""
    mu_s, mu_d = src.mean(0), dst.mean(0)
    a, b = src - mu_s, dst - mu_d
    cov = b.T @ a / len(src)
    u, d, vt = np.linalg.svd(cov)
    sign = np.eye(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        sign[2, 2] = -1
    rot = u @ sign @ vt
    var_s = (a * a).sum() / len(src)
    scale = np.trace(np.diag(d) @ sign) / var_s
    return scale, rot, mu_d - scale * rot @ mu_s


def compared_positions(traj, eval_config, frame):
    """World positions of the body the evaluator compared: the estimate's, or the robot centre."""
    positions = traj[:, 1:4]
    if frame != "robot":
        return positions
    rfe = eval_config.get("robot_from_est")
    if not rfe:
        raise ValueError("eval/config.json: frame is robot but robot_from_est is null")
    r_robot_from_est = quat_to_matrix(np.array([rfe["quaternion_xyzw"]], dtype=float))[0]
    t_est_from_robot = -r_robot_from_est.T @ np.array(rfe["translation"], dtype=float)
    return positions + quat_to_matrix(traj[:, 4:8]) @ t_est_from_robot


class WorldToGroundTruth:
    """p_gt = scale * rotation @ p_world + translation, with the fit's in-plane (x, y) RMS residual [m]."""

    def __init__(self, scale, rotation, translation, rms, pairs):
        self.scale, self.rotation, self.translation, self.rms, self.pairs = scale, rotation, translation, rms, pairs

    def apply(self, points):
        return self.scale * points @ self.rotation.T + self.translation


def recover(eval_dir, metrics, view=(0, 1)):
    """The world -> ground-truth similarity of an eval/ folder of `vismap run`; its residual is
    measured in the VIEW plane (the two coordinates a top view draws)."""
    with open(os.path.join(eval_dir, "config.json")) as f:
        config = json.load(f)
    est = read_tum(metrics["inputs"]["estimate"])
    aligned = read_tum(os.path.join(eval_dir, "aligned_estimate.tum"))
    common, ie, ia = np.intersect1d(np.round(est[:, 0], 6), np.round(aligned[:, 0], 6), return_indices=True)
    if len(common) < 3:
        raise ValueError(f"{eval_dir}/aligned_estimate.tum: fewer than 3 poses share a time with the estimate")
    src = compared_positions(est[ie], config, metrics.get("frame", "camera"))
    dst = aligned[ia, 1:4]
    scale, rot, trans = umeyama(src, dst)
    # In-plane residual only: after a plane fit the aligned estimate is flat (z = 0), so z keeps
    # the poses' distances to the plane (metrics.json's plane.rms_distance), which the top view drops.
    residual = (dst - (scale * src @ rot.T + trans))[:, list(view)]
    return WorldToGroundTruth(scale, rot, trans, float(np.sqrt((residual ** 2).sum(1).mean())), len(common))


def read_ply_points(path):
    """x y z of an ASCII PLY (local_ba/map.ply, full_ba/map.ply)."""
    with open(path) as f:
        n = 0
        for line in f:
            if line.startswith("element vertex"):
                n = int(line.split()[2])
            if line.strip() == "end_header":
                break
        data = np.loadtxt(f, max_rows=n, ndmin=2) if n else np.zeros((0, 3))
    return data[:, :3]
