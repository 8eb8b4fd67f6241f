// World construction and the spatial index over its static primitives.
#include "sage_icp_sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "layout.hpp"

namespace sage_icp::sim {

namespace {
constexpr double kGridCell = 16.0;

std::vector<Eigen::Vector2d> framePositions(const Trajectory &trajectory) {
    std::vector<Eigen::Vector2d> out;
    for (const Eigen::Isometry3d &T : trajectory.poses) out.push_back(T.translation().head<2>());
    return out;
}
}  // namespace

World::World(const WorldConfig &config, const Trajectory &trajectory)
    : World(config,
            trajectory.path,
            trajectory.path_s,
            framePositions(trajectory),
            config.surfaces.bank_with_roll ? trajectory.path_bank : std::vector<double>()) {}

World::World(const WorldConfig &config,
             const std::vector<Eigen::Vector3d> &path,
             const std::vector<double> &path_s,
             const std::vector<Eigen::Vector2d> &frames,
             const std::vector<double> &path_bank)
    : config_(config),
      path_(path, path_s, path_bank),
      section_(config.preset, config.seed),
      traffic_(config.preset, section_, config.seed, config.traffic_density) {
    section_.precompute(path_.sMin() - 1.0, path_.sMax() + 1.0);
    road_ =
        std::make_unique<RoadField>(path_, section_, config_.band, config_.lidar_height,
                                    config_.surfaces, config_.seed, frames, config_.frame_reach);
    build();
}

void World::build() {
    detail::Layout layout(config_, path_, section_, *road_, primitives_);
    switch (config_.preset) {
        case Preset::kUrban:
            detail::layoutUrban(layout);
            break;
        case Preset::kHighway:
            detail::layoutHighway(layout);
            break;
        case Preset::kCountry:
            detail::layoutCountry(layout);
            break;
    }
    // Bin by centre; queries widen by the largest footprint radius.
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector2d hi = -lo;
    for (const Primitive &p : primitives_) {
        lo = lo.cwiseMin(Eigen::Vector2d(p.cx, p.cy));
        hi = hi.cwiseMax(Eigen::Vector2d(p.cx, p.cy));
        max_radius_ = std::max(max_radius_, p.footprintRadius());
    }
    if (primitives_.empty()) return;
    grid_origin_ = lo;
    grid_w_ = static_cast<int>((hi.x() - lo.x()) / kGridCell) + 1;
    grid_h_ = static_cast<int>((hi.y() - lo.y()) / kGridCell) + 1;
    const auto cell_of = [&](const Primitive &p) {
        const int ix = static_cast<int>((p.cx - grid_origin_.x()) / kGridCell);
        const int iy = static_cast<int>((p.cy - grid_origin_.y()) / kGridCell);
        return static_cast<std::size_t>(iy) * static_cast<std::size_t>(grid_w_) +
               static_cast<std::size_t>(ix);
    };
    cell_start_.assign(static_cast<std::size_t>(grid_w_) * grid_h_ + 1, 0);
    for (const Primitive &p : primitives_) ++cell_start_[cell_of(p) + 1];
    for (std::size_t i = 1; i < cell_start_.size(); ++i) cell_start_[i] += cell_start_[i - 1];
    cell_items_.resize(primitives_.size());
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < primitives_.size(); ++i) {
        cell_items_[fill[cell_of(primitives_[i])]++] = static_cast<std::uint32_t>(i);
    }
}

void World::staticNear(const Eigen::Vector2d &centre,
                       double radius,
                       std::vector<std::uint32_t> &out) const {
    if (primitives_.empty()) return;
    const double r = radius + max_radius_;
    const int x0 =
        std::max(0, static_cast<int>(std::floor((centre.x() - r - grid_origin_.x()) / kGridCell)));
    const int x1 = std::min(
        grid_w_ - 1, static_cast<int>(std::floor((centre.x() + r - grid_origin_.x()) / kGridCell)));
    const int y0 =
        std::max(0, static_cast<int>(std::floor((centre.y() - r - grid_origin_.y()) / kGridCell)));
    const int y1 = std::min(
        grid_h_ - 1, static_cast<int>(std::floor((centre.y() + r - grid_origin_.y()) / kGridCell)));
    for (int iy = y0; iy <= y1; ++iy) {
        for (int ix = x0; ix <= x1; ++ix) {
            const std::size_t c = static_cast<std::size_t>(iy) * grid_w_ + ix;
            for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
                const Primitive &p = primitives_[cell_items_[k]];
                const double d = std::hypot(p.cx - centre.x(), p.cy - centre.y());
                if (d - p.footprintRadius() <= radius) out.push_back(cell_items_[k]);
            }
        }
    }
}

void World::movingNear(double time,
                       const Eigen::Vector2d &centre,
                       double radius,
                       std::vector<Primitive> &out) const {
    if (!config_.moving_traffic) return;
    traffic_.append(time, path_, *road_, section_.egoOffset(), path_.sMin(), path_.sMax(), centre,
                    radius + 15.0, out);
}

}  // namespace sage_icp::sim
