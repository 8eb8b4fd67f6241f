// Helpers shared by the simulator tests (tests/test_simulator*.cpp).
#pragma once

#ifdef SAGE_ICP_HAVE_SIMULATOR

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "sage_icp/se3.hpp"
#include "sage_icp_sim/labels.hpp"
#include "sage_icp_sim/simulator.hpp"

namespace sage_icp::test {

/// Share of the points in each semantic class, over several scans.
struct Histogram {
    std::map<std::uint16_t, std::size_t> counts;
    std::size_t total = 0;

    void add(const sim::Scan &scan) {
        for (const std::uint32_t l : scan.labels) ++counts[sim::label::semantic(l)];
        total += scan.size();
    }
    double share(std::initializer_list<std::uint16_t> ids) const {
        std::size_t n = 0;
        for (const std::uint16_t id : ids) {
            const auto it = counts.find(id);
            if (it != counts.end()) n += it->second;
        }
        return total == 0 ? 0.0 : static_cast<double>(n) / static_cast<double>(total);
    }
    double vehicles() const {
        using namespace sim::label;
        return share({kCar, kTruck, kOtherVehicle, kMovingCar, kMovingTruck, kMovingOtherVehicle});
    }
    std::string describe() const {
        std::string s;
        for (const auto &[id, n] : counts) {
            s += std::string(sim::label::name(id)) + "=" +
                 std::to_string(100.0 * static_cast<double>(n) / static_cast<double>(total))
                     .substr(0, 5) +
                 "% ";
        }
        return s;
    }
};

inline std::vector<char> readBytes(const std::filesystem::path &file) {
    std::ifstream in(file, std::ios::binary);
    return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// A fresh, empty directory under the system temp dir.
inline std::filesystem::path freshTempDir(const std::string &name) {
    const auto dir = std::filesystem::temp_directory_path() / ("sage_icp_sim_test_" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

// The frame (>= 1) whose motion from the previous one turns the most: where motion distortion and
// its compensation are largest.
inline std::size_t fastestTurningFrame(const sim::Trajectory &traj) {
    std::size_t fastest = 1;
    double most = 0.0;
    for (std::size_t k = 1; k < traj.poses.size(); ++k) {
        const double turn = rotationAngle(traj.poses[k - 1].inverse() * traj.poses[k]);
        if (turn > most) {
            most = turn;
            fastest = k;
        }
    }
    return fastest;
}

}  // namespace sage_icp::test

#endif  // SAGE_ICP_HAVE_SIMULATOR
