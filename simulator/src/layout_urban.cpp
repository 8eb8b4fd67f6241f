// Urban streets (KITTI 00/05/07-like): 2 + 2 lanes, parking lanes or wide sidewalks, facades with
// relief and gaps, front yards with hedges and fences, avenue trees, street lights, a few signs,
// bins and bus shelters, cars parked on parking lanes and sidewalks, queues stopped at lights.
#include <cmath>

#include "layout.hpp"

namespace sage_icp::sim::detail {

namespace {

enum Kind : std::int64_t {
    kBuildingLot = 1,
    kYard,
    kAvenue,
    kLight,
    kSign,
    kObject,
    kShelter,
    kBoundary,
    kParked,
    kQueue,
};

void building(Layout &L, int side, std::int64_t lot, Rng &rng) {
    constexpr double kLot = 24.0;
    const double s = lot * kLot + 0.5 * kLot + rng.uniform(-2.0, 2.0);
    const Section sec = L.section().section(s);
    double w = rng.uniform(10.0, 21.0);
    const double depth = rng.uniform(9.0, 16.0);
    const int floors = rng.integer(2, 7);
    const double height = 3.0 * floors + rng.uniform(0.4, 1.4);
    const double setback = sec.variant == 2 ? rng.uniform(3.0, 7.0) : rng.uniform(1.0, 4.0);
    const Anchor a = L.at(s, side * (sec.other + setback + 0.5 * depth));
    const std::initializer_list<std::uint16_t> ground = {label::kTerrain, label::kOtherGround};
    if (!L.claim(a, 0.0, 0.0, 0.5 * w, 0.5 * depth, ground)) {
        w *= 0.55;
        if (!L.claim(a, 0.0, 0.0, 0.5 * w, 0.5 * depth, ground)) return;
    }
    const double z = L.minGroundZ(a, 0.0, 0.0, 0.5 * w, 0.5 * depth) - 0.3;
    const auto tone = static_cast<float>(rng.uniform(0.2, 0.45));
    const double face = -side * 0.5 * depth;  // facade towards the road, in the anchor's y
    L.box(a, Offset{0.0, 0.0}, HalfSize{0.5 * w, 0.5 * depth}, Span{z, z + height},
          Look{label::kBuilding, tone});
    L.box(a, Offset{0.0, 0.0}, HalfSize{0.5 * w + 0.25, 0.5 * depth + 0.25},
          Span{z + height - 0.35, z + height}, Look{label::kBuilding, tone});  // cornice
    // Pilasters every 3-4.5 m and, on some buildings, balconies on every other bay.
    const int bays = std::max(2, static_cast<int>(w / rng.uniform(3.0, 4.5)));
    const bool balconies = rng.chance(0.5);
    for (int i = 0; i <= bays; ++i) {
        const double lx = -0.5 * w + w * i / bays;
        L.box(a, Offset{lx, face - side * 0.15}, HalfSize{0.2, 0.15}, Span{z, z + height - 0.35},
              Look{label::kBuilding, tone});
        if (!balconies || i == bays || i % 2 == 1) continue;
        for (int f = 1; f < floors; ++f) {
            L.box(a, Offset{lx + 0.5 * w / bays, face - side * 0.55},
                  HalfSize{0.4 * w / bays, 0.55}, Span{z + 0.3 + 3.0 * f, z + 1.35 + 3.0 * f},
                  Look{label::kBuilding, tone + 0.05f});
        }
    }
    if (rng.chance(0.35)) {  // shop awning over the ground floor
        L.box(a, Offset{0.0, face - side * 0.9}, HalfSize{0.45 * w, 0.9}, Span{z + 2.9, z + 3.2},
              Look{label::kBuilding, 0.5f});
    }
    // Front-yard bushes and trees behind the building (they show above the roofs).
    for (double lx = -0.5 * w + 1.0; setback > 1.6 && lx < 0.5 * w - 1.0;
         lx += rng.uniform(2.5, 5.0)) {
        const Anchor y = L.at(s + lx, side * (sec.other + rng.uniform(0.9, setback - 0.9)));
        if (rng.chance(0.8) && L.claim(y, 0.0, 0.0, 0.6, 0.6, ground)) {
            if (rng.chance(0.35)) {
                L.tree(y, 0.0, 0.0, rng, 0.9);
            } else {
                L.bush(y, 0.0, 0.0, rng);
            }
        }
    }
    for (int i = rng.integer(1, 3); i > 0; --i) {
        const Anchor b = L.at(s + rng.uniform(-0.6, 0.6) * w,
                              side * (sec.other + setback + depth + rng.uniform(2.0, 9.0)));
        if (L.claim(b, 0.0, 0.0, 1.0, 1.0, ground)) L.tree(b, 0.0, 0.0, rng, rng.uniform(1.3, 1.9));
    }
    if (rng.chance(0.4)) {  // roof structure
        // Drawn in the order GCC evaluated them as call arguments (see Layout::tree).
        const double rise = rng.uniform(1.5, 3.0), hy = rng.uniform(1.0, 2.5);
        const double hx = rng.uniform(1.0, 2.5), lx = rng.uniform(-0.2, 0.2) * w;
        L.box(a, Offset{lx, 0.0}, HalfSize{hx, hy}, Span{z + height, z + height + rise},
              Look{label::kBuilding, tone});
    }
}

}  // namespace

void layoutUrban(Layout &L) {
    const CrossSection &cs = L.section();
    const double block = cs.blockLength();
    for (int side : {-1, 1}) {
        // Per block: front-yard boundary (fence, low wall or hedge) and avenue trees.
        for (std::int64_t b = L.firstSlot(block); b <= L.lastSlot(block); ++b) {
            const double s0 = b * block, s1 = s0 + block;
            const Section sec = cs.section(s0 + 1.0);
            Rng rng = L.rng(kBoundary, side, b);
            const double r = rng.uniform();
            const double u = side * (sec.other + 0.35);
            if (r < 0.25) {
                L.fence(s0 + 2.0, s1 - 2.0, u, rng.uniform(0.9, 1.6), false, label::kFence);
            } else if (r < 0.35) {
                L.fence(s0 + 2.0, s1 - 2.0, u, rng.uniform(0.5, 1.0), false,
                        label::kOtherStructure);
            } else {  // a hedge with gaps
                for (double s = s0 + 2.0; s < s1 - 4.0; s += 4.0) {
                    const Anchor a = L.at(s + 2.0, side * (sec.other + 0.7));
                    if (rng.chance(0.2) ||
                        !L.claim(a, 0.0, 0.0, 2.0, 0.5, {label::kTerrain, label::kOtherGround}))
                        continue;
                    const double z = L.groundZ(a.p);
                    L.box(a, Offset{0.0, 0.0}, HalfSize{2.0, 0.5},
                          Span{z - 0.2, z + rng.uniform(1.0, 1.8)},
                          Look{label::kVegetation, 0.42f, 0.3f});
                }
            }
            // Avenue trees near the curb; on wide sidewalks, trees in pits every 10-14 m.
            Rng avenue = L.rng(kAvenue, side, b);
            const bool pits = sec.variant == 1;
            if (avenue.chance(pits ? 0.6 : 0.8)) {
                for (double s = s0 + 4.0; s < s1 - 2.0;
                     s += pits ? avenue.uniform(10.0, 14.0) : avenue.uniform(7.0, 10.0)) {
                    const Anchor a = L.at(s, side * (sec.parking + (pits ? 1.0 : 0.7)));
                    if (avenue.chance(0.85) && L.claim(a, 0.0, 0.0, 0.4, 0.4, {label::kSidewalk})) {
                        L.tree(a, 0.0, 0.0, avenue);
                    }
                }
            }
            // Traffic lights at zebra crossings.
            if (sec.zebra) {
                const Anchor a = L.at(s0 + 4.0, side * (sec.parking + 0.5));
                if (L.claim(a, 0.0, 0.0, 0.2, 0.2, {label::kSidewalk})) {
                    const double z = L.groundZ(a.p);
                    L.cylinder(a, Offset{0.0, 0.0}, 0.07, Span{z - 0.2, z + 3.6},
                               Look{label::kPole, 0.45f});
                    L.box(a, Offset{0.0, -side * 0.25}, HalfSize{0.15, 0.18},
                          Span{z + 2.6, z + 3.5}, Look{label::kTrafficSign, 0.7f});
                }
            }
        }
        // Facades (after the boundaries, which they keep clear of).
        for (std::int64_t j = L.firstSlot(24.0); j <= L.lastSlot(24.0); ++j) {
            Rng rng = L.rng(kBuildingLot, side, j);
            if (rng.chance(0.75)) {
                building(L, side, j, rng);
            } else {  // an open lot: trees and bushes between the buildings
                const int n = rng.integer(2, 6);
                for (int i = 0; i < n; ++i) {
                    const double s = j * 24.0 + rng.uniform(2.0, 22.0);
                    const Section sec = cs.section(s);
                    const double u = side * (sec.other + rng.uniform(2.0, 14.0));
                    const Anchor a = L.at(s, u);
                    if (!L.claim(a, 0.0, 0.0, 1.2, 1.2, {label::kTerrain, label::kOtherGround}))
                        continue;
                    if (rng.chance(0.6)) {
                        L.tree(a, 0.0, 0.0, rng, rng.uniform(1.0, 1.5));
                    } else {
                        L.bush(a, 0.0, 0.0, rng);
                    }
                }
            }
        }
        // Street lights every ~32 m, staggered between the sides.
        for (std::int64_t j = L.firstSlot(32.0); j <= L.lastSlot(32.0); ++j) {
            Rng rng = L.rng(kLight, side, j);
            const double s = j * 32.0 + (side > 0 ? 16.0 : 0.0) + rng.uniform(-1.5, 1.5);
            const Section sec = cs.section(s);
            const Anchor a = L.at(s, side * (sec.parking + 0.4));
            if (L.claim(a, 0.0, 0.0, 0.3, 0.3, {label::kSidewalk}))
                L.streetLight(a, 0.0, 0.0, -side, rng);
        }
        // Signs: scarce.
        for (std::int64_t j = L.firstSlot(45.0); j <= L.lastSlot(45.0); ++j) {
            Rng rng = L.rng(kSign, side, j);
            if (!rng.chance(0.4)) continue;
            const double s = j * 45.0 + rng.uniform(0.0, 40.0);
            const Section sec = cs.section(s);
            const Anchor a = L.at(s, side * (sec.parking + 0.35));
            if (L.claim(a, 0.0, 0.0, 0.25, 0.25, {label::kSidewalk})) L.sign(a, 0.0, 0.0, rng);
        }
        // Bins, benches, cabinets (other-object) and bus shelters (other-structure).
        for (std::int64_t j = L.firstSlot(15.0); j <= L.lastSlot(15.0); ++j) {
            Rng rng = L.rng(kObject, side, j);
            if (!rng.chance(0.3)) continue;
            const double s = j * 15.0 + rng.uniform(0.0, 14.0);
            const Section sec = cs.section(s);
            const double hx = rng.uniform(0.25, 0.9), hy = rng.uniform(0.2, 0.4);
            const Anchor a = L.at(s, side * (sec.sidewalk - 0.3 - hy));
            if (!L.claim(a, 0.0, 0.0, hx, hy, {label::kSidewalk})) continue;
            const double z = L.groundZ(a.p);
            const auto tone =
                static_cast<float>(rng.uniform(0.2, 0.6));  // drawn first (GCC's order)
            L.box(a, Offset{0.0, 0.0}, HalfSize{hx, hy}, Span{z - 0.05, z + rng.uniform(0.5, 1.4)},
                  Look{label::kOtherObject, tone});
        }
        for (std::int64_t j = L.firstSlot(150.0); j <= L.lastSlot(150.0); ++j) {
            Rng rng = L.rng(kShelter, side, j);
            if (!rng.chance(0.5)) continue;
            const double s = j * 150.0 + rng.uniform(0.0, 140.0);
            const Section sec = cs.section(s);
            const Anchor a = L.at(s, side * (sec.sidewalk - 1.0));
            if (!L.claim(a, 0.0, 0.0, 1.8, 0.7, {label::kSidewalk})) continue;
            const double z = L.groundZ(a.p);
            L.box(a, Offset{0.0, 0.0}, HalfSize{1.8, 0.75}, Span{z + 2.3, z + 2.45},
                  Look{label::kOtherStructure, 0.5f});
            L.box(a, Offset{0.0, side * 0.65}, HalfSize{1.8, 0.05}, Span{z, z + 2.3},
                  Look{label::kOtherStructure, 0.5f});
            L.box(a, Offset{-1.75, 0.0}, HalfSize{0.05, 0.7}, Span{z, z + 2.3},
                  Look{label::kOtherStructure, 0.5f});
        }
        // Parked cars: on the parking lane, or on the sidewalk where there is none.
        for (std::int64_t j = L.firstSlot(6.3); j <= L.lastSlot(6.3); ++j) {
            Rng rng = L.rng(kParked, side, j);
            const double s = j * 6.3 + 3.15;
            const Section sec = cs.section(s);
            const bool lane = sec.parking > sec.road;
            if (!rng.chance(lane ? 0.5 : 0.35)) continue;
            const VehicleSpec v = randomVehicle(rng, 0.02, 0.04, 0.12);
            if (v.length > 6.0) continue;
            const double u = lane ? 0.5 * (sec.road + sec.parking) : sec.road + 0.3 + 0.5 * v.width;
            const double sc = s + rng.uniform(-0.4, 0.4), uc = side * (u + rng.uniform(-0.1, 0.1));
            if (!L.claimVehicle(L.at(sc, uc), v, {lane ? label::kParking : label::kSidewalk})) {
                continue;
            }
            L.vehicle(v, sc, uc, (side > 0 ? M_PI : 0.0) + rng.uniform(-0.04, 0.04));
        }
    }
    // Queues stopped at lights in the oncoming outer lane.
    for (std::int64_t b = L.firstSlot(block); b <= L.lastSlot(block); ++b) {
        Rng rng = L.rng(kQueue, 1, b);
        if (!rng.chance(0.35)) continue;
        double s = b * block + rng.uniform(4.0, 8.0);
        const int n = rng.integer(1, 5);
        for (int i = 0; i < n; ++i) {
            const VehicleSpec v = randomVehicle(rng, 0.05, 0.04, 0.12);
            s += 0.5 * v.length;
            const double u = cs.lanes()[3].u + rng.uniform(-0.2, 0.2);
            if (L.claimVehicle(L.at(s, u), v, {label::kRoad, label::kLaneMarking})) {
                L.vehicle(v, s, u, M_PI + rng.uniform(-0.03, 0.03));
            }
            s += 0.5 * v.length + rng.uniform(1.2, 3.0);
        }
    }
}

}  // namespace sage_icp::sim::detail
