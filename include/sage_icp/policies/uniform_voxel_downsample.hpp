// DownsamplePolicy of KISS-ICP: one grid for all points, keeping the first point seen per voxel.
//
// The DownsamplePolicy concept:
//   struct Setting;
//   template <class Labels>
//   LabelledCloud apply(const LabelledCloud &in, double scale, double voxel_size,
//                       const Labels &) const;
// `scale` is 0.5 for the map frame and 1.5 for the registered source (KISS-ICP's choice);
// `voxel_size` is the pipeline's voxel size, which a policy may replace with its own sizes.
#pragma once

#include <tsl/robin_map.h>

#include "sage_icp/labelled_cloud.hpp"
#include "sage_icp/voxel.hpp"

namespace sage_icp {

namespace detail {
/// Keeps the first point (in input order) of every voxel of edge `voxel_size`. The output follows
/// the grid's iteration order, exactly as KISS-ICP's VoxelDownsample does: which points the 1.5 v
/// pass then keeps depends on that order, and matching it reproduces KISS-ICP's poses to the
/// millimetre on KITTI (input order moves them by up to 2 cm). The order is deterministic.
inline void firstPointPerVoxel(const LabelledCloud &in, double voxel_size, LabelledCloud &out) {
    tsl::robin_map<Voxel, std::size_t, VoxelHash> grid;
    grid.reserve(in.size());
    // Scans arrive ring by ring, so neighbours in the input often share a voxel: skipping the
    // lookup for a repeat leaves the grid (and its iteration order) exactly as without the skip.
    Voxel last(0, 0, 0);
    for (std::size_t i = 0; i < in.size(); ++i) {
        const Voxel voxel = toVoxel(in.points[i], voxel_size);
        if (i > 0 && voxel == last) continue;
        grid.insert({voxel, i});
        last = voxel;
    }
    out.reserve(out.size() + grid.size());
    for (const auto &[voxel, index] : grid) out.push_back(in.points[index], in.labels[index]);
}
}  // namespace detail

struct UniformVoxelDownsample {
    struct Setting {};

    UniformVoxelDownsample() = default;
    explicit UniformVoxelDownsample(const Setting &) {}

    template <class Labels>
    LabelledCloud apply(const LabelledCloud &in,
                        double scale,
                        double voxel_size,
                        const Labels & /*labels*/) const {
        LabelledCloud out;
        detail::firstPointPerVoxel(in, scale * voxel_size, out);
        return out;
    }
};

}  // namespace sage_icp
