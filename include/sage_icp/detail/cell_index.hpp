// Points grouped by the cubic cell they fall in: the grid behind Euclidean clustering and RDI's
// neighbourhood counts. Cells are numbered in order of their first point and the members of a cell
// are contiguous, in input order (a stable counting sort), so whatever walks the index sees the
// points in an order that depends only on the input.
#pragma once

#include <tsl/robin_map.h>
#include <tsl/robin_set.h>

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "sage_icp/detail/group_by_key.hpp"
#include "sage_icp/voxel.hpp"

namespace sage_icp::detail {

using CellSet = tsl::robin_set<Voxel, VoxelHash>;

/// The cells of `cells` and their 26 neighbours: every cell that can hold a point within one cell
/// edge of a point in `cells`.
inline void withNeighbours(const CellSet &cells, CellSet &out) {
    out.clear();
    for (const Voxel &c : cells) {
        for (int dx = -1; dx <= 1; ++dx) {
            for (int dy = -1; dy <= 1; ++dy) {
                for (int dz = -1; dz <= 1; ++dz) out.insert(c + Voxel(dx, dy, dz));
            }
        }
    }
}

class CellIndex {
  public:
    static constexpr std::uint32_t kNoCell = ~std::uint32_t{0};

    CellIndex() = default;
    CellIndex(const std::vector<Eigen::Vector3d> &points, double cell) { rebuild(points, cell); }

    /// Indexes `points` anew, reusing this index's storage (a frame allocates nothing once the
    /// sizes have been reached: fresh pages cost more than the indexing, bench/RESULTS.md).
    void rebuild(const std::vector<Eigen::Vector3d> &points, double cell) {
        cell_size_ = cell;
        cell_of_key_.clear();
        keys_.clear();
        cell_of_point_.resize(points.size());
        // Neighbouring points of a scan mostly share a cell: the last cell found is asked first.
        Voxel last_key(0, 0, 0);
        std::uint32_t last_cell = kNoCell;
        for (std::size_t i = 0; i < points.size(); ++i) {
            const Voxel key = toVoxel(points[i], cell_size_);
            if (last_cell == kNoCell || key != last_key) {
                const auto [it, inserted] =
                    cell_of_key_.insert({key, static_cast<std::uint32_t>(keys_.size())});
                if (inserted) keys_.push_back(key);
                last_key = key;
                last_cell = it->second;
            }
            cell_of_point_[i] = last_cell;
        }
        groupByKey(cell_of_point_, keys_.size(), start_, counts_, members_);
    }

    double cellSize() const { return cell_size_; }
    std::size_t numCells() const { return keys_.size(); }
    const Voxel &key(std::uint32_t c) const { return keys_[c]; }
    std::uint32_t cellOf(std::size_t point) const { return cell_of_point_[point]; }
    /// The number of the cell with this key, kNoCell when no point is in it.
    std::uint32_t find(const Voxel &key) const {
        const auto it = cell_of_key_.find(key);
        return it == cell_of_key_.end() ? kNoCell : it->second;
    }
    /// The members of cell number c: [begin, end) of point indices.
    const std::uint32_t *begin(std::uint32_t c) const { return members_.data() + start_[c]; }
    const std::uint32_t *end(std::uint32_t c) const { return members_.data() + start_[c + 1]; }

    /// Calls f(point index) for the members of `cell`, while f returns true; false when f stopped.
    template <class F>
    bool forEachIn(const Voxel &cell, F &&f) const {
        const std::uint32_t c = find(cell);
        if (c == kNoCell) return true;
        for (const std::uint32_t *m = begin(c); m != end(c); ++m) {
            if (!f(*m)) return false;
        }
        return true;
    }

    /// forEachIn over `cell` and its 26 neighbours: every point that can be within one cell edge
    /// of a point in `cell`.
    template <class F>
    bool forEachNear(const Voxel &cell, F &&f) const {
        for (int dx = -1; dx <= 1; ++dx) {
            for (int dy = -1; dy <= 1; ++dy) {
                for (int dz = -1; dz <= 1; ++dz) {
                    if (!forEachIn(cell + Voxel(dx, dy, dz), f)) return false;
                }
            }
        }
        return true;
    }

  private:
    double cell_size_ = 1.0;
    tsl::robin_map<Voxel, std::uint32_t, VoxelHash> cell_of_key_;
    std::vector<Voxel> keys_;                     ///< by cell number
    std::vector<std::uint32_t> cell_of_point_;    ///< by point
    std::vector<std::uint32_t> start_, members_;  ///< cell c's members: [start_[c], start_[c + 1])
    std::vector<std::uint32_t> counts_;           ///< rebuild's scratch
};

/// The members of the 27 cells around a point's cell: every point of the grid that can be within
/// one cell edge of it. Gathered once per run of queries in one cell (a scan's neighbouring points
/// share cells) rather than once per query; what a caller derives from them (InstanceRuns) is
/// derived again only when gather() says they changed.
class CellCandidates {
  public:
    explicit CellCandidates(const CellIndex &grid) : grid_(grid) {}

    /// Gathers the members around q's cell unless they are already those; true when they changed.
    bool gather(const Eigen::Vector3d &q) {
        const Voxel cell = toVoxel(q, grid_.cellSize());
        if (gathered_ && cell == cell_) return false;
        members_.clear();
        grid_.forEachNear(cell, [&](std::uint32_t k) {
            members_.push_back(k);
            return true;
        });
        cell_ = cell;
        gathered_ = true;
        return true;
    }
    const std::vector<std::uint32_t> &members() const { return members_; }
    const std::vector<std::uint32_t> &around(const Eigen::Vector3d &q) {
        gather(q);
        return members_;
    }

  private:
    const CellIndex &grid_;
    std::vector<std::uint32_t> members_;
    Voxel cell_ = Voxel::Zero();
    bool gathered_ = false;
};

}  // namespace sage_icp::detail
