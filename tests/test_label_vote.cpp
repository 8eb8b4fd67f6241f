// The label vote per voxel (label_vote.hpp): outvoted groups take the majority's label, real
// minorities and unlabeled points stay, and the result is a fixed point of the vote.
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "sage_icp/sage_icp.hpp"
#include "test_support.hpp"

using sage_icp::Label;
using sage_icp::LabelledCloud;
using sage_icp::LabelVoteSetting;
using sage_icp::SemanticKittiLabels;
using sage_icp::voteLabels;

namespace {

/// `n` points inside voxel (0, 0, 0) of edge 1 with the given labels, in order.
void addToVoxel(LabelledCloud &cloud, const std::vector<std::pair<Label, int>> &labels) {
    for (const auto &[label, n] : labels) {
        for (int i = 0; i < n; ++i) {
            const double t = (cloud.size() % 97 + 0.5) / 97.0;
            cloud.push_back(Eigen::Vector3d(t, 1.0 - t, 0.5 * t), label);
        }
    }
}

std::size_t vote(LabelledCloud &cloud, double min_share = 0.2, int threads = 1) {
    sage_icp::detail::LabelVoteScratch scratch;
    return voteLabels(cloud, SemanticKittiLabels(), LabelVoteSetting{1.0, min_share}, scratch,
                      threads);
}

/// A street-like cloud in a 40 m square: each 2 m cell holds one true class, and a share
/// `noise` of the points gets a random other class of the label set.
LabelledCloud noisyCloud(std::size_t n, double noise, std::uint64_t seed) {
    const std::vector<Label> classes{40, 48, 70, 72, 80, 81, 10, 18, 50, 51, 0};
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> xy(-20.0, 20.0), z(-2.0, 2.0), u(0.0, 1.0);
    LabelledCloud cloud;
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d p(xy(rng), xy(rng), z(rng));
        const auto cell =
            static_cast<std::size_t>(std::floor(p.x() / 2.0) * 31 + std::floor(p.y() / 2.0) + 1000);
        Label label = classes[cell % classes.size()];
        if (u(rng) < noise) label = classes[rng() % classes.size()];
        cloud.push_back(p, label);
    }
    return cloud;
}

}  // namespace

TEST_CASE("Label vote: a group below the share takes the first point of the majority's label",
          "[label_vote]") {
    LabelledCloud cloud;
    addToVoxel(cloud, {{10, 1}, {48, 3}, {40, 16}});  // car 1, sidewalk 3, road 16: road group 19
    REQUIRE(vote(cloud) == 1);
    CHECK(cloud.labels[0] == 48);  // the road group's first point is a sidewalk point
    for (std::size_t i = 1; i < cloud.size(); ++i) CHECK(cloud.labels[i] == (i < 4 ? 48 : 40));
}

TEST_CASE("Label vote: a group at or above the share keeps its labels", "[label_vote]") {
    LabelledCloud cloud;
    addToVoxel(cloud, {{40, 16}, {80, 4}});  // a pole at 4 / 20 = the share 0.2
    const LabelledCloud before = cloud;
    CHECK(vote(cloud) == 0);
    CHECK(cloud.labels == before.labels);
    addToVoxel(cloud, {{40, 1}});  // now 4 / 21 < 0.2
    CHECK(vote(cloud) == 4);
    for (const Label l : cloud.labels) CHECK(l == 40);
}

TEST_CASE("Label vote: a lane marking votes with the road it is painted on", "[label_vote]") {
    LabelledCloud cloud;
    addToVoxel(cloud, {{40, 30}, {60, 2}});  // a stripe on the road: kept
    const LabelledCloud before = cloud;
    CHECK(vote(cloud) == 0);
    CHECK(cloud.labels == before.labels);
    LabelledCloud wall;
    addToVoxel(wall, {{50, 30}, {60, 2}});  // "lane marking" on a building: outvoted
    CHECK(vote(wall) == 2);
    for (const Label l : wall.labels) CHECK(l == 50);
    // Without vote groups the vote goes by the groups, and the stripe (object) is outvoted.
    struct TableIGroups {  // what voteLabels asks of a label policy that declares none
        SemanticKittiLabels labels;
        int group(Label l) const { return labels.group(l); }
        int numGroups() const { return labels.numGroups(); }
    };
    static_assert(sage_icp::kDeclaresVoteGroups<SemanticKittiLabels>);
    static_assert(!sage_icp::kDeclaresVoteGroups<TableIGroups>);
    LabelledCloud plain = before;
    sage_icp::detail::LabelVoteScratch scratch;
    CHECK(voteLabels(plain, TableIGroups(), LabelVoteSetting{1.0, 0.2}, scratch) == 2);
}

TEST_CASE("Label vote: unlabeled points neither vote nor change", "[label_vote]") {
    LabelledCloud cloud;
    addToVoxel(cloud, {{0, 50}, {10, 1}, {40, 2}});
    const LabelledCloud before = cloud;
    CHECK(vote(cloud) == 0);  // the car is a third of the labelled points
    CHECK(cloud.labels == before.labels);
    addToVoxel(cloud, {{40, 3}});  // 1 of 6 labelled points
    CHECK(vote(cloud) == 1);
    for (std::size_t i = 0; i < 50; ++i) CHECK(cloud.labels[i] == 0);
    CHECK(cloud.labels[50] == 40);
}

TEST_CASE("Label vote: off by default, with voxel size 0", "[label_vote]") {
    LabelledCloud cloud;
    addToVoxel(cloud, {{40, 30}, {10, 1}});
    sage_icp::detail::LabelVoteScratch scratch;
    CHECK(voteLabels(cloud, SemanticKittiLabels(), LabelVoteSetting(), scratch) == 0);
    CHECK(cloud.labels.back() == 10);
}

TEST_CASE(
    "Label vote: every group left holds the share, a second vote changes nothing, and the "
    "thread count does not matter",
    "[label_vote]") {
    const SemanticKittiLabels labels;
    for (const double min_share : {0.1, 0.2, 0.34}) {
        for (std::uint64_t seed = 1; seed <= 3; ++seed) {
            CAPTURE(min_share, seed);
            const LabelledCloud in = noisyCloud(30000, 0.2, seed);
            LabelledCloud once = in;
            const std::size_t changed = vote(once, min_share);
            CHECK(changed > 0);
            std::size_t differ = 0;
            for (std::size_t i = 0; i < in.size(); ++i) differ += in.labels[i] != once.labels[i];
            CHECK(differ == changed);
            // Per voxel: the labelled count is unchanged and every group holds the share.
            std::map<std::array<int, 3>, std::map<int, int>> groups_before, groups_after;
            for (std::size_t i = 0; i < in.size(); ++i) {
                const sage_icp::Voxel v = sage_icp::toVoxel(in.points[i], 1.0);
                const std::array<int, 3> key{v.x(), v.y(), v.z()};
                if (in.labels[i] != 0) ++groups_before[key][labels.group(in.labels[i])];
                if (once.labels[i] != 0) ++groups_after[key][labels.group(once.labels[i])];
                CHECK((in.labels[i] == 0) == (once.labels[i] == 0));
            }
            for (const auto &[key, groups] : groups_after) {
                int total = 0, total_before = 0;
                for (const auto &[g, count] : groups) total += count;
                for (const auto &[g, count] : groups_before.at(key)) total_before += count;
                CHECK(total == total_before);
                for (const auto &[g, count] : groups) CHECK(count >= min_share * total);
            }
            LabelledCloud twice = once;
            CHECK(vote(twice, min_share) == 0);
            CHECK(twice.labels == once.labels);
            for (const int threads : {2, 3}) {
                LabelledCloud parallel = in;
                CHECK(vote(parallel, min_share, threads) == changed);
                CHECK(parallel.labels == once.labels);
            }
        }
    }
}

TEST_CASE("Label vote: a sparse cloud (hash-map tallies) votes as a dense one", "[label_vote]") {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        CAPTURE(seed);
        LabelledCloud dense = noisyCloud(20000, 0.2, seed);
        // Two lone points 5 km out make the voxel box far larger than the cloud: the tallies go
        // through the hash map instead of the dense array. Alone in their voxels, they stay.
        LabelledCloud sparse = dense;
        sparse.push_back(Eigen::Vector3d(5000.0, 0.0, 0.0), 80);
        sparse.push_back(Eigen::Vector3d(-5000.0, 0.0, 0.0), 10);
        const std::size_t changed = vote(dense);
        CHECK(vote(sparse, 0.2, 2) == changed);
        sparse.labels.resize(dense.size());
        CHECK(sparse.labels == dense.labels);
    }
}

TEST_CASE("Label vote: invalid settings are refused naming the header and field", "[label_vote]") {
    const auto refused = [](LabelVoteSetting s, const std::string &field) {
        try {
            s.validate();
        } catch (const std::invalid_argument &e) {
            const std::string what = e.what();
            return what.find("label_vote.hpp") != std::string::npos &&
                   what.find(field) != std::string::npos;
        }
        return false;
    };
    CHECK(refused({-1.0, 0.2}, "voxel_size"));
    CHECK(refused({1.0, 0.0}, "min_share"));
    CHECK(refused({1.0, 1.5}, "min_share"));
    CHECK_NOTHROW(LabelVoteSetting{1.0, 1.0}.validate());
}

TEST_CASE("Label vote: on in sage, off in sage-paper, counted in label_voted", "[label_vote]") {
    using Point = sage_icp::test::LabelledPoint;
    auto scene = sage_icp::test::syntheticScene(3, 25);
    // Every 25th point within the label range says "car": mostly alone in its voxel, outvoted.
    std::size_t cars = 0;
    for (std::size_t i = 0; i < scene.size(); i += 25) {
        if (std::hypot(double{scene[i].x}, double{scene[i].y}, double{scene[i].z}) > 45.0) continue;
        scene[i].label = 10;
        ++cars;
    }
    REQUIRE(cars > 100);
    const auto config = [](const char *name) {
        return sage_icp::presetConfig<sage_icp::SageICP<Point>>(name, {});
    };
    CHECK(config("sage").pipeline.label_vote.enabled());
    CHECK_FALSE(config("sage-paper").pipeline.label_vote.enabled());
    sage_icp::SageICP<Point> sage(config("sage")), paper(config("sage-paper"));
    const auto voted = sage.registerFrame(scene).preprocess.label_voted;
    CHECK(voted > cars / 2);
    CHECK(paper.registerFrame(scene).preprocess.label_voted == 0);
}
