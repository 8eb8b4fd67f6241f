// Umbrella header: the pipeline, every policy (plain and semantic), KISS-ICP and the presets.
// SageICP<PointT> (the full SAGE-ICP) needs the semantic policies this header includes.
#pragma once

#include "sage_icp/kiss_icp.hpp"
#include "sage_icp/pipeline.hpp"
#include "sage_icp/policies/adaptive_voxel_map.hpp"
#include "sage_icp/policies/class_wise_voxel_downsample.hpp"
#include "sage_icp/policies/point_to_plane.hpp"
#include "sage_icp/policies/remove_dynamic_instances.hpp"
#include "sage_icp/policies/semantic_kitti_labels.hpp"
#include "sage_icp/policies/semantic_nearest_neighbor.hpp"
#include "sage_icp/presets.hpp"
