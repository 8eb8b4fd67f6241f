#!/usr/bin/env python3
"""Speed runner: ms per frame on the real KITTI frames (the issue's targets), the per-stage times
of whole simulated 64 x 2048 frames (the paper's Table II), 1 and 2 threads, and the growth of
frame and microbenchmark times with input size; writes its section of bench/RESULTS.md (between
the speed markers, leaving the rest of the file as it is).

    python3 bench/run_speed.py [--build build] [--reps 7] [--output bench/RESULTS.md]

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
    args = ap.parse_args()
    if not (DATA / "kitti" / "sequences" / "00").is_dir():
        sys.exit(f"run_speed: {DATA}/kitti/sequences/00 not found (set SAGE_ICP_DATA_DIR)")
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    load = os.getloadavg()[0]
    lines = [BEGIN, "## Speed", "",
             f"Produced by `python3 bench/run_speed.py --reps {args.reps}` on "
             f"{datetime.date.today()}, commit {commit}; machine: {machine()}; load average "
             f"{load:.2f} at the start.", "",
             "Real KITTI 00 (11 frames, about 121k points each, labels none: `sage` runs its four "
             "modules, with every point unlabeled). ms: median over runs of each run's median "
             "frame time (min-max over runs); stages: medians, ms.", "",
             "| config | threads | median ms | range | target | preprocess | RDI | downsample | "
             "registration | map update |", "|---|---|---|---|---|---|---|---|---|---|"]
    for config in ["kiss", "sage"]:
        for threads in [1, 2]:
            medians, st = kitti_runs(args.build, config, threads, args.reps)
            target = TARGETS.get((config, threads))
            m = statistics.median(medians)
            verdict = "" if target is None else f"<= {target:g} ({'met' if m <= target else 'MISSED'})"
            lines.append(f"| {config} | {threads} | {m:.2f} | {min(medians):.2f}-{max(medians):.2f} "
                         f"| {verdict} | " + " | ".join(f"{st[s]:.2f}" for s in STAGES) + " |")
            print(lines[-1], flush=True)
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
