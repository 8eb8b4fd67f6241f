// Named configurations, so that one binary can run KISS-ICP, SAGE-ICP and every ablation.
// Each name selects a policy composition (a distinct SageICP type) and its settings; callers
// receive the constructed pipeline through a generic visitor.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "sage_icp/kiss_icp.hpp"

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

inline std::vector<std::string> configurationNames() {
    return {"kiss"};
}

/// Constructs the pipeline named `name` and calls visit(pipeline) with it (a non-const lvalue).
/// Unknown names throw std::invalid_argument listing the known ones.
template <class PointT, class Visitor>
void visitConfiguration(const std::string &name, const PresetOptions &options, Visitor &&visit) {
    if (name == "kiss") {
        typename KissICP<PointT>::Config config;
        config.pipeline = pipelineSetting(options);
        KissICP<PointT> pipeline(config);
        visit(pipeline);
        return;
    }
    std::string known;
    for (const auto &n : configurationNames()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown configuration '" + name + "' (known: " + known + ")");
}

}  // namespace sage_icp
