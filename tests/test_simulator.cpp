// The simulator's scans: point counts, label histograms per preset, determinism, moving traffic,
// and that a frame looks the same whatever range of the drive it is generated in.
#ifdef SAGE_ICP_HAVE_SIMULATOR

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#include "sage_icp_sim/simulator.hpp"
#include "test_simulator_support.hpp"
#include "test_support.hpp"

namespace sim = sage_icp::sim;
using sage_icp::test::Histogram;
using namespace sim::label;

namespace {

sim::World makeWorld(sim::Preset preset,
                     const sim::Trajectory &traj,
                     std::uint64_t seed,
                     bool traffic = true) {
    sim::WorldConfig config;
    config.preset = preset;
    config.seed = seed;
    config.moving_traffic = traffic;
    return sim::World(config, traj);
}

sim::SensorConfig sensor(int columns) {
    sim::SensorConfig s;
    s.columns = columns;
    return s;
}

bool sameBytes(const sim::Scan &a, const sim::Scan &b) {
    return a.size() == b.size() &&
           std::memcmp(a.points.data(), b.points.data(), a.size() * sizeof(sim::Point)) == 0 &&
           a.labels == b.labels && a.rows == b.rows && a.columns == b.columns && a.times == b.times;
}

}  // namespace

TEST_CASE("64 x 2048 scans have 90k to 130k points on every preset", "[simulator]") {
    for (const sim::Preset preset :
         {sim::Preset::kUrban, sim::Preset::kHighway, sim::Preset::kCountry}) {
        const sim::Trajectory traj = sim::generateTrajectory(preset, 200.0, 11);
        const sim::World world = makeWorld(preset, traj, 11);
        const sim::Simulator simulator(world, sensor(2048));
        for (const std::size_t i : {std::size_t{0}, traj.poses.size() / 2, traj.poses.size() - 1}) {
            const sim::Scan scan = simulator.scanFrame(traj, i);
            INFO(sim::toString(preset) << " frame " << i);
            CHECK(scan.size() >= 90000);
            CHECK(scan.size() <= 130000);
            CHECK(scan.labels.size() == scan.size());
            CHECK(scan.times.empty());  // motion-compensated
        }
    }
}

TEST_CASE("label histograms resemble SemanticKITTI for each preset", "[simulator][long]") {
    const auto histogram = [](sim::Preset preset) {
        const sim::Trajectory traj = sim::generateTrajectory(preset, 500.0, 5);
        const sim::World world = makeWorld(preset, traj, 5);
        const sim::Simulator simulator(world, sensor(1024));
        Histogram h;
        for (std::size_t i = 0; i < traj.poses.size(); i += traj.poses.size() / 8)
            h.add(simulator.scanFrame(traj, i));
        return h;
    };
    SECTION(
        "urban: road, sidewalk, building, vegetation, terrain dominate; objects a few percent") {
        const Histogram h = histogram(sim::Preset::kUrban);
        INFO(h.describe());
        CHECK(h.share({kRoad, kSidewalk, kBuilding, kVegetation, kTerrain}) > 0.65);
        for (const auto id : {kRoad, kSidewalk, kBuilding, kVegetation, kTerrain})
            CHECK(h.share({id}) > 0.03);
        CHECK(h.share({kParking, kLaneMarking, kOtherGround, kFence, kOtherStructure}) > 0.02);
        const double objects = h.share({kPole, kTrafficSign, kTrunk, kOtherObject});
        CHECK(objects > 0.005);
        CHECK(objects < 0.05);
        CHECK(h.share({kPole}) > 0.0);
        CHECK(h.share({kTrafficSign}) > 0.0);
        CHECK(h.vehicles() > 0.02);
        CHECK(h.vehicles() < 0.2);
        CHECK(h.share({kCar}) > 0.01);  // parked
    }
    SECTION("highway: road, terrain, vegetation, guard rails; heavy traffic; few structures") {
        const Histogram h = histogram(sim::Preset::kHighway);
        INFO(h.describe());
        CHECK(h.share({kRoad, kTerrain, kVegetation, kFence}) > 0.7);
        CHECK(h.share({kMovingCar, kMovingTruck, kMovingOtherVehicle}) > 0.02);
        CHECK(h.share({kBuilding, kOtherStructure}) < 0.05);
        CHECK(h.share({kSidewalk, kParking}) == 0.0);
        CHECK(h.share({kPole, kTrafficSign}) < 0.005);  // scarce
    }
    SECTION("country: terrain, road, vegetation dominate") {
        const Histogram h = histogram(sim::Preset::kCountry);
        INFO(h.describe());
        CHECK(h.share({kTerrain, kRoad, kVegetation}) > 0.7);
        CHECK(h.share({kVegetation, kTrunk}) > 0.05);
        CHECK(h.share({kBuilding}) < 0.05);
        CHECK(h.share({kSidewalk}) == 0.0);
    }
}

TEST_CASE("scans are byte-identical for the same arguments and any thread count", "[simulator]") {
    const sim::Trajectory traj = sim::generateTrajectory(sim::Preset::kUrban, 80.0, 3);
    const sim::World a = makeWorld(sim::Preset::kUrban, traj, 3);
    const sim::World b = makeWorld(sim::Preset::kUrban, traj, 3);
    sim::SensorConfig one = sensor(1024), two = sensor(1024);
    one.num_threads = 1;
    two.num_threads = 2;
    const sim::Simulator sa(a, one), sb(b, two);
    for (const std::size_t i : {std::size_t{0}, std::size_t{5}}) {
        CHECK(sameBytes(sa.scanFrame(traj, i), sb.scanFrame(traj, i)));
        CHECK(sameBytes(sa.scanFrame(traj, i, true), sb.scanFrame(traj, i, true)));
    }
    // A different seed is a different world.
    const sim::World c = makeWorld(sim::Preset::kUrban, traj, 4);
    CHECK_FALSE(sameBytes(sa.scanFrame(traj, 0), sim::Simulator(c, one).scanFrame(traj, 0)));
}

TEST_CASE("moving vehicles move between frames, parked ones do not", "[simulator]") {
    const sim::Trajectory traj = sim::generateTrajectory(sim::Preset::kHighway, 300.0, 2);
    const sim::World world = makeWorld(sim::Preset::kHighway, traj, 2);
    const sim::Simulator simulator(world, sensor(1024));
    // Vehicle points of two frames 0.3 s apart, in the world frame, by instance.
    const auto instances = [&](std::size_t i) {
        const sim::Scan scan = simulator.scanFrame(traj, i);
        std::map<std::uint16_t, std::vector<Eigen::Vector3d>> out;
        for (std::size_t k = 0; k < scan.size(); ++k) {
            if (!isVehicle(semantic(scan.labels[k]))) continue;
            const sim::Point &p = scan.points[k];
            out[instance(scan.labels[k])].push_back(traj.poses[i] * Eigen::Vector3d(p.x, p.y, p.z));
        }
        return std::make_pair(out, scan);
    };
    const std::size_t i0 = traj.poses.size() / 2;
    const auto [a, scan_a] = instances(i0);
    const auto [b, scan_b] = instances(i0 + 3);
    std::map<std::uint16_t, std::uint16_t> semantic_of;
    for (const std::uint32_t l : scan_a.labels) semantic_of[instance(l)] = semantic(l);
    int moved = 0;
    for (const auto &[id, pts] : a) {
        const auto it = b.find(id);
        if (id == 0 || it == b.end() || pts.size() < 30 || it->second.size() < 30) continue;
        Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
        for (const auto &p : pts) ca += p;
        for (const auto &p : it->second) cb += p;
        const double shift = (ca / pts.size() - cb / it->second.size()).head<2>().norm();
        INFO("instance " << id << " " << name(semantic_of[id]) << " moved " << shift << " m");
        if (isMoving(semantic_of[id])) {
            CHECK(id >= sim::Traffic::kFirstInstance);
            // Highway lanes move at >= 20 m/s, jams at >= 1 m/s: 0.3 m in 0.3 s at the least.
            CHECK(shift > 0.25);
            if (shift > 4.0) ++moved;
        } else {
            CHECK(shift < 1.0);  // parked or stopped: only the viewpoint changed
        }
    }
    CHECK(moved >= 2);
}

TEST_CASE("traffic density scales the moving vehicles and nothing else", "[simulator][long]") {
    const sim::Trajectory traj = sim::generateTrajectory(sim::Preset::kHighway, 400.0, 6);
    const auto scans = [&](double density) {
        sim::WorldConfig config;
        config.preset = sim::Preset::kHighway;
        config.seed = 6;
        config.traffic_density = density;
        const sim::World world(config, traj);
        const sim::Simulator simulator(world, sensor(512));
        std::vector<sim::Scan> out;
        for (std::size_t i = 0; i < traj.poses.size(); i += traj.poses.size() / 6)
            out.push_back(simulator.scanFrame(traj, i));
        return out;
    };
    // Moving-vehicle points and distinct moving instances over the same frames.
    const auto moving = [](const std::vector<sim::Scan> &frames) {
        std::size_t points = 0;
        std::set<std::uint16_t> ids;
        for (const sim::Scan &scan : frames) {
            for (const std::uint32_t l : scan.labels) {
                if (!isMoving(semantic(l))) continue;
                ++points;
                ids.insert(instance(l));
            }
        }
        return std::make_pair(points, ids.size());
    };
    const std::vector<sim::Scan> none = scans(0.0), preset = scans(1.0), heavy = scans(2.0);
    const auto [p0, n0] = moving(none);
    const auto [p1, n1] = moving(preset);
    const auto [p2, n2] = moving(heavy);
    INFO("moving points " << p0 << " / " << p1 << " / " << p2 << ", vehicles " << n0 << " / " << n1
                          << " / " << n2 << " at density 0 / 1 / 2");
    CHECK(p0 == 0);
    CHECK(n0 == 0);
    CHECK(p1 > 0);
    CHECK(static_cast<double>(p2) > 1.3 * static_cast<double>(p1));
    CHECK(static_cast<double>(n2) > 1.3 * static_cast<double>(n1));
    // The static world is the same: density 0 scans as a world without moving traffic, and 1 is
    // the default, byte for byte.
    const std::size_t frame = 2 * (traj.poses.size() / 6);
    sim::WorldConfig still;
    still.preset = sim::Preset::kHighway;
    still.seed = 6;
    still.moving_traffic = false;
    const sim::World static_world(still, traj);
    const sim::World default_world = makeWorld(sim::Preset::kHighway, traj, 6);
    CHECK(sameBytes(none[2], sim::Simulator(static_world, sensor(512)).scanFrame(traj, frame)));
    CHECK(sameBytes(preset[2], sim::Simulator(default_world, sensor(512)).scanFrame(traj, frame)));
    for (const double bad : {-0.5, std::nan(""), std::numeric_limits<double>::infinity()}) {
        sim::WorldConfig config;
        config.preset = sim::Preset::kHighway;
        config.traffic_density = bad;
        CHECK_THROWS_WITH(sim::World(config, traj), Catch::Contains("traffic_density"));
    }
}

TEST_CASE("a frame looks the same whatever range of the drive it is generated in", "[simulator]") {
    // World content is keyed on the global arc length and world position, traffic on the frame
    // index: two overlapping sub-ranges give byte-identical scans of a common frame. The drive is
    // a gentle curve at 10 m/s (on a winding road, places 120 m away in a straight line can lie
    // beyond the 150 m of path each world is laid along, and legitimately differ).
    const auto curve = [](double s) {
        return Eigen::Vector3d(s, 30.0 * std::sin(s / 300.0), 0.02 * s);
    };
    const auto window = [&](int first, int count) {
        sim::Trajectory t;
        t.first_frame = first;
        for (int i = first; i < first + count; ++i) {
            const double s = 1.0 * i;  // 10 m/s
            const Eigen::Vector3d p = curve(s), q = curve(s + 0.1);
            Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
            T.linear() = Eigen::AngleAxisd(std::atan2(q.y() - p.y(), q.x() - p.x()),
                                           Eigen::Vector3d::UnitZ())
                             .toRotationMatrix();
            T.translation() = p + Eigen::Vector3d(0.0, 0.0, 1.73);
            t.poses.push_back(T);
        }
        for (double s = std::floor(first - 150.0); s <= first + count + 150.0; s += 1.0) {
            t.path.push_back(curve(s) + Eigen::Vector3d(0.0, 0.0, 1.73));
            t.path_s.push_back(
                s);  // arc length ~ x on this gentle curve; any increasing value works
        }
        return t;
    };
    const sim::Trajectory early = window(20, 60), late = window(50, 60);
    for (const sim::Preset preset : {sim::Preset::kUrban, sim::Preset::kHighway}) {
        const sim::World wa = makeWorld(preset, early, 9);
        const sim::World wb = makeWorld(preset, late, 9);
        const sim::Simulator sa(wa, sensor(1024)), sb(wb, sensor(1024));
        // Frame 65 of the drive is early[45] and late[15].
        const sim::Scan a = sa.scanFrame(early, 45), b = sb.scanFrame(late, 15);
        INFO(sim::toString(preset));
        CHECK(a.size() > 50000);
        CHECK(sameBytes(a, b));
    }
}

TEST_CASE("KITTI trajectories load as LiDAR poses and give consistent worlds", "[simulator]") {
    SAGE_ICP_REQUIRE_DATA("kitti/poses/00.txt");
    const std::string poses = (sage_icp::test::dataDir() / "kitti/poses/00.txt").string();
    const sim::Trajectory t = sim::loadKittiTrajectory(poses, 100, 5);
    REQUIRE(t.poses.size() == 5);
    CHECK(t.first_frame == 100);
    // LiDAR frame: x forward, z up; KITTI 00 starts by driving straight ahead.
    const sim::Trajectory start = sim::loadKittiTrajectory(poses, 0, 11);
    CHECK(start.poses[0].translation().norm() < 1e-6);
    CHECK(start.poses[10].translation().x() > 7.0);
    CHECK(std::abs(start.poses[10].translation().z()) < 0.5);
    // Extrapolated 150 m behind the start of the sequence.
    CHECK(start.path_s.front() == Approx(-150.0).margin(1.0));
    CHECK(start.path_s.size() == start.path.size());
    CHECK_THROWS_WITH(sim::loadKittiTrajectory(poses, 4540, 5), Catch::Contains("exceed"));
}

TEST_CASE("along a KITTI drive that rolls, the road banks with the car", "[simulator]") {
    // KITTI 00 frames 2010-2020 roll by 4-5 degrees against frame 0. Across the road, the ground
    // under a car contains the car's left axis; without the bank it stays level and the sensor
    // sees the road tilted by the roll.
    SAGE_ICP_REQUIRE_DATA("kitti/poses/00.txt");
    const std::string poses = (sage_icp::test::dataDir() / "kitti/poses/00.txt").string();
    const sim::Trajectory traj = sim::loadKittiTrajectory(poses, 2010, 11);
    REQUIRE(traj.path_bank.size() == traj.path.size());
    sim::WorldConfig config = sim::WorldConfig::ideal(sim::Preset::kUrban, 3);
    const sim::World level(config, traj);
    config.surfaces.bank_with_roll = true;
    const sim::World banked(config, traj);
    const auto crossSlope = [](const sim::World &world, const Eigen::Isometry3d &pose) {
        const Eigen::Vector3d left = pose.linear().col(1);
        const Eigen::Vector2d h = left.head<2>().normalized();
        const Eigen::Vector2d c = pose.translation().head<2>();
        // From the ego to 3 m left of it, over the carriageway (the kerb is on the right).
        sim::GroundQuery a, b;
        REQUIRE(world.ground(c.x() + 3.0 * h.x(), c.y() + 3.0 * h.y(), a));
        REQUIRE(world.ground(c.x(), c.y(), b));
        return (a.z - b.z) / 3.0;
    };
    for (const std::size_t i : {0u, 5u, 10u}) {
        const Eigen::Isometry3d &pose = traj.poses[i];
        const Eigen::Vector3d left = pose.linear().col(1);
        const double car_slope = left.z() / left.head<2>().norm();  // the car's left axis
        INFO("frame " << 2010 + i << ", the car's cross slope " << car_slope);
        REQUIRE(std::abs(car_slope) > 0.05);
        // The bank is the roll smoothed over 12 m of path, as the road's height is.
        CHECK(crossSlope(banked, pose) == Approx(car_slope).margin(0.015));
        CHECK(std::abs(crossSlope(level, pose)) < 0.005);
    }
}

TEST_CASE("a sub-range of a KITTI drive shows exactly the frames of a longer run", "[simulator]") {
    // With every error source on (the default) and distorted sweeps. KITTI 00 turns right about
    // 90 m after its start, so the first frames see road that a short run's path (150 m beyond its
    // last frame) would end on; the world is laid along the whole file, so they do not differ.
    SAGE_ICP_REQUIRE_DATA("kitti/poses/00.txt");
    const std::string poses = (sage_icp::test::dataDir() / "kitti/poses/00.txt").string();
    const sim::Trajectory longer = sim::loadKittiTrajectory(poses, 0, 60);
    const sim::World world_long({sim::Preset::kUrban, 3}, longer);
    const sim::Simulator sim_long(world_long, sensor(1024));
    for (const auto &[first, count] : {std::pair(0, 3), std::pair(40, 3)}) {
        const sim::Trajectory shorter = sim::loadKittiTrajectory(poses, first, count);
        const sim::World world_short({sim::Preset::kUrban, 3}, shorter);
        const sim::Simulator sim_short(world_short, sensor(1024));
        for (int i = 0; i < count; ++i) {
            INFO("frame " << first + i << " of a run of " << count << " from " << first);
            const sim::Scan a = sim_short.scanFrame(shorter, static_cast<std::size_t>(i),
                                                    sim::MotionModel::kDistorted);
            const sim::Scan b = sim_long.scanFrame(longer, static_cast<std::size_t>(first + i),
                                                   sim::MotionModel::kDistorted);
            CHECK(a.size() > 30000);
            CHECK(sameBytes(a, b));
        }
    }
}

#endif  // SAGE_ICP_HAVE_SIMULATOR
