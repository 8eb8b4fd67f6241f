#!/usr/bin/env python3
"""Side-by-side bird's-eye views of two labelled scans (docs/segmentation_kitti_vs_sim.png):

    render_comparison.py OUT.png LEFT.bin LEFT.label "left title" RIGHT.bin RIGHT.label "right title"

Each panel is +-50 m around the sensor, x forward up, points drawn low first so roofs stay on top,
coloured with SemanticKITTI's palette; a legend of the classes present below. Draws with the
helpers and colours of simulator/tools/render_scan.py (numpy and matplotlib).
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "simulator", "tools"))
from render_scan import bird_eye, figure, legend, read_scan  # noqa: E402

# Moving ids shown as their static class: the model does not tell moving from parked.
FOLD_MOVING = {252: 10, 253: 31, 254: 30, 255: 32, 256: 16, 257: 13, 258: 18, 259: 20}


def load(bin_file, label_file):
    points, labels = read_scan(bin_file, label_file)
    return points, np.array([FOLD_MOVING.get(int(l), int(l)) for l in labels], dtype=np.int64)


def main():
    if len(sys.argv) != 8:
        print(__doc__)
        return 2
    out = sys.argv[1]
    try:
        panels = [load(sys.argv[2], sys.argv[3]) + (sys.argv[4],),
                  load(sys.argv[5], sys.argv[6]) + (sys.argv[7],)]
    except (OSError, ValueError) as e:
        print("render_comparison.py: %s" % e, file=sys.stderr)
        return 1
    size, half, gap, title_h, legend_h = 720, 50.0, 16, 34, 120
    width, height = 2 * size + gap, title_h + size + legend_h
    plt, fig = figure(width, height)
    for k, (points, labels, title) in enumerate(panels):
        x0 = k * (size + gap) / width
        ax = fig.add_axes([x0, legend_h / height, size / width, size / height])
        bird_eye(ax, points, labels, half)
        fig.text(x0 + 8 / width, 1 - 8 / height, title, color="0.9", va="top", fontsize=12,
                 family="monospace")
    present = np.concatenate([p[1] for p in panels])
    legend(fig.add_axes([0.005, 0, 0.99, (legend_h - 10) / height]), np.unique(present),
           columns=6, shares=False)
    fig.savefig(out, dpi=100, facecolor=fig.get_facecolor())
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
