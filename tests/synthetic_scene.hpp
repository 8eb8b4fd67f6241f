// A small deterministic scene for property tests that must run without ../shared: ground with a
// gentle slope, walls with windows, poles and boxes, sampled densely on their surfaces.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace sage_icp::test {

/// Uniform in [lo, hi) from the raw engine output (std distributions differ between libraries).
inline double uniform(std::mt19937_64 &rng, double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

struct LabelledPoint {
    float x, y, z;
    std::uint32_t label;
};

inline std::vector<LabelledPoint> syntheticScene(std::uint64_t seed = 42, int points_per_m2 = 4) {
    std::mt19937_64 rng(seed);
    std::vector<LabelledPoint> out;
    const auto add = [&](const Eigen::Vector3d &p, std::uint32_t label) {
        out.push_back({static_cast<float>(p.x()), static_cast<float>(p.y()),
                       static_cast<float>(p.z()), label});
    };
    const auto area = [&](double a) { return static_cast<int>(a * points_per_m2); };
    // Ground (road 40): a plane with a slight slope and a low bump.
    for (int i = 0; i < area(80.0 * 80.0); ++i) {
        const double x = uniform(rng, -40, 40), y = uniform(rng, -40, 40);
        const double z = -1.7 + 0.01 * x + 0.3 * std::exp(-((x - 10) * (x - 10) + y * y) / 50.0);
        add({x, y, z}, 40);
    }
    // Walls (building 50) on three sides with window recesses.
    for (int w = 0; w < 3; ++w) {
        for (int i = 0; i < area(60.0 * 10.0); ++i) {
            const double s = uniform(rng, -30, 30), h = uniform(rng, -1.7, 8.0);
            const bool window =
                std::fmod(std::abs(s) + 100.0, 4.0) < 1.5 && std::fmod(h + 10.0, 3.0) < 1.2;
            const double d = (window ? 0.3 : 0.0) + (w == 2 ? 25.0 : 18.0 + 3.0 * w);
            if (w == 0) add({s, d, h}, 50);
            if (w == 1) add({s, -d, h}, 50);
            if (w == 2) add({d, s, h}, 50);
        }
    }
    // Poles (80) and boxes (car 10).
    for (int k = 0; k < 12; ++k) {
        const Eigen::Vector2d c(-30.0 + 5.0 * k, (k % 2 ? 1.0 : -1.0) * (8.0 + k % 3));
        for (int i = 0; i < 300; ++i) {
            const double a = uniform(rng, 0, 2 * M_PI), h = uniform(rng, -1.7, 4.0);
            add({c.x() + 0.15 * std::cos(a), c.y() + 0.15 * std::sin(a), h}, 80);
        }
    }
    for (int k = 0; k < 6; ++k) {
        const Eigen::Vector3d c(-20.0 + 8.0 * k, (k % 2 ? 5.0 : -5.5), -0.95);
        for (int i = 0; i < 1500; ++i) {
            Eigen::Vector3d p(uniform(rng, -2.2, 2.2), uniform(rng, -0.9, 0.9),
                              uniform(rng, -0.75, 0.75));
            const int face = static_cast<int>(rng() % 3);
            p[face] = (rng() % 2 ? 1.0 : -1.0) * (face == 0 ? 2.2 : face == 1 ? 0.9 : 0.75);
            add(c + p, 10);
        }
    }
    return out;
}

/// The scene as seen by a sensor at `sensor_pose` (world <- sensor).
inline std::vector<LabelledPoint> seenFrom(const std::vector<LabelledPoint> &scene,
                                           const Eigen::Isometry3d &sensor_pose) {
    const Eigen::Isometry3d inv = sensor_pose.inverse();
    std::vector<LabelledPoint> out = scene;
    for (auto &p : out) {
        const Eigen::Vector3d q = inv * Eigen::Vector3d(p.x, p.y, p.z);
        p.x = static_cast<float>(q.x());
        p.y = static_cast<float>(q.y());
        p.z = static_cast<float>(q.z());
    }
    return out;
}

}  // namespace sage_icp::test
