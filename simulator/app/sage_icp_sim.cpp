// sage_icp_sim: writes a labelled LiDAR sequence in the KITTI layout.
//
//   sage_icp_sim --preset P --out DIR
//                (--trajectory POSES.txt [--first F] [--frames N] | --length-m L)
//                [--seed S] [--columns C] [--motion M] [--errors LIST] [--ideal]
//                [--noise MODEL ...] [--static] [--traffic-density D] [--threads T]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>

#include "sage_icp_sim/kitti_writer.hpp"
#include "sage_icp_sim/labels.hpp"
#include "sage_icp_sim/noise.hpp"
#include "sage_icp_sim/pose_noise.hpp"
#include "sage_icp_sim/simulator.hpp"

namespace sim = sage_icp::sim;

namespace {

const char *kUsage =
    "usage: sage_icp_sim --preset urban|highway|country --out DIR\n"
    "                    (--trajectory POSES.txt [--first F] [--frames N] | --length-m L)\n"
    "                    [--seed S] [--columns C] [--motion M] [--errors LIST] [--ideal]\n"
    "                    [--static] [--traffic-density D] [--threads T] [--noise MODEL]...\n"
    "  --trajectory  KITTI ground-truth poses (camera frame) to drive along\n"
    "  --length-m    generate a drive of L metres instead\n"
    "  --seed        world and noise seed (default 1)\n"
    "  --columns     columns per revolution (default 2048)\n"
    "  --motion      distorted (default: the sensor moves during the sweep, per-point times in\n"
    "                point_times/), dataset (distorted, then compensated with an imperfect motion\n"
    "                estimate, no times: KITTI odometry), compensated (exact, the ideal sweep)\n"
    "  --distort     the same as --motion distorted\n"
    "  --errors      the error sources to simulate, comma-separated, or all (default) or none:\n"
    "                calibration, vertical-angle, mixed-pixels, roughness, road-shape,\n"
    "                vegetation-motion, pose-noise\n"
    "  --ideal       no error source and exact sweeps (--errors none --motion compensated;\n"
    "                an explicit --errors or --motion, before or after it, wins)\n"
    "  --static      no moving traffic (parked and stopped vehicles stay)\n"
    "  --traffic-density  moving vehicles per lane metre x D (default 1; 0: none; >= 0)\n"
    "  --noise       also write labels_<model>/: uniform:P, confusion[:S], range:P, dropout:P\n";

[[noreturn]] void fail(const std::string &message) {
    std::cerr << "sage_icp_sim: " << message << "\n" << kUsage;
    std::exit(2);
}

const char *const kErrorSources[] = {"calibration", "vertical-angle", "mixed-pixels",
                                     "roughness",   "road-shape",     "vegetation-motion",
                                     "pose-noise"};

/// The set of error sources named by --errors.
std::set<std::string> parseErrorSources(const std::string &v) {
    std::set<std::string> out;
    if (v == "none") return out;
    if (v == "all") return {std::begin(kErrorSources), std::end(kErrorSources)};
    std::size_t start = 0;
    while (start <= v.size()) {
        const std::size_t comma = std::min(v.find(',', start), v.size());
        const std::string name = v.substr(start, comma - start);
        if (std::find(std::begin(kErrorSources), std::end(kErrorSources), name) ==
            std::end(kErrorSources))
            fail("--errors: unknown error source '" + name + "' in '" + v + "'");
        out.insert(name);
        start = comma + 1;
    }
    return out;
}

sim::MotionModel parseMotion(const std::string &v) {
    if (v == "distorted") return sim::MotionModel::kDistorted;
    if (v == "dataset") return sim::MotionModel::kDatasetCompensated;
    if (v == "compensated") return sim::MotionModel::kCompensated;
    fail("--motion needs distorted, dataset or compensated, got '" + v + "'");
}

long parseInt(const std::string &flag, const std::string &v, long lo) {
    char *end = nullptr;
    const long x = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end != 0 || x < lo)
        fail(flag + " needs an integer >= " + std::to_string(lo) + ", got '" + v + "'");
    return x;
}

}  // namespace

int main(int argc, char **argv) {
    std::optional<sim::Preset> preset;
    std::string out, trajectory_file;
    long first = 0, frames = -1, columns = 2048, threads = 0;
    double length = 0.0, traffic_density = 1.0;
    std::uint64_t seed = 1;
    bool static_world = false;
    sim::MotionModel motion = sim::MotionModel::kDistorted;
    std::set<std::string> errors = parseErrorSources("all");
    bool ideal = false, motion_given = false, errors_given = false;
    std::vector<sim::NoiseModel> noise;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const auto value = [&]() -> std::string {
            if (i + 1 >= argc) fail(a + " needs a value");
            return argv[++i];
        };
        try {
            if (a == "--preset")
                preset = sim::parsePreset(value());
            else if (a == "--out")
                out = value();
            else if (a == "--trajectory")
                trajectory_file = value();
            else if (a == "--first")
                first = parseInt(a, value(), 0);
            else if (a == "--frames")
                frames = parseInt(a, value(), 1);
            else if (a == "--length-m") {
                const std::string v = value();
                char *end = nullptr;
                length = std::strtod(v.c_str(), &end);
                if (v.empty() || *end != 0 || !(length >= 1.0))
                    fail("--length-m needs a length >= 1, got '" + v + "'");
            } else if (a == "--traffic-density") {
                const std::string v = value();
                char *end = nullptr;
                traffic_density = std::strtod(v.c_str(), &end);
                if (v.empty() || *end != 0 || !std::isfinite(traffic_density) ||
                    traffic_density < 0.0)
                    fail("--traffic-density needs a finite number >= 0, got '" + v + "'");
            } else if (a == "--seed")
                seed = static_cast<std::uint64_t>(parseInt(a, value(), 0));
            else if (a == "--columns")
                columns = parseInt(a, value(), 16);
            else if (a == "--threads")
                threads = parseInt(a, value(), 0);
            else if (a == "--distort") {
                motion = sim::MotionModel::kDistorted;
                motion_given = true;
            } else if (a == "--motion") {
                motion = parseMotion(value());
                motion_given = true;
            } else if (a == "--errors") {
                errors = parseErrorSources(value());
                errors_given = true;
            } else if (a == "--ideal")
                ideal = true;
            else if (a == "--static")
                static_world = true;
            else if (a == "--noise")
                noise.push_back(sim::NoiseModel::parse(value()));
            else if (a == "--help" || a == "-h") {
                std::cout << kUsage;
                return 0;
            } else
                fail("unknown argument '" + a + "'");
        } catch (const std::invalid_argument &e) {
            fail(e.what());
        }
    }
    // --ideal sets what --motion and --errors do not (in any order).
    if (ideal && !motion_given) motion = sim::MotionModel::kCompensated;
    if (ideal && !errors_given) errors.clear();
    if (!preset) fail("--preset is required");
    if (out.empty()) fail("--out is required");
    if (trajectory_file.empty() == (length == 0.0))
        fail("give exactly one of --trajectory and --length-m");
    if (length > 0.0 && (first != 0 || frames != -1))
        fail("--first and --frames go with --trajectory");

    try {
        const auto t0 = std::chrono::steady_clock::now();
        const sim::Trajectory traj =
            trajectory_file.empty()
                ? sim::generateTrajectory(*preset, length, seed)
                : sim::loadKittiTrajectory(trajectory_file, static_cast<int>(first),
                                           static_cast<int>(frames));
        sim::WorldConfig wc;
        wc.preset = *preset;
        wc.seed = seed;
        wc.moving_traffic = !static_world;
        wc.traffic_density = traffic_density;
        const auto on = [&](const char *source) { return errors.count(source) > 0; };
        const sim::SurfaceErrors all_surfaces;
        wc.surfaces = sim::SurfaceErrors::none();
        if (on("roughness")) {
            wc.surfaces.paved_roughness = all_surfaces.paved_roughness;
            wc.surfaces.terrain_roughness = all_surfaces.terrain_roughness;
        }
        if (on("road-shape")) {
            wc.surfaces.crown_slope = all_surfaces.crown_slope;
            wc.surfaces.undulation = all_surfaces.undulation;
        }
        if (on("vegetation-motion")) wc.surfaces.vegetation_sway = all_surfaces.vegetation_sway;
        const sim::World world(wc, traj);
        sim::SensorConfig sc;
        sc.columns = static_cast<int>(columns);
        sc.num_threads = static_cast<int>(threads);
        const sim::SensorErrors all_sensor;
        sc.errors = sim::SensorErrors::none();
        if (on("calibration")) {
            sc.errors.elevation_sigma_deg = all_sensor.elevation_sigma_deg;
            sc.errors.azimuth_sigma_deg = all_sensor.azimuth_sigma_deg;
            sc.errors.range_offset_sigma = all_sensor.range_offset_sigma;
            sc.errors.range_scale_sigma = all_sensor.range_scale_sigma;
        }
        if (on("vertical-angle"))
            sc.errors.vertical_angle_offset_deg = all_sensor.vertical_angle_offset_deg;
        if (on("mixed-pixels")) sc.errors.beam_divergence = all_sensor.beam_divergence;
        const sim::PoseNoise pose_noise =
            on("pose-noise") ? sim::PoseNoise() : sim::PoseNoise::none();
        const sim::Simulator simulator(world, sc);
        const auto t1 = std::chrono::steady_clock::now();
        sim::KittiWriter writer(out, noise, seed);
        std::size_t points = 0;
        std::map<std::uint16_t, std::size_t> histogram;
        for (std::size_t i = 0; i < traj.poses.size(); ++i) {
            const sim::Scan scan = simulator.scanFrame(traj, i, motion);
            const std::int64_t frame = traj.first_frame + static_cast<std::int64_t>(i);
            if (pose_noise.enabled()) {
                const Eigen::Isometry3d recorded =
                    sim::noisyPose(pose_noise, seed, frame, traj.poses[i]);
                writer.write(i, frame, scan, traj.poses[i], &recorded);
            } else {
                writer.write(i, frame, scan, traj.poses[i]);
            }
            points += scan.size();
            for (const std::uint32_t l : scan.labels) ++histogram[sim::label::semantic(l)];
        }
        writer.finish();
        const auto t2 = std::chrono::steady_clock::now();
        const double build_s = std::chrono::duration<double>(t1 - t0).count();
        const double sim_s = std::chrono::duration<double>(t2 - t1).count();
        const std::size_t n = traj.poses.size();
        std::printf(
            "frames=%zu points_per_frame=%.0f world_primitives=%zu build_s=%.2f "
            "frames_per_s=%.2f\n",
            n, static_cast<double>(points) / n, world.primitives().size(), build_s, n / sim_s);
        for (const auto &[id, count] : histogram) {
            std::printf("  %-22s %6.2f %%\n", sim::label::name(id), 100.0 * count / points);
        }
    } catch (const std::exception &e) {
        std::cerr << "sage_icp_sim: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
