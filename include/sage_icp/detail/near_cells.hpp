// The cells near a point set: every cell of edge `cell` that holds one of the points or is one of
// the 26 neighbours of such a cell, with a membership test for any cell. RDI gathers the static
// points in these cells around the vehicle points.
//
// One bit per cell over the points' bounding box (grown by a cell on each side): the points' cells
// are set, then the bits are dilated by one cell along x, y and z in turn, which is the same set
// as the 27 cells around each (a cube is the product of its three edges). Noisy labels scatter
// vehicle points over the whole scan, and filling the hash set of 27 cells per point that this
// replaces was a large part of RDI's time for them (bench/RESULTS.md, issue 15). A box of more
// than kMaxBits cells (points far apart) falls back to that hash set.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "sage_icp/detail/cell_index.hpp"
#include "sage_icp/voxel.hpp"

namespace sage_icp::detail {

class NearCells {
  public:
    /// The cells near `points`, reusing this object's storage.
    void rebuild(const std::vector<Eigen::Vector3d> &points, double cell) {
        cells_.clear();
        hashed_ = false;
        hashed_cells_.clear();
        std::array<std::int64_t, 3> lo{}, hi{};
        lo.fill(std::numeric_limits<std::int64_t>::max());
        hi.fill(std::numeric_limits<std::int64_t>::min());
        for (const auto &p : points) {
            cells_.push_back(toVoxel(p, cell));
            for (int a = 0; a < 3; ++a) {
                lo[a] = std::min<std::int64_t>(lo[a], cells_.back()[a] - 1);
                hi[a] = std::max<std::int64_t>(hi[a], cells_.back()[a] + 1);
            }
        }
        size_ = {0, 0, 0};
        if (cells_.empty()) return;
        const std::int64_t nx = hi[0] - lo[0] + 1, ny = hi[1] - lo[1] + 1, nz = hi[2] - lo[2] + 1;
        if (nx > kMaxBits || ny > kMaxBits || nz > kMaxBits || nx * ny > kMaxBits ||
            nx * ny * nz > kMaxBits) {
            hashed_ = true;
            CellSet own(cells_.begin(), cells_.end());
            withNeighbours(own, hashed_cells_);
            return;
        }
        origin_ = lo;
        size_ = {nx, ny, nz};
        words_per_row_ = static_cast<std::size_t>((nx + 63) / 64);
        const std::size_t rows = static_cast<std::size_t>(ny * nz);
        bits_.assign(words_per_row_ * rows, 0);
        for (const Voxel &c : cells_) {
            const auto [word, bit] = at(c.x(), c.y(), c.z());
            bits_[word] |= std::uint64_t{1} << bit;
        }
        // Along x: a bit and its two neighbours in the row, across word boundaries.
        for (std::size_t r = 0; r < rows; ++r) {
            std::uint64_t *row = bits_.data() + r * words_per_row_;
            std::uint64_t previous = 0;
            for (std::size_t k = 0; k < words_per_row_; ++k) {
                const std::uint64_t w = row[k];
                const std::uint64_t next = k + 1 < words_per_row_ ? row[k + 1] : 0;
                row[k] = w | w << 1 | previous >> 63 | w >> 1 | next << 63;
                previous = w;
            }
        }
        // Along y (consecutive rows), then z (rows ny apart).
        const auto y_rows = static_cast<std::size_t>(ny), z_rows = static_cast<std::size_t>(nz);
        dilateLines(z_rows, y_rows, y_rows, 1);
        dilateLines(y_rows, 1, z_rows, y_rows);
    }

    bool contains(const Voxel &c) const {
        if (hashed_) return hashed_cells_.count(c) != 0;
        const std::int64_t x = std::int64_t{c.x()} - origin_[0],
                           y = std::int64_t{c.y()} - origin_[1],
                           z = std::int64_t{c.z()} - origin_[2];
        if (x < 0 || y < 0 || z < 0 || x >= size_[0] || y >= size_[1] || z >= size_[2]) {
            return false;
        }
        const auto [word, bit] = at(c.x(), c.y(), c.z());
        return (bits_[word] >> bit & 1u) != 0;
    }

  private:
    static constexpr std::int64_t kMaxBits = std::int64_t{1} << 24;  // 2 MiB

    std::pair<std::size_t, int> at(std::int64_t x, std::int64_t y, std::int64_t z) const {
        x -= origin_[0];
        const auto row = static_cast<std::size_t>((z - origin_[2]) * size_[1] + (y - origin_[1]));
        return {row * words_per_row_ + static_cast<std::size_t>(x / 64), static_cast<int>(x % 64)};
    }

    /// ORs into every row its two neighbours along a line of rows: `lines` lines of `length`
    /// rows, `step` rows apart, line l starting at row l * `line_stride` (rows are z * ny + y).
    void dilateLines(std::size_t lines,
                     std::size_t line_stride,
                     std::size_t length,
                     std::size_t step) {
        kept_.resize(words_per_row_);
        for (std::size_t l = 0; l < lines; ++l) {
            std::uint64_t *first = bits_.data() + l * line_stride * words_per_row_;
            std::fill(kept_.begin(), kept_.end(), 0);  // the row before, as it was
            for (std::size_t i = 0; i < length; ++i) {
                std::uint64_t *row = first + i * step * words_per_row_;
                const std::uint64_t *next = i + 1 < length ? row + step * words_per_row_ : nullptr;
                for (std::size_t k = 0; k < words_per_row_; ++k) {
                    const std::uint64_t w = row[k];
                    row[k] = w | kept_[k] | (next != nullptr ? next[k] : 0);
                    kept_[k] = w;
                }
            }
        }
    }

    std::vector<Voxel> cells_;  ///< of the points
    std::array<std::int64_t, 3> origin_{}, size_{};
    std::size_t words_per_row_ = 0;
    std::vector<std::uint64_t> bits_, kept_;
    bool hashed_ = false;
    CellSet hashed_cells_;
};

}  // namespace sage_icp::detail
