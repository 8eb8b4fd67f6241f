// Moving traffic. Each lane carries an endless file of vehicle slots at a fixed spacing, all
// moving at the lane's speed, so vehicles never run into each other and the state of every vehicle
// is a pure function of (seed, lane, slot, time): a frame always looks the same, whatever range of
// the sequence it is generated in. Vehicle k of a lane is at station k * spacing + jitter_k +
// direction * speed * time.
//
// Density d (WorldConfig::traffic_density) scales each lane's expected number of vehicles per
// metre, presence / spacing, by d. While d * presence <= 1 only the presence changes (d *
// presence): the slots stay where they are and each keeps its vehicle, so a denser file holds
// every vehicle of a sparser one plus new ones. Beyond that every slot is occupied and the slots
// shrink to spacing / (d * presence), but not below kMinSpacing (the longest vehicle, 11 m, plus
// a 4 m gap) or the lane's own spacing if that is shorter: then the lane is full. d = 1 is the
// preset's traffic exactly, d = 0 none.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "sage_icp_sim/cross_section.hpp"
#include "sage_icp_sim/path.hpp"
#include "sage_icp_sim/primitive.hpp"
#include "sage_icp_sim/road_field.hpp"

namespace sage_icp::sim {

struct TrafficLane {
    Lane lane;
    int id = 0;             ///< 0..7, part of the vehicles' instance ids
    double speed = 10.0;    ///< m/s along the lane (> 0)
    double spacing = 40.0;  ///< slot length [m]
    double presence = 0.5;  ///< probability that a slot holds a vehicle
    double truck_share = 0.0, other_share = 0.0, van_share = 0.1;
};

class Traffic {
  public:
    /// Lanes of `preset` with their traffic scaled by `density` (finite, >= 0; else
    /// std::invalid_argument).
    Traffic(Preset preset, const CrossSection &section, std::uint64_t seed, double density = 1.0);

    const std::vector<TrafficLane> &lanes() const { return lanes_; }

    /// Appends the boxes of the vehicles at `time` [s] whose station is in [s_lo, s_hi] and whose
    /// centre lies within `radius` of `centre`. Vehicles that would overlap the ego path (only
    /// possible where a loop drives the same road the other way) are left out.
    void append(double time,
                const Path &path,
                const RoadField &road,
                double ego_offset,
                double s_lo,
                double s_hi,
                const Eigen::Vector2d &centre,
                double radius,
                std::vector<Primitive> &out) const;

    /// Instance ids of moving vehicles are in [kFirstInstance, 65535]; static ones below.
    static constexpr std::uint16_t kFirstInstance = 32768;
    /// The shortest slot a density above 1 / presence makes [m].
    static constexpr double kMinSpacing = 15.0;

  private:
    std::uint64_t seed_;
    std::vector<TrafficLane> lanes_;
};

}  // namespace sage_icp::sim
