#!/usr/bin/env python3
"""Issue 19's measurements of the ONNX segmenter example, on held-out simulated data fixed before
training (seeds and drives never used for training or model selection, see
examples/onnx_segmenter/README.md):

  1. IoU per class on frames 5, 15, 25, 35 of urban 101 (60 m), highway 102 (120 m) and country
     103 (80 m), and the time per scan with 1 and 2 threads (sage_icp_onnx_segment);
  2. odometry on urban 104 (250 m) and highway 105 (400 m, started with --initial-motion from the
     first two exact poses, as run_accuracy.py --odometer): kiss, kiss-beam (kiss with sage's
     same-beam penalty: the geometry-only counterpart), sage with ground-truth labels,
     sage with the model's labels (--labels onnx:MODEL, segmentation timed separately by
     sage_icp_kitti).

    /usr/bin/python3 bench/run_segmenter.py [--build build] [--model examples/onnx_segmenter/model]
                                            [--work /tmp/sage_icp_segmenter]

The simulator's default output throughout, scored against its `poses.txt` (GPS/INS-like, as
KITTI's) and, in the second odometry table, against `poses_exact.txt` (the odometry's own error).
Prints markdown tables; the sequences are generated once into --work and reused, the poses of
each run are kept there (DRIVE_kiss.txt, DRIVE_kiss-beam.txt, DRIVE_gt.txt, DRIVE_model.txt).
"""
import argparse
import re
import subprocess
from pathlib import Path

from simulator_output import exact_scores, first_step

ROOT = Path(__file__).resolve().parent.parent
IOU_SEQS = [("urban", 101, 60), ("highway", 102, 120), ("country", 103, 80)]
ODO_SEQS = [("urban", 104, 250), ("highway", 105, 400)]


def sequence(build, work, preset, seed, length):
    out = work / f"{preset}_{seed}"
    if not (out / "poses.txt").exists():
        subprocess.run([str(build / "simulator" / "sage_icp_sim"), "--preset", preset, "--seed",
                        str(seed), "--length-m", str(length), "--out", str(out)], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return out


def keyvalues(text):
    return dict(re.findall(r"(\w+)=([-\w.]+)", text))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", type=Path, default=ROOT / "build")
    ap.add_argument("--model", type=Path, default=ROOT / "examples" / "onnx_segmenter" / "model")
    ap.add_argument("--work", type=Path, default=Path("/tmp/sage_icp_segmenter"))
    a = ap.parse_args()
    a.work.mkdir(parents=True, exist_ok=True)
    segment = str(a.build / "examples" / "onnx_segmenter" / "sage_icp_onnx_segment")
    kitti = str(a.build / "examples" / "sage_icp_kitti")

    seqs = [str(sequence(a.build, a.work, *s)) for s in IOU_SEQS]
    for threads in (1, 2):
        out = subprocess.run([segment, str(a.model), *seqs, "--first", "5", "--frames", "31",
                              "--step", "10", "--threads", str(threads)], check=True,
                             capture_output=True, text=True).stdout
        kv = keyvalues(out)
        print(f"{threads} thread(s): {kv['ms_per_frame']} ms per scan, network {kv['network_ms']} ms")
    print("\n| class | IoU | points |\n|---|---|---|")
    for cls, iou, pts in re.findall(r"class (\d+)\s+IoU ([\d.]+)\s+\((\d+) points\)", out):
        print(f"| {cls} | {iou} | {pts} |")
    print(f"\nmIoU {keyvalues(out)['mIoU']}\n")

    rows = {"poses.txt": [], "poses_exact.txt": []}
    for preset, seed, length in ODO_SEQS:
        seq = sequence(a.build, a.work, preset, seed, length)
        extra = ["--initial-motion", f"{first_step(seq):.4f}"] if preset == "highway" else []
        t, exact, seg_ms = {}, {}, ""
        for name, config, labels in [("kiss", "kiss", "none"), ("kiss-beam", "kiss-beam", "none"),
                                     ("gt", "sage", "gt"), ("model", "sage", f"onnx:{a.model}")]:
            poses = a.work / f"{preset}_{seed}_{name}.txt"
            out = subprocess.run([kitti, str(seq), "--output", str(poses), "--config", config,
                                  "--labels", labels, "--threads", "2", *extra], check=True,
                                 capture_output=True, text=True).stdout
            t[name] = float(keyvalues(out)["kitti_translation_error_percent"])
            exact[name] = exact_scores(a.build, seq, poses).get("t_exact", float("nan"))
            m = re.search(r"segmentation_ms mean=([\d.]+)", out)
            seg_ms = m.group(1) if m else seg_ms
        for against, v in [("poses.txt", t), ("poses_exact.txt", exact)]:
            gain = v["kiss"] - v["gt"]
            share = f"{(v['kiss'] - v['model']) / gain:.0%}" if gain > 0 else "n/a"
            rows[against].append(f"| {preset} {seed} | {v['kiss']:.3f} | {v['kiss-beam']:.3f} | "
                                 f"{v['gt']:.3f} | {v['model']:.3f} | {v['model'] / v['kiss']:.3f} | "
                                 f"{v['model'] / v['kiss-beam']:.3f} | {share} | {seg_ms} |")
    for against, lines in rows.items():
        print(f"\nAgainst `{against}`:\n")
        print("| drive | kiss t (%) | kiss-beam t (%) | sage GT t (%) | sage model t (%) |"
              " model / kiss | model / kiss-beam | share of GT gain | segmentation ms |")
        print("|---|---|---|---|---|---|---|---|---|")
        print("\n".join(lines))


if __name__ == "__main__":
    main()
