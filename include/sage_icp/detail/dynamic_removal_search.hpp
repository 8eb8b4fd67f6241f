// The static-point neighbourhood queries of RDI (dynamic_instance_removal.hpp): the static points
// that lie near some vehicle point, and the two counting rules. Only static points in the 27 cells
// (edge = the search radius) around a vehicle point's cell can be within the radius of it, so the
// neighbourhood holds just those: typically a few percent of the scan (a bitmap of those cells'
// columns rejects the rest of the scan cheaply).
//  - countUnique (the paper's rule) asks, for each static point of the neighbourhood, which
//    instances have a point within the radius (a grid of all instances' points), for all
//    instances at once. A radius search per instance point instead met every static point once
//    per instance point near it, and a pass per instance once per instance near it: with noisy
//    labels, instances spread over dense ground and crowd each other, and that multiplicity made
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
#include "sage_icp/detail/near_cells.hpp"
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

/// The instance points around a query (CellCandidates), copied contiguously and cut into runs of
/// one instance each: a query then tests an instance's points only until the first one within the
/// radius. Cut again only when the candidates change.
class InstanceRuns {
  public:
    struct Run {
        std::uint32_t begin, end, instance;
    };

    InstanceRuns(const CellIndex &grid,
                 const std::vector<Eigen::Vector3d> &points,
                 const std::vector<std::uint32_t> &instance_of)
        : candidates_(grid), points_(points), instance_of_(instance_of) {}

    void gather(const Eigen::Vector3d &q) {
        if (!candidates_.gather(q)) return;
        points_near_.clear();
        runs_.clear();
        for (const std::uint32_t k : candidates_.members()) {
            const auto at = static_cast<std::uint32_t>(points_near_.size());
            if (runs_.empty() || runs_.back().instance != instance_of_[k]) {
                runs_.push_back({at, at, instance_of_[k]});
            }
            points_near_.push_back(points_[k]);
            runs_.back().end = at + 1;
        }
    }
    const std::vector<Run> &runs() const { return runs_; }
    /// Whether a point of `run` is within squared distance `radius2` of p (squaredDistance).
    bool anyWithin(const Run &run, const Eigen::Vector3d &p, double radius2) const {
        for (std::uint32_t j = run.begin; j != run.end; ++j) {
            if (squaredDistance(points_near_[j], p) < radius2) return true;
        }
        return false;
    }

  private:
    CellCandidates candidates_;
    const std::vector<Eigen::Vector3d> &points_;
    const std::vector<std::uint32_t> &instance_of_;
    std::vector<Eigen::Vector3d> points_near_;
    std::vector<Run> runs_;
};

/// The static points of a scan (non-zero labels that are not dynamic) in the 27 cells of edge
/// `radius` around any vehicle point's cell, in input order, with their landmark flags. Gathered
/// from the scan, or from a wider gather: one of at least this radius around a superset of the
/// vehicle points holds every point this one takes, in the same order, so the result is the same
/// and RDI's two neighbourhoods pass over the scan once. Reuses the storage of the last gather:
/// over a sequence, a frame allocates nothing once the sizes have been reached (fresh pages made
/// RDI up to twice as slow, bench/RESULTS.md).
class StaticPoints {
  public:
    template <class Labels>
    void gather(const LabelledCloud &cloud,
                const Labels &labels,
                const std::vector<Eigen::Vector3d> &vehicle_points,
                double radius,
                int threads = 1) {
        prepare(vehicle_points, radius, cloud.size());
        collect(cloud, labels, threads);
    }
    /// From `wider`, gathered around a superset of `vehicle_points` with a radius >= `radius`.
    void gather(const StaticPoints &wider,
                const std::vector<Eigen::Vector3d> &vehicle_points,
                double radius,
                int threads = 1) {
        if (!nested(radius, wider.radius_)) {
            throw std::invalid_argument(
                "dynamic_removal_search.hpp: a gather from another needs its radius equal or at "
                "least twice this one's (its cells must hold these)");
        }
        prepare(vehicle_points, radius, wider.size());
        collect(wider.size(), threads, [&](std::size_t i) {
            return std::pair<const Eigen::Vector3d &, int>(wider.points_[i], wider.landmark_[i]);
        });
    }

    /// gather(cloud, ...) into `wide` at `wide_radius`, then `narrow` at `radius` from it (or
    /// from the scan, where the cells do not nest), around the same vehicle points. When a sample
    /// of the scan says that `wide` would hold most of it (noisy labels scatter vehicle points
    /// everywhere), it would save nothing: only `narrow` is gathered, from the scan, `wide` is
    /// left empty, and false returned.
    template <class Labels>
    static bool gatherBoth(const LabelledCloud &cloud,
                           const Labels &labels,
                           const std::vector<Eigen::Vector3d> &vehicle_points,
                           double radius,
                           StaticPoints &narrow,
                           double wide_radius,
                           StaticPoints &wide,
                           int threads = 1) {
        if (radius > wide_radius) {
            throw std::invalid_argument("dynamic_removal_search.hpp: the wide radius is smaller");
        }
        wide.prepare(vehicle_points, wide_radius, cloud.size());
        constexpr std::size_t kSampleStep = 61;
        std::size_t sampled = 0, inside = 0;
        for (std::size_t i = 0; i < cloud.size(); i += kSampleStep) {
            if (landmarkOf(cloud, labels, i) < 0) continue;
            ++sampled;
            inside += wide.takes(cloud.points[i]) ? 1 : 0;
        }
        const bool most = 2 * inside > sampled;
        if (most) {
            wide.points_.clear();
            wide.landmark_.clear();
        } else {
            wide.collect(cloud, labels, threads);
        }
        if (!most && nested(radius, wide_radius)) {
            narrow.gather(wide, vehicle_points, radius, threads);
        } else {
            narrow.gather(cloud, labels, vehicle_points, radius, threads);
        }
        return !most;
    }

    double radius() const { return radius_; }
    std::size_t size() const { return points_.size(); }
    const std::vector<Eigen::Vector3d> &points() const { return points_; }
    const std::vector<std::uint8_t> &landmark() const { return landmark_; }

  private:
    static constexpr std::size_t kBlock = 8192;  ///< points per parallel block

    /// Whether the 27 cells of edge r around a point's cell lie inside the 27 cells of edge w
    /// around its cell: each reaches less than 2 r from the point along an axis, and any point
    /// less than w away is inside the second.
    static bool nested(double r, double w) { return r == w || 2.0 * r <= w; }

    /// 1 for a landmark, 0 for another static point, -1 for a point that is not static.
    template <class Labels>
    static int landmarkOf(const LabelledCloud &cloud, const Labels &labels, std::size_t i) {
        const Label l = cloud.labels[i];
        return (l == 0 || labels.isDynamic(l)) ? -1 : labels.isLandmark(l) ? 1 : 0;
    }

    /// The cells around `vehicle_points`, and empty blocks for n input points.
    void prepare(const std::vector<Eigen::Vector3d> &vehicle_points, double radius, std::size_t n) {
        radius_ = radius;
        near_cells_.rebuild(vehicle_points, radius);
        blocks_.resize((n + kBlock - 1) / kBlock);
        for (Gathered &g : blocks_) {
            g.points.clear();
            g.landmark.clear();
        }
    }
    bool takes(const Eigen::Vector3d &p) const { return near_cells_.contains(toVoxel(p, radius_)); }
    /// The blocks joined in order: the same points for any number of threads.
    void join() {
        points_.clear();
        landmark_.clear();
        for (const Gathered &g : blocks_) {
            points_.insert(points_.end(), g.points.begin(), g.points.end());
            landmark_.insert(landmark_.end(), g.landmark.begin(), g.landmark.end());
        }
    }
    /// The prepared cells' points of the scan.
    template <class Labels>
    void collect(const LabelledCloud &cloud, const Labels &labels, int threads) {
        collect(cloud.size(), threads, [&](std::size_t i) {
            return std::pair<const Eigen::Vector3d &, int>(cloud.points[i],
                                                           landmarkOf(cloud, labels, i));
        });
    }
    /// The prepared cells' points of n inputs; `at(i)`: input point i and its landmark flag, -1
    /// for a point that is not static. Blocks in parallel, joined in order.
    template <class At>
    void collect(std::size_t n, int threads, At &&at) {
        parallelFor(blocks_.size(), threads, [&](std::size_t b) {
            const std::size_t end = std::min(n, (b + 1) * kBlock);
            for (std::size_t i = b * kBlock; i < end; ++i) {
                const auto [p, landmark] = at(i);
                if (landmark >= 0 && takes(p)) blocks_[b].push(p, landmark);
            }
        });
        join();
    }

    double radius_ = 0.0;
    std::vector<Eigen::Vector3d> points_;
    std::vector<std::uint8_t> landmark_;
    struct Gathered {
        std::vector<Eigen::Vector3d> points;
        std::vector<std::uint8_t> landmark;
        void push(const Eigen::Vector3d &p, int is_landmark) {
            points.push_back(p);
            landmark.push_back(static_cast<std::uint8_t>(is_landmark));
        }
    };
    std::vector<Gathered> blocks_;  ///< per parallel block, kept for the next gather
    NearCells near_cells_;
};

class StaticNeighbourhood {
  public:
    StaticNeighbourhood() : adaptor_{gathered_.points()} {}
    /// build(...) at construction.
    template <class Labels>
    StaticNeighbourhood(const LabelledCloud &cloud,
                        const Labels &labels,
                        const std::vector<Eigen::Vector3d> &vehicle_points,
                        double max_radius,
                        bool with_multiplicity = false,
                        int threads = 1)
        : StaticNeighbourhood() {
        build(cloud, labels, vehicle_points, max_radius, with_multiplicity, threads);
    }
    // The k-d tree's adaptor refers to this object's points.
    StaticNeighbourhood(const StaticNeighbourhood &) = delete;
    StaticNeighbourhood &operator=(const StaticNeighbourhood &) = delete;

    /// The static points near `vehicle_points` (StaticPoints), indexed. `max_radius` bounds every
    /// later query. `with_multiplicity`: countWithMultiplicity will be asked (it needs a k-d tree).
    /// The same points for any `threads`.
    template <class Labels>
    void build(const LabelledCloud &cloud,
               const Labels &labels,
               const std::vector<Eigen::Vector3d> &vehicle_points,
               double max_radius,
               bool with_multiplicity = false,
               int threads = 1) {
        gathered_.gather(cloud, labels, vehicle_points, max_radius, threads);
        index(with_multiplicity);
    }
    /// The same, and `wider` gathered at `wider_radius` around the same points in the same pass
    /// (StaticPoints::gatherBoth), for a later build from it, unless that would save nothing:
    /// false then, and `wider` is not gathered. Grid only.
    template <class Labels>
    bool build(const LabelledCloud &cloud,
               const Labels &labels,
               const std::vector<Eigen::Vector3d> &vehicle_points,
               double max_radius,
               StaticPoints &wider,
               double wider_radius,
               int threads = 1) {
        const bool gathered_wider = StaticPoints::gatherBoth(
            cloud, labels, vehicle_points, max_radius, gathered_, wider_radius, wider, threads);
        index(false);
        return gathered_wider;
    }
    /// The same from a wider gather (StaticPoints::gather's condition).
    void build(const StaticPoints &wider,
               const std::vector<Eigen::Vector3d> &vehicle_points,
               double max_radius,
               bool with_multiplicity = false,
               int threads = 1) {
        gathered_.gather(wider, vehicle_points, max_radius, threads);
        index(with_multiplicity);
    }

    std::size_t size() const { return gathered_.size(); }

    /// |P_r| and |P_ic| of every instance at once: for each instance, the distinct static
    /// (landmark) points within `radius` of any of its points; `instance_of[k]` in [0, counts'
    /// size) is the instance of queries[k]. Each static point is visited once, however many
    /// instances lie near it (noisy labels crowd them together), and asks only the instance points
    /// in the 27 cells around its own. Blocks of cells run in parallel with their own integer
    /// counts, summed in block order: the same counts for any `threads`.
    void countUnique(const std::vector<Eigen::Vector3d> &queries,
                     const std::vector<std::uint32_t> &instance_of,
                     double radius,
                     int threads,
                     std::vector<std::size_t> &num_static,
                     std::vector<std::size_t> &num_landmark) const {
        check(radius);
        if (!has_grid_)
            throw std::logic_error("dynamic_removal_search.hpp: built for multiplicity");
        const std::size_t num_instances = num_static.size();
        if (instance_of.size() != queries.size() || num_landmark.size() != num_instances ||
            std::any_of(instance_of.begin(), instance_of.end(),
                        [&](std::uint32_t c) { return c >= num_instances; })) {
            throw std::invalid_argument(
                "dynamic_removal_search.hpp: an instance per query, each in [0, the counts' size)");
        }
        std::fill(num_static.begin(), num_static.end(), 0);
        std::fill(num_landmark.begin(), num_landmark.end(), 0);
        CellIndex &instances = instances_;
        instances.rebuild(queries, radius);
        const double radius2 = radius * radius;
        const std::vector<Eigen::Vector3d> &points = gathered_.points();
        const std::vector<std::uint8_t> &landmark = gathered_.landmark();
        // A scan's instances have a few hundred cells around them: blocks of 256 left one block,
        // and so one thread, for most frames.
        constexpr std::size_t kCellsPerBlock = 32;
        const std::size_t num_blocks = (grid_.numCells() + kCellsPerBlock - 1) / kCellsPerBlock;
        // Each block's tally per instance (with the last static point it counted, so that a point
        // counts once per instance), summed in block order below.
        struct Tally {
            std::size_t num_static = 0, num_landmark = 0;
            std::uint32_t last_point = kNone;
        };
        std::vector<std::vector<Tally>> tallies(num_blocks);
        parallelFor(num_blocks, threads, [&](std::size_t b) {
            std::vector<Tally> &tally = tallies[b];
            tally.assign(num_instances, Tally());
            InstanceRuns near(instances, queries, instance_of);
            const auto end_cell =
                static_cast<std::uint32_t>(std::min(grid_.numCells(), (b + 1) * kCellsPerBlock));
            for (auto cell = static_cast<std::uint32_t>(b * kCellsPerBlock); cell < end_cell;
                 ++cell) {
                for (const std::uint32_t *m = grid_.begin(cell); m != grid_.end(cell); ++m) {
                    const Eigen::Vector3d &p = points[*m];
                    near.gather(p);
                    // An instance counts p once: its remaining points are skipped after a hit.
                    for (const InstanceRuns::Run &run : near.runs()) {
                        Tally &t = tally[run.instance];
                        if (t.last_point == *m || !near.anyWithin(run, p, radius2)) continue;
                        t.last_point = *m;
                        ++t.num_static;
                        t.num_landmark += landmark[*m];
                    }
                }
            }
        });
        for (const auto &block : tallies) {
            for (std::size_t c = 0; c < num_instances; ++c) {
                num_static[c] += block[c].num_static;
                num_landmark[c] += block[c].num_landmark;
            }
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
        AllHits hits{radius * radius, gathered_.landmark()};
        for (const auto &q : queries)
            tree_->findNeighbors(hits, q.data(), nanoflann::SearchParams());
        num_static = hits.total;
        num_landmark = hits.landmarks;
    }

  private:
    static constexpr std::uint32_t kNone = ~std::uint32_t{0};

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
        if (radius > gathered_.radius()) {
            throw std::invalid_argument(
                "dynamic_removal_search.hpp: query radius exceeds the neighbourhood's radius");
        }
    }

    void index(bool with_multiplicity) {
        tree_.reset();
        has_grid_ = !with_multiplicity;
        if (with_multiplicity) {
            tree_ = std::make_unique<PointVectorTree>(
                3, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(10));
        } else {
            grid_.rebuild(gathered_.points(), gathered_.radius());
        }
    }

    StaticPoints gathered_;  ///< first: the k-d tree's adaptor refers to its points
    PointVectorAdaptor adaptor_;
    std::unique_ptr<PointVectorTree> tree_;  ///< with_multiplicity only
    CellIndex grid_;                         ///< otherwise
    /// countUnique's index of its queries, kept only for its storage (countUnique is not called
    /// from two threads at once).
    mutable CellIndex instances_;
    bool has_grid_ = false;
};

/// RDI's neighbourhoods, kept from frame to frame by the pipeline stage so that their storage is
/// reused (detectDynamicInstances).
struct DynamicRemovalBuffers {
    StaticPoints around_all;  ///< at the widest radius, around every instance
    StaticNeighbourhood near, wide;
    CellIndex clusters, previous;  ///< the vehicle points' grids: clustering, the motion check
    /// The last call's vehicle points (vehiclePoints() of its cloud) and their indices.
    std::vector<Eigen::Vector3d> vehicle_points;
    std::vector<std::uint32_t> vehicle;
    std::vector<std::size_t> block_offsets;  ///< of each block's vehicle points
};

/// The points of `instance` (n points) within `depth` [m] of each end of its horizontal principal
/// axis (the direction a vehicle drives along), as indices into it: {rear, front} in either order.
inline std::array<std::vector<std::uint32_t>, 2> endsOf(const Eigen::Vector3d *instance,
                                                        std::size_t n,
                                                        double depth) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (std::size_t i = 0; i < n; ++i) mean += instance[i].head<2>();
    mean /= static_cast<double>(n);
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector2d d = instance[i].head<2>() - mean;
        cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(cov);
    const Eigen::Vector2d axis = solver.eigenvectors().col(1);  // the larger eigenvalue's
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t i = 0; i < n; ++i) {
        const double t = axis.dot(instance[i].head<2>() - mean);
        lo = std::min(lo, t);
        hi = std::max(hi, t);
    }
    std::array<std::vector<std::uint32_t>, 2> ends;
    for (std::size_t i = 0; i < n; ++i) {
        const double t = axis.dot(instance[i].head<2>() - mean);
        if (t < lo + depth) ends[0].push_back(static_cast<std::uint32_t>(i));
        if (t > hi - depth) ends[1].push_back(static_cast<std::uint32_t>(i));
    }
    return ends;
}

/// The previous scan's vehicle points, for RDI's motion check: whether a point of an instance has
/// one of them within a radius (the check counts the fraction of such points). A grid of cell edge the radius answers "any point
/// within it" from the 27 cells around the query, with the k-d tree's distance and comparison, so
/// the same points count as with the nanoflann tree it replaces, which took longer to build than
/// its queries took (bench/RESULTS.md, issue 15: the motion check's grid).
class PreviousScanNeighbourhood {
  public:
    /// `previous` (kept by reference: it must outlive this) in the queries' coordinates;
    /// `grid` lends its storage (also kept by reference).
    PreviousScanNeighbourhood(const std::vector<Eigen::Vector3d> &previous,
                              double radius,
                              CellIndex &grid)
        : radius2_(radius * radius), previous_(previous), grid_(grid) {
        grid.rebuild(previous, radius);
    }

    /// Whether a point lies within the radius of q; `near` (over this object's grid) caches the
    /// candidates of q's cell for the next query.
    bool supports(const Eigen::Vector3d &q, CellCandidates &near) const {
        for (const std::uint32_t k : near.around(q)) {
            if (squaredDistance(q, previous_[k]) < radius2_) return true;
        }
        return false;
    }
    const CellIndex &grid() const { return grid_; }

  private:
    double radius2_;
    const std::vector<Eigen::Vector3d> &previous_;
    const CellIndex &grid_;
};

}  // namespace sage_icp::detail
