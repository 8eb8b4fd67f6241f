// Per-frame preprocessing: KITTI's vertical-angle correction, deskewing with the constant-velocity
// model, validity and range limits, and labels through the LabelPolicy.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "sage_icp/detail/parallel.hpp"
#include "sage_icp/detail/setting_check.hpp"
#include "sage_icp/detail/sweep_transforms.hpp"
#include "sage_icp/labelled_cloud.hpp"
#include "sage_icp/point_traits.hpp"
#include "sage_icp/se3.hpp"

namespace sage_icp {

struct PreprocessSetting {
    double max_range = 100.0;  ///< points at or beyond are dropped [m]; finite, > 0
    double min_range = 0.0;    ///< points at or within are dropped [m]; in [0, max_range)
    bool deskew = true;        ///< when the scan carries per-point times
    /// Rotate each point by 0.205 deg about p x z, the intrinsic-calibration error of KITTI's
    /// HDL-64E that KISS-ICP, CT-ICP and SAGE-ICP correct on KITTI data.
    bool kitti_vertical_correction = false;

    /// Throws std::invalid_argument naming the first invalid setting. max_range must be finite:
    /// it bounds the adaptive threshold's model error (adaptive_threshold.hpp).
    void validate() const {
        const detail::SettingCheck check("preprocessing.hpp");
        check.positive("max_range", max_range);
        check.nonNegative("min_range", min_range);
        if (!(min_range < max_range)) {
            check.refuse("min_range",
                         "< max_range = " + detail::settingValue(max_range) +
                             " (need 0 <= min_range < max_range)",
                         detail::settingValue(min_range));
        }
    }
};

/// How many points each step removed: nothing is dropped without being counted.
struct PreprocessStats {
    std::size_t input = 0;
    std::size_t non_finite = 0;     ///< NaN or Inf coordinates
    std::size_t out_of_range = 0;   ///< outside (min_range, max_range)
    std::size_t label_dropped = 0;  ///< removed by the LabelPolicy (kDropPoint)
    std::size_t kept = 0;
    /// Not a removal: points whose label the pipeline's vote changed afterwards (label_vote.hpp).
    std::size_t label_voted = 0;
    bool deskewed = false;
};

/// Rotates p by 0.205 deg about the axis k = (p x z) / |p x z|. Since k is orthogonal to p,
/// Rodrigues' formula reduces to p cos(a) + (k x p) sin(a), with
///     k x p = (-x z, -y z, x^2 + y^2) / r_xy.
inline Eigen::Vector3d correctKittiVerticalAngle(const Eigen::Vector3d &p) {
    constexpr double kOffset = 0.205 * M_PI / 180.0;
    static const double c = std::cos(kOffset), s = std::sin(kOffset);
    const double r_xy = std::sqrt(p.x() * p.x() + p.y() * p.y());
    if (r_xy < 1e-12) return p;  // on the z axis the rotation axis is undefined; nothing to correct
    return c * p + (s / r_xy) * Eigen::Vector3d(-p.x() * p.z(), -p.y() * p.z(), r_xy * r_xy);
}

namespace detail {
/// Points per preprocessing block; blocks are concatenated in order, whatever the thread count.
inline constexpr std::size_t kPreprocessBlock = 8192;

/// Per-block outputs, kept between frames so that preprocessing allocates nothing in steady state.
struct PreprocessBuffers {
    std::vector<LabelledCloud> blocks;
    std::vector<PreprocessStats> stats;
    std::vector<std::size_t> offsets;  ///< of each block in the output, and the total
    SweepTransforms sweep;
};
}  // namespace detail

/// Reads `n` user points through PointTraits into `out` (replacing its contents). `labels`
/// (optional) overrides the points' own labels; `times` (optional) overrides their own times.
/// `last_delta` is the previous frame-to-frame motion, used to deskew every point to the end of
/// the scan (KISS-ICP: exp((t - 1) log(dT)) p). `buffers` is scratch memory reused across calls.
template <class PointT, class Labels>
void preprocess(const PointT *points,
                std::size_t n,
                const std::uint32_t *labels,
                const double *times,
                const Eigen::Isometry3d &last_delta,
                const PreprocessSetting &setting,
                const Labels &label_policy,
                PreprocessStats &stats,
                LabelledCloud &out,
                detail::PreprocessBuffers &buffers,
                int num_threads = 1) {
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
    auto &sweep = buffers.sweep;
    if (setting.deskew && has_times) {
        sweep.clear();
        for (std::size_t i = 0; i < n; ++i) {
            const double t = time_of(i);
            if (!std::isfinite(t)) continue;
            t_min = std::min(t_min, t);
            t_max = std::max(t_max, t);
            sweep.insert(t);
        }
    }
    const bool deskew = setting.deskew && has_times && t_max > t_min;
    stats.deskewed = deskew;
    const Vector6d omega = deskew ? se3Log(last_delta) : Vector6d::Zero();
    const auto transform_at = [&](double t) {
        return se3Exp(((t - t_min) / (t_max - t_min) - 1.0) * omega);
    };
    if (deskew) sweep.compute(transform_at);

    const std::size_t num_blocks = (n + detail::kPreprocessBlock - 1) / detail::kPreprocessBlock;
    auto &blocks = buffers.blocks;
    auto &block_stats = buffers.stats;
    blocks.resize(num_blocks);
    block_stats.resize(num_blocks);
    detail::parallelFor(num_blocks, num_threads, [&](std::size_t b) {
        // Filled as locals and moved back: neighbouring blocks' vector headers and counters share
        // cache lines, and writing them in place from two threads would ping-pong those lines.
        LabelledCloud block = std::move(blocks[b]);
        PreprocessStats st;
        const std::size_t end = std::min(n, (b + 1) * detail::kPreprocessBlock);
        block.clear();
        block.reserve(end - b * detail::kPreprocessBlock);
        for (std::size_t i = b * detail::kPreprocessBlock; i < end; ++i) {
            Eigen::Vector3d p = Traits::position(points[i]);
            if (!p.allFinite()) {
                ++st.non_finite;
                continue;
            }
            if (setting.kitti_vertical_correction) p = correctKittiVerticalAngle(p);
            if (deskew) {
                const double t = time_of(i);
                // A point without a usable time is left where the sensor saw it.
                if (std::isfinite(t)) {
                    if (const Eigen::Isometry3d *T = sweep.find(t); T != nullptr) {
                        p = *T * p;
                    } else {
                        p = transform_at(t) * p;
                    }
                }
            }
            const double range = p.norm();
            if (!(range < setting.max_range && range > setting.min_range)) {
                ++st.out_of_range;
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
                ++st.label_dropped;
                continue;
            }
            block.push_back(p, label);
        }
        blocks[b] = std::move(block);
        block_stats[b] = st;
    });

    // The blocks in order, copied in parallel: the copy is a memory-bound pass over the scan.
    auto &offsets = buffers.offsets;
    offsets.resize(num_blocks + 1);
    offsets[0] = 0;
    for (std::size_t b = 0; b < num_blocks; ++b) {
        offsets[b + 1] = offsets[b] + blocks[b].size();
        stats.non_finite += block_stats[b].non_finite;
        stats.out_of_range += block_stats[b].out_of_range;
        stats.label_dropped += block_stats[b].label_dropped;
    }
    out.points.resize(offsets[num_blocks]);  // Eigen's default constructor leaves them as they are
    out.labels.resize(offsets[num_blocks]);
    detail::parallelFor(num_blocks, num_threads, [&](std::size_t b) {
        std::copy(blocks[b].points.begin(), blocks[b].points.end(),
                  out.points.begin() + offsets[b]);
        std::copy(blocks[b].labels.begin(), blocks[b].labels.end(),
                  out.labels.begin() + offsets[b]);
    });
    stats.kept = out.size();
}

}  // namespace sage_icp
