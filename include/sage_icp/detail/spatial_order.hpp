// A cache-friendly order for the registered points: sorted along a Z-order (Morton) curve of their
// voxels, so that consecutive nearest-neighbour queries touch the same map voxels. The downsampled
// source otherwise comes in the downsampling's scrambled voxel order (detail/
// first_point_per_voxel.hpp), which is spatially random: every query then misses the cache twice
// (the voxel's bucket and its points). Only the order of the points changes.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "sage_icp/labelled_cloud.hpp"

namespace sage_icp::detail {

/// Interleaves the low 21 bits of x, y and z (x in bit 0).
inline std::uint64_t mortonCode(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
    const auto spread = [](std::uint64_t v) {
        v &= 0x1FFFFF;
        v = (v | v << 32) & 0x1F00000000FFFFull;
        v = (v | v << 16) & 0x1F0000FF0000FFull;
        v = (v | v << 8) & 0x100F00F00F00F00Full;
        v = (v | v << 4) & 0x10C30C30C30C30C3ull;
        v = (v | v << 2) & 0x1249249249249249ull;
        return v;
    };
    return spread(x) | spread(y) << 1 | spread(z) << 2;
}

/// Reorders `cloud` along the Z-order curve of cells of edge `cell` (ties keep input order, so the
/// result is deterministic). `keys` and `scratch` are reused memory.
inline void sortSpatially(LabelledCloud &cloud,
                          double cell,
                          std::vector<std::pair<std::uint64_t, std::uint32_t>> &keys,
                          LabelledCloud &scratch) {
    const std::size_t n = cloud.size();
    keys.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d &p = cloud.points[i];
        // Offset so that a neighbourhood of the sensor does not straddle the sign change; cells
        // beyond 2^20 from it wrap, which costs locality only.
        const auto index = [cell](double c) {
            return static_cast<std::uint32_t>(static_cast<std::int64_t>(std::floor(c / cell)) +
                                              (std::int64_t{1} << 20));
        };
        keys[i] = {mortonCode(index(p.x()), index(p.y()), index(p.z())),
                   static_cast<std::uint32_t>(i)};
    }
    std::sort(keys.begin(), keys.end());
    scratch.points.resize(n);
    scratch.labels.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        scratch.points[k] = cloud.points[keys[k].second];
        scratch.labels[k] = cloud.labels[keys[k].second];
    }
    std::swap(cloud, scratch);
}

}  // namespace sage_icp::detail
