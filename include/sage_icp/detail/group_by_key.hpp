// A stable counting sort of indices by a small integer key: CellIndex's cells and
// ClassWiseVoxelDownsample's label groups.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "sage_icp/detail/stable_scatter.hpp"

namespace sage_icp::detail {

/// Groups the indices 0 .. key.size() - 1 by key[i] (each < num_keys): key k's indices, in
/// increasing order, are members[start[k]] .. members[start[k + 1] - 1]. `counts` is scratch. The
/// three vectors keep their storage, so a caller that keeps them allocates nothing per call.
/// Serial: with a few keys, two threads scattering into the same buckets were slower (measured on
/// the class-wise downsampler's label groups, bench/RESULTS.md).
inline void groupByKey(const std::vector<std::uint32_t> &key,
                       std::size_t num_keys,
                       std::vector<std::uint32_t> &start,
                       std::vector<std::uint32_t> &counts,
                       std::vector<std::uint32_t> &members) {
    members.resize(key.size());
    stableScatter(
        key.size(), num_keys, [&](std::size_t i) { return key[i]; },
        [&](std::size_t i, std::uint32_t at) { members[at] = static_cast<std::uint32_t>(i); },
        start, counts);
}

}  // namespace sage_icp::detail
