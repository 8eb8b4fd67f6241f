// Simulator speed: frames per second of 64-beam sweeps (targets on 2 cores: >= 10 at 1024
// columns, >= 4 at 2048). Each iteration scans the next frame of a generated 300 m drive with
// moving traffic; the world is built once per preset, outside the timing. The preset benchmarks
// time the default output (every error source on, distorted sweeps, as `sage_icp_sim` writes);
// the urban variants time the dataset-compensated sweep and the error-free one (--ideal).
//
//   bench_simulator --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <memory>

#include "sage_icp_sim/simulator.hpp"

namespace sim = sage_icp::sim;

namespace {

struct Fixture {
    sim::Trajectory trajectory;
    std::unique_ptr<sim::World> world;
};

// The world once per preset, with its surface errors (the default) or without (--ideal).
const Fixture &fixture(sim::Preset preset, bool ideal) {
    static Fixture fixtures[3][2];
    Fixture &f = fixtures[static_cast<int>(preset)][ideal ? 1 : 0];
    if (!f.world) {
        f.trajectory = sim::generateTrajectory(preset, 300.0, 1);
        sim::WorldConfig config = sim::WorldConfig::ideal(preset, 1);
        if (!ideal) config.surfaces = sim::WorldConfig().surfaces;
        f.world = std::make_unique<sim::World>(config, f.trajectory);
    }
    return f;
}

void scan(benchmark::State &state,
          sim::Preset preset,
          sim::MotionModel motion,
          bool ideal = false) {
    const Fixture &f = fixture(preset, ideal);
    sim::SensorConfig sensor = ideal ? sim::SensorConfig::ideal() : sim::SensorConfig();
    sensor.columns = static_cast<int>(state.range(0));
    const sim::Simulator simulator(*f.world, sensor);
    std::size_t i = 0, points = 0, frames = 0;
    for (auto _ : state) {
        const sim::Scan s = simulator.scanFrame(f.trajectory, i, motion);
        benchmark::DoNotOptimize(s.points.data());
        points += s.size();
        ++frames;
        i = (i + 1) % f.trajectory.poses.size();
    }
    state.counters["frames_per_s"] =
        benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
    state.counters["points"] = static_cast<double>(points) / static_cast<double>(frames);
}

void BM_ScanUrban(benchmark::State &s) {
    scan(s, sim::Preset::kUrban, sim::MotionModel::kDistorted);
}
void BM_ScanHighway(benchmark::State &s) {
    scan(s, sim::Preset::kHighway, sim::MotionModel::kDistorted);
}
void BM_ScanCountry(benchmark::State &s) {
    scan(s, sim::Preset::kCountry, sim::MotionModel::kDistorted);
}
void BM_ScanUrbanDatasetCompensated(benchmark::State &s) {
    scan(s, sim::Preset::kUrban, sim::MotionModel::kDatasetCompensated);
}
void BM_ScanUrbanIdeal(benchmark::State &s) {
    scan(s, sim::Preset::kUrban, sim::MotionModel::kCompensated, true);
}

void BM_BuildWorld(benchmark::State &state) {
    const sim::Trajectory t =
        sim::generateTrajectory(sim::Preset::kUrban, static_cast<double>(state.range(0)), 1);
    for (auto _ : state) {
        sim::WorldConfig config;
        const sim::World world(config, t);
        benchmark::DoNotOptimize(world.primitives().data());
    }
    state.SetLabel("urban, metres of drive");
}

}  // namespace

BENCHMARK(BM_ScanUrban)->Arg(1024)->Arg(2048)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ScanHighway)->Arg(1024)->Arg(2048)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ScanCountry)->Arg(1024)->Arg(2048)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ScanUrbanDatasetCompensated)
    ->Arg(1024)
    ->Arg(2048)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_ScanUrbanIdeal)->Arg(1024)->Arg(2048)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BuildWorld)->Arg(200)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
