// Segmentation-error models: what the labels of a single-scan network look like instead of the
// ground truth. Every model outputs semantic ids only (instance 0) and collapses the moving ids to
// their static class, as a network cannot tell a parked car from a moving one. Each is a pure
// function of (seed, model, frame, point), so label folders are reproducible.
//
//   uniform:P    each point, with probability P, gets a uniformly drawn other class
//   confusion[:S] the confusions real networks make, at strength S (default 1): whole trucks,
//                other-vehicles (60 % / 50 % of instances) and vans (tall cars, 35 %) called
//                building (as the SAGE-ICP paper reports on KITTI-360); 2 m patches of vegetation
//                <-> terrain (30 %), sidewalk <-> road (18 %), parking -> road (35 %),
//                other-ground -> terrain, fence -> building; 1 m patches of pole <-> trunk (35 %),
//                sign -> pole; lane markings -> road (45 %)
//   range:P      those confusions (or a random class where none applies) with a probability that
//                grows with range: P * (r / 50 m)^2, at most 0.9
//   dropout:P    each point, with probability P, becomes unlabeled (0)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sage_icp_sim/simulator.hpp"

namespace sage_icp::sim {

struct NoiseModel {
    enum class Kind { kUniform, kConfusion, kRange, kDropout };
    Kind kind = Kind::kUniform;
    double rate = 0.1;  ///< P, or the strength S of `confusion`

    /// Parses "uniform:0.2", "confusion", "confusion:0.5", "range:0.3", "dropout:0.1".
    /// Throws std::invalid_argument naming the spec on anything else.
    static NoiseModel parse(const std::string &spec);
    /// Folder-friendly name: uniform_20, confusion, confusion_50, range_30, dropout_10.
    std::string name() const;
};

/// The noisy labels of `scan` (same order) for model `model`, frame `frame`.
std::vector<std::uint32_t> applyNoise(const NoiseModel &model,
                                      const Scan &scan,
                                      std::uint64_t seed,
                                      std::int64_t frame);

}  // namespace sage_icp::sim
