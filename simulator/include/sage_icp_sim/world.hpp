// The world: road raster, static primitives and lane traffic, laid out along an ego path.
// Built once, deterministically from (preset, seed, path); static content is a function of world
// position, so a place looks the same every time it is visited. Only moving vehicles depend on
// time.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "sage_icp_sim/cross_section.hpp"
#include "sage_icp_sim/path.hpp"
#include "sage_icp_sim/preset.hpp"
#include "sage_icp_sim/primitive.hpp"
#include "sage_icp_sim/road_field.hpp"
#include "sage_icp_sim/surface_errors.hpp"
#include "sage_icp_sim/traffic.hpp"
#include "sage_icp_sim/trajectory.hpp"

namespace sage_icp::sim {

struct WorldConfig {
    Preset preset = Preset::kUrban;
    std::uint64_t seed = 1;
    bool moving_traffic = true;  ///< false: a static-only world (parked and stopped cars stay)
    double lidar_height = 1.73;  ///< LiDAR above the road [m] (KITTI's HDL-64E)
    double band = 150.0;         ///< the ground is modelled this far from the road [m]
    /// A world built for a trajectory's frames builds its ground only this far from them [m]: the
    /// sensor's 120 m plus the largest objects' reach, so that what any frame sees does not
    /// depend on the range of frames the world was built for.
    double frame_reach = 220.0;
    /// Scales the moving traffic: every lane carries `traffic_density` times as many moving
    /// vehicles per metre as the preset's (expected count), until the lane is full (see
    /// Traffic). 1: the preset's traffic; 0: no moving vehicles; finite and >= 0, else the World
    /// constructor throws std::invalid_argument. Parked and stopped vehicles are not affected.
    double traffic_density = 1.0;
    /// Rough ground, road crown and unevenness, swaying vegetation (SurfaceErrors::none(): the
    /// ideal world).
    SurfaceErrors surfaces = SurfaceErrors();

    /// The error-free world of earlier versions (flat ground, still vegetation).
    static WorldConfig ideal(Preset preset, std::uint64_t seed) {
        WorldConfig c;
        c.preset = preset;
        c.seed = seed;
        c.surfaces = SurfaceErrors::none();
        return c;
    }
};

class World {
  public:
    World(const WorldConfig &config, const Trajectory &trajectory);
    /// From an ego path alone (positions in driving order and their stations, see Trajectory);
    /// with `frames`, only what lies within config.frame_reach of one of them is built.
    World(const WorldConfig &config,
          const std::vector<Eigen::Vector3d> &path,
          const std::vector<double> &path_s,
          const std::vector<Eigen::Vector2d> &frames = {},
          const std::vector<double> &path_bank = {});

    const WorldConfig &config() const { return config_; }
    const Path &path() const { return path_; }
    const CrossSection &section() const { return section_; }
    const RoadField &road() const { return *road_; }
    const Traffic &traffic() const { return traffic_; }

    /// All static primitives (buildings, vegetation, poles, parked and stopped vehicles, ...).
    const std::vector<Primitive> &primitives() const { return primitives_; }
    /// Indices of the static primitives that may reach within `radius` of `centre`.
    void staticNear(const Eigen::Vector2d &centre,
                    double radius,
                    std::vector<std::uint32_t> &out) const;
    /// Appends the moving vehicles at `time` [s] within `radius` of `centre` (none if
    /// config().moving_traffic is false).
    void movingNear(double time,
                    const Eigen::Vector2d &centre,
                    double radius,
                    std::vector<Primitive> &out) const;
    /// Ground at (x, y): height with curbs, label, intensity; false beyond the modelled band.
    bool ground(double x, double y, GroundQuery &q) const { return road_->query(x, y, q); }

  private:
    void build();

    WorldConfig config_;
    Path path_;
    CrossSection section_;
    std::unique_ptr<RoadField> road_;
    Traffic traffic_;
    std::vector<Primitive> primitives_;
    // Static primitives binned by centre on a 16 m grid (CSR).
    Eigen::Vector2d grid_origin_ = Eigen::Vector2d::Zero();
    int grid_w_ = 0, grid_h_ = 0;
    std::vector<std::uint32_t> cell_start_, cell_items_;
    double max_radius_ = 0.0;
};

}  // namespace sage_icp::sim
