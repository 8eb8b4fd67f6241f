// Voxel downsampling of a labelled cloud, swept over its size: KISS-ICP's UniformVoxelDownsample
// (one grid) and SAGE-ICP's ClassWiseVoxelDownsample (one grid per label group, Table I KITTI
// sizes), both at the pipeline's map-frame pass (scale 0.5, v = 1 m) and at its source pass
// (scale 1.5 applied to the 0.5 pass's output, as registerFrame does). The inputs are simulated
// urban scans (preprocessed, world frame, about 122k points each) subsampled or concatenated to
// 8k..128k points (bench_fixtures.hpp); labels are the simulator's ground truth. The benchmark
// argument is the raw size; the 1.5 pass's complexity N and items are its actual input (the 0.5
// pass's output, the "input" counter).
//
//   bench_downsample --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <map>

#include "bench_fixtures.hpp"

namespace sb = sage_icp::bench;

namespace {

template <class Downsample>
void downsample(benchmark::State &state, double scale) {
    const auto n = static_cast<std::size_t>(state.range(0));
    Downsample policy;
    const sage_icp::SemanticKittiLabels labels;
    // The 1.5 pass runs on the 0.5 pass's output: its N (and items) is that output's size.
    static std::map<std::size_t, sage_icp::LabelledCloud> halves;
    const sage_icp::LabelledCloud *input = &sb::sizedWorldScans(n);
    if (scale > 1.0) {
        auto it = halves.find(n);
        if (it == halves.end()) {
            it = halves.emplace(n, downsampled(policy, *input, 0.5, sb::kVoxelSize, labels)).first;
        }
        input = &it->second;
    }
    // As in the pipeline: one policy and one output cloud for every call (their memory is reused).
    sage_icp::LabelledCloud out;
    for (auto _ : state) {
        policy.apply(*input, scale, sb::kVoxelSize, labels, out);
        benchmark::DoNotOptimize(out.points.data());
    }
    const std::size_t kept = out.size();
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(input->size()));
    state.SetComplexityN(static_cast<std::int64_t>(input->size()));
    state.counters["input"] = static_cast<double>(input->size());
    state.counters["kept"] = static_cast<double>(kept);
}

void BM_UniformDownsample_0_5(benchmark::State &state) {
    downsample<sage_icp::UniformVoxelDownsample>(state, 0.5);
}
void BM_ClassWiseDownsample_0_5(benchmark::State &state) {
    downsample<sage_icp::ClassWiseVoxelDownsample>(state, 0.5);
}
void BM_UniformDownsample_1_5(benchmark::State &state) {
    downsample<sage_icp::UniformVoxelDownsample>(state, 1.5);
}
void BM_ClassWiseDownsample_1_5(benchmark::State &state) {
    downsample<sage_icp::ClassWiseVoxelDownsample>(state, 1.5);
}

}  // namespace

#define SAGE_ICP_DOWNSAMPLE_SWEEP(f)    \
    BENCHMARK(f)                        \
        ->RangeMultiplier(2)            \
        ->Range(8 << 10, 128 << 10)     \
        ->Unit(benchmark::kMicrosecond) \
        ->Complexity(benchmark::oN)
SAGE_ICP_DOWNSAMPLE_SWEEP(BM_UniformDownsample_0_5);
SAGE_ICP_DOWNSAMPLE_SWEEP(BM_ClassWiseDownsample_0_5);
SAGE_ICP_DOWNSAMPLE_SWEEP(BM_UniformDownsample_1_5);
SAGE_ICP_DOWNSAMPLE_SWEEP(BM_ClassWiseDownsample_1_5);

BENCHMARK_MAIN();
