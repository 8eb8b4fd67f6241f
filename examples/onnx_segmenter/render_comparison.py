#!/usr/bin/env python3
"""Side-by-side bird's-eye views of two labelled scans (docs/segmentation_kitti_vs_sim.png):

    render_comparison.py OUT.png LEFT.bin LEFT.label "left title" RIGHT.bin RIGHT.label "right title"

Each panel is +-50 m around the sensor, x forward up, points drawn low first so roofs stay on top,
coloured with SemanticKITTI's palette; a legend of the classes present below. Uses the canvas,
font and colours of simulator/tools/render_scan.py (Python standard library only).
"""
import os
import struct
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "simulator", "tools"))
from render_scan import COLOURS, NAMES, Canvas  # noqa: E402

FOLD_MOVING = {252: 10, 253: 31, 254: 30, 255: 32, 256: 16, 257: 13, 258: 18, 259: 20}


def load(bin_file, label_file):
    with open(bin_file, "rb") as f:
        data = f.read()
    with open(label_file, "rb") as f:
        labels = struct.unpack("<%dI" % (len(data) // 16), f.read())
    labels = [FOLD_MOVING.get(l & 0xFFFF, l & 0xFFFF) for l in labels]
    return list(struct.iter_unpack("<4f", data)), labels


def main():
    if len(sys.argv) != 8:
        print(__doc__)
        return 2
    out = sys.argv[1]
    panels = [load(sys.argv[2], sys.argv[3]) + (sys.argv[4],),
              load(sys.argv[5], sys.argv[6]) + (sys.argv[7],)]
    size, half, gap, title_h, legend_h = 720, 50.0, 16, 34, 120
    scale = size / (2 * half)
    canvas = Canvas(2 * size + gap, title_h + size + legend_h)
    present = set()
    for k, (pts, labels, title) in enumerate(panels):
        x0 = k * (size + gap)
        canvas.text(x0 + 8, 8, title)
        for i in sorted(range(len(pts)), key=lambda i: pts[i][2]):
            x, y = pts[i][0], pts[i][1]
            u, v = int(x0 + size / 2 - y * scale), int(title_h + size / 2 - x * scale)
            if x0 <= u < x0 + size and title_h <= v < title_h + size:
                canvas.rect(u, v, u + 2, v + 2, COLOURS.get(labels[i], (128, 128, 128)))
        canvas.rect(x0 + size // 2 - 3, title_h + size // 2 - 3, x0 + size // 2 + 3,
                    title_h + size // 2 + 3, (255, 255, 255))
        present |= set(labels)
    y1 = title_h + size + 10
    for k, lab in enumerate(sorted(present)):
        col, row = k % 6, k // 6
        x, y = 10 + col * 240, y1 + row * 26
        canvas.rect(x, y, x + 16, y + 16, COLOURS.get(lab, (128, 128, 128)))
        canvas.text(x + 22, y + 1, NAMES.get(lab, str(lab)))
    canvas.save(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
