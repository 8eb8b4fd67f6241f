// Optional OpenMP backend. Work is split into blocks whose boundaries do not depend on the thread
// count and partial results are combined in block order, so results are bit-identical for any
// number of threads. No process-global thread setting is touched.
#pragma once

#include <cstddef>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace sage_icp::detail {

/// 0 means "all available".
inline int resolveThreads(int requested) {
#ifdef _OPENMP
    return requested > 0 ? requested : omp_get_num_procs();
#else
    (void)requested;
    return 1;
#endif
}

/// Calls f(i) for i in [0, n), in parallel when threads > 1. Blocks are handed out one at a time
/// (dynamic schedule): on a loaded machine a thread that loses its core delays only the block it
/// holds, where a static split makes the whole region wait for that thread's half (measured:
/// bench/RESULTS.md, 'Measurements behind design choices').
template <typename F>
void parallelFor(std::size_t n, int threads, F &&f) {
#ifdef _OPENMP
    if (threads > 1 && n > 1) {
        const auto count = static_cast<long long>(n);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
        for (long long i = 0; i < count; ++i) f(static_cast<std::size_t>(i));
        return;
    }
#else
    (void)threads;
#endif
    for (std::size_t i = 0; i < n; ++i) f(i);
}

}  // namespace sage_icp::detail
