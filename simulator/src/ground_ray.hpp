// Internal: where the rays of one column meet the ground. The height is sampled every 0.5 m
// along the column's azimuth once; a ray is below the ground at sample k iff its slope is below
// the slope from the sensor to that sample, so its first crossing is the first sample whose
// running maximum slope exceeds the ray's (a binary search). The crossing is then refined on the
// true height (Illinois regula falsi), which keeps curbs sharp: a ray that meets a curb face
// converges onto it and is labelled sidewalk.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "sage_icp_sim/road_field.hpp"

namespace sage_icp::sim::detail {

class GroundProfile {
  public:
    static constexpr double kStep = 0.5;  ///< [m] horizontal sample spacing

    explicit GroundProfile(double max_range);

    /// Samples the ground seen from `origin` along the horizontal unit direction `h`.
    void sample(const RoadField &road, const Eigen::Vector3d &origin, const Eigen::Vector2d &h);
    /// First crossing of the ray origin + t d (the origin given to sample()) within
    /// [min_t, max_t); fills t and the ground's label and intensity.
    bool intersect(const RoadField &road,
                   const Eigen::Vector3d &d,
                   double min_t,
                   double max_t,
                   double &t,
                   GroundQuery &ground) const;

  private:
    int n_;
    Eigen::Vector3d origin_;
    std::vector<double> max_slope_;  ///< [k]: max over samples 1..k of (height - z) / range
};

}  // namespace sage_icp::sim::detail
