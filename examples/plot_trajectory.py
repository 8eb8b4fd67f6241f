#!/usr/bin/env python3
"""Plots odometry results against ground truth: the trajectories from above and the KITTI error
per segment length, one colour per result.

    plot_trajectory.py GT_POSES RESULT_POSES... -o OUT.png [--plane xz|xy] [--title TEXT]

Pose files are KITTI's: one 3 x 4 row-major [R | t] per line, each result with as many poses as
the ground truth. Poses in KITTI's camera frame (a sequence with calib.txt, as sage_icp_kitti and
the simulator write them: x right, y down, z forward) are seen from above in the x-z plane (the
default); LiDAR-frame poses (x forward, y left, z up; a scan folder without calib.txt) in x-y.

The error is the KITTI devkit's (evaluate_odometry.cpp, as sage_icp/eval/kitti_metric.hpp): from
every 10th frame, the first frame more than L metres further along the ground truth, for
L = 100, 200, ..., 800 m; the relative pose error over that segment, translation in % of L and
rotation in deg per 100 m, averaged per L. Lengths no segment fits (a sequence shorter than 800 m)
are left out. Needs numpy and matplotlib (Debian: python3-numpy python3-matplotlib).
"""
import argparse
import os
import sys

import numpy as np

LENGTHS = (100, 200, 300, 400, 500, 600, 700, 800)  # [m], the devkit's
STEP = 10  # frames between segment starts, the devkit's


class PoseFileError(Exception):
    """A missing or malformed pose file; the message names it."""


def read_poses(path):
    """(N, 4, 4) poses of a KITTI pose file."""
    try:
        with open(path) as f:
            text = f.read()
    except OSError as e:
        raise PoseFileError("%s: cannot read: %s" % (path, e.strerror or e)) from None
    poses = []
    for number, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            values = [float(v) for v in line.split()]
        except ValueError:
            raise PoseFileError("%s:%d: not a number in '%s'" % (path, number, line.strip())) from None
        if len(values) != 12:
            raise PoseFileError("%s:%d: %d values, a KITTI pose has 12" % (path, number, len(values)))
        if not np.all(np.isfinite(values)):
            raise PoseFileError("%s:%d: a value is not finite" % (path, number))
        pose = np.eye(4)
        pose[:3, :] = np.reshape(values, (3, 4))
        poses.append(pose)
    if not poses:
        raise PoseFileError("%s: no poses" % path)
    return np.array(poses)


def rotation_angle(r):
    """[rad] of a rotation matrix (the devkit's rotationError)."""
    return np.arccos(np.clip(0.5 * (np.trace(r) - 1.0), -1.0, 1.0))


def segment_errors(gt, result, lengths=LENGTHS, step=STEP):
    """{L: (translation error [%], rotation error [deg / 100 m], segments)} for every L some
    segment of the ground truth fits."""
    steps = np.linalg.norm(np.diff(gt[:, :3, 3], axis=0), axis=1)
    dist = np.concatenate([[0.0], np.cumsum(steps)])
    out = {}
    for length in lengths:
        t_err, r_err = [], []
        for first in range(0, len(gt), step):
            beyond = np.nonzero(dist > dist[first] + length)[0]
            if len(beyond) == 0:
                continue
            last = beyond[0]
            delta_gt = np.linalg.inv(gt[first]) @ gt[last]
            delta_result = np.linalg.inv(result[first]) @ result[last]
            error = np.linalg.inv(delta_result) @ delta_gt
            t_err.append(np.linalg.norm(error[:3, 3]) / length)
            r_err.append(rotation_angle(error[:3, :3]) / length)
        if t_err:
            out[length] = (100.0 * np.mean(t_err), np.degrees(np.mean(r_err)) * 100.0, len(t_err))
    return out


def plot(gt, results, out, plane="xz", title=""):
    """results: [(label, poses)]. Writes the PNG `out`."""
    import matplotlib

    matplotlib.use("Agg")  # no display needed
    import matplotlib.pyplot as plt

    a, b = {"xz": (0, 2), "xy": (0, 1)}[plane]
    fig, (top, t_ax, r_ax) = plt.subplots(1, 3, figsize=(15, 5),
                                         gridspec_kw={"width_ratios": (1.3, 1, 1)})
    top.plot(gt[:, a, 3], gt[:, b, 3], color="black", lw=2.0, label="ground truth")
    top.plot(gt[0, a, 3], gt[0, b, 3], "o", color="black", ms=6)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (label, poses) in enumerate(results):
        colour = colours[k % len(colours)]
        top.plot(poses[:, a, 3], poses[:, b, 3], color=colour, lw=1.2, label=label)
        errors = segment_errors(gt, poses)
        lengths = sorted(errors)
        t_ax.plot(lengths, [errors[L][0] for L in lengths], "o-", color=colour, label=label)
        r_ax.plot(lengths, [errors[L][1] for L in lengths], "o-", color=colour, label=label)
    top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("%s [m]" % plane[0])
    top.set_ylabel("%s [m]" % plane[1])
    top.set_title("trajectory from above")
    top.legend(fontsize="small")
    t_ax.set_title("translation error per segment")
    t_ax.set_xlabel("segment length [m]")
    t_ax.set_ylabel("translation error [%]")
    r_ax.set_title("rotation error per segment")
    r_ax.set_xlabel("segment length [m]")
    r_ax.set_ylabel("rotation error [deg / 100 m]")
    for ax in (t_ax, r_ax):
        ax.grid(alpha=0.3)
        ax.set_ylim(bottom=0.0)
        if not ax.lines or not len(ax.lines[0].get_xdata()):
            ax.text(0.5, 0.5, "ground truth shorter than 100 m", ha="center",
                    transform=ax.transAxes)
        else:
            ax.legend(fontsize="small")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("gt", metavar="GT_POSES", help="ground-truth KITTI pose file")
    ap.add_argument("results", metavar="RESULT_POSES", nargs="+",
                    help="KITTI pose files to compare (legend: their file names)")
    ap.add_argument("-o", "--output", required=True, metavar="OUT.png", help="PNG to write")
    ap.add_argument("--plane", choices=("xz", "xy"), default="xz",
                    help="plane seen from above: xz for KITTI camera-frame poses (default), xy "
                         "for LiDAR-frame poses")
    ap.add_argument("--title", default="", help="figure title")
    args = ap.parse_args(argv)
    try:
        gt = read_poses(args.gt)
        # The legend names each result by its file name, by its path where two names agree.
        names = [os.path.basename(p) for p in args.results]
        labels = [n if names.count(n) == 1 else p for n, p in zip(names, args.results)]
        results = []
        for path, label in zip(args.results, labels):
            poses = read_poses(path)
            if len(poses) != len(gt):
                raise PoseFileError("%s: %d poses, the ground truth %s has %d"
                                    % (path, len(poses), args.gt, len(gt)))
            results.append((label, poses))
        plot(gt, results, args.output, args.plane, args.title)
    except PoseFileError as e:
        print("plot_trajectory.py: %s" % e, file=sys.stderr)
        return 1
    except OSError as e:
        print("plot_trajectory.py: %s: cannot write: %s" % (args.output, e.strerror or e),
              file=sys.stderr)
        return 1
    for label, poses in results:
        errors = segment_errors(gt, poses)
        summary = " ".join("%dm=%.3f%%" % (L, errors[L][0]) for L in sorted(errors))
        print("%s: translation error per segment %s" % (label, summary or "none (< 100 m)"))
    print("wrote %s" % args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
