// The residual seam (correspondence.hpp) and its point-to-plane sibling (PointToPlane): the
// plane factor's normal equations against finite differences, the per-voxel normal, exact
// registration on a scene made of planes where point-to-point is not exact, and the pipelines
// that use it.
#include <catch2/catch.hpp>
#include <random>

#include "sage_icp/kiss_icp.hpp"
#include "sage_icp/policies/point_to_plane.hpp"
#include "sage_icp/presets.hpp"
#include "synthetic_scene.hpp"

using namespace sage_icp;
using test::uniform;

namespace {

Eigen::Vector3d randomUnit(std::mt19937_64 &rng) {
    Eigen::Vector3d d;
    do {
        d = Eigen::Vector3d(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    } while (d.squaredNorm() > 1.0 || d.squaredNorm() < 1e-6);
    return d.normalized();
}

/// A rotated box room: six walls, every degree of freedom constrained. Each call samples new
/// random points on the same walls, `margin` [m] away from their edges (the map's voxels within
/// a voxel diagonal of an edge hold two walls: not flat).
LabelledCloud planeRoom(std::mt19937_64 &rng, int points_per_wall, double margin) {
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    const Eigen::Vector3d half(14.3, 9.7, 4.1);
    const Eigen::Vector3d inner = half - Eigen::Vector3d::Constant(margin);
    LabelledCloud room;
    for (int axis = 0; axis < 3; ++axis) {
        for (const double side : {-1.0, 1.0}) {
            for (int i = 0; i < points_per_wall; ++i) {
                Eigen::Vector3d p(uniform(rng, -inner.x(), inner.x()),
                                  uniform(rng, -inner.y(), inner.y()),
                                  uniform(rng, -inner.z(), inner.z()));
                p[axis] = side * half[axis];
                room.push_back(R * p, axis == 2 && side < 0 ? 40 : 50);
            }
        }
    }
    return room;
}

}  // namespace

TEST_CASE("point-to-plane normal equations match finite differences of the residual",
          "[registration][point-to-plane][property]") {
    std::mt19937_64 rng(3);
    for (int k = 0; k < 50; ++k) {
        const Eigen::Vector3d p(uniform(rng, -20, 20), uniform(rng, -20, 20), uniform(rng, -3, 3));
        const Eigen::Vector3d q =
            p + Eigen::Vector3d(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
        const Eigen::Vector3d n = randomUnit(rng);
        const double w = uniform(rng, 0.1, 2.0);
        const auto residual = [&](const Vector6d &dx) { return n.dot(se3Exp(dx) * p - q); };
        Vector6d J;
        const double h = 1e-6;
        for (int j = 0; j < 6; ++j) {
            Vector6d e = Vector6d::Zero();
            e[j] = h;
            J[j] = (residual(e) - residual(-e)) / (2 * h);
        }
        detail::NormalEquations ne;
        ne.addPlane(p, n, residual(Vector6d::Zero()), w);
        const Eigen::Matrix<double, 6, 6> expected = w * J * J.transpose();
        CHECK((ne.hessian() - expected).norm() < 1e-6 * (1.0 + expected.norm()));
        CHECK((ne.JTr - w * residual(Vector6d::Zero()) * J).norm() < 1e-6 * (1.0 + J.norm()));
        CHECK(ne.count == 1);
    }
}

TEST_CASE("PointToPlane's normal is the map voxel's plane, and zero where the voxel is not flat",
          "[point-to-plane]") {
    std::mt19937_64 rng(5);
    LabelledCloud cloud;
    const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.2, 1.0).normalized();
    const Eigen::Vector3d centre(0.5, 0.5, 0.5);
    const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
    for (int i = 0; i < 20; ++i) {  // a flat patch inside voxel (0, 0, 0), road
        cloud.push_back(centre + uniform(rng, -0.4, 0.4) * u + uniform(rng, -0.4, 0.4) * v, 40);
    }
    for (int i = 0; i < 20; ++i) {  // a scattered blob inside voxel (3, 0, 0), vegetation
        cloud.push_back(Eigen::Vector3d(3.5, 0.5, 0.5) + 0.4 * randomUnit(rng), 70);
    }
    VoxelHashMap::Setting setting;
    setting.spacing = 0.01;
    VoxelHashMap map(setting, 1.0, 100.0);
    map.update(cloud, Eigen::Vector3d::Zero(), IgnoreLabels{});

    const PointToPlane<NearestNeighbor> plane;
    const Eigen::Vector3d on_patch = cloud.points[3];
    const Eigen::Vector3d normal = plane.normalAt(map, on_patch);
    CHECK(std::abs(std::abs(normal.dot(n)) - 1.0) < 1e-9);
    CHECK(plane.normalAt(map, cloud.points[25]) == Eigen::Vector3d::Zero());
    CHECK(plane.normalAt(map, Eigen::Vector3d(-5, -5, -5)) == Eigen::Vector3d::Zero());

    // find(): the base policy's point, with the normal attached.
    Correspondence c;
    REQUIRE(plane.find(map, on_patch + 0.05 * n, 40, 1.0, c));
    CHECK(c.point == on_patch);
    CHECK(c.isPlane());
    // Restricted to classes: a vegetation source point stays point-to-point, a road one does not.
    PointToPlane<NearestNeighbor>::Setting road;
    road.classes = {40};
    const PointToPlane<NearestNeighbor> ground(road);
    Correspondence a, b;
    REQUIRE(ground.find(map, on_patch, 70, 1.0, a));
    CHECK_FALSE(a.isPlane());
    REQUIRE(ground.find(map, on_patch, 40, 1.0, b));
    CHECK(b.normal == normal);
    // Too few points of the classes: no plane.
    road.classes = {40};
    road.min_points = 21;
    CHECK(PointToPlane<NearestNeighbor>(road).normalAt(map, on_patch) == Eigen::Vector3d::Zero());
}

TEST_CASE("PointToPlane refuses invalid settings, naming them", "[point-to-plane][settings]") {
    PointToPlane<NearestNeighbor>::Setting s;
    s.min_points = 2;
    CHECK_THROWS_WITH(PointToPlane<NearestNeighbor>(s),
                      Catch::Contains("point_to_plane.hpp") && Catch::Contains("min_points"));
    s = {};
    s.max_flatness = 0.0;
    CHECK_THROWS_WITH(PointToPlane<NearestNeighbor>(s), Catch::Contains("max_flatness"));
    s.max_flatness = 1.5;
    CHECK_THROWS_WITH(PointToPlane<NearestNeighbor>(s), Catch::Contains("max_flatness"));
}

TEST_CASE("on a scene of planes, point-to-plane registers new samples exactly",
          "[registration][point-to-plane][property]") {
    // Map and source are different random samples of the same planes: every source point lies on
    // its map plane at the true pose, so point-to-plane's optimum is exact, while point-to-point's
    // is offset by the sampling (its residuals cannot all vanish).
    std::mt19937_64 rng(17);
    const LabelledCloud map_points = planeRoom(rng, 6000, 0.0);
    VoxelHashMap map(VoxelHashMap::Setting{}, 1.0, 100.0);
    map.update(map_points, Eigen::Vector3d::Zero(), IgnoreLabels{});
    for (int k = 0; k < 4; ++k) {
        Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
        truth.translation() = 0.5 * randomUnit(rng);
        truth.linear() =
            Eigen::AngleAxisd(uniform(rng, -0.04, 0.04), randomUnit(rng)).toRotationMatrix();
        LabelledCloud source = planeRoom(rng, 500, 2.5);
        for (auto &p : source.points) p = truth.inverse() * p;
        RegistrationSetting setting;
        setting.convergence = 1e-10;
        const auto error = [&](const auto &association) {
            const RegistrationResult r = alignPointsToMap(
                source, map, association, Eigen::Isometry3d::Identity(), 3.0, 1.0, setting, 2);
            const Eigen::Isometry3d e = truth.inverse() * r.pose;
            return e.translation().norm() + rotationAngle(e);
        };
        const double plane = error(PointToPlane<NearestNeighbor>{});
        const double point = error(NearestNeighbor{});
        INFO("motion " << k << ": point-to-plane " << plane << ", point-to-point " << point);
        CHECK(plane < 1e-8);
        CHECK(point > 100 * plane);
    }
}

TEST_CASE("kiss-p2pl and sage-ground-plane recover known motions through the pipeline",
          "[pipeline][point-to-plane]") {
    const auto scene = test::syntheticScene(42, 12);
    Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
    truth.translation() = Eigen::Vector3d(0.8, -0.3, 0.05);
    truth.linear() = Eigen::AngleAxisd(0.04, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    PresetOptions options;
    options.max_range = 60.0;
    const auto run = [&](auto icp, const std::string &name) {
        icp.registerFrame(scene);
        const FrameResult r = icp.registerFrame(test::seenFrom(scene, truth));
        const Eigen::Isometry3d error = truth.inverse() * r.pose;
        INFO(name << ": " << error.translation().transpose());
        CHECK(r.status == FrameStatus::kOk);
        CHECK(error.translation().norm() < 5e-3);
        CHECK(rotationAngle(error) * 180.0 / M_PI < 0.02);
    };
    using P = test::LabelledPoint;
    run(KissP2Pl<P>(presetConfig<KissP2Pl<P>>("kiss-p2pl", options)), "kiss-p2pl");
    // The residual under test, without sage's same-beam penalty. On one synthetic pair, whose map
    // is a single scan, the penalty moves the estimate by about 7 mm (2.6 mm off the truth without
    // it, 5.2 mm with it): it takes away the nearest candidates of many points, which a map of
    // one scan cannot replace. Its effect on odometry is measured on sequences (bench/RESULTS.md,
    // "Issue 14: the same-beam penalty in sage").
    auto ground_plane = presetConfig<SageGroundPlane<P>>("sage-ground-plane", options);
    CHECK(ground_plane.association.association.same_beam.factor == kSameBeamFactor);
    ground_plane.association.association.same_beam.factor = 1.0;
    run(SageGroundPlane<P>(ground_plane), "sage-ground-plane");
}
