// Internal: the primitives in range of one sweep, binned by azimuth around the sensor and sorted
// nearest first in each bin, so a ray tests only what lies in its direction and stops as soon as
// nothing can be nearer than its current hit.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "sage_icp_sim/primitive.hpp"
#include "sage_icp_sim/world.hpp"

namespace sage_icp::sim::detail {

struct Scene {
    static constexpr int kBins = 4096;

    struct Entry {
        float near;  ///< horizontal distance from the origin below which it cannot be hit
        std::uint32_t index;
    };
    std::vector<Primitive> prims;          ///< static copies and the moving vehicles
    std::vector<std::uint32_t> bin_start;  ///< kBins + 1 offsets into entries
    std::vector<Entry> entries;

    static int binOf(double azimuth);
    const Entry *begin(int bin) const {
        return entries.data() + bin_start[static_cast<std::size_t>(bin)];
    }
    const Entry *end(int bin) const {
        return entries.data() + bin_start[static_cast<std::size_t>(bin) + 1];
    }
};

/// Gathers the static primitives and the moving vehicles at `time` within `reach` of `origin`.
/// `slack` widens every primitive by the sensor's own travel during the sweep, and `sweep_time`
/// by each vehicle's, so distorted sweeps (ray origins move) are still binned conservatively.
Scene buildScene(const World &world,
                 const Eigen::Vector2d &origin,
                 double reach,
                 double slack,
                 double time,
                 double sweep_time);

}  // namespace sage_icp::sim::detail
