// KISS-ICP (Vizzo et al., RA-L 2023) as one composition of the SageICP pipeline: labels ignored,
// nothing removed as dynamic, uniform voxel downsampling, Euclidean nearest neighbour, the
// KISS-ICP voxel hash map. Includes only the plain policies.
#pragma once

#include "sage_icp/pipeline.hpp"
#include "sage_icp/policies/ignore_labels.hpp"
#include "sage_icp/policies/keep_all_points.hpp"
#include "sage_icp/policies/nearest_neighbor.hpp"
#include "sage_icp/policies/uniform_voxel_downsample.hpp"
#include "sage_icp/policies/voxel_hash_map.hpp"

namespace sage_icp {

template <class PointT>
using KissICP = SageICP<PointT,
                        IgnoreLabels,
                        UniformVoxelDownsample,
                        NearestNeighbor,
                        VoxelHashMap,
                        KeepAllPoints>;

}  // namespace sage_icp
