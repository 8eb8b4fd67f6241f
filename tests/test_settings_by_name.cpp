// Settings by name (settings.hpp) for the keys that take a name or a list: each sets its Config
// field, reads back with getSetting, and refuses a bad name, a bad list element or a value of
// another kind with a SettingError naming the key.
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sage_icp/presets.hpp"
#include "sage_icp/settings.hpp"

using namespace sage_icp;
using Catch::Contains;

namespace {

using XyzPoint = Eigen::Vector3d;

template <class Config>
std::string settingError(Config &config, const std::string &key, const SettingValue &value) {
    try {
        applySetting(config, key, value);
    } catch (const SettingError &e) {
        CHECK(e.key() == key);
        return e.what();
    }
    FAIL("expected a SettingError for " << key);
    return {};
}

SettingValue name(const char *n) {
    return SettingValue(std::string(n));
}

template <class Config>
std::string valueOf(const Config &config, const std::string &key) {
    SettingValue v;
    REQUIRE(getSetting(config, key, v));
    REQUIRE(std::holds_alternative<std::string>(v));
    return std::get<std::string>(v);
}

}  // namespace

TEST_CASE("registration.kernel takes sigma or sigma_third", "[settings]") {
    auto c = presetConfig<KissICP<XyzPoint>>("kiss", {});
    REQUIRE(c.pipeline.registration.kernel == KernelScale::kSigma);
    CHECK(valueOf(c, "registration.kernel") == "sigma");
    applySetting(c, "registration.kernel", name("sigma_third"));
    CHECK(c.pipeline.registration.kernel == KernelScale::kSigmaThird);
    CHECK(valueOf(c, "registration.kernel") == "sigma_third");
    applySetting(c, "registration.kernel", name("sigma"));
    CHECK(c.pipeline.registration.kernel == KernelScale::kSigma);
    CHECK_THAT(settingError(c, "registration.kernel", name("Sigma")),
               Contains("setting 'registration.kernel': unknown name 'Sigma' (accepted: sigma, "
                        "sigma_third)"));
    CHECK_THAT(settingError(c, "registration.kernel", SettingValue(1LL)),
               Contains("setting 'registration.kernel': must be a name, one of: sigma, "
                        "sigma_third"));
    CHECK(c.pipeline.registration.kernel ==
          KernelScale::kSigma);  // a refused value changes nothing
}

TEST_CASE("adaptive_map.prune_by takes voxel_centre or first_point", "[settings]") {
    auto c = presetConfig<SageICP<XyzPoint>>("sage", {});
    REQUIRE(c.map.prune_by == AdaptiveVoxelMap::PruneBy::kVoxelCentre);
    CHECK(valueOf(c, "adaptive_map.prune_by") == "voxel_centre");
    applySetting(c, "adaptive_map.prune_by", name("first_point"));
    CHECK(c.map.prune_by == AdaptiveVoxelMap::PruneBy::kFirstPoint);
    CHECK(valueOf(c, "adaptive_map.prune_by") == "first_point");
    CHECK_THAT(settingError(c, "adaptive_map.prune_by", name("voxel_center")),
               Contains("setting 'adaptive_map.prune_by': unknown name 'voxel_center' "
                        "(accepted: voxel_centre, first_point)"));
    auto kiss = presetConfig<KissICP<XyzPoint>>("kiss", {});
    CHECK_THAT(settingError(kiss, "adaptive_map.prune_by", name("first_point")),
               Contains("setting 'adaptive_map.prune_by': does not apply"));
}

TEST_CASE("dynamic_removal.rule takes landmark_ratio or reference_count", "[settings]") {
    auto c = presetConfig<SageICP<XyzPoint>>("sage", {});
    REQUIRE(c.dynamic_removal.rule == DynamicRemovalSetting::Rule::kLandmarkRatio);
    CHECK(valueOf(c, "dynamic_removal.rule") == "landmark_ratio");
    applySetting(c, "dynamic_removal.rule", name("reference_count"));
    CHECK(c.dynamic_removal.rule == DynamicRemovalSetting::Rule::kReferenceCount);
    CHECK(valueOf(c, "dynamic_removal.rule") == "reference_count");
    CHECK_THAT(settingError(c, "dynamic_removal.rule", name("")),
               Contains("setting 'dynamic_removal.rule': unknown name '' (accepted: "
                        "landmark_ratio, reference_count)"));
    CHECK_THAT(settingError(c, "dynamic_removal.rule", SettingValue(true)),
               Contains("setting 'dynamic_removal.rule': must be a name"));
}

TEST_CASE("labels.unassigned takes drop or unlabeled", "[settings]") {
    auto c = presetConfig<SageICP<XyzPoint>>("sage", {});
    REQUIRE(c.labels.unassigned == SemanticKittiLabels::Unassigned::kDrop);
    CHECK(valueOf(c, "labels.unassigned") == "drop");
    applySetting(c, "labels.unassigned", name("unlabeled"));
    CHECK(c.labels.unassigned == SemanticKittiLabels::Unassigned::kUnlabeled);
    CHECK(valueOf(c, "labels.unassigned") == "unlabeled");
    CHECK_THAT(settingError(c, "labels.unassigned", name("keep")),
               Contains("setting 'labels.unassigned': unknown name 'keep' (accepted: drop, "
                        "unlabeled)"));
    // The setting takes effect: a person (30) is kept as unlabeled geometry, not dropped.
    CHECK(SemanticKittiLabels(c.labels).classify(30, 1.0) == 0);
    CHECK(
        SemanticKittiLabels(presetConfig<SageICP<XyzPoint>>("sage", {}).labels).classify(30, 1.0) ==
        kDropPoint);
}

TEST_CASE("point_to_plane.classes takes a list of label ids, [] for every point", "[settings]") {
    auto c = presetConfig<SageGroundPlane<XyzPoint>>("sage-ground-plane", {});
    REQUIRE(c.association.classes == std::vector<Label>{40, 44, 48, 49});
    SettingValue v;
    REQUIRE(getSetting(c, "point_to_plane.classes", v));
    CHECK(v == SettingValue(std::vector<long long>{40, 44, 48, 49}));
    applySetting(c, "point_to_plane.classes", SettingValue(std::vector<long long>{48, 0, 65535}));
    CHECK(c.association.classes == std::vector<Label>{48, 0, 65535});
    applySetting(c, "point_to_plane.classes", SettingValue(std::vector<long long>{}));
    CHECK(c.association.classes.empty());
    REQUIRE(getSetting(c, "point_to_plane.classes", v));
    CHECK(v == SettingValue(std::vector<long long>{}));

    applySetting(c, "point_to_plane.classes", SettingValue(std::vector<long long>{40}));
    CHECK_THAT(
        settingError(c, "point_to_plane.classes", SettingValue(std::vector<long long>{40, -1})),
        Contains("setting 'point_to_plane.classes': element 1 must be in [0, 65535] (a "
                 "label id), got -1"));
    CHECK_THAT(
        settingError(c, "point_to_plane.classes", SettingValue(std::vector<long long>{65536})),
        Contains("setting 'point_to_plane.classes': element 0 must be in [0, 65535] (a "
                 "label id), got 65536"));
    CHECK_THAT(settingError(c, "point_to_plane.classes", SettingValue(40LL)),
               Contains("setting 'point_to_plane.classes': must be a list of integers"));
    CHECK(c.association.classes == std::vector<Label>{40});  // refused lists change nothing

    // kiss-p2pl has the key too (its list is empty: every point).
    auto p2pl = presetConfig<KissP2Pl<XyzPoint>>("kiss-p2pl", {});
    CHECK(p2pl.association.classes.empty());
    applySetting(p2pl, "point_to_plane.classes", SettingValue(std::vector<long long>{0}));
    CHECK(p2pl.association.classes == std::vector<Label>{0});
    auto sage = presetConfig<SageICP<XyzPoint>>("sage", {});
    CHECK_THAT(settingError(sage, "point_to_plane.classes", SettingValue(std::vector<long long>{})),
               Contains("setting 'point_to_plane.classes': does not apply"));
}

TEST_CASE("scalar keys refuse names and lists", "[settings]") {
    auto c = presetConfig<SageICP<XyzPoint>>("sage", {});
    CHECK_THAT(settingError(c, "data.max_range", name("80")),
               Contains("setting 'data.max_range': must be a number"));
    CHECK_THAT(settingError(c, "data.deskew", name("true")),
               Contains("setting 'data.deskew': must be a bool"));
    CHECK_THAT(settingError(c, "adaptive_map.n1", SettingValue(std::vector<long long>{10})),
               Contains("setting 'adaptive_map.n1': must be an integer"));
}

TEST_CASE("every name of every enumeration key reads back as itself", "[settings]") {
    auto c = presetConfig<SageGroundPlane<XyzPoint>>("sage-ground-plane", {});
    const auto roundTrip = [&](const std::string &key, const auto &names) {
        INFO(key);
        for (const auto &n : names) {
            applySetting(c, key, name(n.name));
            CHECK(valueOf(c, key) == n.name);
        }
    };
    roundTrip("registration.kernel", kKernelScaleNames);
    roundTrip("adaptive_map.prune_by", kPruneByNames);
    roundTrip("dynamic_removal.rule", kDynamicRemovalRuleNames);
    roundTrip("labels.unassigned", kUnassignedNames);
    // Every key of kind kName is one of those four.
    std::vector<std::string> named;
    for (const SettingInfo &info : settingKeys()) {
        if (info.kind == SettingKind::kName) named.push_back(info.key);
    }
    CHECK(named == std::vector<std::string>{"registration.kernel", "labels.unassigned",
                                            "adaptive_map.prune_by", "dynamic_removal.rule"});
}
