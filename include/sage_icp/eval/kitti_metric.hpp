// The KITTI odometry metric: a port of the official devkit's `evaluate_odometry.cpp`
// (ALGORITHM.md section 6). For every 10th frame and every length 100, 200, ..., 800 m of
// ground-truth path, the relative motion over that segment is compared between result and ground
// truth; the headline numbers are plain means over all segments (pooled over sequences, as the
// devkit pools 00-10), in % and deg/100 m. No alignment and no scale correction: the metric is
// relative, so a constant transform applied to a whole trajectory does not change it.
//
// The devkit computes in single precision; this port uses double throughout and agrees with the
// devkit's printed numbers to about 1e-5 (tests/test_kitti_metric.cpp checks every reference row).
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace sage_icp::eval {

using Trajectory = std::vector<Eigen::Isometry3d>;

/// The devkit's segment lengths [m] and its step between segment starts [frames] (1 s at 10 Hz).
inline constexpr std::array<double, 8> kSegmentLengths = {100, 200, 300, 400, 500, 600, 700, 800};
inline constexpr std::size_t kSegmentStep = 10;
inline constexpr double kPi = 3.14159265358979323846;

/// One segment, as the devkit's `errors` struct: errors are per metre of segment length.
struct SegmentError {
    std::size_t first_frame = 0;
    std::size_t last_frame = 0;
    double length = 0.0;             ///< nominal segment length [m]
    double rotation_error = 0.0;     ///< [rad / m]
    double translation_error = 0.0;  ///< [m / m]
};

/// Means over a set of segments, in the units the KITTI leaderboard prints. With no segments the
/// means are NaN (not 0, which would read as a perfect result).
struct MetricSummary {
    double translation_error_percent = std::numeric_limits<double>::quiet_NaN();
    double rotation_error_deg_per_100m = std::numeric_limits<double>::quiet_NaN();
    std::size_t segments = 0;
};

/// One row of the per-length table.
struct LengthSummary {
    double length = 0.0;
    MetricSummary errors;
};

namespace detail {

inline void validatePair(const Trajectory &gt, const Trajectory &result) {
    if (gt.empty()) throw std::invalid_argument("KITTI metric: the ground truth has no poses");
    if (gt.size() != result.size()) {
        throw std::invalid_argument("KITTI metric: the ground truth has " +
                                    std::to_string(gt.size()) + " poses but the result has " +
                                    std::to_string(result.size()));
    }
    for (std::size_t i = 0; i < gt.size(); ++i) {
        if (!gt[i].matrix().allFinite() || !result[i].matrix().allFinite()) {
            throw std::invalid_argument("KITTI metric: pose " + std::to_string(i) +
                                        " is not finite");
        }
    }
}

/// The devkit's rotationError: angle of E from its trace, clamped against rounding.
inline double rotationAngle(const Eigen::Matrix4d &E) {
    const double d = 0.5 * (E(0, 0) + E(1, 1) + E(2, 2) - 1.0);
    return std::acos(std::clamp(d, -1.0, 1.0));
}

}  // namespace detail

/// Cumulative ground-truth path length at every frame (the devkit's trajectoryDistances).
inline std::vector<double> trajectoryDistances(const Trajectory &poses) {
    std::vector<double> dist(poses.size(), 0.0);
    for (std::size_t i = 1; i < poses.size(); ++i) {
        dist[i] = dist[i - 1] + (poses[i].translation() - poses[i - 1].translation()).norm();
    }
    return dist;
}

/// First frame whose path length exceeds the start's by more than `length`; none if the
/// trajectory ends first (the devkit returns -1 and skips the segment).
inline std::optional<std::size_t> lastFrameFromSegmentLength(const std::vector<double> &dist,
                                                             std::size_t first_frame,
                                                             double length) {
    for (std::size_t i = first_frame; i < dist.size(); ++i) {
        if (dist[i] > dist[first_frame] + length) return i;
    }
    return std::nullopt;
}

/// Every segment of one sequence (the devkit's calcSequenceErrors), in the devkit's order:
/// by first frame, then by length. Throws std::invalid_argument for mismatched pose counts.
inline std::vector<SegmentError> sequenceErrors(const Trajectory &gt, const Trajectory &result) {
    detail::validatePair(gt, result);
    const std::vector<double> dist = trajectoryDistances(gt);
    std::vector<SegmentError> errors;
    for (std::size_t first = 0; first < gt.size(); first += kSegmentStep) {
        for (const double length : kSegmentLengths) {
            const std::optional<std::size_t> last = lastFrameFromSegmentLength(dist, first, length);
            if (!last) continue;
            // General 4x4 inverses, as the devkit: result files are orthonormal only to print
            // precision, and E = (R_f^-1 R_l)^-1 (G_f^-1 G_l) is evaluated exactly as written.
            const Eigen::Matrix4d delta_gt = gt[first].matrix().inverse() * gt[*last].matrix();
            const Eigen::Matrix4d delta_result =
                result[first].matrix().inverse() * result[*last].matrix();
            const Eigen::Matrix4d E = delta_result.inverse() * delta_gt;
            SegmentError e;
            e.first_frame = first;
            e.last_frame = *last;
            e.length = length;
            e.rotation_error = detail::rotationAngle(E) / length;
            e.translation_error = E.block<3, 1>(0, 3).norm() / length;
            errors.push_back(e);
        }
    }
    return errors;
}

/// Plain mean over the given segments (pool several sequences by concatenating their segments).
inline MetricSummary summarize(const std::vector<SegmentError> &segments) {
    MetricSummary s;
    s.segments = segments.size();
    if (segments.empty()) return s;
    double t = 0.0;
    double r = 0.0;
    for (const SegmentError &e : segments) {
        t += e.translation_error;
        r += e.rotation_error;
    }
    const double n = static_cast<double>(segments.size());
    s.translation_error_percent = 100.0 * t / n;
    s.rotation_error_deg_per_100m = 100.0 * (180.0 / kPi) * r / n;
    return s;
}

/// One row per length 100..800 m (rows without segments have segments == 0 and NaN means).
inline std::vector<LengthSummary> perLengthTable(const std::vector<SegmentError> &segments) {
    std::vector<LengthSummary> table;
    for (const double length : kSegmentLengths) {
        std::vector<SegmentError> of_length;
        for (const SegmentError &e : segments) {
            if (e.length == length) of_length.push_back(e);
        }
        table.push_back({length, summarize(of_length)});
    }
    return table;
}

/// A ground truth and a result of the same sequence, for pooling.
struct TrajectoryPair {
    Trajectory ground_truth;
    Trajectory result;
};

/// The devkit's headline numbers over several sequences: the mean over all their segments.
inline MetricSummary evaluatePooled(const std::vector<TrajectoryPair> &pairs) {
    std::vector<SegmentError> all;
    for (const TrajectoryPair &p : pairs) {
        const std::vector<SegmentError> e = sequenceErrors(p.ground_truth, p.result);
        all.insert(all.end(), e.begin(), e.end());
    }
    return summarize(all);
}

/// Distance between the last ground-truth and the last result position [m] (same frame assumed).
inline double finalPositionError(const Trajectory &gt, const Trajectory &result) {
    detail::validatePair(gt, result);
    return (gt.back().translation() - result.back().translation()).norm();
}

}  // namespace sage_icp::eval
