#!/usr/bin/env python3
"""Accuracy runner: every configuration on simulator sequences along real KITTI trajectories, with
ground-truth and noisy labels, plus the real KITTI frames; writes bench/RESULTS.md.

    python3 bench/run_accuracy.py [--build build] [--cache bench/cache] [--jobs 2] [--quick]

Sequences are generated once into the cache (delete it to regenerate). Each run is one
`sage_icp_kitti` process with --threads 1 (runs go in parallel, `--jobs` at a time); its KITTI
metric, final-position error, per-frame time and peak memory (ru_maxrss) are collected.
"""
import argparse
import datetime
import os
import platform
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(os.environ.get("SAGE_ICP_DATA_DIR", ROOT.parent / "shared" / "data"))

# name, preset, KITTI trajectory, first frame, frames (each >= 1 km of driving).
SEQUENCES = [
    ("urban-00", "urban", "00", 0, 1300),
    ("highway-01", "highway", "01", 0, 450),
    ("country-10", "country", "10", 0, 1000),
]
CONFIGS = ["kiss", "sage", "sage-no-rdi", "sage-no-ss", "sage-no-saa", "sage-no-avm"]
NOISE = ["uniform:0.1", "uniform:0.2", "uniform:0.3", "confusion"]
# The ablation (every configuration) runs on ground-truth labels and 20 % uniform noise; the
# label-noise sweep (every noise model) on `sage`. kiss ignores labels: one run per sequence.
ABLATION_LABELS = ["gt", "labels_uniform_20"]
COLUMNS = 1024
SPEED_BEGIN, SPEED_END = "<!-- speed:begin -->", "<!-- speed:end -->"  # bench/run_speed.py
# This runner's part of RESULTS.md; everything outside the markers (speed, memory) is kept.
BEGIN, END = "<!-- accuracy:begin -->", "<!-- accuracy:end -->"


def noise_dir(spec):
    kind, _, rate = spec.partition(":")
    return "labels_" + (kind if not rate else f"{kind}_{round(float(rate) * 100)}")


def run_measured(cmd):
    """Like run(), but with the child's own peak RSS from wait4."""
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    out = proc.stdout.read()
    err = proc.stderr.read()
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed ({proc.returncode}):\n{err}")
    return out, usage.ru_maxrss / 1024.0


def parse(out):
    values = dict(re.findall(r"(\w+)=([-\w.]+)", out))
    get = lambda k: float(values[k]) if k in values else float("nan")
    return {
        "t_err": get("kitti_translation_error_percent"),
        "r_err": get("kitti_rotation_error_deg_per_100m"),
        "final": get("final_position_error_m"),
        "median_ms": get("median_ms"),
        "p95_ms": get("p95_ms"),
        "frames": int(get("frames")),
    }


def generate(build, cache, name, preset, traj, first, frames):
    out = cache / name
    if (out / "poses.txt").exists():
        return out
    cmd = [build / "simulator" / "sage_icp_sim", "--preset", preset, "--out", out,
           "--trajectory", DATA / "kitti" / "poses" / f"{traj}.txt", "--first", str(first),
           "--frames", str(frames), "--seed", "1", "--columns", str(COLUMNS)]
    for n in NOISE:
        cmd += ["--noise", n]
    print(f"generating {name} ({frames} frames)", flush=True)
    run_measured([str(c) for c in cmd])
    return out


def odometry(build, seq, config, labels, extra=()):
    cmd = [str(build / "examples" / "sage_icp_kitti"), str(seq), "--output",
           str(seq / f"result_{config}_{labels}.txt"), "--config", config, "--labels", labels,
           "--threads", "1", *extra]
    out, rss = run_measured(cmd)
    r = parse(out)
    r["rss_mb"] = rss
    return r


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=ROOT / "build", type=Path)
    ap.add_argument("--cache", default=ROOT / "bench" / "cache", type=Path)
    ap.add_argument("--jobs", default=2, type=int)
    ap.add_argument("--quick", action="store_true", help="first 200 frames of each sequence")
    ap.add_argument("--output", default=ROOT / "bench" / "RESULTS.md", type=Path)
    ap.add_argument("--sequences", nargs="*", default=None,
                    help="only these sequence names (default: all)")
    ap.add_argument("--rdi-only", action="store_true",
                    help="only score RDI on the cached sequences and append that table")
    args = ap.parse_args()
    if not (DATA / "kitti" / "poses").is_dir():
        sys.exit(f"run_accuracy: {DATA}/kitti/poses not found (set SAGE_ICP_DATA_DIR)")
    seqs = [(n, p, t, f, 200 if args.quick else k) for n, p, t, f, k in SEQUENCES
            if args.sequences is None or n in args.sequences]
    cache = args.cache / ("quick" if args.quick else "full")
    cache.mkdir(parents=True, exist_ok=True)
    started = datetime.datetime.now()
    if args.rdi_only:
        dirs = [cache / name for name, *_ in seqs]
        with open(args.output, "a") as out:
            out.write("\n".join(rdi_section(args.build, seqs, dirs)) + "\n")
        return

    with ThreadPoolExecutor(args.jobs) as pool:
        dirs = list(pool.map(lambda s: generate(args.build, cache, *s), seqs))
        jobs = []
        planned = []  # (key, sequence dir, extra args, estimated cost)
        for (name, _, _, _, frames), seq in zip(seqs, dirs):
            runs = [("kiss", "none")]
            runs += [(c, l) for l in ABLATION_LABELS for c in CONFIGS if c != "kiss"]
            runs += [("sage", noise_dir(n)) for n in NOISE if noise_dir(n) not in ABLATION_LABELS]
            for config, labels in runs:
                # Noisy labels cost 2-4x per frame (more points survive class-wise downsampling).
                cost = frames * (1 if config == "kiss" else 3 if labels == "gt" else 8)
                planned.append(((name, config, labels), seq, ["--no-kitti-correction"], cost))
        kitti = DATA / "kitti" / "sequences" / "00"
        for config in CONFIGS:
            planned.append((("kitti-00 (real, 11 frames)", config, "none"), kitti, [], 0))
        # Longest first, so that the two workers finish together; the table keeps the plan order.
        futures = {}
        for key, seq, extra, _ in sorted(planned, key=lambda p: -p[3]):
            futures[key] = pool.submit(odometry, args.build, seq, key[1], key[2], extra)
        results = []
        for key, *_ in planned:
            results.append((key, futures[key].result()))
            print(f"{key}: {results[-1][1]}", flush=True)

    write(args, results, started, rdi_section(args.build, seqs, dirs))


def rdi_section(build, seqs, dirs):
    """RDI precision / recall per sequence and label set (bench/rdi_scores)."""
    lines = ["## RDI against ground-truth moving ids", "",
             "`bench/rdi_scores`: per point, removed by RDI vs ground-truth moving id (252-259); "
             "labels as RDI sees them, scored against the ground truth. Within 100 m; labels "
             "beyond 50 m are 0 (label range), so vehicles there are never removed.", "",
             "| sequence | labels | precision | recall | parked kept | moving points |",
             "|---|---|---|---|---|---|"]
    for (name, *_), seq in zip(seqs, dirs):
        for labels in ["labels", "labels_uniform_20", "labels_confusion"]:
            out = subprocess.run([str(build / "bench" / "rdi_scores"), str(seq), "--labels", labels],
                                 capture_output=True, text=True, check=True).stdout
            v = dict(re.findall(r"(\w+)=([-\w.]+)", out))
            lines.append(f"| {name} | {labels} | {float(v['precision']):.3f} | {float(v['recall']):.3f} | "
                         f"{float(v['parked_kept']):.3f} | {v['moving_points']} |")
    lines += ['On highway-01 the "parked" vehicles are the stopped jam on the oncoming carriageway: '
              "removed by design (vehicles stopped on the road, paper Sec. III-B).", ""]
    return lines


def machine():
    model = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"


def write(args, results, started, extra):
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    minutes = (datetime.datetime.now() - started).total_seconds() / 60
    lines = [
        BEGIN,
        f"Produced by `python3 bench/run_accuracy.py{' --quick' if args.quick else ''}` on "
        f"{started:%Y-%m-%d} ({minutes:.1f} min), commit {commit}.",
        f"Machine: {machine()}.",
        "",
        "Simulator sequences (64 x %d, seed 1) follow real KITTI ground-truth trajectories; `gt` labels "
        "are the simulator's ground truth, `labels_*` its seeded segmentation-error models. "
        "t / r: KITTI relative translation (%%) and rotation (deg/100 m) errors; final: final-position "
        "error (m); ms: registration time per frame with 1 thread while %d runs share the machine "
        "(see bench/README.md for the speed benchmark); RSS: peak resident memory of the process." % (COLUMNS, args.jobs),
        "",
    ]
    by_seq = {}
    for (seq, config, labels), r in results:
        by_seq.setdefault(seq, []).append((config, labels, r))
    for seq, rows in by_seq.items():
        lines += [f"## {seq}", "", "| config | labels | t (%) | r (deg/100 m) | final (m) | median ms | p95 ms | RSS (MiB) |",
                  "|---|---|---|---|---|---|---|---|"]
        for config, labels, r in rows:
            lines.append(f"| {config} | {labels} | {r['t_err']:.3f} | {r['r_err']:.3f} | {r['final']:.2f} | "
                         f"{r['median_ms']:.2f} | {r['p95_ms']:.2f} | {r['rss_mb']:.0f} |")
        lines.append("")
    section = "\n".join(lines + extra + [END])
    # Replace this runner's section; keep the rest of the file (run_speed.py's section, notes).
    old = args.output.read_text() if args.output.exists() else ""
    if BEGIN in old and END in old:
        text = old.split(BEGIN, 1)[0] + section + old.split(END, 1)[1]
    else:
        text = "# Accuracy and speed results\n\n" + section + "\n"
        if SPEED_BEGIN in old and SPEED_END in old:
            text += "\n" + SPEED_BEGIN + old.split(SPEED_BEGIN, 1)[1].split(SPEED_END, 1)[0] + SPEED_END + "\n"
    args.output.write_text(text)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
