#!/usr/bin/env python3
"""Issue 14's label-vote experiment (bench/RESULTS.md, "a majority vote of labels per voxel"):
writes a copy of a sequence's label set in which every point whose class is alone in its voxel
takes the voxel's majority class, when at least `--min-majority` points hold that class.

    label_vote.py SEQ [SEQ...] [--source labels_uniform_20] [--voxel 0.5] [--min-majority 3]

writes SEQ/<source>_vote/ (so `sage_icp_kitti SEQ --labels <source>_vote` runs on it) and prints
the share of points relabelled. SEQ must be a sequence this project generated (bench/cache/...):
never a directory of ../shared. Needs numpy (/usr/bin/python3 on Debian).
"""
import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np


def vote(points, labels, voxel, min_majority):
    """The voted labels (uint32, instance bits of relabelled points cleared) and how many changed."""
    sem = (labels & 0xFFFF).astype(np.int64)
    _, cell = np.unique(np.floor(points / voxel).astype(np.int64), axis=0, return_inverse=True)
    cell = cell.ravel()
    pairs, pair_of, pair_count = np.unique(cell * 65536 + sem, return_inverse=True,
                                           return_counts=True)
    pair_cell, pair_class = pairs // 65536, pairs % 65536
    # The most frequent class of each cell (the smallest id among equal counts).
    order = np.lexsort((pair_class, -pair_count, pair_cell))
    first = np.ones(len(order), bool)
    first[1:] = pair_cell[order][1:] != pair_cell[order][:-1]
    majority = np.zeros(cell.max() + 1, np.int64)
    majority_count = np.zeros(cell.max() + 1, np.int64)
    majority[pair_cell[order][first]] = pair_class[order][first]
    majority_count[pair_cell[order][first]] = pair_count[order][first]
    change = (pair_count[pair_of] == 1) & (majority_count[cell] >= min_majority) & \
        (majority[cell] != sem)
    out = labels.copy()
    out[change] = majority[cell][change].astype(np.uint32)
    return out, int(change.sum())


def one_frame(job):
    seq, source, target, voxel, min_majority, name = job
    points = np.fromfile(seq / "velodyne" / f"{name}.bin", np.float32).reshape(-1, 4)[:, :3]
    labels = np.fromfile(seq / source / f"{name}.label", np.uint32)
    if len(labels) != len(points):
        sys.exit(f"label_vote.py: {seq / source / name}.label has {len(labels)} labels for "
                 f"{len(points)} points")
    out, changed = vote(points, labels, voxel, min_majority)
    out.tofile(seq / target / f"{name}.label")
    return changed, len(labels)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sequences", nargs="+", type=Path)
    ap.add_argument("--source", default="labels_uniform_20")
    ap.add_argument("--voxel", type=float, default=0.5, help="vote cell edge [m]")
    ap.add_argument("--min-majority", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    if a.voxel <= 0 or a.min_majority < 1:
        sys.exit("label_vote.py: --voxel must be > 0 and --min-majority >= 1")
    for seq in a.sequences:
        if not (seq / a.source).is_dir() or not (seq / "velodyne").is_dir():
            sys.exit(f"label_vote.py: {seq} has no {a.source}/ or velodyne/")
        target = f"{a.source}_vote"
        (seq / target).mkdir(exist_ok=True)
        names = sorted(p.stem for p in (seq / a.source).glob("*.label"))
        jobs = [(seq, a.source, target, a.voxel, a.min_majority, n) for n in names]
        with ProcessPoolExecutor(a.jobs) as ex:
            done = list(ex.map(one_frame, jobs, chunksize=20))
        changed = sum(c for c, _ in done)
        total = sum(n for _, n in done)
        print(f"{seq.name}: {target}/, {len(names)} frames, {changed / max(total, 1):.4f} of the "
              f"points relabelled")


if __name__ == "__main__":
    main()
