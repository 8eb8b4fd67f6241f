// Semantic subsampling (ClassWiseVoxelDownsample): one grid per label group with its own size,
// the first-point rule inside each group, and small objects that survive it.
#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "sage_icp/detail/first_point_per_voxel.hpp"
#include "sage_icp/detail/stable_scatter.hpp"
#include "sage_icp/io/kitti.hpp"
#include "sage_icp/sage_icp.hpp"
#include "test_support.hpp"

using sage_icp::ClassWiseVoxelDownsample;
using sage_icp::downsampled;
using sage_icp::LabelledCloud;
using sage_icp::SemanticKittiLabels;
using sage_icp::UniformVoxelDownsample;
using sage_icp::Voxel;

namespace {

double uniform01(std::mt19937_64 &rng) {
    return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

/// A random cloud of the given labels in a 20 m cube.
LabelledCloud randomCloud(std::size_t n,
                          const std::vector<sage_icp::Label> &labels,
                          std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    LabelledCloud c;
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d p(20 * uniform01(rng) - 10, 20 * uniform01(rng) - 10,
                                4 * uniform01(rng) - 2);
        c.push_back(p, labels[rng() % labels.size()]);
    }
    return c;
}

}  // namespace

TEST_CASE("ClassWiseVoxelDownsample: one point per voxel of each group's own size",
          "[downsample]") {
    const SemanticKittiLabels labels;
    const LabelledCloud in = randomCloud(20000, {40, 70, 80, 10, 50, 0}, 1);
    ClassWiseVoxelDownsample ds;  // Table I KITTI sizes
    const std::vector<double> sizes = ds.setting().voxel_sizes;
    for (double scale : {0.5, 1.5}) {
        const LabelledCloud out = downsampled(ds, in, scale, 1.0, labels);
        // Expected: the first point of every (group, voxel) in input order.
        std::map<std::pair<int, std::array<int, 3>>, std::size_t> first;
        for (std::size_t i = 0; i < in.size(); ++i) {
            const int g = labels.group(in.labels[i]);
            const Voxel v = sage_icp::toVoxel(in.points[i], scale * sizes[g]);
            first.insert({{g, {v.x(), v.y(), v.z()}}, i});
        }
        REQUIRE(out.size() == first.size());
        std::set<std::size_t> expected;
        for (const auto &kv : first) expected.insert(kv.second);
        std::map<std::array<double, 3>, std::size_t> index_of;
        for (std::size_t i = 0; i < in.size(); ++i) {
            index_of[{in.points[i].x(), in.points[i].y(), in.points[i].z()}] = i;
        }
        std::set<std::size_t> got;
        for (std::size_t k = 0; k < out.size(); ++k) {
            const std::size_t i =
                index_of.at({out.points[k].x(), out.points[k].y(), out.points[k].z()});
            CHECK(in.labels[i] == out.labels[k]);
            got.insert(i);
        }
        CHECK(got == expected);
        // Output is grouped in group order.
        for (std::size_t k = 1; k < out.size(); ++k) {
            REQUIRE(labels.group(out.labels[k - 1]) <= labels.group(out.labels[k]));
        }
    }
}

TEST_CASE("ClassWiseVoxelDownsample: a single group at v equals UniformVoxelDownsample",
          "[downsample]") {
    const sage_icp::IgnoreLabels ignore;
    const LabelledCloud in = randomCloud(5000, {0}, 2);
    ClassWiseVoxelDownsample::Setting s;
    s.voxel_sizes = {};
    ClassWiseVoxelDownsample classwise(s);
    UniformVoxelDownsample uniform;
    for (double scale : {0.5, 1.5}) {
        const LabelledCloud a = downsampled(classwise, in, scale, 0.8, ignore);
        const LabelledCloud b = downsampled(uniform, in, scale, 0.8, ignore);
        CHECK(a.points == b.points);
        CHECK(a.labels == b.labels);
    }
}

TEST_CASE("ClassWiseVoxelDownsample: a pole inside building voxels survives", "[downsample]") {
    // A wall (building) scanned before a thin pole standing 0.3 m behind its plane: on one uniform
    // grid every pole voxel already holds a wall point, on the class-wise grid it does not.
    LabelledCloud in;
    for (double y = -3.0; y <= 3.0; y += 0.05) {
        for (double z = 0.0; z <= 4.0; z += 0.05) in.push_back({10.0, y, z}, 50);
    }
    for (double z = 0.0; z <= 4.0; z += 0.05) in.push_back({10.3, 0.1, z}, 80);
    const SemanticKittiLabels labels;
    const auto poles = [](const LabelledCloud &c) {
        return std::count(c.labels.begin(), c.labels.end(), sage_icp::Label{80});
    };
    const LabelledCloud uniform_frame = downsampled(UniformVoxelDownsample(), in, 0.5, 1.0, labels);
    const LabelledCloud uniform_source =
        downsampled(UniformVoxelDownsample(), uniform_frame, 1.5, 1.0, labels);
    ClassWiseVoxelDownsample classwise;
    const LabelledCloud frame = downsampled(classwise, in, 0.5, 1.0, labels);
    const LabelledCloud source = downsampled(classwise, frame, 1.5, 1.0, labels);
    CHECK(poles(uniform_source) == 0);
    CHECK(poles(source) >= 1);
    // Object voxels are 1.5 * 0.8 m: a 4 m pole keeps one point per 1.2 m cell it crosses.
    CHECK(poles(source) == 4);
}

TEST_CASE("Downsampling reuses its scratch without changing a result", "[downsample]") {
    // The policies keep their scratch and output memory between calls: a long-lived policy must
    // give exactly what a new one gives, call after call, whatever the input sizes.
    const SemanticKittiLabels labels;
    const std::vector<sage_icp::Label> classes = {0, 40, 50, 70, 80, 81, 10};
    ClassWiseVoxelDownsample classwise;
    UniformVoxelDownsample uniform;
    LabelledCloud out_c, out_u;
    for (const std::size_t n : {5000u, 5000u, 120u, 70000u, 4999u, 0u, 65537u, 5000u}) {
        const LabelledCloud in = randomCloud(n, classes, n + 7);
        for (const double scale : {0.5, 1.5}) {
            classwise.apply(in, scale, 1.0, labels, out_c);
            uniform.apply(in, scale, 1.0, labels, out_u);
            const LabelledCloud fresh_c =
                downsampled(ClassWiseVoxelDownsample(), in, scale, 1.0, labels);
            const LabelledCloud fresh_u =
                downsampled(UniformVoxelDownsample(), in, scale, 1.0, labels);
            INFO("n = " << n << ", scale " << scale);
            CHECK(out_c.points == fresh_c.points);
            CHECK(out_c.labels == fresh_c.labels);
            CHECK(out_u.points == fresh_u.points);
            CHECK(out_u.labels == fresh_u.labels);
        }
    }
}

namespace {

/// The rule written out plainly: the first input point of every voxel (std::map over voxels), the
/// kept points in input order.
LabelledCloud firstPointsInInputOrder(const LabelledCloud &in, double voxel_size) {
    std::map<std::array<int, 3>, std::size_t> first;
    for (std::size_t i = 0; i < in.size(); ++i) {
        const Voxel v = sage_icp::toVoxel(in.points[i], voxel_size);
        first.insert({{v.x(), v.y(), v.z()}, i});
    }
    std::vector<std::size_t> kept;
    for (const auto &kv : first) kept.push_back(kv.second);
    std::sort(kept.begin(), kept.end());
    LabelledCloud out;
    for (const std::size_t i : kept) out.push_back(in.points[i], in.labels[i]);
    return out;
}

/// `out` (points of `in`, each once) re-ordered by their position in `in`.
LabelledCloud inInputOrder(const LabelledCloud &in, const LabelledCloud &out) {
    std::map<std::array<double, 3>, std::size_t> index_of;
    for (std::size_t i = 0; i < in.size(); ++i) {
        index_of.insert({{in.points[i].x(), in.points[i].y(), in.points[i].z()}, i});
    }
    std::vector<std::pair<std::size_t, std::size_t>> order;  // (input index, output index)
    for (std::size_t k = 0; k < out.size(); ++k) {
        const auto &p = out.points[k];
        order.push_back({index_of.at({p.x(), p.y(), p.z()}), k});
    }
    std::sort(order.begin(), order.end());
    LabelledCloud sorted;
    for (const auto &[i, k] : order) sorted.push_back(out.points[k], out.labels[k]);
    return sorted;
}

}  // namespace

TEST_CASE("Downsampling keeps the first input point of each voxel, the same for any threads",
          "[downsample]") {
    // Small clouds with few voxels, dense ones (many points per voxel) and wide ones (many
    // voxels, several blocks), ring-ordered ones (runs of a voxel, dropped early) and shuffled
    // ones; 1, 2 and 4 threads; labels carried along.
    sage_icp::detail::FirstPointScratch scratch;
    std::size_t checked = 0;
    for (std::uint32_t seed = 1; seed <= 120; ++seed) {
        std::mt19937_64 rng(seed);
        const std::size_t n = seed <= 60 ? 1 + rng() % 64 : 1 + rng() % 40000;
        const double extent = seed % 3 == 0 ? 2.0 : seed % 3 == 1 ? 20.0 : 400.0;
        const auto u = [&] { return extent * (2.0 * uniform01(rng) - 1.0); };
        LabelledCloud in;
        for (std::size_t i = 0; i < n; ++i) {
            const double x = u(), y = u(), z = 0.1 * u();
            in.push_back(Eigen::Vector3d(x, y, z), sage_icp::Label(rng() % 7));
        }
        if (seed % 2 == 0) {  // ring-like: sorted by azimuth, so neighbours share voxels
            std::vector<std::size_t> order(n);
            std::iota(order.begin(), order.end(), std::size_t{0});
            std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
                return std::atan2(in.points[a].y(), in.points[a].x()) <
                       std::atan2(in.points[b].y(), in.points[b].x());
            });
            LabelledCloud sorted;
            for (const std::size_t i : order) sorted.push_back(in.points[i], in.labels[i]);
            in = sorted;
        }
        const double voxel_size = 0.25 + 0.25 * (seed % 6);
        const LabelledCloud expected = firstPointsInInputOrder(in, voxel_size);
        LabelledCloud one;
        for (const int threads : {1, 2, 4}) {
            LabelledCloud out;
            sage_icp::detail::firstPointPerVoxel(in, nullptr, in.size(), voxel_size, scratch, out,
                                                 threads);
            INFO("seed " << seed << ", n " << n << ", threads " << threads);
            if (threads == 1) {
                const LabelledCloud sorted = inInputOrder(in, out);
                REQUIRE(sorted.points == expected.points);
                REQUIRE(sorted.labels == expected.labels);  // each point keeps its label
                one = out;
            }
            REQUIRE(out.points == one.points);  // same points in the same order
            REQUIRE(out.labels == one.labels);
            ++checked;
        }
    }
    CHECK(checked == 360);
    // An index list selects the points (as ClassWiseVoxelDownsample's groups do).
    const LabelledCloud in = randomCloud(30000, {0, 40}, 9);
    std::vector<std::uint32_t> odd;
    LabelledCloud odd_cloud;
    for (std::uint32_t i = 1; i < in.size(); i += 2) {
        odd.push_back(i);
        odd_cloud.push_back(in.points[i], in.labels[i]);
    }
    for (const int threads : {1, 2, 4}) {
        LabelledCloud out;
        sage_icp::detail::firstPointPerVoxel(in, odd.data(), odd.size(), 0.5, scratch, out,
                                             threads);
        CHECK(inInputOrder(in, out).points == firstPointsInInputOrder(odd_cloud, 0.5).points);
    }
    // Real scans: KITTI frames at the pipeline's 0.5 and 1.5 m.
    if (sage_icp::test::haveData("kitti/sequences/00/velodyne/000000.bin")) {
        const auto dir = sage_icp::test::dataDir() / "kitti/sequences/00/velodyne";
        for (int f = 0; f < 11; f += 5) {
            char name[16];
            std::snprintf(name, sizeof(name), "%06d.bin", f);
            LabelledCloud in;
            for (const auto &p : sage_icp::io::readKittiScan(dir / name)) {
                in.push_back(Eigen::Vector3d(p.x, p.y, p.z), 0);
            }
            for (const double voxel_size : {0.5, 1.5}) {
                for (const int threads : {1, 2}) {
                    LabelledCloud out;
                    sage_icp::detail::firstPointPerVoxel(in, nullptr, in.size(), voxel_size,
                                                         scratch, out, threads);
                    CHECK(inInputOrder(in, out).points ==
                          firstPointsInInputOrder(in, voxel_size).points);
                }
            }
        }
    }
}

TEST_CASE("The parallel counting sort places items as a stable sort does, for any threads",
          "[downsample]") {
    // Few buckets and many (the radix sort's 2048), one chunk and many, empty buckets; the
    // positions against std::stable_sort's, and the bucket starts against the counts.
    std::vector<std::uint32_t> starts, counts;
    for (std::uint32_t seed = 1; seed <= 40; ++seed) {
        std::mt19937_64 rng(seed);
        const std::size_t n = seed % 4 == 0 ? rng() % 8 : 1 + rng() % 60000;
        const std::size_t buckets = seed % 2 == 0 ? 1 + rng() % 7 : 2048;
        std::vector<std::uint32_t> bucket(n);
        for (auto &b : bucket) b = static_cast<std::uint32_t>(rng() % buckets);
        std::vector<std::uint32_t> expected(n);
        std::iota(expected.begin(), expected.end(), 0u);
        std::stable_sort(expected.begin(), expected.end(),
                         [&](std::uint32_t a, std::uint32_t b) { return bucket[a] < bucket[b]; });
        for (const int threads : {1, 2, 4}) {
            for (const std::size_t min_parallel : {std::size_t{1}, std::size_t{16384}}) {
                INFO("seed " << seed << ", n " << n << ", threads " << threads << ", min_parallel "
                             << min_parallel);
                std::vector<std::uint32_t> sorted(n, ~0u);
                sage_icp::detail::stableScatter(
                    n, buckets, [&](std::size_t i) { return bucket[i]; },
                    [&](std::size_t i, std::uint32_t at) {
                        sorted[at] = static_cast<std::uint32_t>(i);
                    },
                    starts, counts, threads, min_parallel);
                REQUIRE(sorted == expected);
                REQUIRE(starts.size() == buckets + 1);
                for (std::size_t b = 0; b < buckets; ++b) {
                    const auto in_b = std::count(bucket.begin(), bucket.end(), b);
                    REQUIRE(starts[b + 1] - starts[b] == static_cast<std::uint32_t>(in_b));
                }
                REQUIRE(starts[buckets] == n);
            }
        }
    }
}

TEST_CASE("Downsampling never merges voxels beyond the packable range", "[downsample]") {
    // Cells more than 2^20 voxels from the origin take the exact path: two points one voxel apart
    // stay two voxels, two in one voxel become one, wherever they are and mixed with near points.
    const double v = 1.0;
    LabelledCloud in;
    for (const double far : {0.0, 2e6, -3e9, 1e15, 1e300}) {
        in.push_back({far + 0.25, 1.0, 0.0}, 1);
        in.push_back({far + 0.5, 1.0, 0.0}, 2);  // the previous point's voxel
        in.push_back({0.5, far, 0.0}, 3);
        in.push_back({0.5, far, 1.5}, 4);  // one voxel up in z
        in.push_back({1.0, 2.0, 3.0}, 5);  // a near point between them
    }
    {
        sage_icp::detail::FirstPointScratch scratch;
        LabelledCloud out;
        sage_icp::detail::firstPointPerVoxel(in, nullptr, in.size(), v, scratch, out, 1);
        // Per far value: one of the two same-voxel points, the two z-neighbours; the near point
        // (1, 2, 3) once in all.
        std::map<std::array<double, 3>, int> expected_voxels;
        for (std::size_t i = 0; i < in.size(); ++i) {
            const auto &p = in.points[i];
            expected_voxels.insert(
                {{std::floor(p.x() / v), std::floor(p.y() / v), std::floor(p.z() / v)}, 0});
        }
        CHECK(out.size() == expected_voxels.size());
        std::set<std::array<double, 3>> seen;
        for (const auto &p : out.points) {
            CHECK(seen.insert({std::floor(p.x() / v), std::floor(p.y() / v), std::floor(p.z() / v)})
                      .second);
        }
    }
    LabelledCloud bad = in;
    bad.push_back({std::nan(""), 0.0, 0.0}, 0);
    sage_icp::detail::FirstPointScratch scratch;
    LabelledCloud out;
    CHECK_THROWS_AS(
        sage_icp::detail::firstPointPerVoxel(bad, nullptr, bad.size(), v, scratch, out, 1),
        std::invalid_argument);
}

TEST_CASE("ClassWiseVoxelDownsample: bad voxel sizes are refused", "[downsample]") {
    ClassWiseVoxelDownsample::Setting s;
    s.voxel_sizes = {0.6, 0.0, 0.8, 0.6, 1.0, 1.0};
    CHECK_THROWS_WITH(ClassWiseVoxelDownsample(s), Catch::Contains("group 1"));
    s.voxel_sizes = {0.6, 0.9};
    ClassWiseVoxelDownsample two(s);
    const LabelledCloud in = randomCloud(10, {40}, 4);
    CHECK_THROWS_WITH(downsampled(two, in, 0.5, 1.0, SemanticKittiLabels()),
                      Catch::Contains("2 voxel sizes for a label policy with 6 groups"));
}

#ifdef SAGE_ICP_HAVE_SIMULATOR
#include "sage_icp_sim/simulator.hpp"

namespace {

/// Instances of `classes` in `cloud` (Euclidean clusters), and which of them keep at least one
/// point after the pipeline's two downsampling passes (0.5 and 1.5 scale, v = 1 m).
struct Survival {
    std::size_t instances = 0, lost_uniform = 0, lost_classwise = 0, lost_by_both = 0;
};

template <class Downsample>
LabelledCloud twoPasses(Downsample ds, const LabelledCloud &cloud) {
    const SemanticKittiLabels labels;
    return downsampled(ds, downsampled(ds, cloud, 0.5, 1.0, labels), 1.5, 1.0, labels);
}

void survival(const LabelledCloud &cloud,
              const std::set<sage_icp::Label> &classes,
              double tolerance,
              Survival &out) {
    std::vector<Eigen::Vector3d> points;
    for (std::size_t k = 0; k < cloud.size(); ++k) {
        if (classes.count(cloud.labels[k])) points.push_back(cloud.points[k]);
    }
    const auto clusters = sage_icp::detail::euclideanClusters(points, tolerance);
    std::map<std::array<double, 3>, std::uint32_t> instance_of;
    for (std::size_t k = 0; k < points.size(); ++k) {
        instance_of[{points[k].x(), points[k].y(), points[k].z()}] = clusters.id[k];
    }
    const auto kept = [&](const LabelledCloud &source) {
        std::set<std::uint32_t> ids;
        for (const auto &p : source.points) {
            const auto it = instance_of.find({p.x(), p.y(), p.z()});
            if (it != instance_of.end()) ids.insert(it->second);
        }
        return ids;
    };
    const auto u = kept(twoPasses(UniformVoxelDownsample(), cloud));
    const auto c = kept(twoPasses(ClassWiseVoxelDownsample(), cloud));
    for (std::uint32_t id = 0; id < clusters.count(); ++id) {
        ++out.instances;
        out.lost_uniform += u.count(id) == 0;
        out.lost_classwise += c.count(id) == 0;
        out.lost_by_both += u.count(id) == 0 && c.count(id) == 0;
    }
}

}  // namespace

TEST_CASE("ClassWiseVoxelDownsample keeps the pole and sign instances uniform 1.5 m loses",
          "[downsample][simulator]") {
    namespace sim = sage_icp::sim;
    const SemanticKittiLabels labels;
    const sim::Trajectory trajectory = sim::generateTrajectory(sim::Preset::kUrban, 1000.0, 11);
    const sim::World world(sim::WorldConfig::ideal(sim::Preset::kUrban, 11), trajectory);
    // The error-free sensor these figures were measured on.
    const sim::Simulator simulator(world, sim::SensorConfig::ideal());
    // A pole and the sign it carries are one instance (clusters of pole and sign points, 1 m).
    Survival poles, trunks, markings;
    for (std::size_t i = 0; i < 400; i += 25) {
        const sim::Scan scan = simulator.scanFrame(trajectory, i);
        LabelledCloud cloud;
        for (std::size_t k = 0; k < scan.size(); ++k) {
            const Eigen::Vector3d p(scan.points[k].x, scan.points[k].y, scan.points[k].z);
            const auto l = labels.classify(scan.labels[k], p.norm());
            if (l != sage_icp::kDropPoint) cloud.push_back(p, l);
        }
        survival(cloud, {80, 81}, 1.0, poles);
        survival(cloud, {71}, 0.5, trunks);
        survival(cloud, {60}, 0.5, markings);
    }
    for (const auto &[name, s] : {std::pair{"pole/sign", poles}, std::pair{"trunk", trunks},
                                  std::pair{"lane-marking", markings}}) {
        WARN(name << " instances: " << s.instances << ", lost by uniform 1.5 m: " << s.lost_uniform
                  << ", by class-wise: " << s.lost_classwise << " (" << s.lost_by_both
                  << " by both)");
    }
    REQUIRE(poles.instances > 50);
    REQUIRE(poles.lost_uniform > 0);  // the comparison means something on this scene
    CHECK(poles.lost_by_both == 0);
    CHECK(trunks.lost_classwise < trunks.lost_uniform);
    CHECK(markings.lost_classwise < markings.lost_uniform / 4);
}
#endif
