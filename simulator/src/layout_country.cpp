// Country roads (KITTI 03/04/10-like): 1 + 1 lanes with gravel shoulders, fields with relief,
// hedgerows, tree rows and patches of forest, wooden fences, farm houses and sheds, utility poles
// on one side, rare signs, the odd car on a parking bay.
#include <cmath>

#include "layout.hpp"

namespace sage_icp::sim::detail {

namespace {
enum Kind : std::int64_t {
    kRow = 201,
    kHedge,
    kForest,
    kFence,
    kFarm,
    kUtility,
    kSign,
    kBay,
    kBale,
    kBush
};
}

void layoutCountry(Layout &L) {
    const CrossSection &cs = L.section();
    const double block = cs.blockLength();
    const std::initializer_list<std::uint16_t> field = {label::kTerrain};
    for (int side : {-1, 1}) {
        for (std::int64_t b = L.firstSlot(block); b <= L.lastSlot(block); ++b) {
            const double s0 = b * block, s1 = s0 + block;
            const Section sec = cs.section(s0 + 1.0);
            // Parking bay with a car or two (the bay is on the right-hand side).
            if (sec.variant == 1 && side < 0) {
                Rng bay = L.rng(kBay, side, b);
                for (int i = 0; i < 2; ++i) {
                    if (!bay.chance(0.6)) continue;
                    const VehicleSpec v = randomVehicle(bay, 0.05, 0.1, 0.15);
                    const double s = s0 + 20.0 + 9.0 * i + bay.uniform(-1.0, 1.0), u = side * 4.7;
                    if (L.claimVehicle(L.at(s, u), v, {label::kParking})) {
                        L.vehicle(v, s, u, bay.uniform(-0.05, 0.05));
                    }
                }
            }
            Rng farm = L.rng(kFarm, side, b);
            if (farm.chance(0.18)) {  // a farm house and a shed
                const double w = farm.uniform(9.0, 14.0), d = farm.uniform(7.0, 10.0);
                const Anchor a =
                    L.at(s0 + farm.uniform(15.0, 85.0), side * farm.uniform(14.0, 30.0));
                if (L.claim(a, 0.0, 0.0, 0.5 * w + 1.0, 0.5 * d + 1.0, field)) {
                    const double z = L.minGroundZ(a, 0.0, 0.0, 0.5 * w, 0.5 * d) - 0.4;
                    const double h = farm.uniform(5.0, 8.0);
                    const auto tone = static_cast<float>(farm.uniform(0.25, 0.45));
                    L.box(a, Offset{0.0, 0.0}, HalfSize{0.5 * w, 0.5 * d}, Span{z, z + h},
                          Look{label::kBuilding, tone});
                    L.box(a, Offset{0.0, 0.0}, HalfSize{0.5 * w + 0.4, 0.3 * d},
                          Span{z + h, z + h + 1.2}, Look{label::kBuilding, tone});
                    L.box(a, Offset{0.0, 0.0}, HalfSize{0.5 * w + 0.4, 0.15 * d},
                          Span{z + h + 1.2, z + h + 2.2}, Look{label::kBuilding, tone});
                    const Anchor shed =
                        L.at(s0 + farm.uniform(5.0, 95.0), side * farm.uniform(16.0, 34.0));
                    if (L.claim(shed, 0.0, 0.0, 4.0, 3.0, field)) {
                        const double zs = L.minGroundZ(shed, 0.0, 0.0, 4.0, 3.0) - 0.3;
                        L.box(shed, Offset{0.0, 0.0}, HalfSize{4.0, 3.0},
                              Span{zs, zs + farm.uniform(3.0, 4.5)},
                              Look{label::kOtherStructure, 0.4f});
                    }
                }
            }
            Rng row = L.rng(kRow, side, b);
            const double r = row.uniform();
            if (r < 0.55) {  // a row of trees along the road
                for (double s = s0 + row.uniform(2.0, 8.0); s < s1; s += row.uniform(7.0, 12.0)) {
                    const Anchor a = L.at(s, side * row.uniform(6.5, 8.0));
                    if (L.claim(a, 0.0, 0.0, 0.5, 0.5, field))
                        L.tree(a, 0.0, 0.0, row, row.uniform(1.2, 1.8));
                }
            } else if (r < 0.9) {  // a hedgerow
                const double u = side * row.uniform(5.5, 7.0), h = row.uniform(1.5, 2.8);
                for (double s = s0; s < s1 - 3.0; s += 3.0) {
                    const Anchor a = L.at(s + 1.5, u);
                    if (row.chance(0.12) || !L.claim(a, 0.0, 0.0, 1.5, 0.7, field)) continue;
                    const double z = L.groundZ(a.p);
                    L.box(a, Offset{0.0, 0.0}, HalfSize{1.5, 0.7},
                          Span{z - 0.3, z + h * row.uniform(0.85, 1.1)},
                          Look{label::kVegetation, 0.42f, 0.35f});
                }
            }
            Rng fence = L.rng(kFence, side, b);
            if (fence.chance(0.3)) {  // wooden post-and-rail fence along a field
                const double u = side * fence.uniform(8.0, 9.5);
                for (double s = s0; s < s1; s += 3.0) {
                    const Anchor a = L.at(s, u);
                    if (!L.claim(a, 0.0, 0.0, 0.1, 0.1, field)) continue;
                    const double z = L.groundZ(a.p);
                    L.box(a, Offset{0.0, 0.0}, HalfSize{0.06, 0.06}, Span{z - 0.2, z + 1.2},
                          Look{label::kFence, 0.3f});
                    L.box(a, Offset{1.5, 0.0}, HalfSize{1.5, 0.03}, Span{z + 0.55, z + 0.7},
                          Look{label::kFence, 0.3f});
                    L.box(a, Offset{1.5, 0.0}, HalfSize{1.5, 0.03}, Span{z + 1.0, z + 1.12},
                          Look{label::kFence, 0.3f});
                }
            }
            Rng forest = L.rng(kForest, side, b);
            if (forest.chance(0.6)) {  // a patch of forest
                const double u0 = forest.uniform(8.0, 14.0), u1 = u0 + forest.uniform(15.0, 40.0);
                for (double s = s0; s < s1; s += 5.0) {
                    for (double u = u0; u < u1; u += 5.0) {
                        const Anchor a = L.at(s + forest.uniform(0.0, 4.0),
                                              side * (u + forest.uniform(0.0, 4.0)));
                        if (!L.claim(a, 0.0, 0.0, 0.8, 0.8, field)) continue;
                        if (forest.chance(0.45)) {
                            L.tree(a, 0.0, 0.0, forest, forest.uniform(1.3, 2.0));
                        } else {
                            L.bush(a, 0.0, 0.0, forest);
                        }
                    }
                }
            }
            for (double s = s0; s < s1; s += 10.0) {  // bushes scattered over the fields
                Rng bush = L.rng(kBush, side, static_cast<std::int64_t>(std::floor(s)));
                const Anchor a = L.at(s + bush.uniform(0.0, 10.0), side * bush.uniform(6.0, 40.0));
                if (bush.chance(0.6) && L.claim(a, 0.0, 0.0, 0.8, 0.8, field))
                    L.bush(a, 0.0, 0.0, bush);
            }
            Rng bale = L.rng(kBale, side, b);
            if (bale.chance(0.1)) {  // hay bales or a stack of crates in a field (other-object)
                const Anchor a =
                    L.at(s0 + bale.uniform(10.0, 90.0), side * bale.uniform(10.0, 25.0));
                for (int i = 0; i < bale.integer(1, 4); ++i) {
                    if (!L.claim(a, 1.6 * i, 0.0, 0.7, 0.7, field)) continue;
                    const double z = L.groundZ(a.local(1.6 * i, 0.0));
                    L.box(a, Offset{1.6 * i, 0.0}, HalfSize{0.7, 0.7}, Span{z - 0.1, z + 1.2},
                          Look{label::kOtherObject, 0.45f});
                }
            }
        }
        // Utility poles on the right, every ~50 m; signs every ~250 m.
        if (side < 0) {
            for (std::int64_t j = L.firstSlot(50.0); j <= L.lastSlot(50.0); ++j) {
                Rng rng = L.rng(kUtility, side, j);
                const Anchor a = L.at(j * 50.0 + rng.uniform(-2.0, 2.0), side * 5.0);
                if (!L.claim(a, 0.0, 0.0, 0.3, 0.3, field)) continue;
                const double z = L.groundZ(a.p), h = rng.uniform(7.5, 9.0);
                L.cylinder(a, Offset{0.0, 0.0}, 0.13, Span{z - 0.3, z + h},
                           Look{label::kPole, 0.35f});
                L.box(a, Offset{0.0, 0.0}, HalfSize{0.06, 0.9}, Span{z + h - 0.8, z + h - 0.65},
                      Look{label::kPole, 0.35f});
            }
        }
        for (std::int64_t j = L.firstSlot(250.0); j <= L.lastSlot(250.0); ++j) {
            Rng rng = L.rng(kSign, side, j);
            if (!rng.chance(0.5)) continue;
            const Anchor a = L.at(j * 250.0 + rng.uniform(0.0, 240.0), side * 4.6);
            if (L.claim(a, 0.0, 0.0, 0.25, 0.25, field)) L.sign(a, 0.0, 0.0, rng);
        }
    }
}

}  // namespace sage_icp::sim::detail
