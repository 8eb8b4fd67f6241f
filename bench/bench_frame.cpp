// One whole frame of the kiss and sage configurations (presets.hpp, visitConfiguration) on 1 and
// 2 threads: registerFrame on consecutive frames of a simulated urban drive (motion-compensated
// scans with ground-truth labels, 2048 columns; 1024 and 512 columns by keeping every 2nd / 4th
// column of the same scans). Each benchmark run builds a fresh pipeline and registers frame 0
// untimed; every iteration then registers the next frame. After the last cached frame the pipeline
// is rebuilt (untimed) and starts over, so every timed frame is a steady-state one.
// items_per_second counts the scan's raw points; the counters give the mean stage times (ms).
// Wall-clock time: the pipeline's threads are the point of the 2-thread variants. On a machine
// busier than its core count, 2 threads can be many times slower than 1 with libgomp's default
// wait policy (each ICP iteration ends in a barrier, and a spinning thread holds its core while
// its partner waits to be scheduled); compare with OMP_WAIT_POLICY=passive.
//
//   bench_frame --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "bench_fixtures.hpp"
#include "sage_icp/presets.hpp"

namespace sb = sage_icp::bench;
namespace sim = sage_icp::sim;

namespace {

constexpr std::size_t kFrames = 30;  // cached frames of the drive (about 27 m)

struct Frame {
    std::vector<sim::Point> points;
    std::vector<std::uint32_t> labels;
};

/// The first kFrames frames with every `stride`-th column kept.
const std::vector<Frame> &frames(int stride) {
    static std::map<int, std::vector<Frame>> cache;
    auto it = cache.find(stride);
    if (it == cache.end()) {
        std::vector<Frame> out(kFrames);
        for (std::size_t i = 0; i < kFrames; ++i) {
            const sim::Scan &scan = sb::Drive::get().scan(i);
            for (std::size_t k = 0; k < scan.size(); ++k) {
                if (scan.columns[k] % stride != 0) continue;
                out[i].points.push_back(scan.points[k]);
                out[i].labels.push_back(scan.labels[k]);
            }
        }
        it = cache.emplace(stride, std::move(out)).first;
    }
    return it->second;
}

void BM_Frame(benchmark::State &state, const std::string &config, int threads) {
    const int columns = static_cast<int>(state.range(0));
    const std::vector<Frame> &data = frames(2048 / columns);
    std::size_t mean_points = 0;
    for (const Frame &f : data) mean_points += f.points.size();
    mean_points /= data.size();

    sage_icp::PresetOptions options;
    options.max_range = sb::kMaxRange;
    options.num_threads = threads;
    sage_icp::visitConfiguration<sim::Point>(config, options, [&](auto &prototype) {
        using Pipeline = std::decay_t<decltype(prototype)>;
        const typename Pipeline::Config pipeline_config = prototype.config();
        std::unique_ptr<Pipeline> pipeline;
        const auto restart = [&] {
            pipeline = std::make_unique<Pipeline>(pipeline_config);
            pipeline->registerFrame(data[0].points, data[0].labels);
        };
        restart();
        std::size_t next = 1, points = 0, not_ok = 0, timed = 0;
        std::string first_not_ok;
        sage_icp::StageTimes sum;
        for (auto _ : state) {
            if (next == data.size()) {
                state.PauseTiming();
                restart();
                next = 1;
                state.ResumeTiming();
            }
            const sage_icp::FrameResult r =
                pipeline->registerFrame(data[next].points, data[next].labels);
            points += data[next].points.size();
            if (r.status != sage_icp::FrameStatus::kOk) {
                if (not_ok++ == 0) {
                    first_not_ok = "first not ok: frame " + std::to_string(next) + " " +
                                   sage_icp::toString(r.status);
                }
            }
            ++timed;
            sum.preprocess += r.times.preprocess;
            sum.dynamic_removal += r.times.dynamic_removal;
            sum.downsample += r.times.downsample;
            sum.registration += r.times.registration;
            sum.map_update += r.times.map_update;
            ++next;
        }
        const double frames_timed = static_cast<double>(timed > 0 ? timed : 1);
        state.SetItemsProcessed(static_cast<std::int64_t>(points));
        state.counters["not_ok"] = static_cast<double>(not_ok);
        if (!first_not_ok.empty()) state.SetLabel(first_not_ok);
        state.counters["pre_ms"] = sum.preprocess / frames_timed;
        state.counters["rdi_ms"] = sum.dynamic_removal / frames_timed;
        state.counters["ds_ms"] = sum.downsample / frames_timed;
        state.counters["reg_ms"] = sum.registration / frames_timed;
        state.counters["map_ms"] = sum.map_update / frames_timed;
    });
    state.SetComplexityN(static_cast<std::int64_t>(mean_points));
    state.counters["points"] = static_cast<double>(mean_points);
}

}  // namespace

#define SAGE_ICP_FRAME_SWEEP(name, config, threads)                 \
    BENCHMARK_CAPTURE(BM_Frame, name, std::string(config), threads) \
        ->Arg(512)                                                  \
        ->Arg(1024)                                                 \
        ->Arg(2048)                                                 \
        ->Unit(benchmark::kMillisecond)                             \
        ->UseRealTime()                                             \
        ->Complexity(benchmark::oN)
SAGE_ICP_FRAME_SWEEP(kiss_threads1, "kiss", 1);
SAGE_ICP_FRAME_SWEEP(kiss_threads2, "kiss", 2);
SAGE_ICP_FRAME_SWEEP(sage_threads1, "sage", 1);
SAGE_ICP_FRAME_SWEEP(sage_threads2, "sage", 2);

BENCHMARK_MAIN();
