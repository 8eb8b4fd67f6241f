// Vehicle shapes and the distribution of their sizes.
#include "sage_icp_sim/vehicle.hpp"

#include <cmath>

#include "sage_icp_sim/labels.hpp"

namespace sage_icp::sim {

std::uint16_t VehicleSpec::label() const {
    switch (kind) {
        case VehicleKind::kTruck:
            return label::kTruck;
        case VehicleKind::kOther:
            return label::kOtherVehicle;
        default:
            return label::kCar;
    }
}

VehicleSpec randomVehicle(Rng &rng, double truck_share, double other_share, double van_share) {
    VehicleSpec v;
    const double r = rng.uniform();
    if (r < truck_share) {
        v.kind = VehicleKind::kTruck;
        v.length = rng.uniform(7.0, 11.0);
        v.width = rng.uniform(2.4, 2.55);
        v.height = rng.uniform(3.2, 3.9);
    } else if (r < truck_share + other_share) {
        v.kind = VehicleKind::kOther;
        v.length = rng.uniform(5.5, 11.0);
        v.width = rng.uniform(2.2, 2.5);
        v.height = rng.uniform(2.5, 3.2);
    } else if (r < truck_share + other_share + van_share) {
        v.kind = VehicleKind::kVan;
        v.length = rng.uniform(4.8, 5.6);
        v.width = rng.uniform(1.9, 2.05);
        v.height = rng.uniform(1.9, 2.4);
    } else {
        v.kind = VehicleKind::kCar;
        v.length = rng.uniform(3.8, 4.9);
        v.width = rng.uniform(1.68, 1.88);
        v.height = rng.uniform(1.38, 1.58);
    }
    v.intensity = static_cast<float>(rng.uniform(0.08, 0.6));
    return v;
}

void appendVehicle(const VehicleSpec &spec,
                   const Eigen::Vector2d &centre,
                   double yaw,
                   double ground_z,
                   std::uint16_t label,
                   std::uint16_t instance,
                   const Eigen::Vector2d &velocity,
                   std::vector<Primitive> &out) {
    const double c = std::cos(yaw), s = std::sin(yaw);
    // A box given in the vehicle frame (x forward, y left, z up from the ground).
    const auto box = [&](double x0, double x1, double y0, double y1, double z0, double z1,
                         float intensity) {
        const double lx = 0.5 * (x0 + x1), ly = 0.5 * (y0 + y1);
        Primitive p = makePrimitive(
            Shape::kBox, Offset{centre.x() + c * lx - s * ly, centre.y() + s * lx + c * ly}, yaw,
            HalfSize{0.5 * (x1 - x0), 0.5 * (y1 - y0)}, Span{ground_z + z0, ground_z + z1},
            Look{label, intensity});
        p.instance = instance;
        p.vx = velocity.x();
        p.vy = velocity.y();
        out.push_back(p);
    };
    const double L = spec.length, W = spec.width, H = spec.height, hl = 0.5 * L, hw = 0.5 * W;
    const float paint = spec.intensity, tyre = 0.05f;
    const auto wheels = [&](double x, double radius) {
        box(x - radius, x + radius, hw - 0.25, hw - 0.02, 0.0, 2.0 * radius, tyre);
        box(x - radius, x + radius, -hw + 0.02, -hw + 0.25, 0.0, 2.0 * radius, tyre);
    };
    switch (spec.kind) {
        case VehicleKind::kCar:
            box(-hl, hl, -hw, hw, 0.3, 0.95, paint);                        // body
            box(-0.38 * L, 0.18 * L, -0.46 * W, 0.46 * W, 0.95, H, paint);  // cabin
            wheels(hl - 0.8, 0.31);
            wheels(-hl + 0.8, 0.31);
            break;
        case VehicleKind::kVan:
            box(-hl, hl - 0.9, -hw, hw, 0.35, H, paint);   // box body
            box(hl - 0.9, hl, -hw, hw, 0.35, 1.1, paint);  // bonnet
            wheels(hl - 0.9, 0.33);
            wheels(-hl + 0.9, 0.33);
            break;
        case VehicleKind::kTruck:
            box(hl - 2.2, hl, -hw, hw, 0.5, 3.0, paint);                     // cab
            box(-hl, hl - 2.45, -hw, hw, 1.0, H, paint * 0.8f + 0.1f);       // cargo box
            box(-hl + 0.5, hl - 2.45, -0.35 * W, 0.35 * W, 0.5, 1.0, tyre);  // chassis
            wheels(hl - 1.2, 0.5);
            wheels(-hl + 1.0, 0.5);
            wheels(-hl + 2.1, 0.5);
            break;
        case VehicleKind::kOther:
            box(-hl, hl, -hw, hw, 0.45, H, paint);
            wheels(0.15 * L, 0.4);
            wheels(-0.3 * L, 0.4);
            break;
    }
}

}  // namespace sage_icp::sim
