// Lane traffic per preset and the vehicles' state at a given time.
#include "sage_icp_sim/traffic.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sage_icp_sim/labels.hpp"
#include "sage_icp_sim/rng.hpp"
#include "sage_icp_sim/vehicle.hpp"

namespace sage_icp::sim {

Traffic::Traffic(Preset preset, const CrossSection &section, std::uint64_t seed, double density)
    : seed_(seed) {
    if (!std::isfinite(density) || density < 0.0) {
        throw std::invalid_argument(
            "sim::Traffic: the traffic density (WorldConfig::traffic_density) must be finite and "
            ">= 0, got " +
            std::to_string(density));
    }
    Rng rng(hashKey({static_cast<std::int64_t>(seed), 0x74726166}));
    const auto &l = section.lanes();
    const auto add = [&](std::size_t lane_index, double v_lo, double v_hi, double spacing,
                         double presence, double trucks, double others, double vans) {
        TrafficLane t;
        t.lane = l[lane_index];
        t.id = static_cast<int>(lane_index);
        t.speed = rng.uniform(v_lo, v_hi);
        // Scale the vehicles per metre, presence / spacing, by the density (see traffic.hpp).
        const double occupancy = presence * density;
        if (occupancy <= 1.0) {
            t.spacing = spacing;
            t.presence = occupancy;
        } else {
            t.spacing = std::max(spacing / occupancy, std::min(spacing, kMinSpacing));
            t.presence = std::min(1.0, occupancy * t.spacing / spacing);
        }
        t.truck_share = trucks;
        t.other_share = others;
        t.van_share = vans;
        lanes_.push_back(t);
    };
    switch (preset) {
        case Preset::kUrban:  // lanes: 0 ego, 1 same direction, 2 oncoming, 3 stopped queues
            add(1, 7.0, 11.0, 40.0, 0.15, 0.04, 0.03, 0.12);
            add(2, 8.0, 12.0, 30.0, 0.3, 0.05, 0.03, 0.12);
            break;
        case Preset::kHighway:  // lanes: 0 fast, 1 ego, 2 slow; 3..5 oncoming
            add(0, 27.0, 30.0, 45.0, 0.4, 0.0, 0.02, 0.1);
            add(2, 21.0, 24.0, 35.0, 0.5, 0.4, 0.1, 0.1);
            add(3, 27.0, 30.0, 40.0, 0.55, 0.0, 0.02, 0.1);
            add(4, 24.0, 27.0, 35.0, 0.6, 0.1, 0.05, 0.12);
            if (rng.chance(0.4)) {
                add(5, 1.0, 3.0, 10.5, 0.85, 0.25, 0.05, 0.1);  // a jam on the oncoming side
            } else {
                add(5, 20.0, 23.0, 35.0, 0.65, 0.4, 0.1, 0.1);
            }
            break;
        case Preset::kCountry:
            add(1, 13.0, 20.0, 90.0, 0.6, 0.1, 0.1, 0.1);
            break;
    }
}

void Traffic::append(double time,
                     const Path &path,
                     const RoadField &road,
                     double ego_offset,
                     double s_lo,
                     double s_hi,
                     const Eigen::Vector2d &centre,
                     double radius,
                     std::vector<Primitive> &out) const {
    for (const TrafficLane &lane : lanes_) {
        const double shift = lane.lane.direction * lane.speed * time;
        const auto k0 = static_cast<std::int64_t>(std::floor((s_lo - shift) / lane.spacing)) - 1;
        const auto k1 = static_cast<std::int64_t>(std::floor((s_hi - shift) / lane.spacing));
        for (std::int64_t k = k0; k <= k1; ++k) {
            Rng rng({static_cast<std::int64_t>(seed_), 0x76656869, lane.id, k});
            if (!rng.chance(lane.presence)) continue;
            const VehicleSpec spec =
                randomVehicle(rng, lane.truck_share, lane.other_share, lane.van_share);
            const double room = std::max(0.0, lane.spacing - spec.length - 4.0);
            const double s = static_cast<double>(k) * lane.spacing + 0.5 * spec.length +
                             rng.uniform(0.0, room) + shift;
            if (s < s_lo || s > s_hi) continue;
            const Path::Frame f = path.at(s);
            const Eigen::Vector2d p = f.position + (ego_offset + lane.lane.u) * f.normal;
            if ((p - centre).norm() > radius) continue;
            if (path.distanceToPath(p, 2.5) < 2.5) continue;
            const double ground = road.height(p.x(), p.y());
            if (!std::isfinite(ground)) continue;
            const double yaw =
                std::atan2(f.tangent.y(), f.tangent.x()) + (lane.lane.direction < 0 ? M_PI : 0.0);
            const auto slot = static_cast<std::uint16_t>(((k % 4096) + 4096) % 4096);
            const auto instance = static_cast<std::uint16_t>(kFirstInstance + slot * 8 + lane.id);
            appendVehicle(spec, p, yaw, ground, label::toMoving(spec.label()), instance,
                          lane.lane.direction * lane.speed * f.tangent, out);
        }
    }
}

}  // namespace sage_icp::sim
