#!/usr/bin/env python3
"""Speed runner: the project side by side with KISS-ICP 1.2.3 (../shared/anchors/kiss-icp-1.2.3,
built here unmodified) on the same sequences in the same run, ms per frame on the real KITTI
frames (the issue's targets), the per-stage times of whole simulated 64 x 2048 frames (the paper's
Table II), 1 and 2 threads, and the growth of frame and microbenchmark times with input size;
writes its section of bench/RESULTS.md (between the speed markers, leaving the rest as it is).

    python3 bench/run_speed.py [--build build] [--reps 7] [--output bench/RESULTS.md]
                               [--kiss-build ../kiss-icp-build] [--cache /tmp/sage_icp_speed]
                               [--only side-by-side]

Side by side: each repetition runs KISS-ICP 1.2.3's `kiss_kitti`, then `sage_icp_kitti --config
kiss`, then `--config sage` on one sequence (interleaved, so a change in the machine's speed
touches all three alike): the 11 real KITTI 00 frames (no labels), and one simulated urban
sequence at 64 x 2048 (seed 21, frames 2000-2099 of KITTI 00's trajectory; generated once into
--cache) with ground-truth labels, with 20 % uniformly wrong labels and, when the ONNX example is
built, with the labels of its model (examples/onnx_segmenter, written once into the sequence's
labels_model/; segmentation is not in the times). Both sides do the same
work: no deskewing (kiss_kitti reads no point times; sage_icp_kitti gets --no-deskew), KITTI's
vertical correction on, max range 100 m. Ratios are of medians over repetitions of each run's
median registration time per frame.

Run it on an idle machine: every number is wall-clock time. Each KITTI measurement is `--reps`
separate runs of `sage_icp_kitti` over the 11 frames of ../shared/data/kitti/sequences/00; the
table gives the median over runs of each run's median frame time (and the range over runs).
"""
import argparse
import datetime
import json
import os
import re
import statistics
import subprocess
import sys
from pathlib import Path

from run_accuracy import DATA, ROOT, machine
from run_kiss_equivalence import kiss_reference

BEGIN, END = "<!-- speed:begin -->", "<!-- speed:end -->"
TARGETS = {("kiss", 2): 10.0, ("sage", 2): 12.0, ("sage", 1): 20.0}  # issue 5, median ms
STAGES = ["preprocess", "dynamic_removal", "downsample", "registration", "map_update"]


def kitti_runs(build, config, threads, reps):
    seq = DATA / "kitti" / "sequences" / "00"
    medians, stages = [], {s: [] for s in STAGES}
    for _ in range(reps):
        out = subprocess.run(
            [str(build / "examples" / "sage_icp_kitti"), str(seq), "--output", os.devnull,
             "--config", config, "--threads", str(threads)],
            capture_output=True, text=True, check=True).stdout
        medians.append(float(re.search(r"median_ms=([\d.]+)", out).group(1)))
        line = re.search(r"stages_median_ms (.*)", out).group(1)
        for k, v in re.findall(r"(\w+)=([\d.]+)", line):
            stages[k].append(float(v))
    return medians, {k: statistics.median(v) for k, v in stages.items()}


MODEL_LABELS = "labels_model"  # the ONNX example's labels of the side-by-side sequence
SIDE_SEQUENCE = dict(preset="urban", trajectory="00", first=2000, frames=100, seed=21)
SIDE_TARGETS = {  # issue 15: ours / KISS-ICP 1.2.3, and sage / kiss (the price of semantics)
    ("kitti", "kiss"): 0.25, ("kitti", "sage"): 0.30, ("gt", "sage"): 0.15,
    ("gt", "sage/kiss"): 1.5, ("labels_uniform_20", "sage/kiss"): 2.0}


def simulated_sequence(build, cache):
    """The side-by-side sequence at 64 x 2048 with its 20 % noisy labels (generated once)."""
    q = SIDE_SEQUENCE
    out = cache / f"{q['preset']}-{q['trajectory']}-{q['first']}-{q['frames']}-s{q['seed']}-2048"
    if not (out / "poses.txt").exists():
        print(f"generating {out}", flush=True)
        subprocess.run([str(build / "simulator" / "sage_icp_sim"), "--preset", q["preset"],
                        "--trajectory", str(DATA / "kitti" / "poses" / f"{q['trajectory']}.txt"),
                        "--first", str(q["first"]), "--frames", str(q["frames"]),
                        "--seed", str(q["seed"]), "--columns", "2048", "--noise", "uniform:0.2",
                        "--out", str(out)], check=True, stdout=subprocess.DEVNULL)
    segmenter = build / "examples" / "onnx_segmenter" / "sage_icp_onnx_segment"
    if segmenter.exists() and not (out / MODEL_LABELS).is_dir():
        print(f"labelling {out} with the ONNX example's model", flush=True)
        subprocess.run([str(segmenter), str(ROOT / "examples" / "onnx_segmenter" / "model"),
                        str(out), "--out", str(out / MODEL_LABELS)], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return out


def median_ms(out, pattern):
    return float(re.search(pattern, out).group(1))


def side_by_side(build, reference, seq, labels, threads, reps):
    """{"reference"|"kiss"|"sage": [median ms per run]} and sage's median stage times."""
    times = {"reference": [], "kiss": [], "sage": []}
    stages = {s: [] for s in STAGES}
    for _ in range(reps):
        out = subprocess.run([str(reference), str(seq), os.devnull, "--threads", str(threads)],
                             capture_output=True, text=True, check=True).stdout
        times["reference"].append(median_ms(out, r"median ([\d.]+)"))
        for config in ["kiss", "sage"]:
            cmd = [str(build / "examples" / "sage_icp_kitti"), str(seq), "--output", os.devnull,
                   "--config", config, "--threads", str(threads), "--no-deskew", "--labels",
                   labels]
            out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
            times[config].append(median_ms(out, r"median_ms=([\d.]+)"))
            if config == "sage":
                line = re.search(r"stages_median_ms (.*)", out).group(1)
                for k, v in re.findall(r"(\w+)=([\d.]+)", line):
                    stages[k].append(float(v))
    return times, {k: statistics.median(v) for k, v in stages.items()}


def side_by_side_lines(build, kiss_build, cache, reps):
    reference = kiss_reference(kiss_build)
    if reference is None:
        return ["KISS-ICP 1.2.3 side by side: not run (../shared/anchors/kiss-icp-1.2.3 not found)."]
    sim = simulated_sequence(build, cache)
    q = SIDE_SEQUENCE
    lines = [f"Side by side with KISS-ICP 1.2.3 (`kiss_kitti`, built unmodified from "
             f"../shared/anchors/kiss-icp-1.2.3), interleaved in one run, {reps} repetitions: ms "
             f"= median over repetitions of each run's median registration time per frame "
             f"(range over repetitions); ratios of those medians. Simulated: `{q['preset']}` "
             f"along KITTI {q['trajectory']} frames {q['first']}-{q['first'] + q['frames'] - 1}, "
             f"seed {q['seed']}, 64 x 2048, default output; no deskewing on either side. The "
             f"targets (issue 15) are in brackets.", "",
             "| sequence | labels | threads | KISS-ICP 1.2.3 ms | kiss ms | sage ms | "
             "kiss / KISS-ICP | sage / KISS-ICP | sage / kiss | sage stages: pre / RDI / down / "
             "reg / map |", "|---|---|---|---|---|---|---|---|---|---|"]
    cases = [("KITTI 00, 11 real frames", DATA / "kitti" / "sequences" / "00", "none", "kitti"),
             ("simulated urban", sim, "gt", "gt"),
             ("simulated urban", sim, "labels_uniform_20", "labels_uniform_20")]
    if (sim / MODEL_LABELS).is_dir():
        cases.append(("simulated urban", sim, MODEL_LABELS, MODEL_LABELS))

    def fmt(v, target):
        return f"{v:.2f}" + ("" if target is None else
                             f" (<= {target:g}: {'met' if v <= target else 'MISSED'})")

    for name, seq, labels, key in cases:
        for threads in [1, 2]:
            times, st = side_by_side(build, reference, seq, labels, threads, reps)
            m = {k: statistics.median(v) for k, v in times.items()}
            cell = lambda k: f"{m[k]:.2f} ({min(times[k]):.2f}-{max(times[k]):.2f})"
            lines.append(
                f"| {name} | {labels} | {threads} | {cell('reference')} | {cell('kiss')} | "
                f"{cell('sage')} | {fmt(m['kiss'] / m['reference'], SIDE_TARGETS.get((key, 'kiss')))} | "
                f"{fmt(m['sage'] / m['reference'], SIDE_TARGETS.get((key, 'sage')))} | "
                f"{fmt(m['sage'] / m['kiss'], SIDE_TARGETS.get((key, 'sage/kiss')))} | " +
                " / ".join(f"{st[s]:.2f}" for s in STAGES) + " |")
            print(lines[-1], flush=True)
    return lines


def bench_frame(build):
    """Every bench_frame iteration row (64 x 512, 1024 and 2048 scans), from one run."""
    out = subprocess.run([str(build / "bench" / "bench_frame"), "--benchmark_format=json"],
                         capture_output=True, text=True, check=True).stdout
    return [b for b in json.loads(out)["benchmarks"] if b.get("run_type") == "iteration"]


def table_two(frames):
    rows = []
    for b in frames:
        if b["name"].split("/")[2] != "2048":
            continue
        rows.append((b["name"].split("/")[1], b["real_time"],
                     [b.get(k, float("nan")) for k in ["pre_ms", "rdi_ms", "ds_ms", "reg_ms",
                                                       "map_ms"]], b.get("points", 0)))
    return rows


def growth_rows(build):
    """Per-item time at the smallest and largest size of every swept microbenchmark."""
    rows = []
    for binary in ["bench_association", "bench_downsample", "bench_map_update",
                   "bench_dynamic_removal"]:
        out = subprocess.run([str(build / "bench" / binary), "--benchmark_format=json"],
                             capture_output=True, text=True, check=True).stdout
        families = {}
        rms = {}
        for b in json.loads(out)["benchmarks"]:
            # Drop Google Benchmark's option suffixes (/min_time:0.200, /real_time) from names.
            name = re.sub(r"/(min_time|iterations|repetitions):[\d.]+|/real_time", "", b["name"])
            if b.get("run_type") == "aggregate" and b.get("aggregate_name") == "RMS":
                rms[name[:-len("_RMS")]] = b["rms"]
            elif b.get("run_type") == "iteration" and b.get("items_per_second"):
                family, _, size = name.rpartition("/")
                if size.isdigit():
                    families.setdefault(family, []).append((int(size), 1e9 / b["items_per_second"]))
        for family, sizes in families.items():
            if len(sizes) < 2:
                continue
            (n0, t0), (n1, t1) = sizes[0], sizes[-1]
            rows.append((binary, family, n0, n1, t0, t1, rms.get(family, float("nan"))))
    return rows


def frame_growth(frames):
    return [(b["name"].split("/")[1], int(b["name"].split("/")[2]), b["real_time"],
             b.get("points", 0)) for b in frames]


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=ROOT / "build", type=Path)
    ap.add_argument("--reps", default=7, type=int)
    ap.add_argument("--output", default=ROOT / "bench" / "RESULTS.md", type=Path)
    ap.add_argument("--kiss-build", default=ROOT.parent / "kiss-icp-build", type=Path,
                    help="where KISS-ICP 1.2.3 is (or is to be) built")
    ap.add_argument("--cache", default=Path("/tmp/sage_icp_speed"), type=Path,
                    help="where the simulated sequence is generated")
    ap.add_argument("--only", choices=["side-by-side"],
                    help="print only the side-by-side table (RESULTS.md is not written)")
    args = ap.parse_args()
    if not (DATA / "kitti" / "sequences" / "00").is_dir():
        sys.exit(f"run_speed: {DATA}/kitti/sequences/00 not found (set SAGE_ICP_DATA_DIR)")
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    load = os.getloadavg()[0]
    if args.only == "side-by-side":
        print(f"load average {load:.2f} at the start; commit {commit}; {machine()}")
        side_by_side_lines(args.build, args.kiss_build, args.cache, args.reps)
        return
    lines = [BEGIN, "## Speed", "",
             f"Produced by `python3 bench/run_speed.py --reps {args.reps}` on "
             f"{datetime.date.today()}, commit {commit}; machine: {machine()}; load average "
             f"{load:.2f} at the start.", "",
             "Real KITTI 00 (11 frames, about 121k points each, labels none: `sage` runs its four "
             "modules, with every point unlabeled). ms: median over runs of each run's median "
             "frame time (min-max over runs); stages: medians, ms.", "",
             "| config | threads | median ms | range | target | preprocess | RDI | downsample | "
             "registration | map update |", "|---|---|---|---|---|---|---|---|---|---|"]
    side = side_by_side_lines(args.build, args.kiss_build, args.cache, args.reps)
    for config in ["kiss", "sage"]:
        for threads in [1, 2]:
            medians, st = kitti_runs(args.build, config, threads, args.reps)
            target = TARGETS.get((config, threads))
            m = statistics.median(medians)
            verdict = "" if target is None else f"<= {target:g} ({'met' if m <= target else 'MISSED'})"
            lines.append(f"| {config} | {threads} | {m:.2f} | {min(medians):.2f}-{max(medians):.2f} "
                         f"| {verdict} | " + " | ".join(f"{st[s]:.2f}" for s in STAGES) + " |")
            print(lines[-1], flush=True)
    lines += [""] + side
    lines += ["", "Whole simulated frames, 64 x 2048 (`build/bench/bench_frame "
              "--benchmark_filter=/2048/`, the paper's Table II; mean ms per stage over the "
              "benchmark's frames, ground-truth labels):", "",
              "| benchmark | ms / frame | preprocess | RDI | downsample | registration | "
              "map update | points |", "|---|---|---|---|---|---|---|---|"]
    frames = bench_frame(args.build)
    for name, total, st, points in table_two(frames):
        lines.append(f"| {name} | {total:.2f} | " + " | ".join(f"{v:.2f}" for v in st) +
                     f" | {points:.0f} |")
    lines += ["", "Growth with input size: whole frames (`build/bench/bench_frame`, 64 x C "
              "simulated scans, ground-truth labels; ms per frame and per 100k input points):", "",
              "| benchmark | columns | points | ms / frame | ms / 100k points |",
              "|---|---|---|---|---|"]
    for name, columns, total, points in frame_growth(frames):
        lines.append(f"| {name} | {columns} | {points:.0f} | {total:.2f} | "
                     f"{100000.0 * total / points:.2f} |")
    lines += ["", "Microbenchmarks swept over input size (`build/bench/bench_*`; time per item "
              "from Google Benchmark's items_per_second at the smallest and largest size; "
              "ratio 1 = linear; RMS: relative error of its O(N) fit):", "",
              "| binary | benchmark | N | ns / item at smallest N | at largest N | ratio | "
              "O(N) RMS |", "|---|---|---|---|---|---|---|"]
    for binary, family, n0, n1, t0, t1, rms in growth_rows(args.build):
        lines.append(f"| {binary} | {family} | {n0}-{n1} | {t0:.1f} | {t1:.1f} | {t1 / t0:.2f} | "
                     f"{rms:.2f} |")
    lines += ["", END]

    text = args.output.read_text() if args.output.exists() else "# Accuracy and speed results\n"
    if BEGIN in text and END in text:
        head, rest = text.split(BEGIN, 1)
        text = head + "\n".join(lines) + rest.split(END, 1)[1]
    else:
        text = text.rstrip("\n") + "\n\n" + "\n".join(lines) + "\n"
    args.output.write_text(text)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
