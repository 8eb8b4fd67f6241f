// The ONNX range-image segmenter of examples/onnx_segmenter and its committed model. Built only
// when CMake found OpenCV and defined SAGE_ICP_HAVE_ONNX_SEGMENTER (target
// sage_icp_onnx_segmenter).
#ifdef SAGE_ICP_HAVE_ONNX_SEGMENTER

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "sage_icp/io/kitti.hpp"
#include "sage_icp/sage_icp.hpp"
#include "sage_icp_onnx/evaluation.hpp"
#include "sage_icp_onnx/onnx_segmenter.hpp"
#include "synthetic_scene.hpp"
#include "test_support.hpp"
#ifdef SAGE_ICP_HAVE_SIMULATOR
#include "sage_icp_sim/simulator.hpp"
#endif

namespace {

namespace fs = std::filesystem;
namespace so = sage_icp::onnx;
using sage_icp::SegmenterPoint;

const fs::path kModelDir = SAGE_ICP_ONNX_MODEL_DIR;
/// The mIoU the README states for the held-out frames below (measured there, minus a margin).
constexpr double kMinMeanIoU = 0.68;

std::vector<SegmenterPoint> syntheticSensorScan() {
    std::vector<SegmenterPoint> pts;
    for (const auto &p : sage_icp::test::syntheticScene(3, 2)) {
        if (std::hypot(p.x, p.y) < 60.0f) pts.push_back({p.x, p.y, p.z, 0.3f});
    }
    return pts;
}

/// A copy of the committed config with one line replaced (or appended), in a fresh directory.
fs::path editedModelDir(const std::string &name, const std::string &key, const std::string &line) {
    const fs::path dir = fs::temp_directory_path() / ("sage_icp_onnx_test_" + name);
    fs::create_directories(dir);
    std::ifstream in(kModelDir / "config.yaml");
    std::ofstream out(dir / "config.yaml");
    std::string text;
    bool replaced = false;
    while (std::getline(in, text)) {
        if (!key.empty() && text.rfind(key + ":", 0) == 0) {
            out << line << "\n";
            replaced = true;
        } else if (text.rfind("model:", 0) == 0) {
            out << "model: " << (kModelDir / "model.onnx").string() << "\n";
        } else {
            out << text << "\n";
        }
    }
    if (!replaced) out << line << "\n";
    return dir;
}

std::string loadError(const fs::path &dir) {
    try {
        so::loadOnnxSegmenter(dir);
    } catch (const std::exception &e) {
        return e.what();
    }
    return "no error";
}

}  // namespace

TEST_CASE("Range projection: owners map back to their own pixel, every point gets a class",
          "[onnx]") {
    auto pts = syntheticSensorScan();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    pts.push_back({nan, 1.0f, 1.0f, 0.0f});  // no range: no pixel, class -1
    pts.push_back({0.0f, 0.0f, 0.0f, 0.0f});
    so::ProjectionSetting ps;
    ps.width = 512;
    so::RangeProjection proj;
    so::project(pts.data(), pts.size(), ps, proj);
    std::size_t owners = 0;
    for (std::size_t pix = 0; pix < proj.owner.size(); ++pix) {
        const auto o = proj.owner[pix];
        if (o < 0) continue;
        ++owners;
        REQUIRE(proj.pixel[static_cast<std::size_t>(o)] == static_cast<std::int32_t>(pix));
        REQUIRE(proj.channels[so::kRange * proj.owner.size() + pix] ==
                proj.range[static_cast<std::size_t>(o)]);
    }
    REQUIRE(owners > 1000);
    REQUIRE(owners < pts.size());  // some points lost their pixel: the vote is exercised
    // A class image where every pixel has its own class (mod 13): owners must get exactly it.
    std::vector<std::int32_t> pixel_class(proj.owner.size());
    for (std::size_t pix = 0; pix < pixel_class.size(); ++pix) pixel_class[pix] = pix % 13;
    std::vector<std::int32_t> cls;
    so::backProject(proj, pixel_class.data(), 13, {}, cls);
    REQUIRE(cls.size() == pts.size());
    for (std::size_t i = 0; i + 2 < pts.size(); ++i) {
        const auto pix = proj.pixel[i];
        REQUIRE(pix >= 0);
        REQUIRE(cls[i] >= 0);
        if (proj.owner[static_cast<std::size_t>(pix)] == static_cast<std::int32_t>(i)) {
            REQUIRE(cls[i] == pix % 13);
        }
    }
    CHECK(cls[pts.size() - 2] == -1);
    CHECK(cls[pts.size() - 1] == -1);
}

TEST_CASE("Range projection and back-projection: the same image and classes for any split",
          "[onnx][determinism]") {
    // Many points share a pixel (who owns it is decided in point order), and equal ranges tie.
    auto pts = syntheticSensorScan();
    const std::size_t n = pts.size();
    for (std::size_t i = 0; i < n; i += 3) pts.push_back(pts[i]);
    so::ProjectionSetting ps;
    ps.width = 512;
    so::RangeProjection serial;
    so::project(pts.data(), pts.size(), ps, serial);
    std::vector<std::int32_t> pixel_class(serial.owner.size());
    for (std::size_t pix = 0; pix < pixel_class.size(); ++pix) pixel_class[pix] = (pix * 7) % 11;
    std::vector<std::int32_t> cls_serial;
    so::backProject(serial, pixel_class.data(), 11, {}, cls_serial);
    for (const std::size_t chunks : {2, 3, 7}) {
        // Uneven chunks, last one first, each on its own thread: any split a pool may choose.
        const so::ForRange split = [chunks](std::size_t count, const so::RangeBody &body) {
            std::vector<std::thread> threads;
            for (std::size_t c = chunks; c-- > 0;) {
                threads.emplace_back(body, count * c * c / (chunks * chunks),
                                     count * (c + 1) * (c + 1) / (chunks * chunks));
            }
            for (auto &t : threads) t.join();
        };
        so::RangeProjection split_proj = serial;  // stale buffers must be overwritten
        std::reverse(split_proj.channels.begin(), split_proj.channels.end());
        std::reverse(split_proj.pixel.begin(), split_proj.pixel.end());
        so::project(pts.data(), pts.size(), ps, split_proj, split);
        REQUIRE(split_proj.owner == serial.owner);
        REQUIRE(split_proj.pixel == serial.pixel);
        REQUIRE(split_proj.range == serial.range);
        REQUIRE(split_proj.channels == serial.channels);
        std::vector<std::int32_t> cls_split;
        so::backProject(split_proj, pixel_class.data(), 11, {}, cls_split, split);
        REQUIRE(cls_split == cls_serial);
    }
}

TEST_CASE("Back-projection: a point hidden behind a nearer one takes its own surface's class",
          "[onnx]") {
    // A wall at 20 m (class 1) with a pole at 5 m (class 2) in front of one pixel: the wall point
    // that lost that pixel must vote with its wall neighbours, not take the pole's class.
    std::vector<SegmenterPoint> pts;
    for (int a = -20; a <= 20; ++a) {
        for (int e = -5; e <= 5; ++e) {
            const double az = a * 0.004, el = e * 0.006;
            pts.push_back({float(20 * std::cos(el) * std::cos(az)),
                           float(20 * std::cos(el) * std::sin(az)), float(20 * std::sin(el)), 0});
        }
    }
    const std::size_t hidden = pts.size() / 2;  // a = 0, e = 0
    pts.push_back({5.0f, 0.0f, 0.0f, 0.0f});
    so::ProjectionSetting ps;
    ps.width = 1024;
    so::RangeProjection proj;
    so::project(pts.data(), pts.size(), ps, proj);
    REQUIRE(proj.owner[static_cast<std::size_t>(proj.pixel.back())] ==
            static_cast<std::int32_t>(pts.size() - 1));
    REQUIRE(proj.pixel[hidden] == proj.pixel.back());
    std::vector<std::int32_t> pixel_class(proj.owner.size(), 1);
    pixel_class[static_cast<std::size_t>(proj.pixel.back())] = 2;
    std::vector<std::int32_t> cls;
    so::backProject(proj, pixel_class.data(), 3, {}, cls);
    CHECK(cls.back() == 2);
    CHECK(cls[hidden] == 1);
}

TEST_CASE("OnnxSegmenter: missing files, malformed configs and wrong shapes are named", "[onnx]") {
    CHECK_THAT(loadError(kModelDir / "no_such_dir"), Catch::Contains("not found"));
    const fs::path empty = fs::temp_directory_path() / "sage_icp_onnx_test_empty";
    fs::create_directories(empty);
    CHECK_THAT(loadError(empty), Catch::Contains("config.yaml") && Catch::Contains("cannot open"));
    CHECK_THAT(loadError(editedModelDir("nomodel", "model", "model: missing.onnx")),
               Catch::Contains("missing.onnx") && Catch::Contains("not found"));
    // An appended line is the line after the committed config's last.
    std::ifstream committed(kModelDir / "config.yaml");
    const std::string appended =
        std::to_string(std::count(std::istreambuf_iterator<char>(committed),
                                  std::istreambuf_iterator<char>(), '\n') +
                       1);
    CHECK_THAT(loadError(editedModelDir("badkey", "", "colour: blue")),
               Catch::Contains("config.yaml:" + appended + ": unknown key 'colour'"));
    CHECK_THAT(loadError(editedModelDir("badnum", "height", "height: sixty")),
               Catch::Contains("config.yaml:3: 'height'") && Catch::Contains("sixty"));
    CHECK_THAT(loadError(editedModelDir("badstd", "std", "std: [1, 2, 3]")),
               Catch::Contains("'std' needs 5 value(s), got 3"));
    CHECK_THAT(loadError(editedModelDir("yaml", "std", "std: [1, 2, 3")),
               Catch::Contains("config.yaml:") && Catch::Contains("malformed YAML"));
    CHECK_THAT(loadError(editedModelDir("twice", "", "height: 64")),
               Catch::Contains("config.yaml:" + appended + ": 'height' given twice"));
    CHECK_THAT(loadError(editedModelDir("nomap", "learning_map_inv", "# gone")),
               Catch::Contains("missing required key 'learning_map_inv'"));
    // The model has 16 outputs: a config with 17 classes is an output-shape mismatch.
    CHECK_THAT(loadError(editedModelDir("classes", "learning_map_inv",
                                        "learning_map_inv: [10, 18, 20, 40, 44, 48, 49, 50, 51, "
                                        "52, 70, 71, 72, 80, 81, 99, 1]")),
               Catch::Contains("outputs 1 x 16 x") && Catch::Contains("expects 1 x 17 x"));
    CHECK_THAT(loadError(editedModelDir("map", "learning_map", "learning_map: {10: 0, 99: 16}")),
               Catch::Contains("sends id 99 to class 16, outside 0..15"));
    // A repeated id is refused, not overwritten (the fuzzer found "60:-3 ... 60:3" accepted).
    CHECK_THAT(
        loadError(editedModelDir("dup", "learning_map", "learning_map: {10: 0, 60: -3, 60: 3}")),
        Catch::Contains("lists id 60 twice"));
    CHECK_THAT(
        loadError(editedModelDir("negclass", "learning_map", "learning_map: {10: 0, 60: -3}")),
        Catch::Contains("sends id 60 to class -3"));
    // 63 rows cannot pass the stride-2 level and come back to 63: an input-shape mismatch.
    CHECK_THAT(loadError(editedModelDir("rows", "height", "height: 63")),
               Catch::Contains("does not accept the input 1 x 5 x 63 x"));
    // Not an ONNX file at all.
    const fs::path junk = editedModelDir("junk", "model", "model: junk.onnx");
    std::ofstream(junk / "junk.onnx") << "not a protobuf";
    CHECK_THAT(loadError(junk), Catch::Contains("junk.onnx"));
}

#ifdef SAGE_ICP_HAVE_SIMULATOR
TEST_CASE("OnnxSegmenter: mIoU on held-out simulator frames meets the README's value",
          "[onnx][simulator]") {
    namespace sim = sage_icp::sim;
    auto seg = so::loadOnnxSegmenter(kModelDir);
    so::ConfusionMatrix confusion(seg->config().numClasses());
    // Seeds 101-103 were never used in training or model selection (train seeds: 11-15, 21-25,
    // 31-35; validation 111-113).
    const struct {
        sim::Preset preset;
        std::uint64_t seed;
        double length;
    } held_out[] = {{sim::Preset::kUrban, 101, 60.0},
                    {sim::Preset::kHighway, 102, 120.0},
                    {sim::Preset::kCountry, 103, 80.0}};
    std::vector<SegmenterPoint> pts;
    std::vector<std::uint32_t> labels;
    for (const auto &h : held_out) {
        const sim::Trajectory traj = sim::generateTrajectory(h.preset, h.length, h.seed);
        // The simulator's default output (sage_icp_sim without flags), which the model was
        // trained on: sensor and surface errors, distorted sweeps.
        sim::WorldConfig world_config;
        world_config.preset = h.preset;
        world_config.seed = h.seed;
        const sim::World world(world_config, traj);
        const sim::Simulator simulator(world, sim::SensorConfig());
        for (std::size_t f = 5; f < 40; f += 10) {
            const sim::Scan scan = simulator.scanFrame(traj, f, sim::MotionModel::kDistorted);
            sage_icp::toSegmenterPoints(scan.points.data(), scan.size(), pts);
            seg->segment(pts.data(), pts.size(), labels);
            REQUIRE(labels.size() == scan.size());
            confusion.add(seg->lastClasses(), scan.labels, seg->config().id_to_class);
        }
    }
    for (int k = 0; k < seg->config().numClasses(); ++k) {
        if (confusion.support(k) > 0) {
            INFO("class " << seg->config().class_to_id[static_cast<std::size_t>(k)] << " IoU "
                          << confusion.iou(k));
        }
    }
    CHECK(confusion.missed() == 0);  // every point got a class
    CHECK(confusion.meanIoU() >= kMinMeanIoU);
}
#endif

TEST_CASE("Segmenter -> SageICP on real KITTI frames", "[onnx][kitti]") {
    SAGE_ICP_REQUIRE_DATA("kitti/sequences/00/velodyne/000010.bin");
    const fs::path seq = sage_icp::test::dataDir() / "kitti/sequences/00";
    auto seg = so::loadOnnxSegmenter(kModelDir);
    const std::set<std::uint32_t> known(seg->config().class_to_id.begin(),
                                        seg->config().class_to_id.end());
    using Point = sage_icp::io::KittiPoint;
    sage_icp::SageICP<Point> sage;
    sage_icp::SegmentingPipeline<decltype(sage)> chain(*seg, sage);
    sage_icp::KissICP<Point> kiss;
    std::size_t road = 0, total = 0;
    for (int f = 0; f <= 10; ++f) {
        char name[16];
        std::snprintf(name, sizeof(name), "%06d.bin", f);
        const auto scan = sage_icp::io::readKittiScan(seq / "velodyne" / name);
        const auto r = chain.registerFrame(scan.data(), scan.size());
        kiss.registerFrame(scan);
        REQUIRE(chain.lastLabels().size() == scan.size());
        for (const auto l : chain.lastLabels()) {
            REQUIRE((l == 0 || known.count(l)));
            road += l == 40 ? 1 : 0;
        }
        total += scan.size();
        if (f > 0) REQUIRE(r.status == sage_icp::FrameStatus::kOk);
    }
    // The model, trained on simulated scans only, still finds the road on a real one (a broken
    // projection or channel order finds none). Measured on these frames: 0.131 of the points
    // road (the model of 2026-12-16, at 64 x 512 and weaker on simulated scans, 0.230); the
    // README says what the model gets wrong on real scans.
    CHECK(double(road) / double(total) > 0.10);
    // ...and odometry with its labels agrees with label-free KISS-ICP over the 11 frames (about
    // 8 m driven; the ground truth itself is not tighter than ~0.2 m per frame here).
    const double gap = (chain.pipeline().pose().translation() - kiss.pose().translation()).norm();
    CHECK(gap < 0.3);
    CHECK(chain.pipeline().pose().translation().norm() > 6.0);
}

#endif  // SAGE_ICP_HAVE_ONNX_SEGMENTER
