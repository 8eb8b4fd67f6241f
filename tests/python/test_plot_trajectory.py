"""examples/plot_trajectory.py: the KITTI segment error on known cases, the PNG, bad inputs."""
import subprocess
import sys

import numpy as np
import pytest

import plot_trajectory
from conftest import REPO, png_size, write_poses

SCRIPT = REPO / "examples" / "plot_trajectory.py"


def straight(frames, step=1.0):
    """Camera-frame poses 1 m apart along z (forward), no rotation."""
    poses = np.tile(np.eye(4), (frames, 1, 1))
    poses[:, 2, 3] = step * np.arange(frames)
    return poses


def curve(frames):
    """A left turn in the x-z plane, 1 m a frame, rotating about y (down)."""
    poses = []
    heading = 0.0
    position = np.zeros(3)
    for _ in range(frames):
        c, s = np.cos(heading), np.sin(heading)
        p = np.eye(4)
        p[:3, :3] = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
        p[:3, 3] = position
        poses.append(p)
        position = position + p[:3, :3] @ np.array([0.0, 0.0, 1.0])
        heading += 0.004
    return np.array(poses)


def test_a_result_equal_to_the_ground_truth_has_no_error():
    gt = curve(350)
    errors = plot_trajectory.segment_errors(gt, gt.copy())
    # 349 m of path: the lengths that fit, not the ones that do not.
    assert sorted(errors) == [100, 200, 300]
    for t, r, segments in errors.values():
        assert t == pytest.approx(0.0, abs=1e-9) and r == pytest.approx(0.0, abs=1e-7)
        assert segments > 0


def test_a_constant_scale_error_gives_that_error_per_segment():
    gt = straight(350)
    scale = 0.02
    result = gt.copy()
    result[:, :3, 3] *= 1.0 + scale
    errors = plot_trajectory.segment_errors(gt, result)
    for length, (t, r, _) in errors.items():
        # A segment ends at the first frame beyond L: L + 1 m of 1 m steps, scaled by `scale`.
        assert t == pytest.approx(100.0 * scale * (length + 1) / length, rel=1e-9)
        assert r == pytest.approx(0.0, abs=1e-9)


def test_a_rotation_drift_shows_as_rotation_error():
    gt = straight(250)
    result = curve(250)  # same 1 m steps, turning 0.004 rad a frame
    errors = plot_trajectory.segment_errors(gt, result)
    for length, (_, r, _) in errors.items():
        # The heading changes by 0.004 rad per frame over the L + 1 frames of a segment.
        assert r == pytest.approx(np.degrees(0.004 * (length + 1)) / length * 100.0, rel=1e-6)


def test_the_script_writes_a_png_with_a_result_per_file(tmp_path):
    gt = curve(260)
    write_poses(tmp_path / "gt.txt", gt)
    noisy = gt.copy()
    noisy[:, :3, 3] *= 1.01
    write_poses(tmp_path / "kiss.txt", noisy)
    write_poses(tmp_path / "sage.txt", gt)
    out = tmp_path / "plot.png"
    r = subprocess.run([sys.executable, str(SCRIPT), str(tmp_path / "gt.txt"),
                        str(tmp_path / "kiss.txt"), str(tmp_path / "sage.txt"), "-o", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert out.stat().st_size > 0
    width, height = png_size(out)
    assert width > 500 and height > 200
    assert "kiss.txt: translation error per segment 100m=" in r.stdout
    assert "sage.txt: translation error per segment 100m=0.000%" in r.stdout


@pytest.mark.parametrize("content, message", [
    (None, "missing.txt: cannot read"),
    ("1 0 0 0 0 1 0 0 0 0 1\n", "bad.txt:1: 11 values, a KITTI pose has 12"),
    ("1 0 0 0 0 1 0 0 0 0 1 x\n", "bad.txt:1: not a number"),
    ("1 0 0 0 0 1 0 0 0 0 1 0\n", "bad.txt: 1 poses, the ground truth"),
])
def test_bad_pose_files_are_named(tmp_path, content, message):
    write_poses(tmp_path / "gt.txt", straight(3))
    name = "missing.txt" if content is None else "bad.txt"
    if content is not None:
        (tmp_path / name).write_text(content)
    r = subprocess.run([sys.executable, str(SCRIPT), str(tmp_path / "gt.txt"), str(tmp_path / name),
                        "-o", str(tmp_path / "out.png")], capture_output=True, text=True)
    assert r.returncode == 1
    assert message in r.stderr and str(tmp_path / name) in r.stderr
    assert not (tmp_path / "out.png").exists()
