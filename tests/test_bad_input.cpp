// Bad and hostile input to the pipeline (issue 7). The contract: every frame ends either in a clear
// exception or in a finite pose plus a FrameStatus the caller can check; never a crash, hang or
// NaN. What each input does today:
//   empty scan / all points non-finite / all out of range -> kNoValidPoints, pose = the
//       constant-velocity prediction, map unchanged, the drops counted in PreprocessStats
//   NaN / Inf among valid points  -> dropped and counted; the pose is bit-identical to the clean
//       scan's
//   label array of the wrong size -> std::invalid_argument naming both sizes; state unchanged
//   unknown label ids             -> treated exactly as unlabeled (0): bit-identical poses
//   duplicate points              -> collapse in downsampling; a one-voxel scan stays finite
//   standstill                    -> pose stays at the origin
//   repeated / NaN per-point times -> no deskewing (PreprocessStats::deskewed false)
//   invalid settings              -> std::invalid_argument from the constructor (incl. an infinite
//       max_range and max_range / voxel_size beyond the int voxel index range)
//   a single plane, a tunnel      -> kDegenerate, FrameResult::alignment names the free directions;
//       along them the pose keeps the constant-velocity prediction
//   a sudden 90 deg jump          -> ICP's wrong local minimum, reported as kLowOverlap
//   coordinates offset by 1e6 m   -> out of range (kNoValidPoints) with the default max_range
// Known gap, a `[!mayfail]` case (it runs and reports, but does not fail the suite): with a range
// that admits 1e6 m coordinates the points register but the pose absorbs an unobservable rotation
// about the far origin.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <vector>

#include "sage_icp/sage_icp.hpp"
#include "synthetic_scene.hpp"

using namespace sage_icp;
using sage_icp::test::LabelledPoint;
using Kiss = KissICP<LabelledPoint>;
using Sage = SageICP<LabelledPoint>;
using Scan = std::vector<LabelledPoint>;

namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Isometry3d pose(double x, double y, double yaw_deg) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(x, y, 0.0);
    return T;
}

bool finite(const FrameResult &r) {
    return r.pose.matrix().allFinite();
}

double metres(const Eigen::Isometry3d &a, const Eigen::Isometry3d &b) {
    return (a.inverse() * b).translation().norm();
}
double degrees(const Eigen::Isometry3d &a, const Eigen::Isometry3d &b) {
    return rotationAngle(a.inverse() * b) / kDeg;
}

/// Roll, pitch, yaw [deg] of a pose (z-y-x convention).
Eigen::Vector3d rollPitchYaw(const Eigen::Isometry3d &T) {
    const Eigen::Matrix3d &R = T.linear();
    return Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)), std::asin(-std::clamp(R(2, 0), -1.0, 1.0)),
                           std::atan2(R(1, 0), R(0, 0))) /
           kDeg;
}

const Scan &scene() {  // ~45k points, 4 per m^2
    static const Scan s = test::syntheticScene(42, 4);
    return s;
}

const Scan &sparseScene() {  // ~10k points: every other one of 1 per m^2 (keeps 100 frames cheap)
    static const Scan s = [] {
        const Scan all = test::syntheticScene(7, 1);
        Scan half;
        for (std::size_t i = 0; i < all.size(); i += 2) half.push_back(all[i]);
        return half;
    }();
    return s;
}

/// The scene seen from `at`, with uniform noise of +-`noise` m per coordinate.
Scan observe(const Eigen::Isometry3d &at,
             double noise = 0.0,
             std::uint64_t seed = 1,
             const Scan &world = scene()) {
    Scan out = test::seenFrom(world, at);
    std::mt19937_64 rng(seed);
    for (auto &p : out) {
        p.x += static_cast<float>(test::uniform(rng, -noise, noise));
        p.y += static_cast<float>(test::uniform(rng, -noise, noise));
        p.z += static_cast<float>(test::uniform(rng, -noise, noise));
    }
    return out;
}

/// A 32-beam spinning LiDAR (-25..+3 deg elevation, 0.5 deg azimuth) in a featureless scene: the
/// ground plane 1.7 m below, or a tunnel of radius 5 m along x. Both are invariant to motion along
/// x (and the plane also along y and yaw, the tunnel about x), so every scan is the same pattern up
/// to the range noise, wherever the sensor is: the classic degenerate cases of scan matching.
enum class Surface { kPlane, kTunnel };
Scan ringScan(Surface surface, double noise, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    Scan out;
    for (int beam = 0; beam < 32; ++beam) {
        const double e = (-25.0 + beam * 28.0 / 31.0) * kDeg;
        for (int step = 0; step < 720; ++step) {
            const double a = step * 0.5 * kDeg;
            const Eigen::Vector3d d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a),
                                    std::sin(e));
            double range = std::numeric_limits<double>::infinity();
            if (surface == Surface::kPlane && d.z() < -1e-9) range = -1.7 / d.z();
            const double radial = std::hypot(d.y(), d.z());
            if (surface == Surface::kTunnel && radial > 1e-9) range = 5.0 / radial;
            range += test::uniform(rng, -noise, noise);
            if (!(range < 50.0)) continue;
            const Eigen::Vector3d p = range * d;
            out.push_back({static_cast<float>(p.x()), static_cast<float>(p.y()),
                           static_cast<float>(p.z()), surface == Surface::kPlane ? 40u : 50u});
        }
    }
    return out;
}

/// Registers frames 0..n-1 of the scene seen while driving 0.5 m per frame along x.
template <class Pipeline>
void drive(Pipeline &icp, int n) {
    for (int f = 0; f < n; ++f) REQUIRE(finite(icp.registerFrame(observe(pose(0.5 * f, 0, 0)))));
}

}  // namespace

TEMPLATE_TEST_CASE("bad input: an empty scan keeps the prediction and the map",
                   "[bad_input]",
                   Kiss,
                   Sage) {
    TestType icp;
    const Scan empty;
    const FrameResult first = icp.registerFrame(empty);
    CHECK(first.status == FrameStatus::kNoValidPoints);
    CHECK(first.pose.matrix() == Eigen::Matrix4d::Identity());
    CHECK(icp.map().empty());

    drive(icp, 3);
    const Eigen::Isometry3d prediction = icp.pose() * icp.lastDelta();
    const std::size_t map_points = icp.map().numPoints();
    const FrameResult gap = icp.registerFrame(empty);
    CHECK(gap.status == FrameStatus::kNoValidPoints);
    CHECK(gap.pose.matrix() == prediction.matrix());
    CHECK(icp.map().numPoints() == map_points);
    // The next real scan (one frame later along the same motion) registers normally.
    const FrameResult next = icp.registerFrame(observe(pose(2.0, 0, 0)));
    CHECK(next.status == FrameStatus::kOk);
    CHECK(metres(next.pose, pose(2.0, 0, 0)) < 0.05);
}

TEMPLATE_TEST_CASE("bad input: NaN and Inf points are dropped, counted and change nothing",
                   "[bad_input]",
                   Kiss,
                   Sage) {
    constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
    constexpr float kInf = std::numeric_limits<float>::infinity();
    TestType clean, dirty;
    for (int f = 0; f < 3; ++f) {
        const Scan scan = observe(pose(0.5 * f, 0.1 * f, 1.0 * f));
        Scan with_bad;
        for (std::size_t i = 0; i < scan.size(); ++i) {
            with_bad.push_back(scan[i]);
            if (i % 97 == 0) with_bad.push_back({kNaN, 1.0f, 2.0f, 40});
            if (i % 89 == 0) with_bad.push_back({3.0f, -kInf, 1.0f, 50});
            if (i % 83 == 0) with_bad.push_back({kInf, kNaN, -kInf, 10});
        }
        const FrameResult a = clean.registerFrame(scan);
        const FrameResult b = dirty.registerFrame(with_bad);
        CHECK(b.preprocess.non_finite == with_bad.size() - scan.size());
        CHECK(b.pose.matrix() == a.pose.matrix());
        CHECK(b.status == a.status);
    }
    const Scan all_bad(1000, LabelledPoint{kNaN, kInf, 0.0f, 40});
    const FrameResult r = dirty.registerFrame(all_bad);
    CHECK(r.status == FrameStatus::kNoValidPoints);
    CHECK(r.preprocess.non_finite == all_bad.size());
    CHECK(finite(r));
}

TEMPLATE_TEST_CASE("bad input: a scan entirely outside the range limits",
                   "[bad_input]",
                   Kiss,
                   Sage) {
    typename TestType::Config config;
    config.pipeline.preprocess.min_range = 5.0;
    TestType icp(config);
    drive(icp, 2);
    const std::size_t map_points = icp.map().numPoints();
    Scan outside;  // beyond max_range (100 m; "at or beyond" is out) and within min_range
    for (const auto &p : scene()) outside.push_back({p.x + 200.0f, p.y, p.z, p.label});
    for (const auto &p : scene()) {
        outside.push_back({p.x * 0.05f, p.y * 0.05f, p.z * 0.05f, p.label});
    }
    outside.push_back({100.0f, 0.0f, 0.0f, 40});
    outside.push_back({5.0f, 0.0f, 0.0f, 40});
    const Eigen::Isometry3d prediction = icp.pose() * icp.lastDelta();
    const FrameResult r = icp.registerFrame(outside);
    CHECK(r.status == FrameStatus::kNoValidPoints);
    CHECK(r.preprocess.out_of_range == outside.size());
    CHECK(r.pose.matrix() == prediction.matrix());
    CHECK(icp.map().numPoints() == map_points);
}

TEMPLATE_TEST_CASE("bad input: a label array of the wrong size is refused, state unchanged",
                   "[bad_input]",
                   Kiss,
                   Sage) {
    TestType icp;
    drive(icp, 2);
    const Eigen::Isometry3d before = icp.pose();
    const std::size_t map_points = icp.map().numPoints();
    const Scan scan = observe(pose(1.0, 0, 0));
    for (std::size_t size : {std::size_t{0}, scan.size() - 1, scan.size() + 1}) {
        const std::vector<std::uint32_t> labels(size, 40);
        CHECK_THROWS_AS(icp.registerFrame(scan, labels), std::invalid_argument);
        CHECK_THROWS_WITH(icp.registerFrame(scan, labels),
                          Catch::Contains(std::to_string(size) + " labels for " +
                                          std::to_string(scan.size()) + " points"));
    }
    CHECK(icp.pose().matrix() == before.matrix());
    CHECK(icp.map().numPoints() == map_points);
    const std::vector<std::uint32_t> labels(scan.size(), 40);
    const FrameResult r = icp.registerFrame(scan, labels);
    CHECK(r.status == FrameStatus::kOk);
    CHECK(metres(r.pose, pose(1.0, 0, 0)) < 0.05);
}

TEMPLATE_TEST_CASE("bad input: unknown label ids behave exactly like unlabeled points",
                   "[bad_input]",
                   Kiss,
                   Sage) {
    // Ids outside the SemanticKITTI list (and any instance bits) must not be trusted as classes.
    const std::uint32_t unknown[] = {260u, 1000u, 0xFFFFu, 0xABCD0000u | 300u, 0xFFFFFFFFu, 999u};
    TestType with_unknown, with_zero;
    for (int f = 0; f < 3; ++f) {
        Scan a = observe(pose(0.5 * f, 0, 1.0 * f)), b = a;
        for (std::size_t i = 0; i < a.size(); ++i) {
            a[i].label = unknown[i % 6];
            b[i].label = 0;
        }
        const FrameResult ra = with_unknown.registerFrame(a);
        const FrameResult rb = with_zero.registerFrame(b);
        CHECK(ra.pose.matrix() == rb.pose.matrix());
        CHECK(ra.preprocess.label_dropped == 0);
        CHECK(metres(ra.pose, pose(0.5 * f, 0, 1.0 * f)) < 0.05);
    }
}

TEMPLATE_TEST_CASE("bad input: thousands of duplicate points", "[bad_input]", Kiss, Sage) {
    TestType icp;
    for (int f = 0; f < 3; ++f) {
        Scan scan = observe(pose(0.5 * f, 0, 0));
        const Scan copy = scan;
        scan.insert(scan.end(), copy.begin(), copy.end());  // every point twice
        scan.insert(scan.end(), 5000, copy[123]);           // and one point 5000 more times
        const FrameResult r = icp.registerFrame(scan);
        CHECK(r.status == (f == 0 ? FrameStatus::kFirstFrame : FrameStatus::kOk));
        CHECK(metres(r.pose, pose(0.5 * f, 0, 0)) < 0.05);
    }
    // A scan that is one point repeated: one source point, a rank-3 problem; it must stay finite.
    TestType single;
    for (int f = 0; f < 4; ++f) {
        const Scan scan(5000, LabelledPoint{10.0f + 0.3f * f, 2.0f, -1.0f, 50});
        const FrameResult r = single.registerFrame(scan);
        CHECK(finite(r));
        CHECK(r.num_source_points == 1);
        CHECK(r.status != FrameStatus::kNoValidPoints);
    }
}

TEMPLATE_TEST_CASE("bad input: 100 frames of standstill stay at the origin",
                   "[bad_input][standstill]",
                   Kiss,
                   Sage) {
    const double noise = GENERATE(0.0, 0.01);  // identical scans, then 1 cm sensor noise
    TestType icp;
    double worst_m = 0.0, worst_deg = 0.0;
    for (int f = 0; f < 100; ++f) {
        const FrameResult r =
            icp.registerFrame(observe(Eigen::Isometry3d::Identity(), noise, f, sparseScene()));
        REQUIRE(finite(r));
        INFO("frame " << f << ": " << r.alignment.samples << " samples, information "
                      << r.alignment.information.transpose());
        // This scene is sparse (0.5 points per m^2): seen through 1 m neighbourhoods a direction
        // or two can measure below min_information (0.005-0.007 in a few frames), kDegenerate.
        if (f > 0) CHECK((r.status == FrameStatus::kOk || r.status == FrameStatus::kDegenerate));
        worst_m = std::max(worst_m, r.pose.translation().norm());
        worst_deg = std::max(worst_deg, rotationAngle(r.pose) / kDeg);
    }
    INFO("noise " << noise << " m: worst " << worst_m << " m, " << worst_deg << " deg");
    CHECK(worst_m < 0.01);
    CHECK(worst_deg < 0.05);
}

TEST_CASE("bad input: per-point times that repeat, run backwards or are NaN", "[bad_input]") {
    // Deskewing needs a time span; without one the scan is used as measured.
    Kiss plain, timed;
    for (int f = 0; f < 4; ++f) {
        const Scan scan = observe(pose(0.8 * f, 0, 2.0 * f));
        std::vector<double> times(scan.size(), 0.25);  // one repeated stamp
        if (f == 2) times.assign(scan.size(), std::numeric_limits<double>::quiet_NaN());
        const FrameResult a = plain.registerFrame(scan);
        const FrameResult b = timed.registerFrame(scan.data(), scan.size(), nullptr, times.data());
        CHECK_FALSE(b.preprocess.deskewed);
        CHECK(b.pose.matrix() == a.pose.matrix());
    }
    // Times running backwards (and a few NaN) still give a finite, registered pose.
    const Scan scan = observe(pose(3.2, 0, 8.0));
    std::vector<double> times(scan.size());
    for (std::size_t i = 0; i < scan.size(); ++i) {
        times[i] = i % 50 == 0 ? std::nan("") : 1.0 - static_cast<double>(i) / scan.size();
    }
    const FrameResult r = timed.registerFrame(scan.data(), scan.size(), nullptr, times.data());
    CHECK(r.preprocess.deskewed);
    CHECK(finite(r));
    CHECK(r.status == FrameStatus::kOk);
}

TEST_CASE("bad input: invalid settings are refused by the constructor", "[bad_input]") {
    const auto refuses = [](auto change) {
        Kiss::Config config;
        change(config);
        CHECK_THROWS_AS(Kiss(config), std::invalid_argument);
    };
    refuses([](Kiss::Config &c) { c.pipeline.preprocess.max_range = std::nan(""); });
    refuses([](Kiss::Config &c) { c.pipeline.preprocess.max_range = -1.0; });
    refuses([](Kiss::Config &c) { c.pipeline.preprocess.min_range = 100.0; });
    refuses([](Kiss::Config &c) { c.pipeline.threshold.initial_threshold = 0.0; });
    refuses([](Kiss::Config &c) { c.pipeline.registration.max_iterations = 0; });
    refuses([](Kiss::Config &c) { c.pipeline.voxel_size = -0.5; });  // not "use the default"
    // max_range = inf ("no limit") made AdaptiveThreshold's model error 2 r_max sin(theta / 2)
    // infinite after the first rotation: sigma = inf, Geman-McClure weight inf / inf = NaN, a NaN
    // pose on the third frame, then toVoxel(NaN) (undefined behaviour).
    refuses([](Kiss::Config &c) {
        c.pipeline.preprocess.max_range = std::numeric_limits<double>::infinity();
        c.pipeline.voxel_size = 1.0;
    });
    // toVoxel() casts floor(p / v) to int: undefined behaviour once |p| / v >= 2^31, which an
    // admitted point reaches when max_range / voxel_size does.
    refuses([](Kiss::Config &c) {
        c.pipeline.preprocess.max_range = 1e7;
        c.pipeline.voxel_size = 1e-3;
    });
}

namespace {

/// Frame 1: the scene shifted by `offset`; frame 2: the same points moved by `shift`. Returns the
/// second frame's result and the largest misalignment of the scene's points under its pose.
template <class Pipeline>
std::pair<FrameResult, double> offsetPair(Pipeline &icp,
                                          const Eigen::Vector3d &offset,
                                          const Eigen::Vector3d &shift) {
    std::vector<Eigen::Vector3d> a, b;
    for (const auto &p : scene()) {
        a.push_back(Eigen::Vector3d(p.x, p.y, p.z) + offset);
        b.push_back(a.back() + shift);
    }
    icp.registerFrame(a);
    const FrameResult r = icp.registerFrame(b);
    double worst = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i)
        worst = std::max(worst, (r.pose * b[i] - a[i]).norm());
    return {r, worst};
}

}  // namespace

TEST_CASE("bad input: coordinates offset by 1e6 m are out of range by default", "[bad_input]") {
    KissICP<Eigen::Vector3d> kiss;
    SageICP<Eigen::Vector3d> sage;
    std::vector<Eigen::Vector3d> far;
    for (const auto &p : scene()) far.push_back(Eigen::Vector3d(p.x + 1e6, p.y + 1e6, p.z));
    for (const FrameResult &r : {kiss.registerFrame(far), sage.registerFrame(far)}) {
        CHECK(r.status == FrameStatus::kNoValidPoints);
        CHECK(r.preprocess.out_of_range == far.size());
        CHECK(r.pose.matrix() == Eigen::Matrix4d::Identity());
    }
}

TEST_CASE("bad input: coordinates offset by 1e6 m with a range that admits them",
          "[bad_input][!mayfail]") {
    // The pipeline assumes the sensor at the origin of every scan. With max_range widened to 3e6 m
    // and a fixed 1 m voxel, frame 2 (frame 1 moved by `shift`) must register: its points land on
    // frame 1's (holds), and the pose is the pure translation -shift (fails today: a rotation of a
    // few 1e-5 rad about the far origin moves the scene by millimetres only, so it is barely
    // constrained and the pose absorbs it together with a translation of tens of metres).
    KissICP<Eigen::Vector3d>::Config config;
    config.pipeline.preprocess.max_range = 3e6;
    config.pipeline.voxel_size = 1.0;
    KissICP<Eigen::Vector3d> icp(config);
    const Eigen::Vector3d offset(1e6, 1e6, 0.0), shift(0.5, 0.2, 0.0);
    const auto [r, misalignment] = offsetPair(icp, offset, shift);
    Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
    truth.translation() = -shift;
    INFO("pose t = " << r.pose.translation().transpose() << ", rotation "
                     << rotationAngle(r.pose) / kDeg << " deg; points misaligned by up to "
                     << misalignment << " m");
    REQUIRE(finite(r));
    CHECK(misalignment < 0.05);
    CHECK(metres(r.pose, truth) < 0.01);
    CHECK(degrees(r.pose, truth) < 0.01);
}

TEMPLATE_TEST_CASE("bad input: a sudden 90 degree yaw jump stays finite",
                   "[bad_input]",
                   Kiss,
                   Sage) {
    TestType icp;
    icp.registerFrame(observe(pose(0, 0, 0), 0.0, 1, sparseScene()));
    for (int f = 1; f <= 3; ++f) {  // the jump, then the sensor stands still at 90 deg
        const FrameResult r = icp.registerFrame(observe(pose(0, 0, 90), 0.0, 1, sparseScene()));
        CHECK(finite(r));
        CHECK(r.status != FrameStatus::kNoValidPoints);
    }
}

TEMPLATE_TEST_CASE("bad input: a 90 degree jump is either followed or reported",
                   "[bad_input]",
                   Kiss,
                   Sage) {
    // ICP's basin of convergence is a few degrees; a 90 deg jump cannot be followed from the
    // constant-velocity guess. ICP ends in a wrong local minimum (near 0 deg) with most source
    // points matched within the gate; the overlap check sees that the scan is off the map.
    TestType icp;
    icp.registerFrame(observe(pose(0, 0, 0), 0.0, 1, sparseScene()));
    const FrameResult r = icp.registerFrame(observe(pose(0, 0, 90), 0.0, 1, sparseScene()));
    const bool followed =
        degrees(r.pose, pose(0, 0, 90)) < 1.0 && metres(r.pose, pose(0, 0, 90)) < 0.1;
    INFO("status " << toString(r.status) << ", yaw " << rollPitchYaw(r.pose).z() << " deg, "
                   << r.registration.correspondences << " of " << r.num_source_points
                   << " source points matched");
    CHECK((followed || r.status == FrameStatus::kLowOverlap));
    CHECK(r.alignment.overlap < icp.config().pipeline.alignment.min_overlap);
}

namespace {

struct DegenerateRun {
    std::vector<FrameResult> frames;
    Eigen::Vector3d worst_translation = Eigen::Vector3d::Zero();  ///< max |x|, |y|, |z|
    Eigen::Vector3d worst_angle = Eigen::Vector3d::Zero();        ///< max |roll|, |pitch|, |yaw|
};

/// 20 frames of a featureless surface with 2 cm range noise: the sensor may be moving along the
/// degenerate directions, nothing in the data can tell. Computed once per pipeline and surface
/// (two test cases check different properties of the same run).
template <class Pipeline>
const DegenerateRun &runDegenerate(Surface surface) {
    static std::map<Surface, DegenerateRun> cache;
    if (const auto it = cache.find(surface); it != cache.end()) return it->second;
    Pipeline icp;
    DegenerateRun run;
    for (int f = 0; f < 20; ++f) {
        run.frames.push_back(icp.registerFrame(ringScan(surface, 0.02, f + 1)));
        const FrameResult &r = run.frames.back();
        REQUIRE(finite(r));
        run.worst_translation = run.worst_translation.cwiseMax(r.pose.translation().cwiseAbs());
        run.worst_angle = run.worst_angle.cwiseMax(rollPitchYaw(r.pose).cwiseAbs());
    }
    return cache[surface] = run;
}

}  // namespace

TEMPLATE_TEST_CASE("bad input: a single plane and a featureless tunnel stay finite and still",
                   "[bad_input][degenerate]",
                   Kiss,
                   Sage) {
    // Observable directions must be right; along the unobservable ones (plane: x, y, yaw; tunnel:
    // x, roll) the pose must not wander off on noise.
    const Surface surface = GENERATE(Surface::kPlane, Surface::kTunnel);
    const DegenerateRun &run = runDegenerate<TestType>(surface);
    INFO((surface == Surface::kPlane ? "plane" : "tunnel")
         << ": worst |x y z| = " << run.worst_translation.transpose()
         << " m, worst |roll pitch yaw| = " << run.worst_angle.transpose() << " deg");
    CHECK(run.worst_translation.maxCoeff() < 0.01);
    CHECK(run.worst_angle.maxCoeff() < 0.05);
    for (std::size_t f = 1; f < run.frames.size(); ++f) {
        CHECK(run.frames[f].status != FrameStatus::kNoValidPoints);
    }
}

TEMPLATE_TEST_CASE("bad input: a single plane and a featureless tunnel are reported degenerate",
                   "[bad_input][degenerate]",
                   Kiss,
                   Sage) {
    // A plane leaves x, y and yaw unconstrained, a tunnel x and the roll about its axis; point-to-
    // point ICP's own hessian cannot show it (its translation block is sum(w) I whatever the
    // geometry), the alignment check must, with exactly those directions.
    const Surface surface = GENERATE(Surface::kPlane, Surface::kTunnel);
    const DegenerateRun &run = runDegenerate<TestType>(surface);
    const bool plane = surface == Surface::kPlane;
    // The free directions in the report's (translation, rotation x range) coordinates.
    Eigen::Matrix<double, 6, Eigen::Dynamic> free(6, plane ? 3 : 2);
    free.setZero();
    free(0, 0) = 1.0;  // x
    if (plane) {
        free(1, 1) = 1.0;  // y
        free(5, 2) = 1.0;  // yaw
    } else {
        free(3, 1) = 1.0;  // roll
    }
    std::size_t exact = 0;  // frames whose degenerate subspace is exactly the free one
    for (std::size_t f = 1; f < run.frames.size(); ++f) {
        const FrameResult &r = run.frames[f];
        INFO((plane ? "plane" : "tunnel")
             << ", frame " << f << ": status " << toString(r.status) << ", information "
             << r.alignment.information.transpose());
        CHECK(r.status == FrameStatus::kDegenerate);
        if (r.alignment.degenerate_directions != free.cols()) continue;
        // Each free direction lies in the reported degenerate subspace, the rest is constrained.
        const auto basis = r.alignment.directions.leftCols(free.cols());
        bool spans = r.alignment.information(free.cols()) > 0.05;
        for (int k = 0; k < free.cols(); ++k) {
            spans = spans && (basis * (basis.transpose() * free.col(k))).norm() > 0.99;
        }
        exact += spans;
    }
    // Measured: every frame for kiss; for sage the tunnel's frame 3 shows x at 0.053 (only roll
    // flagged), the sampled map briefly holding something along the axis.
    INFO(exact << " of " << run.frames.size() - 1 << " frames name exactly the free directions");
    CHECK(exact >= (run.frames.size() - 1) * 9 / 10);
}

TEMPLATE_TEST_CASE("bad input: on a plane the pose follows what is observable only",
                   "[bad_input][degenerate]",
                   Kiss,
                   Sage) {
    // The sensor drives 1 m per frame along x (invisible: the plane looks the same) and rises
    // 2 cm per frame (visible). The pose must rise with it and keep the prediction along x, y
    // and yaw: the constant velocity of the frames before, zero from the start.
    TestType icp;
    for (int f = 0; f < 10; ++f) {
        Scan scan = ringScan(Surface::kPlane, 0.02, f + 1);
        for (auto &p : scan) p.z -= static_cast<float>(0.02 * f);  // the plane, seen from higher up
        const FrameResult r = icp.registerFrame(scan);
        REQUIRE(finite(r));
        INFO("frame " << f << ": t = " << r.pose.translation().transpose() << ", yaw "
                      << rollPitchYaw(r.pose).z() << " deg");
        CHECK(std::abs(r.pose.translation().z() - 0.02 * f) < 0.005);
        CHECK(r.pose.translation().head<2>().norm() < 0.005);
        CHECK(std::abs(rollPitchYaw(r.pose).z()) < 0.05);
    }
}
