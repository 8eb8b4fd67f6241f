#!/usr/bin/env python3
"""Renders one scan of a KITTI-layout sequence coloured by its labels, as a PNG.

    render_scan.py SEQUENCE_DIR FRAME OUT.png [--labels labels] [--title TEXT]

Top: a bird's-eye view (+-60 m around the sensor, points sorted by height so roofs stay on top).
Middle: the range image (azimuth x elevation). Bottom: a legend with each class's share of the
points. Colours are SemanticKITTI's palette, except moving vehicles, which are drawn bright red so
they stand out. Needs only the Python standard library (PNG through zlib).
"""
import argparse
import math
import os
import struct
import sys
import zlib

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

# A 5x7 bitmap font for the legend: each glyph is 7 rows of 5 bits.
FONT = {
    "a": "00000 00000 01110 00001 01111 10001 01111", "b": "10000 10000 10110 11001 10001 10001 11110",
    "c": "00000 00000 01110 10000 10000 10001 01110", "d": "00001 00001 01101 10011 10001 10001 01111",
    "e": "00000 00000 01110 10001 11111 10000 01110", "f": "00110 01001 01000 11100 01000 01000 01000",
    "g": "00000 01111 10001 10001 01111 00001 01110", "h": "10000 10000 10110 11001 10001 10001 10001",
    "i": "00100 00000 01100 00100 00100 00100 01110", "j": "00010 00000 00110 00010 00010 10010 01100",
    "k": "10000 10000 10010 10100 11000 10100 10010", "l": "01100 00100 00100 00100 00100 00100 01110",
    "m": "00000 00000 11010 10101 10101 10001 10001", "n": "00000 00000 10110 11001 10001 10001 10001",
    "o": "00000 00000 01110 10001 10001 10001 01110", "p": "00000 00000 11110 10001 11110 10000 10000",
    "q": "00000 00000 01101 10011 01111 00001 00001", "r": "00000 00000 10110 11001 10000 10000 10000",
    "s": "00000 00000 01110 10000 01110 00001 11110", "t": "01000 01000 11100 01000 01000 01001 00110",
    "u": "00000 00000 10001 10001 10001 10011 01101", "v": "00000 00000 10001 10001 10001 01010 00100",
    "w": "00000 00000 10001 10001 10101 10101 01010", "x": "00000 00000 10001 01010 00100 01010 10001",
    "y": "00000 00000 10001 10001 01111 00001 01110", "z": "00000 00000 11111 00010 00100 01000 11111",
    "0": "01110 10001 10011 10101 11001 10001 01110", "1": "00100 01100 00100 00100 00100 00100 01110",
    "2": "01110 10001 00001 00010 00100 01000 11111", "3": "11111 00010 00100 00010 00001 10001 01110",
    "4": "00010 00110 01010 10010 11111 00010 00010", "5": "11111 10000 11110 00001 00001 10001 01110",
    "6": "00110 01000 10000 11110 10001 10001 01110", "7": "11111 00001 00010 00100 01000 01000 01000",
    "8": "01110 10001 10001 01110 10001 10001 01110", "9": "01110 10001 10001 01111 00001 00010 01100",
    "-": "00000 00000 00000 11111 00000 00000 00000", ".": "00000 00000 00000 00000 00000 01100 01100",
    "%": "11000 11001 00010 00100 01000 10011 00011", " ": "00000 00000 00000 00000 00000 00000 00000",
    ":": "00000 01100 01100 00000 01100 01100 00000", "/": "00000 00001 00010 00100 01000 10000 00000",
    "x": "00000 00000 10001 01010 00100 01010 10001", "(": "00010 00100 01000 01000 01000 00100 00010",
    ")": "01000 00100 00010 00010 00010 00100 01000", ",": "00000 00000 00000 00000 01100 00100 01000",
}


class Canvas:
    def __init__(self, width, height, background=(18, 18, 22)):
        self.w, self.h = width, height
        self.px = bytearray(bytes(background) * (width * height))

    def put(self, x, y, rgb):
        if 0 <= x < self.w and 0 <= y < self.h:
            i = 3 * (y * self.w + x)
            self.px[i:i + 3] = bytes(rgb)

    def rect(self, x0, y0, x1, y1, rgb):
        for y in range(max(0, y0), min(self.h, y1)):
            i = 3 * (y * self.w + max(0, x0))
            n = min(self.w, x1) - max(0, x0)
            if n > 0:
                self.px[i:i + 3 * n] = bytes(rgb) * n

    def text(self, x, y, s, rgb=(230, 230, 230), scale=2):
        for ch in s.lower():
            rows = FONT.get(ch, FONT[" "]).split()
            for r, bits in enumerate(rows):
                for c, b in enumerate(bits):
                    if b == "1":
                        self.rect(x + c * scale, y + r * scale, x + (c + 1) * scale, y + (r + 1) * scale, rgb)
            x += 6 * scale

    def save(self, path):
        raw = b"".join(b"\x00" + bytes(self.px[3 * y * self.w:3 * (y + 1) * self.w]) for y in range(self.h))
        def chunk(tag, data):
            return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
        png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", self.w, self.h, 8, 2, 0, 0, 0))
        png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
        with open(path, "wb") as f:
            f.write(png)


def load(seq, frame, labels_dir):
    name = "%06d" % frame
    with open(os.path.join(seq, "velodyne", name + ".bin"), "rb") as f:
        data = f.read()
    with open(os.path.join(seq, labels_dir, name + ".label"), "rb") as f:
        labels = struct.unpack("<%dI" % (len(data) // 16), f.read())
    pts = struct.iter_unpack("<4f", data)
    return list(pts), [l & 0xFFFF for l in labels]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sequence")
    ap.add_argument("frame", type=int)
    ap.add_argument("out")
    ap.add_argument("--labels", default="labels")
    ap.add_argument("--title", default="")
    args = ap.parse_args()
    pts, labels = load(args.sequence, args.frame, args.labels)

    width, half = 1024, 60.0
    scale = width / (2 * half)
    img_h, legend_h, title_h = 192, 150, 30
    canvas = Canvas(width, title_h + width + img_h + legend_h)
    canvas.text(8, 8, args.title or ("%s frame %d, %d points" % (os.path.basename(args.sequence.rstrip("/")), args.frame, len(pts))))
    # Bird's-eye view: x forward is up, y left is left; low points first.
    order = sorted(range(len(pts)), key=lambda i: pts[i][2])
    top = title_h
    for i in order:
        x, y, z, _ = pts[i]
        u, v = int(width / 2 - y * scale), int(top + width / 2 - x * scale)
        if top <= v < top + width:
            rgb = COLOURS.get(labels[i], (128, 128, 128))
            canvas.put(u, v, rgb)
            canvas.put(u + 1, v, rgb)
            canvas.put(u, v + 1, rgb)
            canvas.put(u + 1, v + 1, rgb)
    canvas.rect(width // 2 - 3, top + width // 2 - 3, width // 2 + 3, top + width // 2 + 3, (255, 255, 255))
    # Range image: azimuth (rear-left-front-right-rear) by beam, 3 px a beam. Beams as the
    # simulator's HDL-64E layout (sensor.hpp): 32 from +2 deg 0.338 deg apart, 32 more 0.513 apart.
    y0 = top + width
    canvas.rect(0, y0, width, y0 + img_h, (0, 0, 0))
    upper = (-8.491 - 2.0) / 31.0
    split = -8.491 + 1.5 * upper
    beams = [2.0 + i * upper for i in range(32)] + [split + i * (-24.9 - split) / 31.0 for i in range(32)]
    for (x, y, z, _), lab in zip(pts, labels):
        az = math.atan2(y, x)
        el = math.degrees(math.atan2(z, math.hypot(x, y)))
        c = int((math.pi - az) / (2 * math.pi) * width) % width
        r = min(range(64), key=lambda b: abs(beams[b] - el)) if -25.5 < el < 2.5 else -1
        if 0 <= r < 64:
            canvas.rect(c, y0 + 3 * r, c + 1, y0 + 3 * r + 3, COLOURS.get(lab, (128, 128, 128)))
    # Legend with the share of each class.
    counts = {}
    for lab in labels:
        counts[lab] = counts.get(lab, 0) + 1
    y1 = y0 + img_h + 10
    for k, lab in enumerate(sorted(counts, key=lambda l: -counts[l])):
        col, row = k % 4, k // 4
        x, y = 10 + col * 254, y1 + row * 26
        canvas.rect(x, y, x + 16, y + 16, COLOURS.get(lab, (128, 128, 128)))
        canvas.text(x + 22, y + 1, "%s %.1f%%" % (NAMES.get(lab, str(lab)), 100.0 * counts[lab] / len(labels)))
    canvas.save(args.out)


if __name__ == "__main__":
    sys.exit(main())
