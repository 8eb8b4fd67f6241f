// Building the road raster: for every node, the nearest point of the centre-line polyline.
// Nodes are processed in 13 x 13 blocks; a block keeps only the segments that can be nearest to
// one of its nodes (within the distance to its centre plus its diameter), so the cost stays
// linear in the length of the path.
#include "sage_icp_sim/road_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sage_icp_sim/rng.hpp"

namespace sage_icp::sim {

namespace {

struct Segment {
    Eigen::Vector2d a, ab;
    double l2, s0, s1, z0, z1, bank0, bank1;
};

struct Nearest {
    double dist, u, s, z, bank;
};

Nearest nearestOn(const Segment &g, const Eigen::Vector2d &p) {
    const Eigen::Vector2d ap = p - g.a;
    const double lambda = g.l2 > 0.0 ? std::clamp(ap.dot(g.ab) / g.l2, 0.0, 1.0) : 0.0;
    const Eigen::Vector2d d = ap - lambda * g.ab;
    const double dist = d.norm();
    const double cross = g.ab.x() * ap.y() - g.ab.y() * ap.x();
    return {dist, cross >= 0.0 ? dist : -dist, g.s0 + lambda * (g.s1 - g.s0),
            g.z0 + lambda * (g.z1 - g.z0), g.bank0 + lambda * (g.bank1 - g.bank0)};
}

// Between two road pieces at different heights (a loop over a hill) the nearest piece's height
// would jump at the medial axis, a cliff in the terrain. Beyond the verge, the height blends
// towards the nearest other piece (more than 40 m of path away): half-way at the medial axis,
// not at all within kFlat of a road or when the other piece is kBlendReach farther.
constexpr double kFlat = 15.0, kBlendReach = 40.0;

double smoothstep(double x) {
    x = std::clamp(x, 0.0, 1.0);
    return x * x * (3.0 - 2.0 * x);
}

double blendedHeight(const Nearest &n,
                     const std::vector<const Segment *> &candidates,
                     const Eigen::Vector2d &p) {
    if (n.dist <= kFlat) return n.z;
    Nearest other{std::numeric_limits<double>::infinity(), 0, 0, 0, 0};
    for (const Segment *g : candidates) {
        if (std::abs(0.5 * (g->s0 + g->s1) - n.s) < 40.0) continue;
        const Nearest m = nearestOn(*g, p);
        if (m.dist < other.dist) other = m;
    }
    if (!(other.dist < n.dist + kBlendReach)) return n.z;
    const double beta = 0.5 * smoothstep((n.dist - kFlat) / std::max(1e-6, other.dist - kFlat)) *
                        (1.0 - smoothstep((other.dist - n.dist) / kBlendReach));
    return n.z + beta * (other.z - n.z);
}

}  // namespace

RoadField::RoadField(const Path &path,
                     const CrossSection &section,
                     double band,
                     double lidar_height,
                     const SurfaceErrors &surfaces,
                     std::uint64_t seed,
                     const std::vector<Eigen::Vector2d> &near,
                     double near_radius)
    : section_(section), surfaces_(surfaces), seed_(seed) {
    // The road's own shape: a crown (or, beside a median, a cross-fall to each outer edge) and
    // longitudinal unevenness as three waves of random length and phase (variance undulation^2).
    struct Wave {
        double k, phase;
    };
    std::vector<Wave> undulation;
    if (surfaces_.undulation > 0.0) {
        Rng rng({static_cast<std::int64_t>(seed_), 0x756e6475});
        for (int i = 0; i < 3; ++i) {
            const double length = rng.uniform(8.0, 40.0);
            undulation.push_back({2.0 * M_PI / length, rng.uniform(0.0, 2.0 * M_PI)});
        }
    }
    const auto road_shape = [&](double u, double s) {
        if (!surfaces_.roadShape()) return 0.0;
        const Section sec = section.section(s);
        double z =
            -surfaces_.crown_slope * (std::clamp(std::abs(u), sec.median, sec.road) - sec.median);
        for (const Wave &w : undulation) {
            z += surfaces_.undulation * std::sqrt(2.0 / 3.0) * std::sin(w.k * s + w.phase);
        }
        return z;
    };
    // The bank (Path::Frame::bank) tilts the ground about the ego path, where the car stands,
    // over the street (kFlat either side) and holds the height beyond, so that a roll of a few
    // degrees does not lift the far terrain by metres.
    const auto bank = [&](double u, double slope) {
        return slope * std::clamp(u + section.egoOffset(), -kFlat, kFlat);
    };
    // Centre line = ego path shifted left by the ego lane's offset.
    const auto &samples = path.samples();
    std::vector<Segment> segments;
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector2d hi = -lo;
    std::vector<Eigen::Vector2d> centre(samples.size());
    for (std::size_t k = 0; k < samples.size(); ++k) {
        centre[k] = samples[k].position + section.egoOffset() * samples[k].normal;
        lo = lo.cwiseMin(centre[k]);
        hi = hi.cwiseMax(centre[k]);
    }
    for (std::size_t k = 0; k + 1 < samples.size(); ++k) {
        const Eigen::Vector2d ab = centre[k + 1] - centre[k];
        const double s0 = path.sMin() + static_cast<double>(k);
        segments.push_back({centre[k], ab, ab.squaredNorm(), s0, s0 + 1.0,
                            samples[k].z - lidar_height, samples[k + 1].z - lidar_height,
                            samples[k].bank, samples[k + 1].bank});
    }
    const double tile_size = kTile * kCell;
    // Tiles on a world-aligned grid: the same place gets the same nodes (and so the same ground)
    // whichever part of the path the field was built for.
    origin_ = ((lo.array() - band) / tile_size).floor().matrix() * tile_size;
    tiles_x_ = static_cast<int>(std::ceil((hi.x() + band - origin_.x()) / tile_size));
    tiles_y_ = static_cast<int>(std::ceil((hi.y() + band - origin_.y()) / tile_size));
    tile_index_.assign(static_cast<std::size_t>(tiles_x_) * static_cast<std::size_t>(tiles_y_), -1);

    // Calls visit(tx, ty) for the tiles of the grid that the square of half-side r around c
    // overlaps.
    const auto for_tiles_around = [&](const Eigen::Vector2d &c, double r, auto &&visit) {
        const auto tile = [&](double v, double o) {
            return static_cast<int>(std::floor((v - o) / tile_size));
        };
        const int x1 = std::min(tiles_x_ - 1, tile(c.x() + r, origin_.x()));
        const int y1 = std::min(tiles_y_ - 1, tile(c.y() + r, origin_.y()));
        for (int tx = std::max(0, tile(c.x() - r, origin_.x())); tx <= x1; ++tx)
            for (int ty = std::max(0, tile(c.y() - r, origin_.y())); ty <= y1; ++ty) visit(tx, ty);
    };

    // Tiles near one of the `near` points (all of them without any), marked on the tile grid.
    std::vector<char> wanted(
        static_cast<std::size_t>(tiles_x_) * static_cast<std::size_t>(tiles_y_),
        near.empty() ? 1 : 0);
    for (const Eigen::Vector2d &c : near) {
        for_tiles_around(c, near_radius, [&](int tx, int ty) {
            const Eigen::Vector2d lo_corner = origin_ + tile_size * Eigen::Vector2d(tx, ty);
            const Eigen::Vector2d nearest =
                c.cwiseMax(lo_corner).cwiseMin(lo_corner + Eigen::Vector2d::Constant(tile_size));
            if ((nearest - c).norm() <= near_radius)
                wanted[static_cast<std::size_t>(ty) * tiles_x_ + tx] = 1;
        });
    }

    // Tiles whose square comes within `band` of a centre-line sample.
    std::vector<int> covered;
    for (const Eigen::Vector2d &c : centre) {
        for_tiles_around(c, band, [&](int tx, int ty) {
            int &idx = tile_index_[static_cast<std::size_t>(ty) * tiles_x_ + tx];
            if (idx < 0 && wanted[static_cast<std::size_t>(ty) * tiles_x_ + tx]) {
                idx = static_cast<int>(covered.size());
                covered.push_back(ty * tiles_x_ + tx);
            }
        });
    }
    constexpr int kNodes = kTile + 1;
    nodes_.resize(covered.size() * kNodes * kNodes);
    constexpr int kBlock = 13;  // 65 = 5 x 13 nodes
    const double half_diag = std::sqrt(2.0) * 0.5 * (kBlock - 1) * kCell;
    std::vector<const Segment *> candidates, reach;
    for (std::size_t t = 0; t < covered.size(); ++t) {
        const int tx = covered[t] % tiles_x_, ty = covered[t] / tiles_x_;
        const Eigen::Vector2d tile_origin = origin_ + tile_size * Eigen::Vector2d(tx, ty);
        for (int bx = 0; bx < kNodes; bx += kBlock) {
            for (int by = 0; by < kNodes; by += kBlock) {
                const Eigen::Vector2d centre_p =
                    tile_origin +
                    kCell * Eigen::Vector2d(bx + 0.5 * (kBlock - 1), by + 0.5 * (kBlock - 1));
                double best = std::numeric_limits<double>::infinity();
                for (const Segment &g : segments)
                    best = std::min(best, nearestOn(g, centre_p).dist);
                // Those that can be nearest to a node of the block, and those within blending
                // reach.
                candidates.clear();
                reach.clear();
                for (const Segment &g : segments) {
                    const double d = nearestOn(g, centre_p).dist;
                    if (d <= best + 2.0 * half_diag) candidates.push_back(&g);
                    if (d <= best + 2.0 * half_diag + kBlendReach) reach.push_back(&g);
                }
                for (int i = bx; i < bx + kBlock; ++i) {
                    for (int j = by; j < by + kBlock; ++j) {
                        const Eigen::Vector2d p = tile_origin + kCell * Eigen::Vector2d(i, j);
                        Nearest n{std::numeric_limits<double>::infinity(), 0, 0, 0, 0};
                        for (const Segment *g : candidates) {
                            const Nearest m = nearestOn(*g, p);
                            if (m.dist < n.dist) n = m;
                        }
                        double z = blendedHeight(n, reach, p) +
                                   section.terrainOffset(std::abs(n.u), n.s, p.x(), p.y()) +
                                   road_shape(n.u, n.s);
                        if (n.bank != 0.0) z += bank(n.u, n.bank);
                        nodes_[(t * kNodes + static_cast<std::size_t>(j)) * kNodes +
                               static_cast<std::size_t>(i)] = {static_cast<float>(n.u),
                                                               static_cast<float>(n.s),
                                                               static_cast<float>(z)};
                    }
                }
            }
        }
    }
}

bool RoadField::interpolate(double x, double y, double &u, double &s, double &z) const {
    const double fx = (x - origin_.x()) / kCell, fy = (y - origin_.y()) / kCell;
    if (!(fx >= 0.0) || !(fy >= 0.0)) return false;
    const auto cx = static_cast<long>(fx), cy = static_cast<long>(fy);
    const long tx = cx / kTile, ty = cy / kTile;
    if (tx >= tiles_x_ || ty >= tiles_y_) return false;
    const int t = tile_index_[static_cast<std::size_t>(ty * tiles_x_ + tx)];
    if (t < 0) return false;
    constexpr int kNodes = kTile + 1;
    const long i = cx - tx * kTile, j = cy - ty * kTile;
    const double a = fx - static_cast<double>(cx), b = fy - static_cast<double>(cy);
    const Node *row0 =
        &nodes_[(static_cast<std::size_t>(t) * kNodes + static_cast<std::size_t>(j)) * kNodes +
                static_cast<std::size_t>(i)];
    const Node *row1 = row0 + kNodes;
    const Node &n00 = row0[0], &n10 = row0[1], &n01 = row1[0], &n11 = row1[1];
    const double w00 = (1 - a) * (1 - b), w10 = a * (1 - b), w01 = (1 - a) * b, w11 = a * b;
    // u is signed: across a medial axis (two roads equidistant) it flips sign, and interpolating
    // it would invent a road in between. There, interpolate |u| (continuous) instead.
    const bool mixed = (n00[0] < 0) != (n11[0] < 0) || (n10[0] < 0) != (n01[0] < 0) ||
                       (n00[0] < 0) != (n10[0] < 0);
    const float min_abs = std::min(std::min(std::abs(n00[0]), std::abs(n10[0])),
                                   std::min(std::abs(n01[0]), std::abs(n11[0])));
    if (mixed && min_abs > 1.5f) {
        u = w00 * std::abs(n00[0]) + w10 * std::abs(n10[0]) + w01 * std::abs(n01[0]) +
            w11 * std::abs(n11[0]);
    } else {
        u = w00 * n00[0] + w10 * n10[0] + w01 * n01[0] + w11 * n11[0];
    }
    // s jumps across a medial axis too; take the nearest node's there.
    const float smin = std::min(std::min(n00[1], n10[1]), std::min(n01[1], n11[1]));
    const float smax = std::max(std::max(n00[1], n10[1]), std::max(n01[1], n11[1]));
    if (smax - smin > 4.0f) {
        const Node &n = a < 0.5 ? (b < 0.5 ? n00 : n01) : (b < 0.5 ? n10 : n11);
        s = n[1];
    } else {
        s = w00 * n00[1] + w10 * n10[1] + w01 * n01[1] + w11 * n11[1];
    }
    z = w00 * n00[2] + w10 * n10[2] + w01 * n01[2] + w11 * n11[2];
    return true;
}

double RoadField::texture(double x, double y, double abs_u, double s) const {
    const Section sec = section_.section(s);
    const double rms = abs_u >= sec.median && abs_u < sec.sidewalk ? surfaces_.paved_roughness
                                                                   : surfaces_.terrain_roughness;
    if (rms <= 0.0) return 0.0;
    // Value noise: uniform lattice values of unit variance, bilinear (whose RMS is 2/3 of theirs).
    const double fx = x / surfaces_.roughness_spacing, fy = y / surfaces_.roughness_spacing;
    const double ix = std::floor(fx), iy = std::floor(fy);
    const double a = fx - ix, b = fy - iy;
    const auto value = [&](double i, double j) {
        const std::uint64_t h =
            hashKey({static_cast<std::int64_t>(seed_), 0x72756768, static_cast<std::int64_t>(i),
                     static_cast<std::int64_t>(j)});
        return (static_cast<double>(h >> 11) * 0x1.0p-53 - 0.5) * 2.0 * std::sqrt(3.0);
    };
    const double v = (1 - a) * (1 - b) * value(ix, iy) + a * (1 - b) * value(ix + 1, iy) +
                     (1 - a) * b * value(ix, iy + 1) + a * b * value(ix + 1, iy + 1);
    return 1.5 * rms * v;
}

bool RoadField::query(double x, double y, GroundQuery &out) const {
    double z;
    if (!interpolate(x, y, out.u, out.s, z)) return false;
    out.surface = section_.surface(std::abs(out.u), out.s);
    out.z = z + out.surface.dz;
    if (surfaces_.roughness()) out.z += texture(x, y, std::abs(out.u), out.s);
    return true;
}

double RoadField::height(double x, double y) const {
    double u, s, z;
    if (!interpolate(x, y, u, s, z)) return std::numeric_limits<double>::quiet_NaN();
    const double h = z + section_.step(std::abs(u), s);
    return surfaces_.roughness() ? h + texture(x, y, std::abs(u), s) : h;
}

}  // namespace sage_icp::sim
