// The placement toolbox shared by the presets.
#include <algorithm>
#include <cmath>
#include <limits>

#include "grid_key.hpp"
#include "layout.hpp"

namespace sage_icp::sim::detail {

namespace {
constexpr double kOccupancyCell = 0.5;

std::int64_t occupancyKey(const Eigen::Vector2d &p) {
    const auto ix = static_cast<std::int64_t>(std::floor(p.x() / kOccupancyCell));
    const auto iy = static_cast<std::int64_t>(std::floor(p.y() / kOccupancyCell));
    return gridKey(ix, iy);
}
}  // namespace

Layout::Layout(const WorldConfig &config,
               const Path &path,
               const CrossSection &section,
               const RoadField &road,
               std::vector<Primitive> &out)
    : config_(config), path_(path), section_(section), road_(road), out_(out) {}

std::int64_t Layout::firstSlot(double length) const {
    return static_cast<std::int64_t>(std::ceil(sLo() / length));
}
std::int64_t Layout::lastSlot(double length) const {
    return static_cast<std::int64_t>(std::floor(sHi() / length));
}

Anchor Layout::at(double s, double u) const {
    const Path::Frame f = path_.at(s);
    Anchor a;
    a.t = f.tangent;
    a.n = f.normal;
    a.p = f.position + (section_.egoOffset() + u) * f.normal;
    a.yaw = std::atan2(f.tangent.y(), f.tangent.x());
    return a;
}

double Layout::groundZ(const Eigen::Vector2d &p) const {
    return road_.height(p.x(), p.y());
}

double Layout::minGroundZ(const Anchor &a, double lx, double ly, double hx, double hy) const {
    double z = std::numeric_limits<double>::infinity();
    for (double fx : {-1.0, 0.0, 1.0}) {
        for (double fy : {-1.0, 0.0, 1.0}) {
            const double g = groundZ(a.local(lx + fx * hx, ly + fy * hy));
            if (std::isfinite(g)) z = std::min(z, g);
        }
    }
    return std::isfinite(z) ? z : groundZ(a.p);
}

bool Layout::claim(const Anchor &a,
                   double lx,
                   double ly,
                   double hx,
                   double hy,
                   std::initializer_list<std::uint16_t> allowed,
                   double clearance) {
    const int nx = std::max(1, static_cast<int>(std::ceil(2.0 * hx / kOccupancyCell)));
    const int ny = std::max(1, static_cast<int>(std::ceil(2.0 * hy / kOccupancyCell)));
    std::vector<std::int64_t> keys;
    keys.reserve(static_cast<std::size_t>((nx + 1) * (ny + 1)));
    for (int i = 0; i <= nx; ++i) {
        for (int j = 0; j <= ny; ++j) {
            const Eigen::Vector2d p =
                a.local(lx - hx + 2.0 * hx * i / nx, ly - hy + 2.0 * hy * j / ny);
            GroundQuery q;
            if (!road_.query(p.x(), p.y(), q)) return false;
            if (std::find(allowed.begin(), allowed.end(), q.surface.label) == allowed.end()) {
                return false;
            }
            const std::int64_t key = occupancyKey(p);
            if (occupied_.count(key) != 0) return false;
            if (path_.distanceToPath(p, clearance) < clearance) return false;
            keys.push_back(key);
        }
    }
    occupied_.insert(keys.begin(), keys.end());
    return true;
}

void Layout::vehicle(const VehicleSpec &spec, double s, double u, double yaw_offset) {
    const Anchor a = at(s, u);
    const double ground = minGroundZ(a, 0.0, 0.0, 0.5 * spec.length, 0.5 * spec.width);
    // Vehicles in one of four bands of u are >= 3.8 m apart along s: (s / 0.5 m, band) is unique
    // over 4 km of road.
    const int band = u < -5.0 ? 0 : (u < 0.0 ? 1 : (u < 5.0 ? 2 : 3));
    const auto slot = static_cast<std::int64_t>(std::floor(s / 0.5)) * 4 + band;
    const auto range = static_cast<std::int64_t>(Traffic::kFirstInstance - 1);
    const auto instance = static_cast<std::uint16_t>(1 + ((slot % range) + range) % range);
    appendVehicle(spec, a.p, a.yaw + yaw_offset, ground, spec.label(), instance,
                  Eigen::Vector2d::Zero(), out_);
}

void Layout::tree(const Anchor &a, double lx, double ly, Rng &rng, double scale) {
    const double z = groundZ(a.local(lx, ly)) - 0.2;
    if (!std::isfinite(z)) return;
    const double trunk_r = rng.uniform(0.1, 0.2) * std::sqrt(scale);
    const double crown_base = rng.uniform(1.8, 2.8) * std::sqrt(scale);
    const double crown_r = rng.uniform(1.8, 3.2) * scale;
    const double crown_h = rng.uniform(2.5, 5.0) * scale;
    cylinder(a, Offset{lx, ly}, trunk_r, Span{z, z + crown_base + 0.5 * crown_h},
             Look{label::kTrunk, static_cast<float>(rng.uniform(0.25, 0.35))});
    // Drawn one by one in the order GCC evaluated them as arguments of one call, which an
    // argument list leaves unspecified (clang's order built other worlds from the same seed).
    const auto crown_tone = static_cast<float>(rng.uniform(0.35, 0.5));
    const double crown_dy = rng.uniform(-0.3, 0.3), crown_dx = rng.uniform(-0.3, 0.3);
    ellipsoid(a, Offset{lx + crown_dx, ly + crown_dy}, crown_r,
              Span{z + crown_base, z + crown_base + crown_h},
              Look{label::kVegetation, crown_tone, 0.5f});
}

void Layout::bush(const Anchor &a, double lx, double ly, Rng &rng) {
    const double z = groundZ(a.local(lx, ly));
    if (!std::isfinite(z)) return;
    const double r = rng.uniform(0.6, 1.6), h = rng.uniform(0.8, 2.2);
    ellipsoid(a, Offset{lx, ly}, r, Span{z - 0.4, z + h},
              Look{label::kVegetation, static_cast<float>(rng.uniform(0.35, 0.5)), 0.35f});
}

void Layout::streetLight(const Anchor &a, double lx, double ly, double arm_direction, Rng &rng) {
    const double z = groundZ(a.local(lx, ly));
    if (!std::isfinite(z)) return;
    const double h = rng.uniform(6.5, 8.5), arm = rng.uniform(1.2, 2.0);
    cylinder(a, Offset{lx, ly}, 0.1, Span{z - 0.2, z + h}, Look{label::kPole, 0.45f});
    box(a, Offset{lx, ly + 0.5 * arm * arm_direction}, HalfSize{0.06, 0.5 * arm},
        Span{z + h - 0.12, z + h}, Look{label::kPole, 0.45f});
    box(a, Offset{lx, ly + arm * arm_direction}, HalfSize{0.25, 0.15},
        Span{z + h - 0.3, z + h - 0.05}, Look{label::kPole, 0.6f});
}

void Layout::sign(const Anchor &a, double lx, double ly, Rng &rng) {
    const double z = groundZ(a.local(lx, ly));
    if (!std::isfinite(z)) return;
    const double h = rng.uniform(2.0, 2.6), w = rng.uniform(0.28, 0.45);
    cylinder(a, Offset{lx, ly}, 0.04, Span{z - 0.2, z + h + w}, Look{label::kPole, 0.4f});
    // The plate faces the traffic: thin along the road.
    box(a, Offset{lx + 0.06, ly}, HalfSize{0.02, w},
        Span{z + h, z + h + 2.0 * w * rng.uniform(0.8, 1.1)}, Look{label::kTrafficSign, 0.92f});
}

void Layout::fence(
    double s0, double s1, double u, double height, bool rail, std::uint16_t label, bool corridor) {
    constexpr double kPiece = 4.0;
    const int pieces = std::max(1, static_cast<int>(std::ceil((s1 - s0) / kPiece)));
    const double len = (s1 - s0) / pieces;
    for (int i = 0; i < pieces; ++i) {
        const Anchor a = at(s0 + (i + 0.5) * len, u);
        const double z = groundZ(a.p);
        if (!std::isfinite(z)) continue;
        if (corridor && path_.distanceToPath(a.p, kClearance) < kClearance) continue;
        if (occupied_.count(occupancyKey(a.p)) != 0) continue;
        if (rail) {
            box(a, Offset{0.0, 0.0}, HalfSize{0.5 * len + 0.02, 0.06}, Span{z + 0.45, z + 0.8},
                Look{label, 0.55f});
            box(a, Offset{0.0, 0.0}, HalfSize{0.06, 0.06}, Span{z - 0.1, z + 0.8},
                Look{label, 0.4f});  // post
        } else {
            // Fences are see-through in part (mesh, pickets); walls are solid.
            box(a, Offset{0.0, 0.0},
                HalfSize{0.5 * len + 0.02, label == label::kFence ? 0.03 : 0.12},
                Span{z - 0.1, z + height},
                Look{label, 0.35f, label == label::kFence ? 0.05f : 0.0f});
        }
        occupied_.insert(occupancyKey(a.p));
    }
}

}  // namespace sage_icp::sim::detail
