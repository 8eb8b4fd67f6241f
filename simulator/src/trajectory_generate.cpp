// Generated drives: a smooth plane curve from a few sinusoids of curvature (urban: plus 90-degree
// turns), gentle height waves, and a speed profile limited in curves.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "level_revisits.hpp"
#include "sage_icp_sim/rng.hpp"
#include "sage_icp_sim/trajectory.hpp"

namespace sage_icp::sim {

using detail::levelRevisits;

Trajectory generateTrajectory(Preset preset, double length_m, std::uint64_t seed, double margin_m) {
    if (!(length_m >= 1.0))
        throw std::invalid_argument("generateTrajectory: length_m must be >= 1");
    Rng rng(hashKey({static_cast<std::int64_t>(seed), 0x7472616a}));
    // Curvature kappa(s) and height z(s) as a few sinusoids; urban adds 90-degree turns.
    struct Wave {
        double amp, k, phase;
    };
    const auto waves = [&](int n, double amp, double lambda_lo, double lambda_hi) {
        std::vector<Wave> w;
        for (int i = 0; i < n; ++i) {
            w.push_back({amp * rng.uniform(0.5, 1.0),
                         2.0 * M_PI / rng.uniform(lambda_lo, lambda_hi),
                         rng.uniform(0.0, 2.0 * M_PI)});
        }
        return w;
    };
    std::vector<Wave> kappa, height;
    double speed = 10.0, speed_var = 2.0;
    struct Turn {
        double s0, s1, kappa;
    };
    std::vector<Turn> turns;
    switch (preset) {
        case Preset::kUrban: {
            kappa = waves(2, 1.0 / 600.0, 150.0, 400.0);
            height = waves(2, 1.5, 200.0, 500.0);
            speed = 9.0;
            speed_var = 2.0;
            for (double s = rng.uniform(60.0, 160.0); s < length_m + margin_m;) {
                const double radius = rng.uniform(14.0, 22.0);
                const double angle = (rng.chance(0.5) ? 1.0 : -1.0) * M_PI / 2.0;
                turns.push_back(
                    {s, s + radius * std::abs(angle), angle / std::abs(angle) / radius});
                s += radius * std::abs(angle) + rng.uniform(80.0, 220.0);
            }
            break;
        }
        case Preset::kHighway:
            kappa = waves(2, 1.0 / 1500.0, 1200.0, 3000.0);
            height = waves(2, 4.0, 600.0, 1500.0);
            speed = 25.0;
            speed_var = 2.5;
            break;
        case Preset::kCountry:
            kappa = waves(3, 1.0 / 250.0, 250.0, 700.0);
            height = waves(3, 3.0, 250.0, 800.0);
            speed = 16.0;
            speed_var = 3.0;
            break;
    }
    const auto kappa_at = [&](double s) {
        double k = 0.0;
        for (const Wave &w : kappa) k += w.amp * std::sin(w.k * s + w.phase);
        for (const Turn &t : turns) {
            if (s >= t.s0 && s < t.s1) k += t.kappa;
        }
        return k;
    };
    const auto z_at = [&](double s) {
        double z = 0.0;
        for (const Wave &w : height) z += w.amp * (std::sin(w.k * s + w.phase) - std::sin(w.phase));
        return z;
    };
    // Integrate the plane curve at 0.25 m from s = -margin to length + margin.
    constexpr double ds = 0.25;
    const int steps = static_cast<int>(std::ceil((length_m + 2.0 * margin_m) / ds)) + 1;
    std::vector<Eigen::Vector3d> dense(static_cast<std::size_t>(steps));
    std::vector<double> heading(static_cast<std::size_t>(steps));
    // Integrate from s = 0 outwards in both directions so that the pose at s = 0 is the origin.
    const int i_zero = static_cast<int>(std::round(margin_m / ds));
    dense[static_cast<std::size_t>(i_zero)] = Eigen::Vector3d(0.0, 0.0, 0.0);
    heading[static_cast<std::size_t>(i_zero)] = 0.0;
    for (int i = i_zero + 1; i < steps; ++i) {
        const double s = (i - i_zero) * ds;
        const double th = heading[static_cast<std::size_t>(i - 1)] + kappa_at(s - 0.5 * ds) * ds;
        heading[static_cast<std::size_t>(i)] = th;
        const Eigen::Vector3d &p = dense[static_cast<std::size_t>(i - 1)];
        const double tm = 0.5 * (th + heading[static_cast<std::size_t>(i - 1)]);
        dense[static_cast<std::size_t>(i)] = {p.x() + ds * std::cos(tm), p.y() + ds * std::sin(tm),
                                              z_at(s)};
    }
    for (int i = i_zero - 1; i >= 0; --i) {
        const double s = (i - i_zero) * ds;
        const double th = heading[static_cast<std::size_t>(i + 1)] - kappa_at(s + 0.5 * ds) * ds;
        heading[static_cast<std::size_t>(i)] = th;
        const Eigen::Vector3d &p = dense[static_cast<std::size_t>(i + 1)];
        const double tm = 0.5 * (th + heading[static_cast<std::size_t>(i + 1)]);
        dense[static_cast<std::size_t>(i)] = {p.x() - ds * std::cos(tm), p.y() - ds * std::sin(tm),
                                              z_at(s)};
    }
    const auto sample = [&](double s, double &th) {
        const double x = std::clamp(s / ds + i_zero, 0.0, static_cast<double>(steps - 1));
        const auto i = std::min(static_cast<int>(x), steps - 2);
        const double a = x - i;
        th = (1.0 - a) * heading[static_cast<std::size_t>(i)] +
             a * heading[static_cast<std::size_t>(i + 1)];
        return Eigen::Vector3d((1.0 - a) * dense[static_cast<std::size_t>(i)] +
                               a * dense[static_cast<std::size_t>(i + 1)]);
    };

    Trajectory traj;
    traj.first_frame = 0;
    const double start_s = -std::round(margin_m / ds) * ds;
    // The path every metre, heights levelled where the drive crosses itself (as for KITTI).
    std::vector<Eigen::Isometry3d> samples;
    for (int i = 0; i < steps; i += static_cast<int>(1.0 / ds)) {
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.translation() = dense[static_cast<std::size_t>(i)];
        samples.push_back(T);
    }
    levelRevisits(samples);
    for (std::size_t k = 0; k < samples.size(); ++k) {
        traj.path.push_back(samples[k].translation());
        traj.path_s.push_back(start_s + static_cast<double>(k));
    }
    const auto path_z = [&](double s) {
        const double x = std::clamp((s - start_s), 0.0, static_cast<double>(samples.size() - 1));
        const auto k = std::min(static_cast<std::size_t>(x), samples.size() - 2);
        const double a = x - static_cast<double>(k);
        return (1.0 - a) * traj.path[k].z() + a * traj.path[k + 1].z();
    };
    // Speed: slow sinusoidal variation, limited in curves to 2 m/s^2 lateral acceleration.
    const std::vector<Wave> speed_wave = waves(2, speed_var, 150.0, 400.0);
    std::vector<Eigen::Isometry3d> poses;
    for (double s = 0.0; s <= length_m;) {
        double th = 0.0;
        const Eigen::Vector3d p = sample(s, th);
        const double slope = (z_at(s + 1.0) - z_at(s - 1.0)) / 2.0;
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.linear() = (Eigen::AngleAxisd(th, Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(-std::atan(slope), Eigen::Vector3d::UnitY()))
                         .toRotationMatrix();
        T.translation() = Eigen::Vector3d(p.x(), p.y(), path_z(s));
        poses.push_back(T);
        double v = speed;
        for (const Wave &w : speed_wave) v += w.amp * std::sin(w.k * s + w.phase);
        const double k = std::abs(kappa_at(s));
        if (k > 1e-6) v = std::min(v, std::sqrt(2.0 / k));
        s += std::max(1.0, v) * 0.1;
    }
    traj.poses = poses;
    return traj;
}

}  // namespace sage_icp::sim
