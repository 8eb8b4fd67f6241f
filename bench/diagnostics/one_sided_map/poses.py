"""Pose helpers for the one-sided-map diagnosis (README.md beside this file).

    poses.py lidar SEQ OUT         the exact poses (poses_exact.txt, else poses.txt) in the LiDAR frame, re-based to frame 0: the
                                   oracle poses the patched pipeline reads (SAGE_ORACLE=OUT)
    poses.py absolute SEQ POSES    per frame, the registered pose's error along the direction of
                                   travel against poses_exact.txt (oracle runs: the map is exact,
                                   so each frame's error is its own)
    poses.py relative SEQ POSES    per frame, the error of the estimated motion along the true
                                   motion (odometry runs)
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
from kitti_files import read_poses, require_tr, to_lidar_frame  # noqa: E402 (bench/)


def exact(seq):
    # poses.txt is exact where the sequence has no pose noise (the ideal mode writes no poses_exact.txt)
    path = f"{seq}/poses_exact.txt"
    P = read_poses(path if os.path.exists(path) else f"{seq}/poses.txt")
    return np.linalg.inv(P[0]) @ P


def lidar(seq, out):
    tr = require_tr(f"{seq}/calib.txt")
    L = to_lidar_frame(exact(seq), tr)
    np.savetxt(out, L[:, :3, :].reshape(-1, 12))


def summary(errors_m):
    e = np.asarray(errors_m) * 1000.0
    return f"along mean {e.mean():+.2f} mm, median {np.median(e):+.2f}, rms {np.sqrt((e**2).mean()):.1f}"


def absolute(seq, poses):
    P, E = exact(seq), read_poses(poses)
    out = []
    for i in range(1, len(E) - 1):
        e = np.linalg.inv(P[i]) @ E[i]
        g = np.linalg.inv(P[i]) @ P[i + 1]
        out.append(e[:3, 3] @ (g[:3, 3] / np.linalg.norm(g[:3, 3])))
    print(summary(out))


def relative(seq, poses):
    P, E = exact(seq), read_poses(poses)
    out = []
    for i in range(1, len(E)):
        g = np.linalg.inv(P[i - 1]) @ P[i]
        s = np.linalg.inv(E[i - 1]) @ E[i]
        out.append((s[:3, 3] - g[:3, 3]) @ (g[:3, 3] / np.linalg.norm(g[:3, 3])))
    print(summary(out) + " per frame")


if __name__ == "__main__":
    {"lidar": lidar, "absolute": absolute, "relative": relative}[sys.argv[1]](*sys.argv[2:])
