#!/usr/bin/env python3
"""Renders one scan of a KITTI-layout sequence coloured by its labels, as a PNG.

    render_scan.py SEQUENCE_DIR FRAME OUT.png [--labels labels] [--title TEXT]

Top: a bird's-eye view (+-60 m around the sensor, points sorted by height so roofs stay on top).
Middle: the range image (azimuth x elevation). Bottom: a legend with each class's share of the
points. Colours are SemanticKITTI's palette, except moving vehicles, which are drawn bright red so
they stand out. Needs numpy and matplotlib (Debian: python3-numpy python3-matplotlib).
"""
import argparse
import os
import sys

import numpy as np

# SemanticKITTI colours (RGB). Moving vehicles: red, to tell them from parked ones.
COLOURS = {
    0: (0, 0, 0), 10: (100, 150, 245), 18: (80, 30, 180), 20: (255, 0, 0), 40: (255, 0, 255),
    44: (255, 150, 255), 48: (75, 0, 75), 49: (175, 0, 75), 50: (255, 200, 0), 51: (255, 120, 50),
    52: (255, 150, 0), 60: (150, 255, 170), 70: (0, 175, 0), 71: (135, 60, 0), 72: (150, 240, 80),
    80: (255, 240, 150), 81: (255, 0, 0), 99: (50, 255, 255), 252: (255, 30, 30),
    258: (255, 30, 30), 259: (255, 30, 30),
}
NAMES = {
    0: "unlabeled", 10: "car", 18: "truck", 20: "other-vehicle", 40: "road", 44: "parking",
    48: "sidewalk", 49: "other-ground", 50: "building", 51: "fence", 52: "other-structure",
    60: "lane-marking", 70: "vegetation", 71: "trunk", 72: "terrain", 80: "pole",
    81: "traffic-sign", 99: "other-object", 252: "moving-car", 258: "moving-truck",
    259: "moving-other-vehicle",
}

BACKGROUND = (18, 18, 22)
UNKNOWN = (128, 128, 128)
# The simulator's HDL-64E beams (sensor.hpp) [deg]: 32 from +2 deg down to -8.491 deg, then 32
# more, 1.5 upper steps lower, down to -24.9 deg.
_UPPER = (-8.491 - 2.0) / 31.0
_SPLIT = -8.491 + 1.5 * _UPPER
BEAMS = np.array([2.0 + i * _UPPER for i in range(32)] +
                 [_SPLIT + i * (-24.9 - _SPLIT) / 31.0 for i in range(32)])


def rgb(labels):
    """(N, 3) colours in [0, 1] of SemanticKITTI class ids."""
    ids, inverse = np.unique(labels, return_inverse=True)
    table = np.array([COLOURS.get(int(i), UNKNOWN) for i in ids], float).reshape(-1, 3) / 255.0
    return table[inverse]


def read_scan(bin_file, label_file):
    """(N, 4) float32 points and (N,) class ids (the low 16 bits of each label word)."""
    points = np.fromfile(bin_file, dtype="<f4").reshape(-1, 4)
    labels = np.fromfile(label_file, dtype="<u4")
    if len(labels) != len(points):
        raise ValueError("%s: %d labels for the %d points of %s"
                         % (label_file, len(labels), len(points), bin_file))
    return points, labels & 0xFFFF


def figure(width_px, height_px):
    import matplotlib

    matplotlib.use("Agg")  # no display needed
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(width_px / 100.0, height_px / 100.0), dpi=100)
    fig.patch.set_facecolor(np.array(BACKGROUND) / 255.0)
    return plt, fig


def bird_eye(ax, points, labels, half, title=""):
    """x forward up, y left left, low points first; the sensor as a white square."""
    order = np.argsort(points[:, 2], kind="stable")
    ax.scatter(-points[order, 1], points[order, 0], s=0.6, c=rgb(labels[order]), marker="s",
               linewidths=0)
    ax.plot([0], [0], "s", color="white", ms=4)
    ax.set_xlim(-half, half)
    ax.set_ylim(-half, half)
    ax.set_aspect("equal")
    ax.set_facecolor(np.array(BACKGROUND) / 255.0)
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)
    if title:
        ax.set_title(title, color="0.9", loc="left", fontsize=11, family="monospace")


def legend(ax, labels, columns, shares=True):
    """One swatch per class present (by share, or by id), with its name and share."""
    from matplotlib.patches import Rectangle

    ax.set_axis_off()
    ids, counts = np.unique(labels, return_counts=True)
    order = np.argsort(-counts, kind="stable") if shares else np.arange(len(ids))
    rows = max(1, (len(ids) + columns - 1) // columns)
    for k, i in enumerate(order):
        col, row = k % columns, k // columns
        x, y = col / columns, 1.0 - (row + 0.5) / max(rows, 4)
        ax.add_patch(Rectangle((x + 0.005, y - 0.06), 0.015, 0.12, transform=ax.transAxes,
                               color=np.array(COLOURS.get(int(ids[i]), UNKNOWN)) / 255.0))
        text = NAMES.get(int(ids[i]), str(ids[i]))
        if shares:
            text += " %.1f%%" % (100.0 * counts[i] / len(labels))
        ax.text(x + 0.025, y, text, transform=ax.transAxes, va="center", color="0.9",
                fontsize=10, family="monospace")


def range_image(points, labels, width):
    """(64, width, 3) colours: azimuth rear-left-front-right-rear by beam (nearest elevation)."""
    image = np.zeros((64, width, 3))
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    az = np.arctan2(y, x)
    el = np.degrees(np.arctan2(z, np.hypot(x, y)))
    column = ((np.pi - az) / (2 * np.pi) * width).astype(int) % width
    beam = np.argmin(np.abs(BEAMS[None, :] - el[:, None]), axis=1)
    keep = (el > -25.5) & (el < 2.5)
    image[beam[keep], column[keep]] = rgb(labels[keep])
    return image


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sequence")
    ap.add_argument("frame", type=int)
    ap.add_argument("out")
    ap.add_argument("--labels", default="labels")
    ap.add_argument("--title", default="")
    args = ap.parse_args()
    name = "%06d" % args.frame
    try:
        points, labels = read_scan(os.path.join(args.sequence, "velodyne", name + ".bin"),
                                   os.path.join(args.sequence, args.labels, name + ".label"))
    except (OSError, ValueError) as e:
        print("render_scan.py: %s" % e, file=sys.stderr)
        return 1

    width, half = 1024, 60.0
    img_h, legend_h, title_h = 192, 150, 30
    height = title_h + width + img_h + legend_h
    plt, fig = figure(width, height)
    title = args.title or ("%s frame %d, %d points"
                           % (os.path.basename(args.sequence.rstrip("/")), args.frame, len(points)))
    fig.text(8 / width, 1 - 8 / height, title, color="0.9", va="top", fontsize=12,
             family="monospace")
    bird_eye(fig.add_axes([0, (img_h + legend_h) / height, 1, width / height]), points, labels,
             half)
    ax = fig.add_axes([0, legend_h / height, 1, img_h / height])
    ax.imshow(range_image(points, labels, width), aspect="auto", interpolation="nearest")
    ax.set_axis_off()
    legend(fig.add_axes([0.01, 0, 0.98, (legend_h - 10) / height]), labels, columns=4)
    fig.savefig(args.out, dpi=100, facecolor=fig.get_facecolor())
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
