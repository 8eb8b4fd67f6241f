// Shared, deterministic fixtures of the microbenchmarks: frames of one simulated urban drive
// (HDL-64E-like, 2048 columns, world seed 1, trajectory seed 1) and the pipeline's intermediate
// clouds built from them with ground-truth poses, exactly as SageICP::registerFrame builds them:
//   preprocess (max_range 100 m, SemanticKittiLabels or IgnoreLabels) -> [RDI, sage only] ->
//   0.5 v downsampling (the map frame) -> 1.5 v downsampling (the registered source), v = 1 m.
// Everything is computed once per process (function-local static caches) and only on first use,
// so a benchmark filter that skips a fixture never pays for it.
//
// Inputs of a given size N are made from real frames: the first frames (in order) are
// concatenated until they hold at least N points, then N points are picked evenly by index
// (i * total / N), which keeps the scan's ring order. Below one frame this is an even
// subsampling of frame 0, above it a concatenation of consecutive frames (world frame).
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <vector>

#include "sage_icp/dynamic_instance_removal.hpp"
#include "sage_icp/labelled_cloud.hpp"
#include "sage_icp/policies/adaptive_voxel_map.hpp"
#include "sage_icp/policies/class_wise_voxel_downsample.hpp"
#include "sage_icp/policies/ignore_labels.hpp"
#include "sage_icp/policies/semantic_kitti_labels.hpp"
#include "sage_icp/policies/uniform_voxel_downsample.hpp"
#include "sage_icp/policies/voxel_hash_map.hpp"
#include "sage_icp/preprocessing.hpp"
#include "sage_icp_sim/simulator.hpp"

namespace sage_icp::bench {

namespace sim = sage_icp::sim;

inline constexpr std::uint64_t kSeed = 1;
inline constexpr double kDriveLength = 60.0;  ///< [m] about 65 frames at urban speed
inline constexpr double kVoxelSize = 1.0;     ///< v = max_range / 100, the pipeline's default
inline constexpr double kMaxRange = 100.0;
/// Maps are built from frames [0, kMapFrames); sources and map-update frames start after them.
inline constexpr std::size_t kMapFrames = 10;

/// The simulated drive; scans are generated on first request and cached.
class Drive {
  public:
    static Drive &get() {
        static Drive drive;
        return drive;
    }

    const sim::Scan &scan(std::size_t i) {
        if (i >= trajectory_.poses.size()) throw std::out_of_range("bench: frame beyond the drive");
        while (scans_.size() <= i)
            scans_.push_back(simulator_->scanFrame(trajectory_, scans_.size()));
        return scans_[i];
    }
    const Eigen::Isometry3d &pose(std::size_t i) const { return trajectory_.poses.at(i); }
    std::size_t frames() const { return trajectory_.poses.size(); }

  private:
    Drive() : trajectory_(sim::generateTrajectory(sim::Preset::kUrban, kDriveLength, kSeed)) {
        sim::WorldConfig config;
        config.preset = sim::Preset::kUrban;
        config.seed = kSeed;
        world_ = std::make_unique<sim::World>(config, trajectory_);
        simulator_ = std::make_unique<sim::Simulator>(*world_, sim::SensorConfig());
    }

    sim::Trajectory trajectory_;
    std::unique_ptr<sim::World> world_;
    std::unique_ptr<sim::Simulator> simulator_;
    std::vector<sim::Scan> scans_;
};

/// Frame i after preprocessing with the label policy (sensor frame), as the pipeline sees it.
template <class Labels>
const LabelledCloud &preprocessedScan(std::size_t i) {
    static std::map<std::size_t, LabelledCloud> cache;
    auto it = cache.find(i);
    if (it == cache.end()) {
        const sim::Scan &scan = Drive::get().scan(i);
        PreprocessSetting setting;
        setting.max_range = kMaxRange;
        PreprocessStats stats;
        LabelledCloud cloud;
        sage_icp::detail::PreprocessBuffers buffers;
        preprocess(scan.points.data(), scan.size(), scan.labels.data(), nullptr,
                   Eigen::Isometry3d::Identity(), setting, Labels(), stats, cloud, buffers);
        it = cache.emplace(i, std::move(cloud)).first;
    }
    return it->second;
}

using sage_icp::transformed;

/// Frame i preprocessed with SemanticKittiLabels, in the world frame.
inline const LabelledCloud &worldScan(std::size_t i) {
    static std::map<std::size_t, LabelledCloud> cache;
    auto it = cache.find(i);
    if (it == cache.end()) {
        it = cache
                 .emplace(
                     i, transformed(preprocessedScan<SemanticKittiLabels>(i), Drive::get().pose(i)))
                 .first;
    }
    return it->second;
}

/// N points of the concatenation of part(0), part(1), ..., picked evenly (see the header).
inline LabelledCloud sized(const std::function<const LabelledCloud &(std::size_t)> &part,
                           std::size_t n) {
    LabelledCloud all;
    for (std::size_t i = 0; all.size() < n; ++i) {
        const LabelledCloud &p = part(i);
        all.points.insert(all.points.end(), p.points.begin(), p.points.end());
        all.labels.insert(all.labels.end(), p.labels.begin(), p.labels.end());
    }
    LabelledCloud out;
    out.reserve(n);
    const std::size_t total = all.size();
    for (std::size_t k = 0; k < n; ++k) {
        const auto i = static_cast<std::size_t>(static_cast<unsigned long long>(k) * total / n);
        out.push_back(all.points[i], all.labels[i]);
    }
    return out;
}

/// A sized cloud of world-frame SemanticKittiLabels scans, cached by N.
inline const LabelledCloud &sizedWorldScans(std::size_t n) {
    static std::map<std::size_t, LabelledCloud> cache;
    auto it = cache.find(n);
    if (it == cache.end()) it = cache.emplace(n, sized(worldScan, n)).first;
    return it->second;
}

/// The two compositions whose map-side stages the benchmarks exercise.
struct Kiss {
    using Labels = IgnoreLabels;
    using Downsample = UniformVoxelDownsample;
    using Map = VoxelHashMap;
    static Map::Setting mapSetting() {
        Map::Setting s;
        s.voxel_size = kVoxelSize;
        s.max_points_per_voxel = 20;
        s.max_distance = kMaxRange;
        return s;
    }
    static constexpr bool kRdi = false;
};
struct Sage {
    using Labels = SemanticKittiLabels;
    using Downsample = ClassWiseVoxelDownsample;  // Table I KITTI sizes by default
    using Map = AdaptiveVoxelMap;
    static Map::Setting mapSetting() {
        Map::Setting s;  // 0.8 m, N1 = 20, N2 = 40, r_max = 100 m
        return s;
    }
    static constexpr bool kRdi = true;
};

/// Frame i after preprocessing, RDI (sage) and 0.5 v downsampling: what enters the map (sensor).
template <class C>
const LabelledCloud &mapFrame(std::size_t i) {
    static std::map<std::size_t, LabelledCloud> cache;
    auto it = cache.find(i);
    if (it == cache.end()) {
        const typename C::Labels labels;
        LabelledCloud cloud = preprocessedScan<typename C::Labels>(i);
        if constexpr (C::kRdi) {
            const DynamicRemovalResult rdi =
                detectDynamicInstances(cloud, labels, DynamicRemovalSetting());
            cloud = withoutRemoved(cloud, rdi.removed);
        }
        typename C::Downsample downsample;
        it = cache.emplace(i, downsampled(downsample, cloud, 0.5, kVoxelSize, labels)).first;
    }
    return it->second;
}

/// Frame i's registered source: 1.5 v downsampling of mapFrame(i) (sensor frame).
template <class C>
const LabelledCloud &sourceFrame(std::size_t i) {
    static std::map<std::size_t, LabelledCloud> cache;
    auto it = cache.find(i);
    if (it == cache.end()) {
        typename C::Downsample downsample;
        it = cache
                 .emplace(i, downsampled(downsample, mapFrame<C>(i), 1.5, kVoxelSize,
                                         typename C::Labels()))
                 .first;
    }
    return it->second;
}

/// The map after frames [0, kMapFrames) at their ground-truth poses, as the pipeline builds it.
template <class C>
const typename C::Map &builtMap() {
    static const typename C::Map map = [] {
        typename C::Map m(C::mapSetting(), kVoxelSize, kMaxRange);
        const typename C::Labels labels;
        for (std::size_t i = 0; i < kMapFrames; ++i) {
            const Eigen::Isometry3d &pose = Drive::get().pose(i);
            m.update(transformed(mapFrame<C>(i), pose), pose.translation(), labels);
        }
        return m;
    }();
    return map;
}

}  // namespace sage_icp::bench
