// DynamicPolicy (concept: keep_all_points.hpp): SAGE-ICP's removal of dynamic instances, RDI
// (dynamic_instance_removal.hpp), as a pipeline stage. It keeps the previous scan's vehicle points
// for the motion check (DynamicRemovalSetting::motion_check). With a LabelPolicy
// that does not use labels it does nothing: no point can be a vehicle.
#pragma once

#include <Eigen/Geometry>
#include <limits>
#include <vector>

#include "sage_icp/detail/scratch.hpp"
#include "sage_icp/dynamic_instance_removal.hpp"
#include "sage_icp/dynamic_removal_result.hpp"
#include "sage_icp/labelled_cloud.hpp"

namespace sage_icp {

class RemoveDynamicInstances {
  public:
    using Setting = DynamicRemovalSetting;

    /// Throws std::invalid_argument naming the first invalid setting (validated against the
    /// pipeline's max_range, see DynamicRemovalSetting::validate).
    explicit RemoveDynamicInstances(const Setting &setting = Setting(),
                                    double max_range = std::numeric_limits<double>::infinity())
        : setting_(setting) {
        setting_.validate(max_range);
    }

    template <class Labels>
    void apply(LabelledCloud &cloud,
               const Labels &labels,
               const Eigen::Isometry3d &predicted_motion,
               int threads,
               DynamicRemovalResult &result) {
        if constexpr (Labels::uses_labels) {
            const bool motion_check = setting_.motion_check;
            const PreviousScan previous{previous_vehicles_, predicted_motion};
            result = detectDynamicInstances(cloud, labels, setting_, threads,
                                            motion_check ? &previous : nullptr, &*buffers_);
            // This scan's vehicle points, which the call gathered (the buffers get the old ones'
            // storage back).
            if (motion_check) previous_vehicles_.swap((*buffers_).vehicle_points);
            if (result.removed_points > 0) removeFlagged(cloud, result.removed);
        }
    }

    const Setting &setting() const { return setting_; }

  private:
    Setting setting_;
    std::vector<Eigen::Vector3d> previous_vehicles_;  ///< the last scan's (motion check only)
    detail::Scratch<detail::DynamicRemovalBuffers> buffers_;
};

}  // namespace sage_icp
