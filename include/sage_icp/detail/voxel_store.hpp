// Storage shared by the map policies: a hash map from voxel index to the points (and labels) kept
// in that voxel. The policies differ only in which points they admit.
#pragma once

#include <tsl/robin_map.h>

#include <Eigen/Core>
#include <vector>

#include "sage_icp/labelled_cloud.hpp"
#include "sage_icp/voxel.hpp"

namespace sage_icp::detail {

struct VoxelPoints {
    std::vector<Eigen::Vector3d> points;
    std::vector<Label> labels;
    std::size_t size() const { return points.size(); }
};

class VoxelStore {
  public:
    explicit VoxelStore(double voxel_size) : voxel_size_(voxel_size) {}

    double voxelSize() const { return voxel_size_; }
    bool empty() const { return map_.empty(); }
    std::size_t numVoxels() const { return map_.size(); }
    std::size_t numPoints() const {
        std::size_t n = 0;
        for (const auto &[voxel, block] : map_) n += block.size();
        return n;
    }
    void clear() { map_.clear(); }

    /// The voxel's points, created empty (with capacity `reserve`) when absent.
    VoxelPoints &at(const Voxel &voxel, std::size_t reserve) {
        auto it = map_.find(voxel);
        if (it == map_.end()) {
            VoxelPoints block;
            block.points.reserve(reserve);
            block.labels.reserve(reserve);
            it = map_.insert({voxel, std::move(block)}).first;
        }
        return it.value();
    }
    const VoxelPoints *find(const Voxel &voxel) const {
        const auto it = map_.find(voxel);
        return it == map_.end() ? nullptr : &it->second;
    }

    /// Calls f(q, label) for every point in the 3x3x3 voxels around p.
    template <typename F>
    void forEachCandidate(const Eigen::Vector3d &p, F &&f) const {
        const Voxel c = toVoxel(p, voxel_size_);
        for (int dx = -1; dx <= 1; ++dx) {
            for (int dy = -1; dy <= 1; ++dy) {
                for (int dz = -1; dz <= 1; ++dz) {
                    const auto it = map_.find(Voxel(c.x() + dx, c.y() + dy, c.z() + dz));
                    if (it == map_.end()) continue;
                    const VoxelPoints &block = it->second;
                    for (std::size_t i = 0; i < block.size(); ++i)
                        f(block.points[i], block.labels[i]);
                }
            }
        }
    }

    /// Erases voxels whose first point is at least `max_distance` from `origin` (KISS-ICP's rule),
    /// with the iterator returned by erase, so nothing is skipped or invalidated.
    void removeFarFrom(const Eigen::Vector3d &origin, double max_distance) {
        const double max2 = max_distance * max_distance;
        for (auto it = map_.begin(); it != map_.end();) {
            if (it->second.points.empty() ||
                (it->second.points.front() - origin).squaredNorm() >= max2) {
                it = map_.erase(it);
            } else {
                ++it;
            }
        }
    }

    LabelledCloud points() const {
        LabelledCloud out;
        out.reserve(numPoints());
        for (const auto &[voxel, block] : map_) {
            for (std::size_t i = 0; i < block.size(); ++i)
                out.push_back(block.points[i], block.labels[i]);
        }
        return out;
    }

  private:
    double voxel_size_;
    tsl::robin_map<Voxel, VoxelPoints, VoxelHash> map_;
};

}  // namespace sage_icp::detail
