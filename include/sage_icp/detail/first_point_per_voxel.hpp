// The voxel downsampling rule shared by the DownsamplePolicies: keep the first point (in input
// order) of every occupied voxel, and emit the kept points in the order of a fixed scramble of
// their voxel keys.
//
// Each point's voxel is packed into one integer key, scrambled by a bijection (so distinct voxels
// keep distinct keys), and the (key, input position) pairs are sorted by key with a stable radix
// sort, so by (key, position): the first pair of every key is its voxel's first point. Which points
// are kept and their order depend on the input alone: the same for any thread count (the threads
// only compute the voxels, in fixed blocks). No allocation once the scratch has its sizes.
//
// Why scrambled and not input order: the pipeline's 1.5 v pass takes the 0.5 v pass's output as
// its input, so this order picks which 0.5 v point represents each 1.5 v voxel, and the 0.5 v
// points enter the map in it. KISS-ICP 1.2.3 emits its tsl::robin_map's iteration order, in effect
// a random representative; input order picks the earliest-scanned point every time and cost 12-18 %
// in KITTI translation error on a simulated highway, a scrambled order about nothing (bench/
// RESULTS.md, 'KISS-ICP 1.2.3 equivalence'). The registered points are re-sorted along a Z-order
// curve afterwards anyway (spatial_order.hpp).
//
// Packing: the cell coordinates minus the smallest in the cloud, with just as many bits per axis
// as the cloud's extent needs (at most 21, so at most 63 in all). That is exact for every cell
// within 2^20 cells of the origin (2^20 x 0.25 m = 262 km). A point beyond that (where toVoxel's
// int would also overflow) is not packed but kept on an exact path: its cell as three doubles,
// compared exactly, so it is never merged with another voxel; those points come last. A non-finite
// coordinate throws std::invalid_argument (the pipeline drops those in preprocess).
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
#include "sage_icp/labelled_cloud.hpp"
#include "sage_icp/voxel.hpp"

namespace sage_icp::detail {

/// Memory reused by firstPointPerVoxel between calls (one per grid; not shared between threads).
struct FirstPointScratch {
    struct Candidate {
        Voxel voxel;         ///< valid when !far
        std::uint32_t rank;  ///< position k in the input
        bool far;            ///< outside the packable range: on the exact path
    };
    struct Keyed {
        std::uint64_t key;
        std::uint32_t rank;
    };
    struct FarCell {
        std::array<double, 3> cell;
        std::uint32_t rank;
    };
    std::vector<Candidate> candidates;  ///< block b's start at b * kBlock, block_sizes[b] of them
    std::vector<std::uint32_t> block_sizes;
    std::vector<std::array<int, 6>> block_bounds;  ///< per block: min x, y, z, max x, y, z
    std::vector<Keyed> keyed, sort_buffer;
    std::vector<FarCell> far;
};

/// A bijection of the `bits`-bit integers (bits <= 63) that scatters neighbouring keys: odd
/// multipliers and right xor-shifts, each invertible modulo 2^bits.
inline std::uint64_t scrambleKey(std::uint64_t key, int bits) {
    const std::uint64_t mask = (std::uint64_t{1} << bits) - 1;
    const int shift = (bits + 1) / 2;
    key = (key * 0x9E3779B97F4A7C15ull) & mask;
    key ^= key >> shift;
    key = (key * 0xBF58476D1CE4E5B9ull) & mask;
    return key ^ (key >> shift);
}

/// Stable LSD radix sort of `list` by the low `bits` bits of its keys, 11 bits per pass.
inline void radixSortByKey(std::vector<FirstPointScratch::Keyed> &list,
                           std::vector<FirstPointScratch::Keyed> &buffer,
                           int bits) {
    constexpr int kDigit = 11;
    constexpr std::uint64_t kMask = (std::uint64_t{1} << kDigit) - 1;
    std::array<std::uint32_t, std::size_t{1} << kDigit> count;
    buffer.resize(list.size());
    for (int shift = 0; shift < bits; shift += kDigit) {
        count.fill(0u);
        for (const auto &c : list) ++count[(c.key >> shift) & kMask];
        std::uint32_t sum = 0;
        for (auto &n : count) sum += std::exchange(n, sum);
        for (const auto &c : list) buffer[count[(c.key >> shift) & kMask]++] = c;
        list.swap(buffer);
    }
}

/// Appends to `out` the first point of every voxel of edge `voxel_size` among in[indices[k]],
/// k = 0..count-1 (or among all of `in` when `indices` is null), in scrambled-key order.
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
    constexpr double kPackable = 1 << 20;  // |cell| below this packs into 21 bits per axis
    const auto point = [&](std::size_t k) { return indices != nullptr ? indices[k] : k; };
    // Threads pay off from a few thousand points on; the output does not depend on them.
    const int used_threads = count < 16384 ? 1 : std::max(1, threads);
    constexpr std::size_t kBlock = 8192;
    const std::size_t blocks = (count + kBlock - 1) / kBlock;
    constexpr int kMax = std::numeric_limits<int>::max(), kMin = std::numeric_limits<int>::min();
    // 1. The voxel of every point, in fixed blocks. Scans arrive ring by ring: a point in its
    // predecessor's voxel is never a first and is dropped here (most of them).
    const auto cellOf = [&](std::size_t k, Voxel &v) {
        const Eigen::Vector3d q = in.points[point(k)] / voxel_size;
        if (!(q.cwiseAbs().maxCoeff() < kPackable)) return false;  // also NaN
        v = Voxel(floorToInt(q.x()), floorToInt(q.y()), floorToInt(q.z()));
        return true;
    };
    scratch.candidates.resize(count);
    scratch.block_sizes.resize(blocks);
    scratch.block_bounds.resize(blocks);
    parallelFor(blocks, used_threads, [&](std::size_t b) {
        const std::size_t first = b * kBlock, end = std::min(count, first + kBlock);
        FirstPointScratch::Candidate *kept = scratch.candidates.data() + first;
        std::array<int, 6> bounds{kMax, kMax, kMax, kMin, kMin, kMin};
        std::uint32_t n = 0;
        Voxel previous = Voxel::Zero();
        bool previous_near = first > 0 && cellOf(first - 1, previous);
        for (std::size_t k = first; k < end; ++k) {
            Voxel voxel = Voxel::Zero();  // stays 0 for a far point
            const bool near = cellOf(k, voxel);
            if (near && previous_near && voxel == previous) continue;
            previous = voxel;
            previous_near = near;
            kept[n++] = {voxel, static_cast<std::uint32_t>(k), !near};
            if (!near) continue;
            for (int a = 0; a < 3; ++a) {
                bounds[a] = std::min(bounds[a], voxel[a]);
                bounds[a + 3] = std::max(bounds[a + 3], voxel[a]);
            }
        }
        scratch.block_sizes[b] = n;
        scratch.block_bounds[b] = bounds;
    });
    std::array<int, 6> bounds{kMax, kMax, kMax, kMin, kMin, kMin};
    for (const auto &bb : scratch.block_bounds) {
        for (int a = 0; a < 3; ++a) {
            bounds[a] = std::min(bounds[a], bb[a]);
            bounds[a + 3] = std::max(bounds[a + 3], bb[a + 3]);
        }
    }
    // 2. Keys: per axis as many bits as the cloud's extent along it needs (x the most significant).
    std::array<int, 3> width{0, 0, 0};
    for (int a = 0; a < 3; ++a) {
        const auto span = static_cast<std::uint32_t>(std::int64_t{bounds[a + 3]} - bounds[a]);
        while (bounds[a] <= bounds[a + 3] && (span >> width[a]) != 0) ++width[a];
    }
    const int bits = width[0] + width[1] + width[2];
    scratch.keyed.clear();
    scratch.far.clear();
    for (std::size_t b = 0; b < blocks; ++b) {
        const FirstPointScratch::Candidate *c = scratch.candidates.data() + b * kBlock;
        for (std::uint32_t i = 0; i < scratch.block_sizes[b]; ++i) {
            if (c[i].far) {
                const Eigen::Vector3d q = in.points[point(c[i].rank)] / voxel_size;
                if (!q.allFinite()) {
                    throw std::invalid_argument("firstPointPerVoxel: a non-finite point");
                }
                scratch.far.push_back(
                    {{std::floor(q.x()), std::floor(q.y()), std::floor(q.z())}, c[i].rank});
                continue;
            }
            std::uint64_t key = 0;
            for (int a = 0; a < 3; ++a) {
                key = key << width[a] |
                      static_cast<std::uint64_t>(std::int64_t{c[i].voxel[a]} - bounds[a]);
            }
            scratch.keyed.push_back({scrambleKey(key, bits), c[i].rank});
        }
    }
    // 3. Sorted by (key, rank), a voxel's candidates are adjacent and its first point leads.
    radixSortByKey(scratch.keyed, scratch.sort_buffer, bits);
    std::sort(scratch.far.begin(), scratch.far.end(), [](const auto &a, const auto &b) {
        return a.cell != b.cell ? a.cell < b.cell : a.rank < b.rank;
    });
    // 4. The leaders, in key order, then the far ones.
    const auto emit = [&](std::uint32_t rank) {
        const std::size_t i = point(rank);
        out.push_back(in.points[i], in.labels[i]);
    };
    for (std::size_t i = 0; i < scratch.keyed.size(); ++i) {
        if (i == 0 || scratch.keyed[i].key != scratch.keyed[i - 1].key) emit(scratch.keyed[i].rank);
    }
    for (std::size_t i = 0; i < scratch.far.size(); ++i) {
        if (i == 0 || scratch.far[i].cell != scratch.far[i - 1].cell) emit(scratch.far[i].rank);
    }
}

}  // namespace sage_icp::detail
