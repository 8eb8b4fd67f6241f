"""Reading the KITTI odometry layout's text files: poses (3 x 4, row-major, per line), calib.txt."""
from pathlib import Path

import numpy as np


def read_poses(path):
    """The poses of a KITTI pose file as an (N, 4, 4) array."""
    rows = np.loadtxt(path, ndmin=2)
    poses = np.tile(np.eye(4), (len(rows), 1, 1))
    poses[:, :3, :4] = rows.reshape(-1, 3, 4)
    return poses


def read_tr(calib):
    """calib.txt's Tr (LiDAR -> camera 0) as a 4 x 4 matrix; None when the file or the line is
    missing."""
    calib = Path(calib)
    if not calib.exists():
        return None
    for line in open(calib):
        if line.startswith("Tr:"):
            tr = np.eye(4)
            tr[:3, :4] = np.array(line.split()[1:], dtype=float).reshape(3, 4)
            return tr
    return None


def require_tr(calib):
    """read_tr, or exit naming the file when it or its Tr line is missing."""
    tr = read_tr(calib)
    if tr is None:
        raise SystemExit(f"{calib}: missing, or without a Tr line")
    return tr


def to_lidar_frame(poses, tr):
    """Camera-0-frame poses (what poses.txt holds) in the LiDAR frame: Tr^-1 P Tr."""
    return np.linalg.inv(tr) @ poses @ tr
