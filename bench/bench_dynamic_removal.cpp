// RDI (detectDynamicInstances, paper Sec. III-B) swept over the scan size, on 1 and 2 threads, and
// the neighbourhood it builds: detail::StaticNeighbourhood (the static points near any vehicle
// point, then a cell index over them for the paper's rule; a few percent of the scan), and, to
// show a k-d tree's own growth (the reference-count rule builds one), a nanoflann build of
// PointVectorTree (L2_Simple, 3-D, uint32 indices, leaf size 10) over N static points. Inputs: simulated urban scans with ground-truth labels, preprocessed with
// SemanticKittiLabels (about 122k points per scan, of which ~1.6 % vehicle points), subsampled or
// concatenated (world frame) to 8k..128k points (bench_fixtures.hpp). RDI uses its defaults
// (kLandmarkRatio, d_r 0.5 m widened up to 2 m, theta0 0.5). The 2-thread variant is timed on the
// wall clock; on a loaded machine it is dominated by OpenMP's barrier waits (see bench_frame.cpp).
//
//   bench_dynamic_removal --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <nanoflann.hpp>

#include <map>
#include <vector>

#include "bench_fixtures.hpp"
#include "sage_icp/detail/dynamic_removal_search.hpp"

namespace sb = sage_icp::bench;

namespace {

void BM_DetectDynamicInstances(benchmark::State &state, int threads) {
    const auto n = static_cast<std::size_t>(state.range(0));
    const sage_icp::LabelledCloud &cloud = sb::sizedWorldScans(n);
    const sage_icp::SemanticKittiLabels labels;
    const sage_icp::DynamicRemovalSetting setting;
    sage_icp::DynamicRemovalResult result;
    for (auto _ : state) {
        result = sage_icp::detectDynamicInstances(cloud, labels, setting, threads);
        benchmark::DoNotOptimize(result.removed_points);
    }
    state.SetItemsProcessed(state.iterations() * state.range(0));
    state.SetComplexityN(state.range(0));
    state.counters["vehicle_points"] = static_cast<double>(result.vehicle_points);
    state.counters["instances"] = static_cast<double>(result.instances.size());
    state.counters["removed"] = static_cast<double>(result.removed_points);
}

std::vector<Eigen::Vector3d> vehiclePoints(const sage_icp::LabelledCloud &cloud) {
    const sage_icp::SemanticKittiLabels labels;
    std::vector<Eigen::Vector3d> out;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        if (labels.isDynamic(cloud.labels[i])) out.push_back(cloud.points[i]);
    }
    return out;
}

/// What RDI builds first: the neighbourhood at d_r = 0.5 m around every vehicle point.
void BM_StaticNeighbourhoodBuild(benchmark::State &state) {
    const auto n = static_cast<std::size_t>(state.range(0));
    const sage_icp::LabelledCloud &cloud = sb::sizedWorldScans(n);
    static std::map<std::size_t, std::vector<Eigen::Vector3d>> vehicles;
    auto it = vehicles.find(n);
    if (it == vehicles.end()) it = vehicles.emplace(n, vehiclePoints(cloud)).first;
    const sage_icp::SemanticKittiLabels labels;
    std::size_t tree_points = 0;
    for (auto _ : state) {
        const sage_icp::detail::StaticNeighbourhood near(cloud, labels, it->second, 0.5);
        tree_points = near.size();
        benchmark::DoNotOptimize(tree_points);
    }
    state.SetItemsProcessed(state.iterations() * state.range(0));
    state.SetComplexityN(state.range(0));
    state.counters["vehicle_points"] = static_cast<double>(it->second.size());
    state.counters["tree_points"] = static_cast<double>(tree_points);
}

using Adaptor = sage_icp::detail::PointVectorAdaptor;  // the tree of the reference-count rule
using Tree = sage_icp::detail::PointVectorTree;

/// N static (non-zero, non-vehicle) points of the sized scans, in scan order.
const std::vector<Eigen::Vector3d> &staticPoints(std::size_t n) {
    static std::map<std::size_t, std::vector<Eigen::Vector3d>> cache;
    auto it = cache.find(n);
    if (it == cache.end()) {
        const sage_icp::SemanticKittiLabels labels;
        std::vector<Eigen::Vector3d> pts;
        // Static points are most of a scan: twice N raw points always hold N of them.
        const sage_icp::LabelledCloud &cloud = sb::sizedWorldScans(2 * n);
        for (std::size_t i = 0; i < cloud.size() && pts.size() < n; ++i) {
            const sage_icp::Label l = cloud.labels[i];
            if (l != 0 && !labels.isDynamic(l)) pts.push_back(cloud.points[i]);
        }
        it = cache.emplace(n, std::move(pts)).first;
    }
    return it->second;
}

void BM_KdTreeBuild(benchmark::State &state) {
    const std::vector<Eigen::Vector3d> &points =
        staticPoints(static_cast<std::size_t>(state.range(0)));
    const Adaptor adaptor{points};
    for (auto _ : state) {
        Tree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
        benchmark::DoNotOptimize(tree.root_node);
    }
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(points.size()));
    state.SetComplexityN(static_cast<std::int64_t>(points.size()));
}

}  // namespace

BENCHMARK_CAPTURE(BM_DetectDynamicInstances, threads1, 1)
    ->RangeMultiplier(2)
    ->Range(8 << 10, 128 << 10)
    ->Unit(benchmark::kMicrosecond)
    ->Complexity(benchmark::oN);
BENCHMARK_CAPTURE(BM_DetectDynamicInstances, threads2, 2)
    ->RangeMultiplier(2)
    ->Range(8 << 10, 128 << 10)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime()
    ->Complexity(benchmark::oN);
BENCHMARK(BM_StaticNeighbourhoodBuild)
    ->RangeMultiplier(2)
    ->Range(8 << 10, 128 << 10)
    ->Unit(benchmark::kMicrosecond)
    ->Complexity(benchmark::oN);
BENCHMARK(BM_KdTreeBuild)
    ->RangeMultiplier(4)
    ->Range(1 << 10, 64 << 10)
    ->Unit(benchmark::kMicrosecond)
    ->Complexity(benchmark::oNLogN);

BENCHMARK_MAIN();
