// The pipeline's internal point set: positions with one semantic label each, in input order.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sage_icp {

/// Semantic class ids as the LabelPolicy maps them (0 = unlabeled).
using Label = std::uint16_t;

/// Returned by a LabelPolicy to remove a point before registration (counted, never silent).
inline constexpr Label kDropPoint = 0xFFFF;

struct LabelledCloud {
    std::vector<Eigen::Vector3d> points;
    std::vector<Label> labels;  ///< same size as points

    std::size_t size() const { return points.size(); }
    bool empty() const { return points.empty(); }
    void reserve(std::size_t n) {
        points.reserve(n);
        labels.reserve(n);
    }
    void push_back(const Eigen::Vector3d &p, Label label) {
        points.push_back(p);
        labels.push_back(label);
    }
    void clear() {
        points.clear();
        labels.clear();
    }
};

/// Replaces `out` with the cloud moved by T, labels unchanged (reuses out's memory).
inline void transform(const LabelledCloud &cloud, const Eigen::Isometry3d &T, LabelledCloud &out) {
    out.labels.assign(cloud.labels.begin(), cloud.labels.end());
    out.points.resize(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) out.points[i] = T * cloud.points[i];
}

/// The cloud moved by T, labels unchanged.
inline LabelledCloud transformed(const LabelledCloud &cloud, const Eigen::Isometry3d &T) {
    LabelledCloud out;
    transform(cloud, T, out);
    return out;
}

}  // namespace sage_icp
