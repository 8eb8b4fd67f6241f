// Simulator speed: frames per second of 64-beam sweeps (targets on 2 cores: >= 10 at 1024
// columns, >= 4 at 2048). Each iteration scans the next frame of a generated 300 m drive with
// moving traffic; the world is built once per preset, outside the timing.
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

const Fixture &fixture(sim::Preset preset) {
    static Fixture fixtures[3];
    Fixture &f = fixtures[static_cast<int>(preset)];
    if (!f.world) {
        f.trajectory = sim::generateTrajectory(preset, 300.0, 1);
        sim::WorldConfig config;
        config.preset = preset;
        config.seed = 1;
        f.world = std::make_unique<sim::World>(config, f.trajectory);
    }
    return f;
}

void scan(benchmark::State &state, sim::Preset preset, bool distort) {
    const Fixture &f = fixture(preset);
    sim::SensorConfig sensor;
    sensor.columns = static_cast<int>(state.range(0));
    const sim::Simulator simulator(*f.world, sensor);
    std::size_t i = 0, points = 0, frames = 0;
    for (auto _ : state) {
        const sim::Scan s = simulator.scanFrame(f.trajectory, i, distort);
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
    scan(s, sim::Preset::kUrban, false);
}
void BM_ScanHighway(benchmark::State &s) {
    scan(s, sim::Preset::kHighway, false);
}
void BM_ScanCountry(benchmark::State &s) {
    scan(s, sim::Preset::kCountry, false);
}
void BM_ScanUrbanDistorted(benchmark::State &s) {
    scan(s, sim::Preset::kUrban, true);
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
BENCHMARK(BM_ScanUrbanDistorted)->Arg(2048)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BuildWorld)->Arg(200)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
