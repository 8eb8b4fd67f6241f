"""simulator/tools/render_scan.py and examples/onnx_segmenter/render_comparison.py write PNGs
of the documented sizes (matplotlib) and name a missing file."""
import subprocess
import sys

import numpy as np

from conftest import REPO, png_size, write_scan

RENDER_SCAN = REPO / "simulator" / "tools" / "render_scan.py"
RENDER_COMPARISON = REPO / "examples" / "onnx_segmenter" / "render_comparison.py"


def scan(seed):
    rng = np.random.default_rng(seed)
    n = 3000
    points = np.column_stack([rng.uniform(-40, 40, n), rng.uniform(-40, 40, n),
                              rng.uniform(-2, 3, n), rng.uniform(0, 1, n)])
    labels = rng.choice([40, 48, 50, 70, 10, 252, 0], n).astype(np.uint32) | (7 << 16)
    return points, labels


def test_render_scan_writes_the_picture(tmp_path):
    write_scan(tmp_path / "seq", 0, *scan(1))
    out = tmp_path / "scan.png"
    r = subprocess.run([sys.executable, str(RENDER_SCAN), str(tmp_path / "seq"), "0", str(out),
                        "--title", "test"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert png_size(out) == (1024, 30 + 1024 + 192 + 150)


def test_render_scan_names_a_missing_scan(tmp_path):
    write_scan(tmp_path / "seq", 0, *scan(1))
    r = subprocess.run([sys.executable, str(RENDER_SCAN), str(tmp_path / "seq"), "3",
                        str(tmp_path / "x.png")], capture_output=True, text=True)
    assert r.returncode == 1 and "000003.bin" in r.stderr


def test_render_comparison_writes_two_panels(tmp_path):
    write_scan(tmp_path / "a", 0, *scan(1))
    write_scan(tmp_path / "b", 0, *scan(2))
    out = tmp_path / "cmp.png"
    files = []
    for seq, title in (("a", "left"), ("b", "right")):
        files += [str(tmp_path / seq / "velodyne" / "000000.bin"),
                  str(tmp_path / seq / "labels" / "000000.label"), title]
    r = subprocess.run([sys.executable, str(RENDER_COMPARISON), str(out)] + files,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert png_size(out) == (2 * 720 + 16, 34 + 720 + 120)
