// KISS-ICP (Vizzo et al., RA-L 2023) as one composition of the SageICP pipeline: labels ignored,
// uniform voxel downsampling, Euclidean nearest neighbour, the KISS-ICP voxel hash map.
#pragma once

#include "sage_icp/pipeline.hpp"

namespace sage_icp {

template <class PointT>
using KissICP =
    SageICP<PointT, IgnoreLabels, UniformVoxelDownsample, NearestNeighbor, VoxelHashMap>;

}  // namespace sage_icp
