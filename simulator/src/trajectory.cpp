// KITTI trajectories: ground-truth poses (camera frame) converted to LiDAR poses, with a longer
// ego path (extrapolated beyond the file's ends) for the world layout.
#include "sage_icp_sim/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "level_revisits.hpp"

namespace sage_icp::sim {

Eigen::Isometry3d kittiTr() {
    // KITTI odometry sequence 00 calib.txt, `Tr:` (LiDAR -> camera 0).
    Eigen::Matrix<double, 3, 4> m;
    m << 4.276802385584e-04, -9.999672484946e-01, -8.084491683471e-03, -1.198459927713e-02,
        -7.210626507497e-03, 8.081198471645e-03, -9.999413164504e-01, -5.403984729748e-02,
        9.999738645903e-01, 4.859485810390e-04, -7.206933692422e-03, -2.921968648686e-01;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    // Re-orthonormalise: the printed rotation has 1e-9 rounding, and the simulator composes it
    // thousands of times.
    T.linear() = Eigen::Quaterniond(m.leftCols<3>()).normalized().toRotationMatrix();
    T.translation() = m.col(3);
    return T;
}

Eigen::Isometry3d lidarToCameraPose(const Eigen::Isometry3d &lidar_pose) {
    const Eigen::Isometry3d Tr = kittiTr();
    return Tr * lidar_pose * Tr.inverse();
}

namespace {

std::vector<Eigen::Isometry3d> readKittiPoses(const std::string &file) {
    std::ifstream in(file);
    if (!in) throw std::runtime_error(file + ": cannot open poses file");
    std::vector<Eigen::Isometry3d> poses;
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
        ++line_no;
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        std::istringstream ss(line);
        double v[12];
        int n = 0;
        while (n < 12 && ss >> v[n]) ++n;
        std::string extra;
        if (n != 12 || (ss >> extra)) {
            throw std::runtime_error(file + ":" + std::to_string(line_no) +
                                     ": expected 12 numbers (a 3x4 row-major pose)");
        }
        Eigen::Isometry3d P = Eigen::Isometry3d::Identity();
        Eigen::Matrix3d R;
        R << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
        for (double x : v) {
            if (!std::isfinite(x)) {
                throw std::runtime_error(file + ":" + std::to_string(line_no) +
                                         ": non-finite pose");
            }
        }
        P.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
        P.translation() = Eigen::Vector3d(v[3], v[7], v[11]);
        poses.push_back(P);
    }
    if (poses.empty()) throw std::runtime_error(file + ": no poses");
    return poses;
}

/// Extends the path straight by `front` metres before its first and `back` metres after its
/// last point, one point per metre, with their stations and the end points' banks.
void extrapolate(std::vector<Eigen::Vector3d> &path,
                 std::vector<double> &stations,
                 std::vector<double> &banks,
                 double front,
                 double back) {
    const auto direction = [&](bool at_front) {
        // Direction over the first/last ~5 m; x axis when the path is too short to tell.
        const Eigen::Vector3d end = at_front ? path.front() : path.back();
        for (std::size_t i = 1; i < path.size(); ++i) {
            const Eigen::Vector3d q = at_front ? path[i] : path[path.size() - 1 - i];
            const Eigen::Vector3d d = end - q;  // points away from the path
            if (d.head<2>().norm() > 5.0)
                return Eigen::Vector3d(Eigen::Vector3d(d.x(), d.y(), 0.0).normalized());
        }
        return Eigen::Vector3d(at_front ? -1.0 : 1.0, 0.0, 0.0);
    };
    if (front > 0.0) {
        const Eigen::Vector3d d = direction(true), p0 = path.front();
        const double s0 = stations.front();
        std::vector<Eigen::Vector3d> pre;
        std::vector<double> pre_s;
        for (double x = std::ceil(front); x >= 1.0; x -= 1.0) {
            pre.push_back(p0 + x * d);
            pre_s.push_back(s0 - x);
        }
        path.insert(path.begin(), pre.begin(), pre.end());
        stations.insert(stations.begin(), pre_s.begin(), pre_s.end());
        banks.insert(banks.begin(), pre.size(), banks.front());
    }
    if (back > 0.0) {
        const Eigen::Vector3d d = direction(false), p1 = path.back();
        const double s1 = stations.back();
        for (double x = 1.0; x <= std::ceil(back); x += 1.0) {
            path.push_back(p1 + x * d);
            stations.push_back(s1 + x);
            banks.push_back(banks.back());
        }
    }
}

}  // namespace

Trajectory loadKittiTrajectory(const std::string &poses_file,
                               int first,
                               int frames,
                               double margin_m) {
    const std::vector<Eigen::Isometry3d> cam = readKittiPoses(poses_file);
    const int n = static_cast<int>(cam.size());
    if (first < 0 || first >= n) {
        throw std::invalid_argument(poses_file + ": --first " + std::to_string(first) +
                                    " is outside the " + std::to_string(n) + " poses");
    }
    if (frames < 0) frames = n - first;
    if (frames == 0 || first + frames > n) {
        throw std::invalid_argument(poses_file + ": frames [" + std::to_string(first) + ", " +
                                    std::to_string(first + frames) + ") exceed its " +
                                    std::to_string(n) + " poses");
    }
    const Eigen::Isometry3d Tr = kittiTr();
    const Eigen::Isometry3d Tr_inv = Tr.inverse();
    std::vector<Eigen::Isometry3d> lidar(cam.size());
    for (std::size_t i = 0; i < cam.size(); ++i) lidar[i] = Tr_inv * cam[i] * Tr;
    detail::levelRevisits(lidar);
    std::vector<Eigen::Vector3d> positions(cam.size());
    std::vector<double> cum(cam.size(), 0.0);
    Trajectory traj;
    traj.first_frame = first;
    for (int i = 0; i < n; ++i) {
        const Eigen::Isometry3d &W = lidar[static_cast<std::size_t>(i)];
        positions[static_cast<std::size_t>(i)] = W.translation();
        if (i > 0) {
            cum[static_cast<std::size_t>(i)] =
                cum[static_cast<std::size_t>(i) - 1] + (positions[static_cast<std::size_t>(i)] -
                                                        positions[static_cast<std::size_t>(i) - 1])
                                                           .head<2>()
                                                           .norm();
        }
        if (i >= first && i < first + frames) traj.poses.push_back(W);
        if (i + 1 == first) traj.pose_before_first = W;
    }
    // The world is laid along the whole source path (plus the margin beyond its ends), whatever
    // the range: then any sub-range sees the same roads and objects as a longer run, also where
    // the drive passes a place again later. World only builds what lies near the frames.
    traj.path = positions;
    traj.path_s = cum;
    traj.path_bank.resize(lidar.size());
    for (std::size_t i = 0; i < lidar.size(); ++i) {
        // The ground plane through the car, perpendicular to its up axis, along its horizontal
        // left direction.
        const Eigen::Vector3d up = lidar[i].linear().col(2);
        const Eigen::Vector3d left = lidar[i].linear().col(1);
        const Eigen::Vector2d h = left.head<2>().normalized();
        traj.path_bank[i] = -up.head<2>().dot(h) / up.z();
    }
    extrapolate(traj.path, traj.path_s, traj.path_bank, margin_m, margin_m);
    return traj;
}

}  // namespace sage_icp::sim
