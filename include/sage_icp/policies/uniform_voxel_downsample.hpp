// DownsamplePolicy of KISS-ICP: one grid for all points, keeping the first point seen per voxel.
//
// The DownsamplePolicy concept:
//   struct Setting;   explicit DownsamplePolicy(const Setting &);
//   template <class Labels>
//   void apply(const LabelledCloud &in, double scale, double voxel_size, const Labels &,
//              LabelledCloud &out);   // replaces out's contents
// or, declared by `static constexpr bool takes_threads = true` (concepts.hpp), the same with a
// trailing `int threads` (the pipeline then passes its thread count).
// `scale` is 0.5 for the map frame and 1.5 for the registered source (KISS-ICP's choice);
// `voxel_size` is the pipeline's voxel size, which a policy may replace with its own sizes.
// apply is not const: a policy may keep scratch tables between calls (so one object must not be
// used from two threads at once). downsampled(policy, in, scale, voxel_size, labels)
// (policies/downsampled.hpp) returns a new cloud instead.
#pragma once

#include "sage_icp/detail/first_point_per_voxel.hpp"
#include "sage_icp/labelled_cloud.hpp"
#include "sage_icp/policies/downsampled.hpp"

namespace sage_icp {

class UniformVoxelDownsample {
  public:
    static constexpr bool takes_threads = true;  ///< apply() takes `int threads` (concepts.hpp)

    struct Setting {};

    UniformVoxelDownsample() = default;
    explicit UniformVoxelDownsample(const Setting &) {}

    /// Replaces `out` with the first point (in input order) of every voxel of edge
    /// scale * voxel_size, in detail/first_point_per_voxel.hpp's order (the same for any thread
    /// count).
    template <class Labels>
    void apply(const LabelledCloud &in,
               double scale,
               double voxel_size,
               const Labels & /*labels*/,
               LabelledCloud &out,
               int threads = 1) {
        out.clear();
        detail::firstPointPerVoxel(in, nullptr, in.size(), scale * voxel_size, scratch_, out,
                                   threads);
    }

  private:
    detail::FirstPointScratch scratch_;
};

}  // namespace sage_icp
