// A stable counting sort of indices by a small integer key: CellIndex's cells and
// ClassWiseVoxelDownsample's label groups.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace sage_icp::detail {

/// Groups the indices 0 .. key.size() - 1 by key[i] (each < num_keys): key k's indices, in
/// increasing order, are members[start[k]] .. members[start[k + 1] - 1]. `fill` is scratch. The
/// three vectors keep their storage, so a caller that keeps them allocates nothing per call.
inline void groupByKey(const std::vector<std::uint32_t> &key,
                       std::size_t num_keys,
                       std::vector<std::uint32_t> &start,
                       std::vector<std::uint32_t> &fill,
                       std::vector<std::uint32_t> &members) {
    start.assign(num_keys + 1, 0);
    for (const std::uint32_t k : key) ++start[k + 1];
    for (std::size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
    fill.assign(start.begin(), start.end() - 1);
    members.resize(key.size());
    for (std::size_t i = 0; i < key.size(); ++i) {
        members[fill[key[i]]++] = static_cast<std::uint32_t>(i);
    }
}

}  // namespace sage_icp::detail
