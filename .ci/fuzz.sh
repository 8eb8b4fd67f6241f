#!/usr/bin/env bash
# Fuzzing job: builds the libFuzzer harnesses of tests/fuzz with clang (ASan + UBSan + LeakSanitizer),
# generates their seed corpora from the shared data at run time (nothing is copied into the repo;
# the ONNX segmenter's config reader is seeded from examples/onnx_segmenter/model/config.yaml, the
# .pcd / .ply readers from tests/data/open3d),
# runs each harness for a bounded time and fails on any crash, leak, UB report, uncaught exception,
# violated property ("FINDING: ...") or timeout. Prints the executions per harness.
#
#   .ci/fuzz.sh                     # every harness, 22 s each
#   FUZZ_SECONDS=300 .ci/fuzz.sh fuzz_kitti_poses fuzz_kiss_icp
#
# Environment:
#   FUZZ_SECONDS       run time per harness [s] (default 22: 12 harnesses in the 4.5 min that 9 x 30 s
#                      took before the .pcd / .ply and configuration-file readers came)
#   FUZZ_BUILD_DIR     build directory (default build-fuzz); corpora grow in $FUZZ_BUILD_DIR/corpus,
#                      crash inputs land in $FUZZ_BUILD_DIR/artifacts, logs in $FUZZ_BUILD_DIR/logs
#   SAGE_ICP_DATA_DIR  the shared data (default ../shared/data beside the project); when absent the
#                      seeds are small synthetic files and a warning says so
#   FUZZ_CXX           the clang++ to use (default clang++)
#   FUZZ_TMPDIR        where the harnesses write their scratch files (default /dev/shm, else TMPDIR)
# Installs what it needs (clang, libclang-rt-14-dev for libFuzzer and the sanitizer runtimes, the
# library's dependencies) with apt-get when missing. Measured on the shared 2-core box (load ~3):
# 7 min from an empty build dir, of which 4.5 min fuzzing (9 harnesses x 30 s; now 12 x 22 s).
# Reproduce a crash:   $FUZZ_BUILD_DIR/<harness> $FUZZ_BUILD_DIR/artifacts/<harness>-crash-<sha>
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="${FUZZ_BUILD_DIR:-$ROOT/build-fuzz}"
SECONDS_EACH="${FUZZ_SECONDS:-22}"
DATA="${SAGE_ICP_DATA_DIR:-$ROOT/../shared/data}"
HARNESSES=("$@")
TARGETS=("$@")
if [ ${#HARNESSES[@]} -eq 0 ]; then
    # All of them: one target depending on every harness, so that make builds two at a time (make
    # builds the targets of one `--target a b c` call one after another: 3.3 min instead of ~2).
    TARGETS=(sage_icp_fuzzers)
    HARNESSES=(fuzz_kitti_scan fuzz_kitti_labels fuzz_kitti_poses fuzz_kitti_calib
               fuzz_kitti_times fuzz_kitti_sequence fuzz_pcd fuzz_ply fuzz_kiss_icp
               fuzz_sage_icp fuzz_segmenter_config fuzz_config_file)
fi

# ---- packages: clang with its sanitizer + libFuzzer runtimes (Debian: libclang-rt-14-dev, not
# pulled in by clang with --no-install-recommends) and the library's dependencies ----
source "$ROOT/.ci/need_packages.sh"
need_packages cmake make clang libclang-rt-14-dev libeigen3-dev libnanoflann-dev robin-map-dev \
    libyaml-cpp-dev

cmake -S "$ROOT/tests/fuzz" -B "$BUILD" -DCMAKE_CXX_COMPILER="${FUZZ_CXX:-clang++}" > /dev/null
cmake --build "$BUILD" -j2 --target "${TARGETS[@]}"

# ---- seed corpora (regenerated every run; the grown corpus is kept beside them) ----
SEQ="$DATA/kitti/sequences/00"
SEM="$DATA/semantickitti-sample/sequences/00"
SEEDS="$BUILD/seeds"
rm -rf "$SEEDS"
mkdir -p "$SEEDS" "$BUILD/corpus" "$BUILD/artifacts" "$BUILD/logs"
for h in "${HARNESSES[@]}"; do mkdir -p "$SEEDS/$h" "$BUILD/corpus/$h"; done
seed() { mkdir -p "$SEEDS/$1" && cat > "$SEEDS/$1/$2"; }
HEADER='\220\200\200\204\200\200\000\000'  # motion bytes (0.125 m forward, 0.16 deg yaw), flags 0
if [ -f "$SEQ/velodyne/000000.bin" ] && [ -f "$SEM/labels/000000.label" ]; then
    head -c 4096 "$SEQ/velodyne/000000.bin" | seed fuzz_kitti_scan kitti00_0_4k.bin
    cat "$SEM/velodyne/000000.bin" | seed fuzz_kitti_scan semantickitti_50.bin
    cat "$SEM/labels/000000.label" | seed fuzz_kitti_labels semantickitti_50.label
    cat "$SEQ/poses.txt" | seed fuzz_kitti_poses poses.txt
    cat "$SEQ/calib.txt" | seed fuzz_kitti_calib calib.txt
    cat "$SEQ/times.txt" | seed fuzz_kitti_times times.txt
    # Sequence (FuzzedDataProvider layout): the strings from the front, each ended by a backslash
    # and one more byte; the uint16 flags from the last two bytes (0x00cd: one scan with labels,
    # poses.txt, calib.txt, times.txt).
    { for f in "$SEM/velodyne/000000.bin" "$SEM/labels/000000.label" "$SEQ/poses.txt" \
          "$SEQ/calib.txt" "$SEQ/times.txt"; do cat "$f"; printf '\\\n'; done
      printf '\315\000'; } | seed fuzz_kitti_sequence seq.bin
    for h in fuzz_kiss_icp fuzz_sage_icp; do
        # 50 labelled points; and 2048 real points with the 50 labels repeated.
        { printf "$HEADER"; cat "$SEM/velodyne/000000.bin" "$SEM/labels/000000.label"; } |
            seed $h semantickitti_50
        { printf "$HEADER"; head -c 32768 "$SEQ/velodyne/000000.bin"
          for _ in $(seq 41); do cat "$SEM/labels/000000.label"; done | head -c 8192; } |
            seed $h kitti00_2048
    done
else
    echo "WARNING: $DATA not found: fuzzing from small synthetic seeds only" >&2
    printf '\000\000\200\077\000\000\000\100\000\000\100\100\000\000\000\077' | seed fuzz_kitti_scan one.bin
    printf '\050\000\000\000\062\000\001\000' | seed fuzz_kitti_labels two.label
    printf '1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0.5 0 1 0 0 0 0 1 0.8\n' | seed fuzz_kitti_poses poses.txt
    printf 'P0: 1 0 0 0 0 1 0 0 0 0 1 0\nTr: 0 -1 0 0 0 0 -1 0 1 0 0 -0.3\n' | seed fuzz_kitti_calib calib.txt
    printf '0.000000e+00\n1.037359e-01\n' | seed fuzz_kitti_times times.txt
    printf '0123456789abcdef\\\n1 0 0 0 0 1 0 0 0 0 1 0\n\\\n\011\000' | seed fuzz_kitti_sequence seq.bin
    for h in fuzz_kiss_icp fuzz_sage_icp; do
        { printf "$HEADER"
          for i in $(seq 0 63); do printf "\\$(printf %03o $((i % 8)))\\000\\240\\100\\000\\000\\040\\101\\000\\000\\200\\277\\000\\000\\000\\000"; done
          for i in $(seq 0 63); do printf '\050\000\000\000'; done; } | seed $h synthetic
    done
fi

# The .pcd / .ply readers: the committed files Open3D wrote (tests/data/open3d; no data needed).
for f in "$ROOT"/tests/data/open3d/*.pcd; do seed fuzz_pcd "$(basename "$f")" < "$f"; done
for f in "$ROOT"/tests/data/open3d/*.ply; do seed fuzz_ply "$(basename "$f")" < "$f"; done

# The segmenter config reader: the committed config (in the repo, no data needed) and a minimal
# one without the optional keys.
cat "$ROOT/examples/onnx_segmenter/model/config.yaml" | seed fuzz_segmenter_config config.yaml
printf 'model: m.onnx\nheight: 64\nwidth: 512\nfov_up_deg: 3\nfov_down_deg: -25\nmean: [0, 0, 0, 0, 0]\nstd: [1, 1, 1, 1, 1]\nlearning_map_inv: [10, 40]\n' |
    seed fuzz_segmenter_config minimal.yaml

# sage_icp_kitti's --config-file reader: a KISS-ICP-style file and one with every kind of value.
printf 'data:\n  deskew: True\n  max_range: 100.0\n  min_range: 5.0\nmapping:\n  voxel_size: 1.0\n  max_points_per_voxel: 20\nadaptive_threshold:\n  initial_threshold: 2.0\n  min_motion_th: 0.1\nregistration:\n  max_num_iterations: 500\n  convergence_criterion: 0.0001\n  max_num_threads: 0\n' |
    seed fuzz_config_file kiss_icp.yaml
printf 'configuration: sage\ndata.max_range: 80\ndownsampling:\n  voxel_size: {road: 2.0, plant: 0.9}\nadaptive_map:\n  n1: 12\n  semantic_spacing: false\ndynamic_removal:\n  theta0: 0.25\n' |
    seed fuzz_config_file sage.yaml

# ---- run ----
# The reader harnesses write every input to a scratch file (fuzz_support.hpp: under TMPDIR). On a
# disk that is a write + truncate per execution, ~40x slower than on tmpfs: use /dev/shm if there.
if [ -z "${FUZZ_TMPDIR:-}" ] && [ -d /dev/shm ] && [ -w /dev/shm ]; then FUZZ_TMPDIR=/dev/shm; fi
SCRATCH="$(mktemp -d "${FUZZ_TMPDIR:-${TMPDIR:-/tmp}}/sage_icp_fuzz.XXXXXX")"
trap 'rm -rf "$SCRATCH"' EXIT
export TMPDIR="$SCRATCH"
status=0
printf '\n%-22s %12s %10s %8s  %s\n' harness executions exec/s corpus result
for h in "${HARNESSES[@]}"; do
    log="$BUILD/logs/$h.log"
    set +e
    # -timeout: one input running > 30 s counts as a hang. Workers are not forked: 1 process each.
    "$BUILD/$h" -max_total_time="$SECONDS_EACH" -timeout=30 -rss_limit_mb=2048 \
        -print_final_stats=1 -artifact_prefix="$BUILD/artifacts/$h-" \
        "$BUILD/corpus/$h" "$SEEDS/$h" > "$log" 2>&1
    rc=$?
    set -e
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
    corpus=$(find "$BUILD/corpus/$h" -type f | wc -l)
    result=ok
    if [ $rc -ne 0 ]; then
        result="FAILED (rc $rc, see $log)"
        status=1
    fi
    printf '%-22s %12s %10s %8s  %s\n' "$h" "${execs:-?}" "${rate:-?}" "$corpus" "$result"
done
if [ $status -ne 0 ]; then
    echo
    for h in "${HARNESSES[@]}"; do
        grep -E "^(FINDING|==[0-9]+==ERROR|SUMMARY|.*runtime error|.*uncaught exception)" \
            "$BUILD/logs/$h.log" 2>/dev/null | head -5 | sed "s/^/$h: /"
    done
    ls "$BUILD"/artifacts/ 2>/dev/null | sed 's/^/artifact: /'
fi
exit $status
