// long_run_memory [POSES.txt] [--frames N] [--columns C] [--config NAME]
//
// Runs one configuration over a long simulated `urban` drive along a KITTI trajectory (default
// ../shared/data/kitti/poses/00.txt, all 4541 frames) with ground-truth labels, generating each
// scan in memory (nothing is written), and prints every 250 frames the process's resident memory
// (VmRSS), its peak so far (VmHWM) and the map size. Memory must stay flat once the map has filled
// the sensor's range: the map keeps only voxels within max_range of the sensor.
//   frame=<i> rss_mib=<f> peak_mib=<f> map_points=<n> map_voxels=<n> position_error_m=<f>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "cli.hpp"
#include "sage_icp/presets.hpp"
#include "sage_icp_sim/simulator.hpp"
#include "sage_icp_sim/trajectory.hpp"
#include "sage_icp_sim/world.hpp"

namespace {

double statusMiB(const char *key) {  // a "Vm...:   123 kB" line of /proc/self/status
    std::ifstream in("/proc/self/status");
    std::string name;
    double kb = 0.0;
    while (in >> name) {
        if (name == key) {
            in >> kb;
            return kb / 1024.0;
        }
        in.ignore(1 << 10, '\n');
    }
    return -1.0;
}

}  // namespace

int main(int argc, char **argv) {
    namespace sim = sage_icp::sim;
    std::string poses = SAGE_ICP_DEFAULT_DATA_DIR "/kitti/poses/00.txt";
    int frames = -1, columns = 1024;
    std::string config = "sage";
    CLI::App app{
        "Resident memory and map size of one configuration over a long simulated urban "
        "drive along a KITTI trajectory.",
        "long_run_memory"};
    sage_icp::tools::configure(app);
    app.add_option("POSES", poses, "KITTI ground-truth poses to drive along");
    app.add_option("--frames", frames, "number of frames (-1: all)");
    app.add_option("--columns", columns, "simulated columns per revolution");
    app.add_option("--config", config, "configuration (presets.hpp)");
    sage_icp::tools::parse(app, argc, argv);
    if (frames == 0 || frames < -1) sage_icp::tools::usageError(app, "--frames must be positive");
    if (columns < 16) sage_icp::tools::usageError(app, "--columns must be >= 16");
    try {
        const sim::Trajectory trajectory = sim::loadKittiTrajectory(poses, 0, frames);
        sim::WorldConfig world_config;
        world_config.preset = sim::Preset::kUrban;
        world_config.seed = 1;
        const sim::World world(world_config, trajectory);
        sim::SensorConfig sensor;
        sensor.columns = columns;
        const sim::Simulator simulator(world, sensor);
        sage_icp::PresetOptions options;
        options.num_threads = 1;
        sage_icp::visitConfiguration<sim::Point>(config, options, [&](auto &icp) {
            const std::size_t n = trajectory.poses.size();
            for (std::size_t i = 0; i < n; ++i) {
                const sim::Scan scan = simulator.scanFrame(trajectory, i);
                const auto r = icp.registerFrame(scan.points, scan.labels);
                if ((i + 1) % 250 == 0 || i + 1 == n) {
                    const Eigen::Vector3d truth =
                        (trajectory.poses.front().inverse() * trajectory.poses[i]).translation();
                    std::printf(
                        "frame=%zu rss_mib=%.1f peak_mib=%.1f map_points=%zu map_voxels=%zu "
                        "position_error_m=%.2f\n",
                        i + 1, statusMiB("VmRSS:"), statusMiB("VmHWM:"), icp.map().numPoints(),
                        icp.map().numVoxels(), (r.pose.translation() - truth).norm());
                    std::fflush(stdout);
                }
            }
        });
    } catch (const std::exception &e) {
        std::fprintf(stderr, "long_run_memory: %s\n", e.what());
        return 1;
    }
    return 0;
}
