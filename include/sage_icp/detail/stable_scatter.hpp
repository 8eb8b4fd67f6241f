// One pass of a stable counting sort, in parallel: the step under the voxel downsampler's radix
// sort and the grouping of points by label group or cell (group_by_key.hpp).
//
// The items are cut into fixed chunks; each chunk counts its buckets, the counts are summed bucket
// by bucket in chunk order, and each chunk then places its items from its own offsets. A stable
// sort has one result, so the positions depend on the buckets alone: not on the threads, nor on
// the chunks.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "sage_icp/detail/parallel.hpp"

namespace sage_icp::detail {

/// Calls put(i, position) once for every item i in [0, n), with i's place in the items sorted
/// stably by bucket(i) (each < buckets); afterwards starts[b] .. starts[b + 1] - 1 are bucket b's
/// places. `counts` is scratch. One chunk (the serial sort) below `min_parallel` items or with one
/// thread: a chunk's counts cost `buckets` entries.
template <class Bucket, class Put>
void stableScatter(std::size_t n,
                   std::size_t buckets,
                   const Bucket &bucket,
                   const Put &put,
                   std::vector<std::uint32_t> &starts,
                   std::vector<std::uint32_t> &counts,
                   int threads = 1,
                   std::size_t min_parallel = 16384) {
    constexpr std::size_t kChunk = 8192;
    const std::size_t chunk =
        threads > 1 && n >= min_parallel ? kChunk : std::max<std::size_t>(n, 1);
    const std::size_t chunks = (n + chunk - 1) / chunk;
    counts.assign(chunks * buckets, 0u);
    parallelFor(chunks, threads, [&](std::size_t c) {
        std::uint32_t *count = counts.data() + c * buckets;
        for (std::size_t i = c * chunk, end = std::min(n, i + chunk); i < end; ++i)
            ++count[bucket(i)];
    });
    starts.resize(buckets + 1);
    std::uint32_t sum = 0;
    for (std::size_t b = 0; b < buckets; ++b) {
        starts[b] = sum;
        for (std::size_t c = 0; c < chunks; ++c) sum += std::exchange(counts[c * buckets + b], sum);
    }
    starts[buckets] = sum;
    parallelFor(chunks, threads, [&](std::size_t c) {
        std::uint32_t *next = counts.data() + c * buckets;
        for (std::size_t i = c * chunk, end = std::min(n, i + chunk); i < end; ++i) {
            put(i, next[bucket(i)]++);
        }
    });
}

}  // namespace sage_icp::detail
