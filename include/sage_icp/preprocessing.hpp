// Per-frame preprocessing: KITTI's vertical-angle correction, deskewing with the constant-velocity
// model, validity and range limits, and labels through the LabelPolicy.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "sage_icp/labelled_cloud.hpp"
#include "sage_icp/point_traits.hpp"
#include "sage_icp/se3.hpp"

namespace sage_icp {

struct PreprocessSetting {
    double max_range = 100.0;  ///< points at or beyond are dropped [m]
    double min_range = 0.0;    ///< points at or within are dropped [m]
    bool deskew = true;        ///< when the scan carries per-point times
    /// Rotate each point by 0.205 deg about p x z, the intrinsic-calibration error of KITTI's
    /// HDL-64E that KISS-ICP, CT-ICP and SAGE-ICP correct on KITTI data.
    bool kitti_vertical_correction = false;
};

/// How many points each step removed: nothing is dropped without being counted.
struct PreprocessStats {
    std::size_t input = 0;
    std::size_t non_finite = 0;     ///< NaN or Inf coordinates
    std::size_t out_of_range = 0;   ///< outside (min_range, max_range)
    std::size_t label_dropped = 0;  ///< removed by the LabelPolicy (kDropPoint)
    std::size_t kept = 0;
    bool deskewed = false;
};

inline Eigen::Vector3d correctKittiVerticalAngle(const Eigen::Vector3d &p) {
    constexpr double kOffset = 0.205 * M_PI / 180.0;
    const Eigen::Vector3d axis = p.cross(Eigen::Vector3d::UnitZ());
    const double n = axis.norm();
    if (n < 1e-12) return p;  // on the z axis the rotation axis is undefined; nothing to correct
    return Eigen::AngleAxisd(kOffset, axis / n) * p;
}

/// Reads `n` user points through PointTraits. `labels` (optional) overrides the points' own labels;
/// `times` (optional) overrides their own times. `last_delta` is the previous frame-to-frame
/// motion, used to deskew every point to the end of the scan (KISS-ICP: exp((t - 1) log(dT)) p).
template <class PointT, class Labels>
LabelledCloud preprocess(const PointT *points,
                         std::size_t n,
                         const std::uint32_t *labels,
                         const double *times,
                         const Eigen::Isometry3d &last_delta,
                         const PreprocessSetting &setting,
                         const Labels &label_policy,
                         PreprocessStats &stats) {
    using Traits = PointTraits<PointT>;
    stats = PreprocessStats{};
    stats.input = n;

    const auto time_of = [&](std::size_t i) -> double {
        if (times != nullptr) return times[i];
        if constexpr (Traits::has_time) return Traits::time(points[i]);
        return 0.0;
    };
    const bool has_times = times != nullptr || Traits::has_time;
    double t_min = std::numeric_limits<double>::infinity();
    double t_max = -t_min;
    if (setting.deskew && has_times) {
        for (std::size_t i = 0; i < n; ++i) {
            const double t = time_of(i);
            if (!std::isfinite(t)) continue;
            t_min = std::min(t_min, t);
            t_max = std::max(t_max, t);
        }
    }
    const bool deskew = setting.deskew && has_times && t_max > t_min;
    stats.deskewed = deskew;
    const Vector6d omega = deskew ? se3Log(last_delta) : Vector6d::Zero();

    LabelledCloud out;
    out.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        Eigen::Vector3d p = Traits::position(points[i]);
        if (!p.allFinite()) {
            ++stats.non_finite;
            continue;
        }
        if (setting.kitti_vertical_correction) p = correctKittiVerticalAngle(p);
        if (deskew) {
            const double t = time_of(i);
            // A point without a usable time is left where the sensor saw it.
            if (std::isfinite(t)) p = se3Exp(((t - t_min) / (t_max - t_min) - 1.0) * omega) * p;
        }
        const double range = p.norm();
        if (!(range < setting.max_range && range > setting.min_range)) {
            ++stats.out_of_range;
            continue;
        }
        std::uint32_t raw = 0;
        if (labels != nullptr) {
            raw = labels[i];
        } else if constexpr (Traits::has_label) {
            raw = Traits::label(points[i]);
        }
        const Label label = label_policy.classify(raw, range);
        if (label == kDropPoint) {
            ++stats.label_dropped;
            continue;
        }
        out.push_back(p, label);
    }
    stats.kept = out.size();
    return out;
}

}  // namespace sage_icp
