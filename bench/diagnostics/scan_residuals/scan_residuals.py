#!/usr/bin/env python3
"""How far each scan's points lie from the previous scan once the two are aligned by an odometry's
poses: the noise point-to-point ICP sees, on real KITTI frames and on simulated ones along the same
poses (bench/RESULTS.md, "Issue 13: scan-to-scan residuals, real against simulated").

    python3 scan_residuals.py SEQ POSES [--frames 11]

SEQ is a KITTI-layout sequence with calib.txt; POSES its odometry in the KITTI format (the frame of
the sequence's poses.txt, as sage_icp_kitti --output writes it). For each pair of consecutive scans
(points 5-40 m away): the distance to the nearest point of the previous scan, and, for every 20th
point, the distance to the plane of its 10 nearest neighbours there where they are planar (smallest
eigenvalue below a tenth of the middle one). Prints the means over the pairs of the medians and 90th
percentiles. numpy and scipy.
"""
import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
from kitti_files import read_poses, require_tr, to_lidar_frame  # noqa: E402 (bench/)


def scan(seq, i):
    return np.fromfile(seq / "velodyne" / f"{i:06d}.bin", np.float32).reshape(-1, 4)[:, :3].astype(float)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("sequence", type=Path)
    ap.add_argument("poses", type=Path)
    ap.add_argument("--frames", type=int, default=11)
    a = ap.parse_args()
    poses = to_lidar_frame(read_poses(a.poses), require_tr(a.sequence / "calib.txt"))
    stats = []
    for i in range(1, min(a.frames, len(poses))):
        before, now = scan(a.sequence, i - 1), scan(a.sequence, i)
        rel = np.linalg.inv(poses[i - 1]) @ poses[i]
        r = np.linalg.norm(now, axis=1)
        q = (now @ rel[:3, :3].T + rel[:3, 3])[(r > 5) & (r < 40)]
        tree = cKDTree(before)
        nearest, _ = tree.query(q, k=1)
        sample = q[::20]
        _, neighbours = tree.query(sample, k=10)
        plane = []
        for p, nb in zip(sample, neighbours):
            pts = before[nb]
            c = pts.mean(0)
            w, v = np.linalg.eigh(np.cov((pts - c).T))
            if w[0] < 0.1 * w[1]:
                plane.append(abs((p - c) @ v[:, 0]))
        plane = np.array(plane)
        stats.append((np.median(nearest), np.percentile(nearest, 90), np.median(plane),
                      np.percentile(plane, 90)))
    s = np.mean(stats, axis=0) * 100
    print(f"{a.sequence}: nearest point median {s[0]:.1f} cm, p90 {s[1]:.1f} cm; "
          f"point-to-plane median {s[2]:.2f} cm, p90 {s[3]:.2f} cm ({len(stats)} pairs)")


if __name__ == "__main__":
    main()
