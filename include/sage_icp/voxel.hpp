// Voxel grid indexing shared by downsampling and the maps.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace sage_icp {

using Voxel = Eigen::Vector3i;

/// floor(x) for x inside the int range, exactly std::floor's value: truncate, then step down for
/// negative non-integers. Without SSE4.1 std::floor compiles to a long branch-free sequence, and
/// voxel indexing is on every hot path (downsampling, every association query, map updates).
inline int floorToInt(double x) {
    const int t = static_cast<int>(x);
    return t - (x < static_cast<double>(t) ? 1 : 0);
}

/// floor(p / size) per axis. Truncation toward zero would merge the cells on both sides of each
/// axis into one twice as wide (a SAGE-ICP reference-code bug).
inline Voxel toVoxel(const Eigen::Vector3d &p, double voxel_size) {
    return Voxel(floorToInt(p.x() / voxel_size), floorToInt(p.y() / voxel_size),
                 floorToInt(p.z() / voxel_size));
}

/// The spatial hash of Teschner et al. used by KISS-ICP, in unsigned arithmetic (signed overflow
/// would be undefined behaviour) and with its three primes.
struct VoxelHash {
    std::size_t operator()(const Voxel &v) const {
        const auto x = static_cast<std::uint32_t>(v.x());
        const auto y = static_cast<std::uint32_t>(v.y());
        const auto z = static_cast<std::uint32_t>(v.z());
        return static_cast<std::size_t>((x * 73856093u) ^ (y * 19349669u) ^ (z * 83492791u));
    }
};

}  // namespace sage_icp
