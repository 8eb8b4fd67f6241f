// Registration properties over every supported point type (Sophus-style generic tests): a scan
// registered to itself under known rigid motions comes back exactly; results do not depend on the
// thread count.
#include <catch2/catch.hpp>

#include "sage_icp/kiss_icp.hpp"
#include "synthetic_scene.hpp"

using namespace sage_icp;
using sage_icp::test::LabelledPoint;

namespace {

struct PclLikePoint {  // PCL's PointXYZI layout, without depending on PCL
    float x, y, z, intensity;
    double time;
};

template <class PointT>
std::vector<PointT> convert(const std::vector<LabelledPoint> &in) {
    std::vector<PointT> out;
    out.reserve(in.size());
    for (const auto &p : in) {
        if constexpr (std::is_same_v<PointT, Eigen::Vector3d> ||
                      std::is_same_v<PointT, Eigen::Vector3f>) {
            out.emplace_back(p.x, p.y, p.z);
        } else if constexpr (std::is_same_v<PointT, PclLikePoint>) {
            out.push_back({p.x, p.y, p.z, 1.0f, 0.0});
        } else {
            out.push_back(p);
        }
    }
    return out;
}

Eigen::Isometry3d motion(
    double tx, double ty, double tz, double yaw_deg, double pitch_deg, double roll_deg) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = (Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(pitch_deg * M_PI / 180, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(roll_deg * M_PI / 180, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    T.translation() = Eigen::Vector3d(tx, ty, tz);
    return T;
}

}  // namespace

const std::vector<Eigen::Isometry3d> &knownMotions() {  // up to 1 m and 5 degrees
    static const std::vector<Eigen::Isometry3d> motions = {
        motion(1.0, 0.0, 0.0, 0, 0, 0),   motion(0.0, -1.0, 0.0, 5, 0, 0),
        motion(0.6, 0.6, 0.3, -5, 1, -1), motion(-0.7, 0.2, -0.1, 3, -2, 2),
        motion(0.0, 0.0, 0.0, 0, 0, 5),   motion(0.577, 0.577, 0.577, 2.9, 2.9, 2.9)};
    return motions;
}

TEST_CASE("a scan registered to itself under a known motion returns it",
          "[registration][property]") {
    // The map holds the scan; the source is the same points seen from the moved sensor, so the
    // exact answer has zero residual and ICP must find it from the identity guess.
    VoxelHashMap map(VoxelHashMap::Setting{}, 1.0, 100.0);
    LabelledCloud scan;
    for (const auto &p : test::syntheticScene()) scan.push_back(Eigen::Vector3d(p.x, p.y, p.z), 0);
    map.update(scan, Eigen::Vector3d::Zero(), IgnoreLabels{});
    const LabelledCloud in_map = map.points();
    for (const auto &truth : knownMotions()) {
        LabelledCloud source = in_map;
        for (auto &p : source.points) p = truth.inverse() * p;
        const RegistrationResult r =
            alignPointsToMap(source, map, NearestNeighbor{}, Eigen::Isometry3d::Identity(), 6.0,
                             2.0, RegistrationSetting{}, 1);
        const Eigen::Isometry3d error = truth.inverse() * r.pose;
        INFO("motion t=" << truth.translation().transpose()
                         << " angle=" << rotationAngle(truth) * 180 / M_PI);
        CHECK(r.converged);
        CHECK(error.translation().norm() < 1e-3);
        CHECK(rotationAngle(error) * 180.0 / M_PI < 0.01);
    }
}

TEMPLATE_TEST_CASE("the pipeline recovers known motions for every point type",
                   "[pipeline][property]",
                   Eigen::Vector3d,
                   Eigen::Vector3f,
                   LabelledPoint,
                   PclLikePoint) {
    // Through the whole pipeline the two frames are downsampled on different grids, so source and
    // map points are different samples of the same surfaces: a few millimetres remain.
    const auto scene = test::syntheticScene(42, 12);
    for (const auto &truth : knownMotions()) {
        typename KissICP<TestType>::Config config;
        config.pipeline.preprocess.max_range = 60.0;
        KissICP<TestType> icp(config);
        icp.registerFrame(convert<TestType>(scene));
        const FrameResult r = icp.registerFrame(convert<TestType>(test::seenFrom(scene, truth)));
        const Eigen::Isometry3d error = truth.inverse() * r.pose;
        INFO("motion t=" << truth.translation().transpose()
                         << " angle=" << rotationAngle(truth) * 180 / M_PI);
        CHECK(r.status == FrameStatus::kOk);
        CHECK(error.translation().norm() < 5e-3);
        CHECK(rotationAngle(error) * 180.0 / M_PI < 0.02);
    }
}

TEST_CASE("poses are bit-identical for 1, 2 and 4 threads", "[registration][determinism]") {
    const auto scene = test::syntheticScene();
    std::vector<std::vector<Eigen::Isometry3d>> runs;
    for (int threads : {1, 2, 4, 1}) {
        KissICP<LabelledPoint>::Config config;
        config.pipeline.num_threads = threads;
        KissICP<LabelledPoint> icp(config);
        std::vector<Eigen::Isometry3d> poses;
        for (int f = 0; f < 5; ++f) {
            const auto pose = motion(0.8 * f, 0.05 * f * f, 0.0, 1.5 * f, 0, 0);
            poses.push_back(icp.registerFrame(test::seenFrom(scene, pose)).pose);
        }
        runs.push_back(poses);
    }
    for (std::size_t r = 1; r < runs.size(); ++r) {
        for (std::size_t f = 0; f < runs[0].size(); ++f) {
            CHECK(runs[r][f].matrix() == runs[0][f].matrix());
        }
    }
}

TEST_CASE("the pipeline reports frames it cannot register", "[pipeline]") {
    KissICP<Eigen::Vector3d> icp;
    const std::vector<Eigen::Vector3d> empty;
    const FrameResult r = icp.registerFrame(empty);
    CHECK(r.status == FrameStatus::kNoValidPoints);
    CHECK(r.pose.matrix() == Eigen::Matrix4d::Identity());
    const std::vector<Eigen::Vector3d> far = {{500.0, 0.0, 0.0}, {0.0, 0.0, std::nan("")}};
    const FrameResult r2 = icp.registerFrame(far);
    CHECK(r2.status == FrameStatus::kNoValidPoints);
    CHECK(r2.preprocess.out_of_range == 1);
    CHECK(r2.preprocess.non_finite == 1);
    CHECK(icp.map().empty());
    // A label array of the wrong size is an error naming both sizes.
    const std::vector<std::uint32_t> labels(3, 40);
    CHECK_THROWS_WITH(icp.registerFrame(far, labels), Catch::Contains("3 labels for 2 points"));
}
