// One 64-bit hash key for a 2D grid cell, shared by the simulator's occupancy and path grids.
#pragma once

#include <cstdint>

namespace sage_icp::sim::detail {

/// ix in the high 32 bits, iy in the low 32 (both two's complement). Shifted as unsigned: a left
/// shift of a negative signed value is undefined before C++20.
inline std::int64_t gridKey(std::int64_t ix, std::int64_t iy) {
    return static_cast<std::int64_t>((static_cast<std::uint64_t>(ix) << 32) ^
                                     (static_cast<std::uint64_t>(iy) & 0xFFFFFFFFull));
}

}  // namespace sage_icp::sim::detail
