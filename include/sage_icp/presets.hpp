// Named configurations, so that one binary can run KISS-ICP, SAGE-ICP and every ablation.
// Each name selects a policy composition (a distinct SageICP type) and its settings; callers
// receive the constructed pipeline through a generic visitor.
//
//   kiss         KISS-ICP: IgnoreLabels, UniformVoxelDownsample, NearestNeighbor, VoxelHashMap
//   sage, kitti  full SAGE-ICP, Table I KITTI odometry row (= a default-constructed
//   SageICP<PointT>) kitti360     full SAGE-ICP, Table I KITTI raw / KITTI-360 row (map voxel 1.0
//   m) kitti-gt     full SAGE-ICP, KITTI row with gamma0 = 0.05 (the reference code's value for
//                ground-truth labels)
//   sage-no-rdi  sage without dynamic instance removal
//   sage-no-ss   sage with UniformVoxelDownsample (one grid, pipeline voxel size v)
//   sage-no-saa  sage with NearestNeighbor (plain Euclidean association)
//   sage-no-avm  sage with KISS-ICP's VoxelHashMap (voxel size v, 20 points, min spacing)
// Every semantic composition uses SemanticKittiLabels; PresetOptions says what the data needs.
#pragma once

#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "sage_icp/kiss_icp.hpp"
#include "sage_icp/pipeline.hpp"

namespace sage_icp {

/// What the caller knows about the data, independent of the configuration.
struct PresetOptions {
    double max_range = 100.0;
    double min_range = 0.0;
    bool kitti_vertical_correction = false;
    int num_threads = 0;
};

inline PipelineSetting pipelineSetting(const PresetOptions &options) {
    PipelineSetting p;
    p.preprocess.max_range = options.max_range;
    p.preprocess.min_range = options.min_range;
    p.preprocess.kitti_vertical_correction = options.kitti_vertical_correction;
    p.num_threads = options.num_threads;
    return p;
}

namespace detail {
template <class T>
struct TypeTag {
    using type = T;
};
}  // namespace detail

/// One row of the paper's Table I (plus the map voxel size given in Sec. IV).
struct SemanticParameters {
    std::vector<double>
        voxel_sizes;  ///< S_road, S_plant, S_object, S_vehicle, S_building, S_unlabel
    double gamma0;
    double theta0;
    int n1, n2;
    double r_max;
    double map_voxel_size;
};

inline SemanticParameters kittiOdometryParameters() {
    return {{0.6, 0.9, 0.8, 0.6, 1.0, 1.0}, 0.4, 0.5, 20, 40, 100.0, 0.8};
}
inline SemanticParameters kitti360Parameters() {
    return {{1.0, 1.0, 0.5, 0.5, 0.5, 1.0}, 0.8, 0.5, 20, 40, 100.0, 1.0};
}

/// Fills the settings of whichever semantic policies the composition `Pipeline` uses.
template <class Pipeline>
typename Pipeline::Config semanticConfig(const PresetOptions &options,
                                         const SemanticParameters &params) {
    typename Pipeline::Config c;
    c.pipeline = pipelineSetting(options);
    c.dynamic_removal.theta0 = params.theta0;
    using Config = typename Pipeline::Config;
    if constexpr (std::is_same_v<decltype(Config::downsample), ClassWiseVoxelDownsample::Setting>) {
        c.downsample.voxel_sizes = params.voxel_sizes;
    }
    if constexpr (std::is_same_v<decltype(Config::association), SemanticNearestNeighbor::Setting>) {
        c.association.gamma0 = params.gamma0;
    }
    if constexpr (std::is_same_v<decltype(Config::map), AdaptiveVoxelMap::Setting>) {
        c.map.voxel_size = params.map_voxel_size;
        c.map.n1 = params.n1;
        c.map.n2 = params.n2;
        c.map.max_distance = params.r_max;
    }
    return c;
}

template <class PointT>
using SageNoSS = SageICP<PointT,
                         SemanticKittiLabels,
                         UniformVoxelDownsample,
                         SemanticNearestNeighbor,
                         AdaptiveVoxelMap>;
template <class PointT>
using SageNoSAA = SageICP<PointT,
                          SemanticKittiLabels,
                          ClassWiseVoxelDownsample,
                          NearestNeighbor,
                          AdaptiveVoxelMap>;
template <class PointT>
using SageNoAVM = SageICP<PointT,
                          SemanticKittiLabels,
                          ClassWiseVoxelDownsample,
                          SemanticNearestNeighbor,
                          VoxelHashMap>;

inline std::vector<std::string> configurationNames() {
    return {"kiss",        "sage",       "kitti",       "kitti360",   "kitti-gt",
            "sage-no-rdi", "sage-no-ss", "sage-no-saa", "sage-no-avm"};
}

/// Constructs the pipeline named `name` and calls visit(pipeline) with it (a non-const lvalue).
/// Unknown names throw std::invalid_argument listing the known ones.
template <class PointT, class Visitor>
void visitConfiguration(const std::string &name, const PresetOptions &options, Visitor &&visit) {
    const auto run = [&](auto tag, const SemanticParameters &params, bool rdi) {
        using Pipeline = typename decltype(tag)::type;
        auto config = semanticConfig<Pipeline>(options, params);
        config.dynamic_removal.enabled = rdi;
        Pipeline pipeline(config);
        visit(pipeline);
    };
    SemanticParameters gt = kittiOdometryParameters();
    gt.gamma0 = 0.05;
    if (name == "kiss") {
        typename KissICP<PointT>::Config config;
        config.pipeline = pipelineSetting(options);
        KissICP<PointT> pipeline(config);
        visit(pipeline);
    } else if (name == "sage" || name == "kitti") {
        run(detail::TypeTag<SageICP<PointT>>(), kittiOdometryParameters(), true);
    } else if (name == "kitti360") {
        run(detail::TypeTag<SageICP<PointT>>(), kitti360Parameters(), true);
    } else if (name == "kitti-gt") {
        run(detail::TypeTag<SageICP<PointT>>(), gt, true);
    } else if (name == "sage-no-rdi") {
        run(detail::TypeTag<SageICP<PointT>>(), kittiOdometryParameters(), false);
    } else if (name == "sage-no-ss") {
        run(detail::TypeTag<SageNoSS<PointT>>(), kittiOdometryParameters(), true);
    } else if (name == "sage-no-saa") {
        run(detail::TypeTag<SageNoSAA<PointT>>(), kittiOdometryParameters(), true);
    } else if (name == "sage-no-avm") {
        run(detail::TypeTag<SageNoAVM<PointT>>(), kittiOdometryParameters(), true);
    } else {
        std::string known;
        for (const auto &n : configurationNames()) known += (known.empty() ? "" : ", ") + n;
        throw std::invalid_argument("unknown configuration '" + name + "' (known: " + known + ")");
    }
}

}  // namespace sage_icp
