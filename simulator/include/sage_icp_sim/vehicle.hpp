// Vehicles as a few boxes with plausible proportions: a car is a body, a cabin and four wheels, a
// truck a cab and a cargo box on six wheels. Used for parked, stopped and moving vehicles alike.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "sage_icp_sim/primitive.hpp"
#include "sage_icp_sim/rng.hpp"

namespace sage_icp::sim {

enum class VehicleKind : std::uint8_t {
    kCar,    ///< SemanticKITTI car (10)
    kVan,    ///< a van with a continuous body: also car (10), but tall (networks call it building)
    kTruck,  ///< truck (18): separate cab and cargo box
    kOther,  ///< other-vehicle (20): caravan, trailer, bus-like box
};

struct VehicleSpec {
    VehicleKind kind = VehicleKind::kCar;
    double length = 4.4, width = 1.8, height = 1.5;
    float intensity = 0.3f;  ///< paint reflectivity

    std::uint16_t label() const;  ///< static SemanticKITTI id
};

/// Draws a vehicle: P(truck) = truck_share, P(other) = other_share, P(van) = van_share, else car.
VehicleSpec randomVehicle(Rng &rng, double truck_share, double other_share, double van_share);

/// Appends the vehicle's boxes standing on the ground at height `ground_z`, centred at `centre`,
/// heading `yaw`, labelled `label` (static or moving id) with `instance`; velocity for moving ones.
void appendVehicle(const VehicleSpec &spec,
                   const Eigen::Vector2d &centre,
                   double yaw,
                   double ground_z,
                   std::uint16_t label,
                   std::uint16_t instance,
                   const Eigen::Vector2d &velocity,
                   std::vector<Primitive> &out);

}  // namespace sage_icp::sim
