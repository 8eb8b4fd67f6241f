// The ego path resampled at whole-metre stations of its arc length s (measured along the whole
// source trajectory), with a smoothed tangent and height. Everything the world builder places is
// positioned as (s, u): station s along the path and lateral offset u (left positive).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace sage_icp::sim {

class Path {
  public:
    struct Frame {
        Eigen::Vector2d position;  ///< ego position (x, y)
        Eigen::Vector2d tangent;   ///< unit driving direction
        Eigen::Vector2d normal;    ///< unit left normal
        double z = 0.0;            ///< smoothed ego (LiDAR) height
        double bank = 0.0;         ///< smoothed cross slope of the ground (up per metre left)
    };

    /// `points` in driving order with their stations (increasing; repeats are skipped) and,
    /// optionally, the ground's cross slope at each (Trajectory::path_bank; empty: level).
    /// Throws std::invalid_argument for fewer than 2 m of path or mismatched sizes.
    Path(const std::vector<Eigen::Vector3d> &points,
         const std::vector<double> &stations,
         const std::vector<double> &banks = {});

    double sMin() const { return s0_; }
    double sMax() const { return s0_ + static_cast<double>(frames_.size() - 1); }
    /// Interpolated frame at station s (clamped to the path).
    Frame at(double s) const;
    /// World (x, y) of station s, lateral offset u.
    Eigen::Vector2d point(double s, double u) const {
        const Frame f = at(s);
        return f.position + u * f.normal;
    }
    /// Horizontal distance to the ego path, or `cap` if it is farther than `cap` (<= 8 m).
    double distanceToPath(const Eigen::Vector2d &p, double cap = 8.0) const;
    /// The per-metre samples, frames_[k] at station sMin() + k.
    const std::vector<Frame> &samples() const { return frames_; }

  private:
    double s0_ = 0.0;            ///< station of frames_[0] (an integer)
    std::vector<Frame> frames_;  ///< one per metre
    std::unordered_map<std::int64_t, std::vector<int>> grid_;  ///< 8 m cells -> sample indices
    static std::int64_t cellKey(const Eigen::Vector2d &p);
};

}  // namespace sage_icp::sim
