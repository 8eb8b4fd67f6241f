// Highways (KITTI 01-like): 3 + 3 lanes with a median and guard rails, embankments and cuttings,
// sparse vegetation, few structures (noise walls, the odd industrial hall), scarce signs and
// gantries, a vehicle stopped on the shoulder now and then. Traffic is in traffic.cpp.
#include <cmath>

#include "layout.hpp"

namespace sage_icp::sim::detail {

namespace {
enum Kind : std::int64_t { kRail = 101, kVegetation, kWall, kHall, kSign, kGantry, kShoulder };
}

void layoutHighway(Layout &L) {
    const CrossSection &cs = L.section();
    const double block = cs.blockLength();
    for (int side : {-1, 1}) {
        for (std::int64_t b = L.firstSlot(block); b <= L.lastSlot(block); ++b) {
            const double s0 = b * block, s1 = s0 + block;
            Rng rng = L.rng(kRail, side, b);
            L.fence(s0, s1, side * 1.2, 0.0, true, label::kFence);  // median barrier
            if (rng.chance(0.8))
                L.fence(s0 + rng.uniform(0.0, 20.0), s1, side * 16.1, 0.0, true, label::kFence);
            Rng wall = L.rng(kWall, side, b);
            if (wall.chance(0.1)) {
                L.fence(s0, s1, side * 19.0, wall.uniform(3.0, 4.5), false, label::kOtherStructure);
            }
            Rng hall = L.rng(kHall, side, b);
            if (hall.chance(0.15)) {
                const double w = hall.uniform(20.0, 50.0), d = hall.uniform(15.0, 30.0);
                const Anchor a = L.at(s0 + hall.uniform(30.0, 170.0),
                                      side * (hall.uniform(35.0, 60.0) + 0.5 * d));
                if (L.claim(a, 0.0, 0.0, 0.5 * w, 0.5 * d, {label::kTerrain})) {
                    const double z = L.minGroundZ(a, 0.0, 0.0, 0.5 * w, 0.5 * d) - 0.5;
                    const double h = hall.uniform(6.0, 12.0);
                    L.box(a, Offset{0.0, 0.0}, HalfSize{0.5 * w, 0.5 * d}, Span{z, z + h},
                          Look{label::kBuilding, 0.35f});
                    L.box(a, Offset{0.0, 0.0}, HalfSize{0.5 * w + 0.3, 0.5 * d + 0.3},
                          Span{z + h - 0.5, z + h}, Look{label::kBuilding, 0.4f});
                }
            }
            // A vehicle stopped on the shoulder.
            Rng stop = L.rng(kShoulder, side, b);
            if (stop.chance(0.15)) {
                const VehicleSpec v = randomVehicle(stop, 0.3, 0.1, 0.15);
                const double s = s0 + stop.uniform(10.0, 190.0), u = side * 14.6;
                if (L.claimVehicle(L.at(s, u), v, {label::kRoad, label::kLaneMarking})) {
                    L.vehicle(v, s, u, side > 0 ? M_PI : 0.0);
                }
            }
        }
        // Groups of bushes and trees on the verges, denser farther out.
        for (std::int64_t j = L.firstSlot(12.0); j <= L.lastSlot(12.0); ++j) {
            Rng rng = L.rng(kVegetation, side, j);
            if (!rng.chance(0.9)) continue;
            const int n = rng.integer(3, 8);
            for (int i = 0; i < n; ++i) {
                const double s = j * 12.0 + rng.uniform(0.0, 12.0);
                const Anchor a = L.at(s, side * rng.uniform(18.5, 40.0));
                if (!L.claim(a, 0.0, 0.0, 1.0, 1.0, {label::kTerrain})) continue;
                if (rng.chance(0.45)) {
                    L.tree(a, 0.0, 0.0, rng, rng.uniform(1.0, 1.6));
                } else {
                    L.bush(a, 0.0, 0.0, rng);
                }
            }
        }
        // Signs on two posts beside the road, every ~400 m on a side.
        for (std::int64_t j = L.firstSlot(400.0); j <= L.lastSlot(400.0); ++j) {
            Rng rng = L.rng(kSign, side, j);
            const Anchor a = L.at(j * 400.0 + rng.uniform(0.0, 380.0), side * 17.5);
            if (!L.claim(a, 0.0, 0.0, 0.3, 1.6, {label::kTerrain, label::kOtherGround})) continue;
            const double z = L.groundZ(a.p), w = rng.uniform(1.0, 1.6), h = rng.uniform(1.0, 1.8);
            L.cylinder(a, Offset{0.0, -w}, 0.06, Span{z - 0.2, z + 2.0 + h},
                       Look{label::kPole, 0.4f});
            L.cylinder(a, Offset{0.0, w}, 0.06, Span{z - 0.2, z + 2.0 + h},
                       Look{label::kPole, 0.4f});
            L.box(a, Offset{0.1, 0.0}, HalfSize{0.03, w + 0.2}, Span{z + 2.0, z + 2.0 + h},
                  Look{label::kTrafficSign, 0.95f});
        }
    }
    // Overhead gantries spanning the ego carriageway, every ~1.5 km.
    for (std::int64_t j = L.firstSlot(1500.0); j <= L.lastSlot(1500.0); ++j) {
        Rng rng = L.rng(kGantry, -1, j);
        const double s = j * 1500.0 + rng.uniform(0.0, 1400.0);
        const Anchor a = L.at(s, -9.0);
        const Anchor in = L.at(s, -1.45), out = L.at(s, -16.6);
        if (!L.claim(in, 0.0, 0.0, 0.2, 0.05, {label::kTerrain, label::kRoad}) ||
            !L.claim(out, 0.0, 0.0, 0.2, 0.2, {label::kTerrain, label::kOtherGround})) {
            continue;
        }
        const double z = L.groundZ(a.p);
        L.cylinder(in, Offset{0.0, 0.0}, 0.2, Span{z - 0.2, z + 6.6}, Look{label::kPole, 0.45f});
        L.cylinder(out, Offset{0.0, 0.0}, 0.2, Span{z - 0.2, z + 6.6}, Look{label::kPole, 0.45f});
        L.box(a, Offset{0.0, 0.0}, HalfSize{0.25, 7.7}, Span{z + 6.0, z + 6.6},
              Look{label::kPole, 0.45f});
        for (int i = 0; i < 3; ++i) {
            L.box(a, Offset{-0.3, -3.75 + 3.75 * i}, HalfSize{0.03, 1.6}, Span{z + 4.9, z + 6.5},
                  Look{label::kTrafficSign, 0.95f});
        }
    }
}

}  // namespace sage_icp::sim::detail
