// Map update: one frame inserted into a map that already holds the first 10 frames of a simulated
// urban drive (the steady state of the pipeline, where most voxels around the sensor are already
// filled), then pruned around the sensor. KISS-ICP's VoxelHashMap (1.0 m, 20 points per voxel,
// min spacing) and SAGE-ICP's AdaptiveVoxelMap (Algorithm 1: 0.8 m, N1 = 20, N2 = 40). The inserted
// frame is the pipeline's 0.5 v map frame (~9.7k points kiss, ~14.5k sage: "frame_points") of the
// frames after the map's, subsampled or concatenated to 4k..64k points, in the world frame
// (ground-truth poses). Each iteration restores the map (untimed), so every iteration inserts into
// the same state. N does not change the pruning pass, which visits every voxel: the fit's constant
// term. Restoring the map (about 3 ms) costs more than most updates, so these benchmarks fix
// MinTime(0.2) to stay within a minute; --benchmark_min_time does not shorten them.
//
//   bench_map_update --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <map>

#include "bench_fixtures.hpp"

namespace sb = sage_icp::bench;

namespace {

template <class C>
const sage_icp::LabelledCloud &insertedFrame(std::size_t k) {
    static std::map<std::size_t, sage_icp::LabelledCloud> cache;
    auto it = cache.find(k);
    if (it == cache.end()) {
        const std::size_t i = sb::kMapFrames + k;
        it = cache.emplace(k, sb::transformed(sb::mapFrame<C>(i), sb::Drive::get().pose(i))).first;
    }
    return it->second;
}

template <class C>
void update(benchmark::State &state) {
    const auto n = static_cast<std::size_t>(state.range(0));
    const typename C::Map &base = sb::builtMap<C>();
    static std::map<std::size_t, sage_icp::LabelledCloud> frames;
    auto it = frames.find(n);
    if (it == frames.end()) it = frames.emplace(n, sb::sized(insertedFrame<C>, n)).first;
    const sage_icp::LabelledCloud &frame = it->second;
    const Eigen::Vector3d origin = sb::Drive::get().pose(sb::kMapFrames).translation();
    const typename C::Labels labels;

    typename C::Map map = base;
    for (auto _ : state) {
        state.PauseTiming();
        map = base;
        state.ResumeTiming();
        map.update(frame, origin, labels);
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(state.iterations() * state.range(0));
    state.SetComplexityN(state.range(0));
    state.counters["frame_points"] = static_cast<double>(sb::mapFrame<C>(sb::kMapFrames).size());
    state.counters["map_points_before"] = static_cast<double>(base.numPoints());
    state.counters["map_points_after"] = static_cast<double>(map.numPoints());
    state.counters["map_voxels_after"] = static_cast<double>(map.numVoxels());
}

void BM_UpdateVoxelHashMap(benchmark::State &state) {
    update<sb::Kiss>(state);
}
void BM_UpdateAdaptiveVoxelMap(benchmark::State &state) {
    update<sb::Sage>(state);
}

}  // namespace

BENCHMARK(BM_UpdateVoxelHashMap)
    ->RangeMultiplier(2)
    ->Range(4 << 10, 64 << 10)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(0.2)
    ->Complexity(benchmark::oN);
BENCHMARK(BM_UpdateAdaptiveVoxelMap)
    ->RangeMultiplier(2)
    ->Range(4 << 10, 64 << 10)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(0.2)
    ->Complexity(benchmark::oN);

BENCHMARK_MAIN();
