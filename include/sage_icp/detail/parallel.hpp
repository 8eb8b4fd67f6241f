// Optional OpenMP backend. Work is split into blocks whose boundaries do not depend on the thread
// count and partial results are combined in block order, so results are bit-identical for any
// number of threads. No process-global thread setting is touched.
#pragma once

#include <cstddef>
#include <exception>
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
/// An exception thrown by f(i) is rethrown once the loop is done (that of the lowest i, as
/// serially; later iterations may have run), instead of escaping the parallel region, which would
/// terminate the program.
template <typename F>
void parallelFor(std::size_t n, int threads, F &&f) {
#ifdef _OPENMP
    if (threads > 1 && n > 1) {
        const auto count = static_cast<long long>(n);
        std::exception_ptr error;
        long long error_at = count;
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
        for (long long i = 0; i < count; ++i) {
            try {
                f(static_cast<std::size_t>(i));
            } catch (...) {
#pragma omp critical(sage_icp_parallel_for_error)
                if (i < error_at) {
                    error_at = i;
                    error = std::current_exception();
                }
            }
        }
        if (error) std::rethrow_exception(error);
        return;
    }
#else
    (void)threads;
#endif
    for (std::size_t i = 0; i < n; ++i) f(i);
}

}  // namespace sage_icp::detail
