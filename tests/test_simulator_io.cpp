// The simulator's KITTI-layout output and its segmentation-error models.
#ifdef SAGE_ICP_HAVE_SIMULATOR

#include <catch2/catch.hpp>
#include <fstream>
#include <set>
#include <sstream>

#include "sage_icp_sim/kitti_writer.hpp"
#include "sage_icp_sim/labels.hpp"
#include "sage_icp_sim/noise.hpp"
#include "sage_icp_sim/simulator.hpp"
#include "test_simulator_support.hpp"

namespace fs = std::filesystem;
namespace sim = sage_icp::sim;
using namespace sim::label;

namespace {

/// A few frames of a generated drive written to `dir` with the given noise models.
void writeSequence(const fs::path &dir, const std::vector<sim::NoiseModel> &noise, bool distort) {
    const sim::Trajectory traj = sim::generateTrajectory(sim::Preset::kHighway, 40.0, 21);
    sim::WorldConfig config;
    config.preset = sim::Preset::kHighway;
    config.seed = 21;
    const sim::World world(config, traj);
    sim::SensorConfig sensor;
    sensor.columns = 512;
    const sim::Simulator simulator(world, sensor);
    sim::KittiWriter writer(dir.string(), noise, 21);
    for (std::size_t i = 0; i < 3; ++i)
        writer.write(i, static_cast<std::int64_t>(i), simulator.scanFrame(traj, i, distort),
                     traj.poses[i]);
    writer.finish();
}

/// An urban and a highway scan: every class, trucks and moving vehicles.
const sim::Scan &testScan() {
    static const sim::Scan scan = [] {
        const sim::Trajectory traj = sim::generateTrajectory(sim::Preset::kHighway, 200.0, 4);
        sim::WorldConfig config;
        config.preset = sim::Preset::kHighway;
        config.seed = 4;
        const sim::World world(config, traj);
        const sim::Simulator simulator(world, sim::SensorConfig{});
        sim::Scan s = simulator.scanFrame(traj, traj.poses.size() / 2);
        const sim::Trajectory urban = sim::generateTrajectory(sim::Preset::kUrban, 100.0, 4);
        config.preset = sim::Preset::kUrban;
        const sim::World city(config, urban);
        const sim::Scan u = sim::Simulator(city, sim::SensorConfig{}).scanFrame(urban, 10);
        s.points.insert(s.points.end(), u.points.begin(), u.points.end());
        s.labels.insert(s.labels.end(), u.labels.begin(), u.labels.end());
        return s;
    }();
    return scan;
}

}  // namespace

TEST_CASE("the KITTI layout is written completely and byte-identically", "[simulator][io]") {
    const std::vector<sim::NoiseModel> noise = {sim::NoiseModel::parse("uniform:0.2"),
                                                sim::NoiseModel::parse("confusion")};
    const fs::path a = sage_icp::test::freshTempDir("io_a"),
                   b = sage_icp::test::freshTempDir("io_b");
    writeSequence(a, noise, true);
    writeSequence(b, noise, true);
    std::size_t files = 0;
    for (const auto &entry : fs::recursive_directory_iterator(a)) {
        if (!entry.is_regular_file()) continue;
        const fs::path rel = fs::relative(entry.path(), a);
        INFO(rel.string());
        CHECK(sage_icp::test::readBytes(entry.path()) == sage_icp::test::readBytes(b / rel));
        ++files;
    }
    // 3 frames x (velodyne, labels, 2 noisy label sets, point times) + poses, times, calib.
    CHECK(files == 3 * 5 + 3);
    const auto bin = fs::file_size(a / "velodyne" / "000001.bin");
    CHECK(bin % 16 == 0);
    CHECK(fs::file_size(a / "labels" / "000001.label") == bin / 4);
    CHECK(fs::file_size(a / "labels_uniform_20" / "000001.label") == bin / 4);
    CHECK(fs::file_size(a / "labels_confusion" / "000001.label") == bin / 4);
    CHECK(fs::file_size(a / "point_times" / "000001.bin") == bin / 4);

    std::ifstream poses(a / "poses.txt");
    std::string line;
    std::vector<std::vector<double>> rows;
    while (std::getline(poses, line)) {
        std::istringstream ss(line);
        rows.emplace_back(std::istream_iterator<double>(ss), std::istream_iterator<double>());
    }
    REQUIRE(rows.size() == 3);
    for (const auto &r : rows) CHECK(r.size() == 12);
    const std::vector<double> identity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    for (int k = 0; k < 12; ++k) CHECK(rows[0][k] == Approx(identity[k]).margin(1e-9));
    // Camera frame: the car drives along the camera's z axis.
    CHECK(rows[2][11] > 2.0);
    std::ifstream calib(a / "calib.txt");
    const std::string text((std::istreambuf_iterator<char>(calib)),
                           std::istreambuf_iterator<char>());
    CHECK(text.find("\nTr: ") != std::string::npos);
    CHECK(text.find("P0: ") == 0);
    std::ifstream times(a / "times.txt");
    std::vector<double> t{std::istream_iterator<double>(times), std::istream_iterator<double>()};
    CHECK(t == std::vector<double>{0.0, 0.1, 0.2});
    fs::remove_all(a);
    fs::remove_all(b);
}

TEST_CASE("noise model specs parse, name their folders and reject nonsense", "[simulator][io]") {
    CHECK(sim::NoiseModel::parse("uniform:0.1").name() == "uniform_10");
    CHECK(sim::NoiseModel::parse("confusion").name() == "confusion");
    CHECK(sim::NoiseModel::parse("confusion:0.5").name() == "confusion_50");
    CHECK(sim::NoiseModel::parse("range:0.3").name() == "range_30");
    CHECK(sim::NoiseModel::parse("dropout:0.05").name() == "dropout_5");
    CHECK_THROWS_WITH(sim::NoiseModel::parse("uniform"), Catch::Contains("needs a rate"));
    CHECK_THROWS_WITH(sim::NoiseModel::parse("gaussian:0.1"), Catch::Contains("gaussian:0.1"));
    CHECK_THROWS_WITH(sim::NoiseModel::parse("uniform:1.5"), Catch::Contains("[0, 1]"));
    CHECK_THROWS_WITH(sim::NoiseModel::parse("dropout:x"), Catch::Contains("dropout:x"));
}

TEST_CASE("segmentation-error models make the errors they promise", "[simulator][io]") {
    const sim::Scan &scan = testScan();
    const auto truth = [&](std::size_t i) { return toStatic(semantic(scan.labels[i])); };
    const auto apply = [&](const char *spec, std::uint64_t seed = 7) {
        return sim::applyNoise(sim::NoiseModel::parse(spec), scan, seed, 3);
    };
    REQUIRE(scan.size() > 100000);

    SECTION("every model: semantic ids only, no moving ids, reproducible") {
        for (const char *spec : {"uniform:0.2", "confusion", "range:0.3", "dropout:0.1"}) {
            const auto noisy = apply(spec);
            CHECK(noisy == apply(spec));
            CHECK(noisy != apply(spec, 8));
            for (const std::uint32_t l : noisy) {
                if (instance(l) != 0 || isMoving(semantic(l))) FAIL(spec << ": label " << l);
            }
        }
    }
    SECTION("uniform flips the given share to other classes") {
        const auto noisy = apply("uniform:0.2");
        std::size_t changed = 0;
        for (std::size_t i = 0; i < scan.size(); ++i) changed += noisy[i] != truth(i);
        CHECK(static_cast<double>(changed) / scan.size() == Approx(0.2).margin(0.01));
    }
    SECTION("dropout unlabels the given share and keeps the rest") {
        const auto noisy = apply("dropout:0.1");
        std::size_t zero = 0, wrong = 0;
        for (std::size_t i = 0; i < scan.size(); ++i) {
            zero += noisy[i] == kUnlabeled;
            wrong += noisy[i] != kUnlabeled && noisy[i] != truth(i);
        }
        CHECK(static_cast<double>(zero) / scan.size() == Approx(0.1).margin(0.01));
        CHECK(wrong == 0);
    }
    SECTION("confusion: whole instances, structured class pairs") {
        const auto noisy = apply("confusion");
        std::map<std::uint16_t, std::set<std::uint32_t>> per_instance;
        std::map<std::pair<std::uint16_t, std::uint32_t>, std::size_t> pairs;
        for (std::size_t i = 0; i < scan.size(); ++i) {
            if (instance(scan.labels[i]) != 0)
                per_instance[instance(scan.labels[i])].insert(noisy[i]);
            ++pairs[{truth(i), noisy[i]}];
        }
        for (const auto &[id, labels] : per_instance)
            CHECK(labels.size() == 1);  // one decision per vehicle
        CHECK(pairs[{kTruck, kBuilding}] > 0);
        CHECK(pairs[{kVegetation, kTerrain}] > 0);
        CHECK(pairs[{kTerrain, kVegetation}] > 0);
        CHECK(pairs[{kRoad, kSidewalk}] > 0);
        CHECK(pairs[{kLaneMarking, kRoad}] > 0);
        // Only the listed confusions happen.
        CHECK(pairs[{kRoad, kVegetation}] == 0);
        CHECK(pairs[{kBuilding, kRoad}] == 0);
    }
    SECTION("range: errors grow with range") {
        const auto noisy = apply("range:0.3");
        std::size_t near_n = 0, near_err = 0, far_n = 0, far_err = 0;
        for (std::size_t i = 0; i < scan.size(); ++i) {
            const auto &p = scan.points[i];
            const double r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
            if (r < 15.0) {
                ++near_n;
                near_err += noisy[i] != truth(i);
            } else if (r > 40.0) {
                ++far_n;
                far_err += noisy[i] != truth(i);
            }
        }
        REQUIRE((near_n > 1000 && far_n > 1000));
        const double near_rate = static_cast<double>(near_err) / near_n,
                     far_rate = static_cast<double>(far_err) / far_n;
        INFO("near " << near_rate << " far " << far_rate);
        CHECK(near_rate < 0.03);
        CHECK(far_rate > 4.0 * near_rate);
    }
}

TEST_CASE("a malformed poses file is rejected with its name and line", "[simulator][io]") {
    const fs::path dir = sage_icp::test::freshTempDir("poses");
    const fs::path file = dir / "bad_poses.txt";
    {
        std::ofstream out(file);
        out << "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n";
    }
    CHECK_THROWS_WITH(sim::loadKittiTrajectory(file.string()), Catch::Contains("bad_poses.txt:2"));
    CHECK_THROWS_WITH(sim::loadKittiTrajectory((dir / "missing.txt").string()),
                      Catch::Contains("cannot open"));
    fs::remove_all(dir);
}

#endif  // SAGE_ICP_HAVE_SIMULATOR
