// The ray caster. Per sweep: gather the primitives in range and bin them by azimuth (scene.hpp).
// Per column: sample the ground along its azimuth (ground_ray.hpp). Per ray: the ground crossing,
// then the primitives of the ray's azimuth bin until none can be nearer than the current hit;
// then range noise, the ego box, intensity and dropout from the ray's own generator.
#include "sage_icp_sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ground_ray.hpp"
#include "sage_icp/se3.hpp"
#include "sage_icp_sim/labels.hpp"
#include "sage_icp_sim/rng.hpp"
#include "scene.hpp"
#ifdef _OPENMP
#include <omp.h>
#endif

namespace sage_icp::sim {

namespace {

constexpr double kFrameRate = 10.0;

struct Hit {
    float x, y, z, intensity;
    std::uint32_t label;
    bool valid;
};

}  // namespace

Simulator::Simulator(const World &world, const SensorConfig &sensor)
    : world_(world), sensor_(sensor), elevations_(sensor.elevations()) {
    if (!(sensor_.max_range > sensor_.min_range) || sensor_.min_range < 0.0) {
        throw std::invalid_argument("SensorConfig: need 0 <= min_range < max_range");
    }
}

Scan Simulator::scan(const Eigen::Isometry3d &pose,
                     std::int64_t frame,
                     const Eigen::Isometry3d *previous_pose) const {
    const int rows = sensor_.rows, cols = sensor_.columns;
    const bool distort = previous_pose != nullptr;
    const Vector6d xi = distort ? se3Log(previous_pose->inverse() * pose) : Vector6d::Zero();
    const auto pose_at = [&](double tau) {
        return distort ? Eigen::Isometry3d(pose * se3Exp((tau - 1.0) * xi)) : pose;
    };
    const Eigen::Vector2d origin = pose_at(0.5).translation().head<2>();
    const double slack = distort ? 0.6 * xi.head<3>().norm() + 0.05 : 0.0;
    const double time = static_cast<double>(frame) / kFrameRate;
    const detail::Scene scene = detail::buildScene(world_, origin, sensor_.max_range, slack, time,
                                                   distort ? 1.0 / kFrameRate : 0.0);
    const RoadField &road = world_.road();
    const std::uint64_t noise_seed =
        hashKey({static_cast<std::int64_t>(world_.config().seed), 0x6c696472});
    std::vector<Hit> hits(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols));

    const auto column = [&](int c, detail::GroundProfile &profile) {
        const double tau = (c + 0.5) / cols;
        const double theta = M_PI - 2.0 * M_PI * (c + 0.5) / cols;  // clockwise from the rear
        const Eigen::Isometry3d T = pose_at(tau);
        const Eigen::Vector3d o = T.translation();
        const Eigen::Matrix3d R = T.linear();
        const double dt = distort ? (tau - 1.0) / kFrameRate : 0.0;
        Eigen::Vector2d h = (R * Eigen::Vector3d(std::cos(theta), std::sin(theta), 0.0)).head<2>();
        profile.sample(road, o, h.normalized());
        for (int row = 0; row < rows; ++row) {
            Hit &out = hits[static_cast<std::size_t>(row) * cols + static_cast<std::size_t>(c)];
            out.valid = false;
            const double e = elevations_[static_cast<std::size_t>(row)];
            const Eigen::Vector3d dl(std::cos(e) * std::cos(theta), std::cos(e) * std::sin(theta),
                                     std::sin(e));
            const Eigen::Vector3d d = R * dl;
            const double hn = d.head<2>().norm();
            Rng rng(hashKey({static_cast<std::int64_t>(noise_seed), frame, row, c}));
            double best = sensor_.max_range;
            std::uint32_t label = 0;
            float intensity = 0.0f;
            bool hit = false;

            double t_ground;
            GroundQuery q;
            if (profile.intersect(road, d, sensor_.min_range, best, t_ground, q)) {
                best = t_ground;
                label = label::pack(q.surface.label, 0);
                intensity = q.surface.intensity;
                hit = true;
            }
            // Objects of this azimuth, nearest first.
            const int bin = detail::Scene::binOf(std::atan2(d.y(), d.x()));
            for (const detail::Scene::Entry *en = scene.begin(bin); en != scene.end(bin); ++en) {
                if (en->near > best * hn) break;
                const Primitive &p = scene.prims[en->index];
                double t_in, t_out;
                if (!intersect(p, o.x() - p.cx - p.vx * dt, o.y() - p.cy - p.vy * dt, o.z(), d.x(),
                               d.y(), d.z(), t_in, t_out))
                    continue;
                if (t_in < sensor_.min_range || t_in >= best) continue;
                double t = t_in;
                if (p.porosity > 0.0f) {
                    t += rng.exponential(p.porosity);
                    if (t > t_out || t >= best) continue;
                }
                best = t;
                label = label::pack(p.label, p.instance);
                intensity = p.intensity;
                hit = true;
            }
            if (!hit) continue;  // sky
            const double range = best + sensor_.range_noise * rng.normal();
            const Eigen::Vector3d pl = range * dl;
            if (sensor_.ego_box.contains(pl)) continue;
            const double fr = best / sensor_.max_range;
            const double inten = std::clamp(
                intensity * (1.0 - 0.25 * fr) + sensor_.intensity_noise * rng.normal(), 0.0, 1.0);
            if (rng.uniform() < sensor_.dropout + sensor_.far_dropout * fr * fr * (1.0 - inten))
                continue;
            out = {static_cast<float>(pl.x()),
                   static_cast<float>(pl.y()),
                   static_cast<float>(pl.z()),
                   static_cast<float>(inten),
                   label,
                   true};
        }
    };

#ifdef _OPENMP
    const int threads = sensor_.num_threads > 0 ? sensor_.num_threads : omp_get_num_procs();
#pragma omp parallel num_threads(threads)
    {
        detail::GroundProfile profile(sensor_.max_range);
#pragma omp for schedule(dynamic, 16)
        for (int c = 0; c < cols; ++c) column(c, profile);
    }
#else
    detail::GroundProfile profile(sensor_.max_range);
    for (int c = 0; c < cols; ++c) column(c, profile);
#endif

    Scan scan;
    const std::size_t n = static_cast<std::size_t>(
        std::count_if(hits.begin(), hits.end(), [](const Hit &h) { return h.valid; }));
    scan.points.reserve(n);
    scan.labels.reserve(n);
    scan.rows.reserve(n);
    scan.columns.reserve(n);
    if (distort) scan.times.reserve(n);
    for (int row = 0; row < rows; ++row) {
        for (int c = 0; c < cols; ++c) {
            const Hit &h = hits[static_cast<std::size_t>(row) * cols + static_cast<std::size_t>(c)];
            if (!h.valid) continue;
            scan.points.push_back({h.x, h.y, h.z, h.intensity});
            scan.labels.push_back(h.label);
            scan.rows.push_back(static_cast<std::uint16_t>(row));
            scan.columns.push_back(static_cast<std::uint16_t>(c));
            if (distort) scan.times.push_back(static_cast<float>((c + 0.5) / cols));
        }
    }
    return scan;
}

Scan Simulator::scanFrame(const Trajectory &trajectory, std::size_t i, bool distort) const {
    if (i >= trajectory.poses.size()) {
        throw std::out_of_range("Simulator::scanFrame: frame " + std::to_string(i) + " of " +
                                std::to_string(trajectory.poses.size()));
    }
    const Eigen::Isometry3d &pose = trajectory.poses[i];
    const std::int64_t frame = trajectory.first_frame + static_cast<std::int64_t>(i);
    if (!distort) return scan(pose, frame);
    Eigen::Isometry3d previous;
    if (i > 0) {
        previous = trajectory.poses[i - 1];
    } else if (trajectory.poses.size() > 1) {
        previous = pose * (trajectory.poses[0].inverse() * trajectory.poses[1]).inverse();
    } else {
        previous = pose;
    }
    return scan(pose, frame, &previous);
}

}  // namespace sage_icp::sim
