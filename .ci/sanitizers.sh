#!/usr/bin/env bash
# Sanitizer job: the test suite under AddressSanitizer + UndefinedBehaviorSanitizer, and the
# parallel (OpenMP) paths under ThreadSanitizer.
#
#   .ci/sanitizers.sh            # both
#   .ci/sanitizers.sh asan       # only ASan + UBSan
#   .ci/sanitizers.sh tsan       # only TSan
#
# asan: GCC (CXX_ASAN, default g++), -fsanitize=address,undefined,float-cast-overflow (GCC leaves
#       the out-of-range float -> int conversion out of "undefined") -fno-sanitize=alignment,null
#       (UBSan's checks on every member access and reference binding: they took 52 of the 134 s
#       that test_config_file.cpp took to compile, measured 2026-12-17; a null dereference still
#       stops the run as ASan's SEGV, and the fuzz job, whose harnesses drive the readers and both
#       pipelines, keeps clang's full -fsanitize=undefined with both checks) -fno-omit-frame-pointer
#       -fno-sanitize-recover=all, -O1 -g1 (line tables: enough for the reports' stack traces,
#       and quicker to build than -g) with assertions on (Eigen's included), in build-asan.
#       Runs every ctest test except (-LE "packaging|long|compile") the packaging ones, which build
#       consumer projects and test the install, not the code; the long runs (odometry over
#       hundreds of frames, statistics over many simulated scans), whose code the shorter tests
#       cover; and the compile-failure checks of concepts.hpp, which test diagnostics.
#       LeakSanitizer is on (ASan's default on Linux).
# tsan: clang++ (CXX_TSAN) with LLVM's libomp (-fopenmp=libomp) and its Archer tool
#       (libarcher.so, loaded through OMP_TOOL_LIBRARIES), which tells TSan about OpenMP's
#       barriers and reductions; GCC's libgomp is not instrumented and gives false positives.
#       -fsanitize=thread -O1 -g1 in build-tsan. Runs the test cases that exercise the parallel
#       paths (TSAN_TESTS, Catch tags and the simulator's thread-count test) with OMP_NUM_THREADS
#       unset: num_threads = 0 means all cores, the determinism tests also use 2 and 4 threads.
# Warnings are not errors here (SAGE_ICP_WERROR=OFF): GCC 12's -Wmaybe-uninitialized gives false
# positives inside libstdc++'s <regex> (used by Catch2) under -fsanitize; .ci/run's normal build
# keeps -Werror.
# Any sanitizer report fails the run (halt_on_error / -fno-sanitize-recover); there are no
# suppressions. Installs the packages it needs with apt-get when missing. The minutes each part
# took are printed at the end.
# Measured from empty build dirs on a shared 2-core box (load 3-5): asan 31.5 min wall / 32 min
# CPU (118 tests, 5-6 min of them), tsan 12 min wall / 10 min CPU; on an idle 2-core runner that
# is roughly 16-17 and 5-6 min.
#
# Environment: BUILD_ASAN, BUILD_TSAN (build dirs), CXX_ASAN, CXX_TSAN, JOBS (default 2),
#              TSAN_TESTS (Catch test spec), SAGE_ICP_DATA_DIR (as for the test suite).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
JOBS="${JOBS:-2}"
WHAT="${1:-all}"
BUILD_ASAN="${BUILD_ASAN:-$ROOT/build-asan}"
BUILD_TSAN="${BUILD_TSAN:-$ROOT/build-tsan}"
TSAN_TESTS="${TSAN_TESTS:-[determinism],[registration],[rdi],[downsample],[pipeline],[avm],[bad_input],[presets],scans are byte-identical for the same arguments and any thread count}"
# The Python bindings are left out: an instrumented extension cannot load into the uninstrumented
# interpreter (the sanitizer runtime must come first), and their C++ is the tested pipeline's.
COMMON=(-DSAGE_ICP_WERROR=OFF -DSAGE_ICP_BUILD_BENCHMARKS=OFF -DSAGE_ICP_BUILD_PYTHON=OFF
        -DCMAKE_BUILD_TYPE=RelWithDebInfo
        -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1")
SAN_ASAN="-fsanitize=address,undefined,float-cast-overflow -fno-sanitize=alignment,null -fno-omit-frame-pointer -fno-sanitize-recover=all"
SAN_TSAN="-fsanitize=thread -fno-omit-frame-pointer"

source "$ROOT/.ci/need_packages.sh"
# The project's build dependencies (as .ci/run), clang with its sanitizer runtimes (Debian:
# libclang-rt-14-dev, not pulled in by clang with --no-install-recommends) and LLVM's OpenMP
# runtime with Archer (libomp-dev -> libomp-14-dev).
need_packages build-essential cmake libeigen3-dev libnanoflann-dev robin-map-dev catch2 \
    libomp-dev libopencv-dev libcli11-dev nlohmann-json3-dev libyaml-cpp-dev clang libclang-rt-14-dev

run_asan() {
    local t0=$SECONDS
    cmake -S "$ROOT" -B "$BUILD_ASAN" "${COMMON[@]}" -DCMAKE_CXX_COMPILER="${CXX_ASAN:-g++}" \
        -DCMAKE_CXX_FLAGS="$SAN_ASAN" -DCMAKE_EXE_LINKER_FLAGS="$SAN_ASAN" > /dev/null
    cmake --build "$BUILD_ASAN" -j"$JOBS"
    ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1:strict_init_order=1:check_initialization_order=1" \
    UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
        ctest --test-dir "$BUILD_ASAN" -LE "packaging|long|compile" -j"$JOBS" --output-on-failure
    ASAN_MINUTES=$(( (SECONDS - t0 + 59) / 60 ))
}

run_tsan() {
    local t0=$SECONDS
    local cxx="${CXX_TSAN:-clang++}"
    local libdir
    libdir="$("$cxx" -print-resource-dir)/../.."  # e.g. /usr/lib/llvm-14/lib
    local omp="$libdir/libomp.so" archer="$libdir/libarcher.so"
    for f in "$omp" "$archer"; do
        [ -f "$f" ] || { echo "tsan: $f not found (install libomp-dev for $cxx)" >&2; exit 1; }
    done
    cmake -S "$ROOT" -B "$BUILD_TSAN" "${COMMON[@]}" -DCMAKE_CXX_COMPILER="$cxx" \
        -DCMAKE_CXX_FLAGS="$SAN_TSAN" -DCMAKE_EXE_LINKER_FLAGS="$SAN_TSAN" \
        -DOpenMP_CXX_FLAGS="-fopenmp=libomp" -DOpenMP_CXX_LIB_NAMES=omp \
        -DOpenMP_omp_LIBRARY="$omp" -DSAGE_ICP_BUILD_EXAMPLES=OFF > /dev/null
    cmake --build "$BUILD_TSAN" -j"$JOBS" --target sage_icp_tests
    local exe="$BUILD_TSAN/tests/sage_icp_tests"
    # Not `grep -q`: it exits at the first match, ldd then dies of SIGPIPE, and pipefail fails
    # the check although libomp is there.
    ldd "$exe" | grep libomp > /dev/null ||
        { echo "tsan: $exe is not linked to libomp: nothing parallel would be checked" >&2; exit 1; }
    # Archer prints "Archer detected OpenMP application with TSan" when it is active; require it.
    set +e
    OMP_TOOL_LIBRARIES="$archer" ARCHER_OPTIONS="verbose=1" \
    TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:ignore_noninstrumented_modules=1" \
        "$exe" "$TSAN_TESTS" --durations yes 2>&1 |
        tee "$BUILD_TSAN/tsan.log"
    local rc=${PIPESTATUS[0]}
    set -e
    grep -q "Archer detected OpenMP application" "$BUILD_TSAN/tsan.log" ||
        { echo "tsan: Archer did not load: OpenMP synchronisation would be unknown to TSan" >&2; exit 1; }
    [ "$rc" -eq 0 ] || { echo "tsan: FAILED (rc $rc)" >&2; exit "$rc"; }
    TSAN_MINUTES=$(( (SECONDS - t0 + 59) / 60 ))
}

case "$WHAT" in
    asan) run_asan ;;
    tsan) run_tsan ;;
    all) run_asan; run_tsan ;;
    *) echo "usage: $0 [asan|tsan|all]" >&2; exit 2 ;;
esac
echo "sanitizers: $WHAT passed (asan ${ASAN_MINUTES:-skipped} min, tsan ${TSAN_MINUTES:-skipped} min)"
