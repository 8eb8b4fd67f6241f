// The static-point neighbourhood queries of RDI (dynamic_instance_removal.hpp): the static points
// that lie near some vehicle point, and the two counting rules. Only static points in the 27 cells
// (edge = the search radius) around a vehicle point's cell can be within the radius of it, so the
// neighbourhood holds just those: typically a few percent of the scan.
//  - countUnique (the paper's rule) asks, for each static point near the instance, whether some
//    instance point lies within the radius (a grid of the instance's points, first hit wins). A
//    radius search per instance point instead met every static point once per instance point
//    near it: with noisy labels, instances spread over dense ground and that multiplicity made
//    RDI most of a frame's time (bench/RESULTS.md, issue 15).
//  - countWithMultiplicity (the reference code's rule) counts with multiplicity by definition: a
//    nanoflann radius search per instance point, on a k-d tree built only for that rule.
// Both compare nanoflann's squared distance (d0^2 + d1^2 + d2^2, in that order) with radius^2.
#pragma once

#include <nanoflann.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include "sage_icp/detail/cell_index.hpp"
#include "sage_icp/detail/parallel.hpp"
#include "sage_icp/labelled_cloud.hpp"
#include "sage_icp/voxel.hpp"

namespace sage_icp::detail {

/// nanoflann adaptor over a point vector, and the k-d tree RDI searches (bench_dynamic_removal
/// times its build).
struct PointVectorAdaptor {
    const std::vector<Eigen::Vector3d> &points;
    std::size_t kdtree_get_point_count() const { return points.size(); }
    double kdtree_get_pt(std::uint32_t i, std::size_t d) const { return points[i][d]; }
    template <class BBox>
    bool kdtree_get_bbox(BBox &) const {
        return false;
    }
};
using PointVectorTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointVectorAdaptor>,
                                        PointVectorAdaptor,
                                        3,
                                        std::uint32_t>;

/// nanoflann's L2_Simple_Adaptor distance, term by term in its order (so that a grid search and
/// the k-d tree agree to the last bit on which points are within a radius).
inline double squaredDistance(const Eigen::Vector3d &a, const Eigen::Vector3d &b) {
    double result = 0.0;
    for (int i = 0; i < 3; ++i) {
        const double diff = a[i] - b[i];
        result += diff * diff;
    }
    return result;
}

class StaticNeighbourhood {
  public:
    /// Static points: non-zero labels that are not dynamic. `max_radius` bounds every later query.
    /// `with_multiplicity`: countWithMultiplicity will be asked (it needs a k-d tree). The scan is
    /// tested in parallel blocks and gathered in input order: the same points for any `threads`.
    template <class Labels>
    StaticNeighbourhood(const LabelledCloud &cloud,
                        const Labels &labels,
                        const std::vector<Eigen::Vector3d> &vehicle_points,
                        double max_radius,
                        bool with_multiplicity = false,
                        int threads = 1)
        : max_radius_(max_radius), adaptor_{points_} {
        CellSet vehicle_cells;
        for (const auto &p : vehicle_points) vehicle_cells.insert(toVoxel(p, max_radius));
        const CellSet near_cells = withNeighbours(vehicle_cells);
        enum : std::uint8_t { kFar, kStatic, kLandmark };
        std::vector<std::uint8_t> kind(cloud.size());
        constexpr std::size_t kBlock = 8192;
        parallelFor((cloud.size() + kBlock - 1) / kBlock, threads, [&](std::size_t b) {
            const std::size_t end = std::min(cloud.size(), (b + 1) * kBlock);
            for (std::size_t i = b * kBlock; i < end; ++i) {
                const Label l = cloud.labels[i];
                if (l == 0 || labels.isDynamic(l)) continue;
                if (near_cells.count(toVoxel(cloud.points[i], max_radius)) == 0) continue;
                kind[i] = labels.isLandmark(l) ? kLandmark : kStatic;
            }
        });
        for (std::size_t i = 0; i < cloud.size(); ++i) {
            if (kind[i] == kFar) continue;
            points_.push_back(cloud.points[i]);
            landmark_.push_back(kind[i] == kLandmark ? 1 : 0);
        }
        if (with_multiplicity) {
            tree_ = std::make_unique<PointVectorTree>(
                3, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(10));
        } else {
            grid_ = std::make_unique<CellIndex>(points_, max_radius);
        }
    }

    std::size_t size() const { return points_.size(); }

    /// |P_r| and |P_ic|: distinct static (landmark) points within `radius` of any query point.
    void countUnique(const std::vector<Eigen::Vector3d> &queries,
                     double radius,
                     std::size_t &num_static,
                     std::size_t &num_landmark) const {
        check(radius);
        if (!grid_) throw std::logic_error("dynamic_removal_search.hpp: built for multiplicity");
        num_static = num_landmark = 0;
        const double radius2 = radius * radius;
        // Each static cell that can hold a point within `radius` of a query, once.
        CellSet query_cells;
        for (const auto &q : queries) query_cells.insert(toVoxel(q, grid_->cellSize()));
        const CellIndex instance(queries, radius);
        for (const Voxel &c : withNeighbours(query_cells)) {
            grid_->forEachIn(c, [&](std::uint32_t i) {
                const Eigen::Vector3d &p = points_[i];
                const bool near = !instance.forEachNear(toVoxel(p, radius), [&](std::uint32_t k) {
                    return squaredDistance(queries[k], p) >= radius2;  // false: stop, it is near
                });
                if (near) {
                    ++num_static;
                    num_landmark += landmark_[i];
                }
                return true;
            });
        }
    }

    /// Static and landmark points within `radius` of each query, summed over the queries.
    void countWithMultiplicity(const std::vector<Eigen::Vector3d> &queries,
                               double radius,
                               std::size_t &num_static,
                               std::size_t &num_landmark) const {
        check(radius);
        if (!tree_)
            throw std::logic_error("dynamic_removal_search.hpp: built without multiplicity");
        AllHits hits{radius * radius, landmark_};
        for (const auto &q : queries)
            tree_->findNeighbors(hits, q.data(), nanoflann::SearchParams());
        num_static = hits.total;
        num_landmark = hits.landmarks;
    }

  private:
    // nanoflann result sets (radius search with a callback): distances are squared.
    struct AllHits {
        double radius2;
        const std::vector<std::uint8_t> &landmark;
        std::size_t total = 0, landmarks = 0;
        bool addPoint(double d2, std::uint32_t i) {
            if (d2 < radius2) {
                ++total;
                landmarks += landmark[i];
            }
            return true;
        }
        double worstDist() const { return radius2; }
        bool full() const { return true; }
    };

    void check(double radius) const {
        if (radius > max_radius_) {
            throw std::invalid_argument(
                "dynamic_removal_search.hpp: query radius exceeds the neighbourhood's radius");
        }
    }

    double max_radius_;
    std::vector<Eigen::Vector3d> points_;
    std::vector<std::uint8_t> landmark_;
    PointVectorAdaptor adaptor_;
    std::unique_ptr<PointVectorTree> tree_;  ///< with_multiplicity only
    std::unique_ptr<CellIndex> grid_;        ///< otherwise
};

/// The points of `instance` within `depth` [m] of each end of its horizontal principal axis (the
/// direction a vehicle drives along): {rear, front} in either order.
inline std::array<std::vector<Eigen::Vector3d>, 2> endsOf(
    const std::vector<Eigen::Vector3d> &instance, double depth) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto &p : instance) mean += p.head<2>();
    mean /= static_cast<double>(instance.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto &p : instance) {
        const Eigen::Vector2d d = p.head<2>() - mean;
        cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(cov);
    const Eigen::Vector2d axis = solver.eigenvectors().col(1);  // the larger eigenvalue's
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto &p : instance) {
        const double t = axis.dot(p.head<2>() - mean);
        lo = std::min(lo, t);
        hi = std::max(hi, t);
    }
    std::array<std::vector<Eigen::Vector3d>, 2> ends;
    for (const auto &p : instance) {
        const double t = axis.dot(p.head<2>() - mean);
        if (t < lo + depth) ends[0].push_back(p);
        if (t > hi - depth) ends[1].push_back(p);
    }
    return ends;
}

/// The previous scan's vehicle points, for RDI's motion check: which fraction of an instance's
/// points has one of them within a radius. A grid of cell edge the radius answers "any point
/// within it" from the 27 cells around the query, with the k-d tree's distance and comparison, so
/// the same points count as with the nanoflann tree it replaces, which took longer to build than
/// its queries took (bench/RESULTS.md, issue 15: the motion check's grid).
class PreviousScanNeighbourhood {
  public:
    /// `previous` (kept by reference: it must outlive this) in the queries' coordinates.
    PreviousScanNeighbourhood(const std::vector<Eigen::Vector3d> &previous, double radius)
        : radius2_(radius * radius), previous_(previous), grid_(previous, radius) {}

    /// The fraction of `queries` with a point within the radius (0 for no queries).
    double support(const std::vector<Eigen::Vector3d> &queries) const {
        if (queries.empty() || previous_.empty()) return 0.0;
        std::size_t hits = 0;
        for (const auto &q : queries) {
            const bool none = grid_.forEachNear(toVoxel(q, grid_.cellSize()), [&](std::uint32_t k) {
                return squaredDistance(q, previous_[k]) >= radius2_;  // false: stop, found one
            });
            hits += none ? 0 : 1;
        }
        return static_cast<double>(hits) / static_cast<double>(queries.size());
    }

  private:
    double radius2_;
    const std::vector<Eigen::Vector3d> &previous_;
    CellIndex grid_;
};

}  // namespace sage_icp::detail
