// What RDI (dynamic_instance_removal.hpp) decided for one scan: the pipeline's FrameResult carries
// it, so it is declared apart from the algorithm and its k-d tree.
#pragma once

#include <cstddef>
#include <vector>

namespace sage_icp {

/// One vehicle instance and the evidence for its decision.
struct DynamicInstance {
    std::size_t first_point = 0;      ///< index (in the input cloud) of its first point
    std::size_t size = 0;             ///< points
    std::size_t static_points = 0;    ///< |P_r| (kReferenceCount: static hits with multiplicity)
    std::size_t landmark_points = 0;  ///< |P_ic| (kReferenceCount: landmark hits with multiplicity)
    double search_radius = 0.0;       ///< the radius that decided (kLandmarkRatio)
    double theta = 0.0;
    /// The motion check (step 6 there): the fraction of its points the previous scan supports; -1
    /// when not evaluated.
    double support = -1.0;
    bool parked = false;  ///< kept in the cloud
};

struct DynamicRemovalResult {
    std::vector<bool> removed;               ///< one flag per input point
    std::vector<DynamicInstance> instances;  ///< in order of first point
    std::size_t vehicle_points = 0;
    std::size_t small_cluster_points = 0;  ///< vehicle points in clusters below min_cluster_size
    std::size_t removed_points = 0;
};

}  // namespace sage_icp
