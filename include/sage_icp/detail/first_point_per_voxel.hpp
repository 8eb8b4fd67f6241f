// KISS-ICP's voxel downsampling rule, shared by the DownsamplePolicies: keep the first point (in
// input order) of every voxel, emit in the grid's iteration order. The grid tables are reused
// across calls so that a frame allocates nothing once the tables have their sizes.
#pragma once

#include <tsl/robin_map.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "sage_icp/labelled_cloud.hpp"
#include "sage_icp/voxel.hpp"

namespace sage_icp::detail {

/// Hash tables for firstPointPerVoxel, kept between calls. A table is reused only when it has the
/// bucket count a fresh `reserve(n)` would give: robin-hood iteration order depends on the bucket
/// count and the insertion sequence alone, so the output is the same as with a new table. (A fresh
/// 8 MB table per pass costs more in page faults than the downsampling itself.)
class FirstPointGrids {
  public:
    using Grid = tsl::robin_map<Voxel, std::uint32_t, VoxelHash>;

    /// An empty table for `n` insertions, laid out exactly as `Grid g; g.reserve(n);`.
    Grid &acquire(std::size_t n) {
        const std::size_t buckets = bucketCountFor(n);
        for (Grid &g : grids_) {
            if (g.bucket_count() == buckets) {
                g.clear();  // keeps the buckets
                return g;
            }
        }
        Grid fresh;
        fresh.reserve(n);
        // A table of this size is probably needed again next frame; keep a few sizes.
        if (grids_.size() < kMaxTables) {
            grids_.push_back(std::move(fresh));
            return grids_.back();
        }
        Grid &slot = grids_[next_victim_];
        next_victim_ = (next_victim_ + 1) % kMaxTables;
        slot = std::move(fresh);
        return slot;
    }

  private:
    static constexpr std::size_t kMaxTables = 8;

    /// tsl::robin_map::reserve(n): ceil(n / max_load_factor) rounded up to a power of two.
    static std::size_t bucketCountFor(std::size_t n) {
        const auto wanted =
            static_cast<std::size_t>(std::ceil(float(n) / Grid().max_load_factor()));
        if (wanted == 0) return 0;
        std::size_t p = 1;
        while (p < wanted) p <<= 1;
        return p;
    }

    std::vector<Grid> grids_;
    std::size_t next_victim_ = 0;
};

/// Appends to `out` the first point of every voxel of edge `voxel_size` among in[indices[k]],
/// k = 0..count-1 (or among all of `in` when `indices` is null), in the grid's iteration order,
/// exactly as KISS-ICP's VoxelDownsample does: which points the 1.5 v pass then keeps depends on
/// that order, and matching it reproduces KISS-ICP's poses to the millimetre on KITTI (input order
/// moves them by up to 2 cm). The order is deterministic.
inline void firstPointPerVoxel(const LabelledCloud &in,
                               const std::uint32_t *indices,
                               std::size_t count,
                               double voxel_size,
                               FirstPointGrids &grids,
                               LabelledCloud &out) {
    if (in.size() > std::numeric_limits<std::uint32_t>::max()) {
        throw std::length_error("firstPointPerVoxel: more than 2^32 - 1 points");
    }
    FirstPointGrids::Grid &grid = grids.acquire(count);
    // Scans arrive ring by ring, so neighbours in the input often share a voxel: skipping the
    // lookup for a repeat leaves the grid (and its iteration order) exactly as without the skip.
    Voxel last(0, 0, 0);
    for (std::size_t k = 0; k < count; ++k) {
        const auto i = indices != nullptr ? indices[k] : static_cast<std::uint32_t>(k);
        const Voxel voxel = toVoxel(in.points[i], voxel_size);
        if (k > 0 && voxel == last) continue;
        grid.insert({voxel, i});
        last = voxel;
    }
    out.reserve(out.size() + grid.size());
    for (const auto &[voxel, index] : grid) out.push_back(in.points[index], in.labels[index]);
}

}  // namespace sage_icp::detail
