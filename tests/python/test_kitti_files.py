"""bench/kitti_files.py: KITTI pose files read back as written, calib.txt's Tr found or reported
missing, and the LiDAR frame undoing the camera frame."""
import sys

import numpy as np
import pytest

from conftest import REPO, write_poses

sys.path.insert(0, str(REPO / "bench"))
from kitti_files import read_poses, read_tr, require_tr, to_lidar_frame  # noqa: E402


def pose(yaw, t):
    c, s = np.cos(yaw), np.sin(yaw)
    p = np.eye(4)
    p[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    p[:3, 3] = t
    return p


def test_poses_read_back_as_written_also_a_single_line(tmp_path):
    poses = [pose(0.1 * i, [i, 2.0 * i, -0.5 * i]) for i in range(3)]
    write_poses(tmp_path / "three.txt", poses)
    write_poses(tmp_path / "one.txt", poses[:1])
    assert read_poses(tmp_path / "three.txt").shape == (3, 4, 4)
    assert np.allclose(read_poses(tmp_path / "three.txt"), poses)
    assert np.allclose(read_poses(tmp_path / "one.txt"), poses[:1])


def test_tr_is_found_among_other_lines_or_reported_missing(tmp_path):
    tr = pose(0.3, [0.1, -0.2, 0.3])
    p0 = "P0: " + " ".join(["1"] * 12) + "\n"
    (tmp_path / "calib.txt").write_text(p0 + "Tr: " + " ".join("%.9e" % v for v in tr[:3].ravel()))
    assert np.allclose(read_tr(tmp_path / "calib.txt"), tr)
    assert read_tr(tmp_path / "absent.txt") is None
    (tmp_path / "no_tr.txt").write_text(p0)
    assert read_tr(tmp_path / "no_tr.txt") is None
    assert np.allclose(require_tr(tmp_path / "calib.txt"), tr)
    with pytest.raises(SystemExit, match="no_tr.txt: missing, or without a Tr line"):
        require_tr(tmp_path / "no_tr.txt")


def test_lidar_frame_undoes_the_camera_frame():
    tr = pose(0.7, [0.3, -0.1, 1.2])
    lidar = np.array([pose(0.05 * i, [3.0 * i, 0.2 * i, 0.0]) for i in range(4)])
    camera = tr @ lidar @ np.linalg.inv(tr)
    assert not np.allclose(camera, lidar)
    assert np.allclose(to_lidar_frame(camera, tr), lidar)
