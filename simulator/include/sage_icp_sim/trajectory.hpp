// Trajectories to simulate: the LiDAR poses of the frames, and the longer ego path along which the
// world is laid out (it extends beyond the first and last frame so the road does not end in view).
// World frame: the LiDAR frame of frame 0 of the source sequence (x forward, y left, z up).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sage_icp_sim/preset.hpp"

namespace sage_icp::sim {

struct Trajectory {
    /// LiDAR poses in the world frame, one per simulated frame (10 Hz).
    std::vector<Eigen::Isometry3d> poses;
    /// Index of poses[0] in the source sequence: frame i is at time (first_frame + i) / 10 s, so a
    /// frame looks the same whatever range it was generated in.
    int first_frame = 0;
    /// The source's pose of the frame before poses[0], when it has one: a distorted first sweep
    /// moves from it, so a sub-range's first frame equals that frame of a longer run.
    std::optional<Eigen::Isometry3d> pose_before_first;
    /// Ego positions (world) in driving order, covering the simulated frames plus margins.
    std::vector<Eigen::Vector3d> path;
    /// Station of each path point: its arc length along the whole source path, measured from the
    /// source's frame 0 (negative for an extrapolated start), increasing. World content is keyed
    /// on it, so any sub-range of a sequence lays out the same world where it overlaps.
    std::vector<double> path_s;
    /// Cross slope of the ground under each path point (metres up per metre to the car's left),
    /// from the pose's roll: the ground under a car is perpendicular to its up axis. Empty: level
    /// (generated drives, whose poses do not roll).
    std::vector<double> path_bank;
};

/// KITTI's LiDAR -> camera-0 extrinsic (the `Tr` of odometry sequence 00): poses files are in the
/// camera frame, LiDAR poses are Tr^-1 * P * Tr.
Eigen::Isometry3d kittiTr();

/// Reads a KITTI poses file (12 numbers per line, camera-0 frame) and keeps frames
/// [first, first + frames) (frames < 0: to the end). The path is the whole file's, extended
/// straight by `margin_m` beyond its ends, so every range of the file lays out the same world.
/// Throws std::runtime_error naming the file and line on malformed input, std::invalid_argument on
/// an empty range.
Trajectory loadKittiTrajectory(const std::string &poses_file,
                               int first = 0,
                               int frames = -1,
                               double margin_m = 150.0);

/// A smooth generated drive of `length_m` metres for the preset (speeds, curvature and slopes
/// typical of it), deterministic in `seed`.
Trajectory generateTrajectory(Preset preset,
                              double length_m,
                              std::uint64_t seed,
                              double margin_m = 150.0);

/// Camera-frame pose (KITTI poses.txt convention) of a LiDAR pose: Tr * T * Tr^-1.
Eigen::Isometry3d lidarToCameraPose(const Eigen::Isometry3d &lidar_pose);

}  // namespace sage_icp::sim
