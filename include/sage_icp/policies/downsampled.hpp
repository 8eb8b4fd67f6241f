// downsampled(): any DownsamplePolicy's apply() into a new cloud. It allocates on every call (the
// pipeline reuses its clouds instead); for tests, benchmarks and one-off use.
#pragma once

#include <utility>

#include "sage_icp/labelled_cloud.hpp"

namespace sage_icp {

template <class Downsample, class Labels>
LabelledCloud downsampled(Downsample &&policy,
                          const LabelledCloud &in,
                          double scale,
                          double voxel_size,
                          const Labels &labels) {
    LabelledCloud out;
    std::forward<Downsample>(policy).apply(in, scale, voxel_size, labels, out);
    return out;
}

}  // namespace sage_icp
