// Euclidean clustering (PCL's EuclideanClusterExtraction, which SAGE-ICP's RDI uses): the connected
// components of the graph that links every two points closer than `tolerance`. Computed exactly on
// a grid instead of by repeated radius searches:
//  - cells have edge s = tolerance / sqrt(3), so their diagonal is `tolerance` and any two
//    points of one cell are closer than it: each cell is connected by itself;
//  - two cells are joined when some pair of their points is closer than `tolerance`; only cells
//    whose gap can be below it are tried (offsets within [-2, 2]^3), and a pair of cells already in
//    one component is skipped, so dense clusters cost little.
// Cluster ids are assigned in order of each cluster's first point, so the result depends only on
// the input (not on hashing or threads). With threads the cells are linked in parallel through a
// lock-free union-find (each root linked under the smaller one by compare-and-swap, as in
// Anderson and Woll, STOC 1991): a thread may miss that two cells are already joined and test
// their points once more, but the components, so the clusters, are the same.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numeric>
#include <utility>
#include <vector>

#include "sage_icp/detail/cell_index.hpp"
#include "sage_icp/detail/parallel.hpp"
#include "sage_icp/voxel.hpp"

namespace sage_icp::detail {

/// Union-find over 0 .. n - 1 that threads may share: find and unite are safe to call
/// concurrently; a root always points to itself or to a smaller element.
class ConcurrentUnionFind {
  public:
    explicit ConcurrentUnionFind(std::size_t n) : parent_(new std::atomic<std::uint32_t>[n]) {
        for (std::size_t i = 0; i < n; ++i) parent_[i].store(static_cast<std::uint32_t>(i));
    }
    std::uint32_t find(std::uint32_t x) const {
        for (;;) {  // path halving: a concurrent one only shortens paths
            std::uint32_t p = parent_[x].load(std::memory_order_relaxed);
            if (p == x) return x;
            const std::uint32_t grand = parent_[p].load(std::memory_order_relaxed);
            if (grand != p) parent_[x].compare_exchange_weak(p, grand, std::memory_order_relaxed);
            x = grand;
        }
    }
    void unite(std::uint32_t a, std::uint32_t b) {
        for (;;) {
            a = find(a);
            b = find(b);
            if (a == b) return;
            if (a < b) std::swap(a, b);
            std::uint32_t root = a;  // the larger root goes under the smaller, if still a root
            if (parent_[a].compare_exchange_strong(root, b, std::memory_order_acq_rel)) return;
        }
    }

  private:
    std::unique_ptr<std::atomic<std::uint32_t>[]> parent_;
};

class UnionFind {
  public:
    explicit UnionFind(std::size_t n) : parent_(n) {
        std::iota(parent_.begin(), parent_.end(), 0u);
    }
    std::uint32_t find(std::uint32_t x) {
        while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];  // path halving
        return x;
    }
    void unite(std::uint32_t a, std::uint32_t b) {
        a = find(a);
        b = find(b);
        if (a != b) parent_[std::max(a, b)] = std::min(a, b);
    }

  private:
    std::vector<std::uint32_t> parent_;
};

struct Clusters {
    std::vector<std::uint32_t> id;  ///< cluster of each point, in [0, count)
    std::vector<std::size_t> size;  ///< points per cluster
    std::size_t count() const { return size.size(); }
};

/// The clusters of `points`; `grid` lends its storage (a sequence of calls then reuses it).
inline Clusters euclideanClusters(const std::vector<Eigen::Vector3d> &points,
                                  double tolerance,
                                  int threads,
                                  CellIndex &grid) {
    Clusters out;
    const std::size_t n = points.size();
    out.id.resize(n);
    if (n == 0) return out;
    const double s = tolerance / std::sqrt(3.0);
    const double tol2 = tolerance * tolerance;

    grid.rebuild(points, s);
    const std::size_t num_cells = grid.numCells();

    // Neighbour offsets (each unordered pair once) whose closest approach can be below tolerance.
    std::vector<Voxel> offsets;
    for (int dx = -2; dx <= 2; ++dx) {
        for (int dy = -2; dy <= 2; ++dy) {
            for (int dz = -2; dz <= 2; ++dz) {
                const Voxel o(dx, dy, dz);
                if (!(dx > 0 || (dx == 0 && (dy > 0 || (dy == 0 && dz > 0))))) continue;
                const Eigen::Array3d gap = (o.cast<double>().array().abs() - 1.0).max(0.0) * s;
                if (gap.square().sum() < tol2) offsets.push_back(o);
            }
        }
    }

    ConcurrentUnionFind sets(num_cells);
    constexpr std::size_t kCellsPerBlock = 128;
    parallelFor((num_cells + kCellsPerBlock - 1) / kCellsPerBlock, threads, [&](std::size_t block) {
        const std::size_t end = std::min(num_cells, (block + 1) * kCellsPerBlock);
        for (auto c = static_cast<std::uint32_t>(block * kCellsPerBlock); c < end; ++c) {
            for (const Voxel &o : offsets) {
                const std::uint32_t d = grid.find(grid.key(c) + o);
                if (d == CellIndex::kNoCell || sets.find(c) == sets.find(d)) continue;
                bool linked = false;
                for (const std::uint32_t *a = grid.begin(c); a != grid.end(c) && !linked; ++a) {
                    for (const std::uint32_t *b = grid.begin(d); b != grid.end(d); ++b) {
                        if ((points[*a] - points[*b]).squaredNorm() < tol2) {
                            linked = true;
                            break;
                        }
                    }
                }
                if (linked) sets.unite(c, d);
            }
        }
    });

    // Number the components in order of their first point.
    std::vector<std::int64_t> cluster_of_root(num_cells, -1);
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t root = sets.find(grid.cellOf(i));
        if (cluster_of_root[root] < 0) {
            cluster_of_root[root] = static_cast<std::int64_t>(out.size.size());
            out.size.push_back(0);
        }
        out.id[i] = static_cast<std::uint32_t>(cluster_of_root[root]);
        ++out.size[out.id[i]];
    }
    return out;
}

inline Clusters euclideanClusters(const std::vector<Eigen::Vector3d> &points,
                                  double tolerance,
                                  int threads = 1) {
    CellIndex grid;
    return euclideanClusters(points, tolerance, threads, grid);
}

}  // namespace sage_icp::detail
