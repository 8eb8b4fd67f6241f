// KISS-ICP's voxel downsampling rule, shared by the DownsamplePolicies: keep the first point (in
// input order) of every voxel, emitted in the order KISS-ICP's table visits them. Which points the
// 1.5 v pass then keeps depends on that order, and so do the poses; matching it reproduces
// KISS-ICP's (measured: bench/RESULTS.md, 'Measurements behind design choices'). The order is
// deterministic.
//
// KISS-ICP inserts every point into a tsl::robin_map reserved for all of them. Here the voxels are
// found in parallel instead (each thread owns a range of that table's home buckets, so it sees
// every point of its voxels, in input order) and the table's iteration order is computed from the
// distinct voxels alone (robin_map_order.hpp). Same output for any thread count; no allocation
// once the scratch has its sizes.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "sage_icp/detail/parallel.hpp"
#include "sage_icp/detail/robin_map_order.hpp"
#include "sage_icp/labelled_cloud.hpp"
#include "sage_icp/voxel.hpp"

namespace sage_icp::detail {

/// tsl::robin_map::reserve(n)'s bucket count: ceil(n / 0.5) (its default max load factor) rounded
/// up to a power of two.
inline std::uint64_t robinMapBucketCount(std::size_t n) {
    const auto wanted = static_cast<std::uint64_t>(std::ceil(float(n) / 0.5f));
    std::uint64_t p = 1;
    while (p < wanted) p <<= 1;
    return wanted == 0 ? 0 : p;
}

struct FirstPointCandidate {
    Voxel voxel;
    std::uint32_t home;  ///< bucket of KISS-ICP's table
    std::uint32_t rank;  ///< position in the input
};

/// Stable LSD radix sort of `list` by home (`bits` wide), 11 bits per pass.
inline void radixSortByHome(std::vector<FirstPointCandidate> &list,
                            std::vector<FirstPointCandidate> &buffer,
                            int bits) {
    constexpr int kDigit = 11;
    std::array<std::uint32_t, std::size_t{1} << kDigit> count;
    buffer.resize(list.size());
    for (int shift = 0; shift < bits; shift += kDigit) {
        count.fill(0u);
        const std::uint32_t mask = (1u << kDigit) - 1;
        for (const auto &c : list) ++count[(c.home >> shift) & mask];
        std::uint32_t sum = 0;
        for (auto &n : count) sum += std::exchange(n, sum);
        for (const auto &c : list) buffer[count[(c.home >> shift) & mask]++] = c;
        list.swap(buffer);
    }
}

/// Memory reused by firstPointPerVoxel between calls (one per grid; not shared between threads).
struct FirstPointScratch {
    /// Block b's candidates start at b * kBlock; block_sizes[b] of them.
    std::vector<FirstPointCandidate> candidates;
    std::vector<std::uint32_t> block_sizes;
    std::vector<std::vector<FirstPointCandidate>> lists, sort_buffers;  ///< per shard
    std::vector<std::vector<HomedKey>> firsts;  ///< per shard: (home, rank) of each first point
    std::vector<HomedKey> keys;
    RobinMapOrder order;
};

/// Appends to `out` the first point of every voxel of edge `voxel_size` among in[indices[k]],
/// k = 0..count-1 (or among all of `in` when `indices` is null), in KISS-ICP's order.
inline void firstPointPerVoxel(const LabelledCloud &in,
                               const std::uint32_t *indices,
                               std::size_t count,
                               double voxel_size,
                               FirstPointScratch &scratch,
                               LabelledCloud &out,
                               int threads = 1) {
    if (in.size() > std::numeric_limits<std::uint32_t>::max()) {
        throw std::length_error("firstPointPerVoxel: more than 2^32 - 1 points");
    }
    if (count == 0) return;
    const std::uint64_t buckets = robinMapBucketCount(count);
    int log2_buckets = 0;
    while ((std::uint64_t{1} << log2_buckets) < buckets) ++log2_buckets;
    const auto point = [&](std::size_t k) { return indices != nullptr ? indices[k] : k; };
    // Threads pay off from a few thousand points on; the output does not depend on them.
    const int used_threads = count < 16384 ? 1 : std::max(1, threads);
    const auto shards = static_cast<std::size_t>(used_threads);
    // Shard s owns the s-th of `shards` equal ranges of home buckets.
    const auto shardOf = [&](std::uint64_t home) { return (home * shards) >> log2_buckets; };
    constexpr std::size_t kBlock = 8192;
    const std::size_t blocks = (count + kBlock - 1) / kBlock;
    // 1. Voxel and home bucket of every point, in fixed blocks. Scans arrive ring by ring: a
    // point in its predecessor's voxel is never a first and is dropped here (most of them).
    scratch.candidates.resize(count);
    scratch.block_sizes.resize(blocks);
    parallelFor(blocks, used_threads, [&](std::size_t b) {
        const std::size_t first = b * kBlock, end = std::min(count, first + kBlock);
        FirstPointCandidate *kept = scratch.candidates.data() + first;
        std::uint32_t n = 0;
        Voxel previous = first > 0 ? toVoxel(in.points[point(first - 1)], voxel_size) : Voxel();
        for (std::size_t k = first; k < end; ++k) {
            const Voxel voxel = toVoxel(in.points[point(k)], voxel_size);
            if (k > 0 && voxel == previous) continue;
            previous = voxel;
            kept[n++] = {voxel, static_cast<std::uint32_t>(VoxelHash()(voxel) & (buckets - 1)),
                         static_cast<std::uint32_t>(k)};
        }
        scratch.block_sizes[b] = n;
    });
    // 2. Per shard: its candidates sorted by (home, rank) (stable radix sort of the input-ordered
    // list), where a voxel's points are adjacent and its first point leads; keep those.
    for (auto *v : {&scratch.lists, &scratch.sort_buffers}) v->resize(std::max(v->size(), shards));
    scratch.firsts.resize(std::max(scratch.firsts.size(), shards));
    parallelFor(shards, used_threads, [&](std::size_t s) {
        auto &list = scratch.lists[s];
        list.clear();
        for (std::size_t b = 0; b < blocks; ++b) {
            const FirstPointCandidate *c = scratch.candidates.data() + b * kBlock;
            for (std::uint32_t i = 0; i < scratch.block_sizes[b]; ++i) {
                if (shards == 1 || shardOf(c[i].home) == s) list.push_back(c[i]);
            }
        }
        radixSortByHome(list, scratch.sort_buffers[s], log2_buckets);
        auto &firsts = scratch.firsts[s];
        firsts.clear();
        for (std::size_t a = 0; a < list.size();) {
            std::size_t b = a + 1;
            while (b < list.size() && list[b].home == list[a].home) ++b;
            for (std::size_t k = a; k < b; ++k) {  // a group is one voxel but for hash collisions
                bool first = true;
                for (std::size_t j = a; j < k && first; ++j) first = list[j].voxel != list[k].voxel;
                if (first) firsts.push_back({list[k].home, list[k].rank});
            }
            a = b;
        }
    });
    auto &keys = scratch.keys;
    keys.clear();
    for (std::size_t s = 0; s < shards; ++s) {
        keys.insert(keys.end(), scratch.firsts[s].begin(), scratch.firsts[s].end());
    }
    scratch.order.apply(keys, buckets);
    out.reserve(out.size() + keys.size());
    for (const HomedKey &key : keys) {
        const std::size_t i = point(key.index);
        out.push_back(in.points[i], in.labels[i]);
    }
}

}  // namespace sage_icp::detail
