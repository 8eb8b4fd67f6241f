// Configuration files (examples/tool_support/yaml_config.hpp) against the settings table: every
// preset written as YAML reads back to the same settings and, for kiss and sage, the same poses;
// each module's keys exist exactly where the module is.
#ifdef SAGE_ICP_HAVE_YAML_CONFIG
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <type_traits>
#include <vector>

#include "sage_icp/presets.hpp"
#include "synthetic_scene.hpp"
#include "test_support.hpp"
#include "yaml_config.hpp"

namespace fs = std::filesystem;
using sage_icp::SettingValue;
using sage_icp::test::LabelledPoint;

namespace {

/// Every setting the composition has, by key.
template <class Config>
std::vector<std::pair<std::string, SettingValue>> allSettings(const Config &config) {
    std::vector<std::pair<std::string, SettingValue>> out;
    for (const auto &info : sage_icp::settingKeys()) {
        SettingValue v;
        if (sage_icp::getSetting(config, info.key, v)) out.emplace_back(info.key, v);
    }
    return out;
}

/// Changes every setting `config` has (bools flipped, numbers moved), bounds ignored: a file
/// that sets every key must undo all of it.
template <class Config>
void perturb(Config &config) {
    sage_icp::forEachSetting(config, [](const sage_icp::SettingInfo &, auto *field) {
        if (field == nullptr) return;
        using T = std::remove_pointer_t<decltype(field)>;
        if constexpr (std::is_same_v<T, bool>) {
            *field = !*field;
        } else {
            *field = *field + 1;
        }
    });
}

/// Poses of `frames` frames through the synthetic scene.
template <class Pipeline>
std::vector<Eigen::Matrix4d> run(Pipeline &pipeline, int frames) {
    const auto scene = sage_icp::test::syntheticScene(5, 2);
    std::vector<Eigen::Matrix4d> poses;
    for (int k = 0; k < frames; ++k) {
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
        pose.translate(Eigen::Vector3d(0.8 * k, 0.05 * k, 0.0));
        pose.rotate(Eigen::AngleAxisd(0.015 * k, Eigen::Vector3d::UnitZ()));
        const std::vector<LabelledPoint> scan = sage_icp::test::seenFrom(scene, pose);
        std::vector<std::uint32_t> labels;
        for (const auto &p : scan) labels.push_back(p.label);
        poses.push_back(pipeline.registerFrame(scan, labels).pose.matrix());
    }
    return poses;
}

}  // namespace

TEST_CASE("every preset dumped as YAML reads back to the same settings", "[tools][config]") {
    sage_icp::test::TempDir tmp("config_file");
    for (const std::string &name : sage_icp::configurationNames()) {
        INFO(name);
        const fs::path file = tmp.path / (name + ".yaml");
        std::size_t keys = 0;
        sage_icp::visitConfiguration<LabelledPoint>(name, {}, [&](auto &preset) {
            const auto &config = preset.config();
            keys = allSettings(config).size();
            sage_icp::test::writeBytes(file, sage_icp::tools::configYaml(config, name));
        });
        const auto read = sage_icp::tools::readConfigFile(file);
        CHECK(read.configuration == name);
        CHECK(read.settings.size() == keys);
        sage_icp::visitConfiguration<LabelledPoint>(name, {}, [&](auto &preset) {
            auto config = preset.config();
            perturb(config);
            REQUIRE(allSettings(config) != allSettings(preset.config()));
            sage_icp::tools::applyConfigFile(read, name, config);
            CHECK(allSettings(config) == allSettings(preset.config()));
            if (name == "kiss" || name == "sage") {
                using Pipeline = std::decay_t<decltype(preset)>;
                Pipeline original(preset.config()), again(config);
                CHECK(run(original, 5) == run(again, 5));
            }
        });
    }
}

TEST_CASE("each module's section exists exactly in the compositions with the module",
          "[tools][config]") {
    const auto has = [](const std::string &name, const std::string &key) {
        bool present = false;
        sage_icp::visitConfiguration<LabelledPoint>(name, {}, [&](auto &p) {
            SettingValue v;
            present = sage_icp::getSetting(p.config(), key, v);
        });
        return present;
    };
    CHECK(has("sage", "downsampling.voxel_size.road"));
    CHECK_FALSE(has("sage-no-ss", "downsampling.voxel_size.road"));
    CHECK(has("sage", "association.gamma0"));
    CHECK(has("sage-ground-plane", "association.gamma0"));
    CHECK_FALSE(has("sage-no-saa", "association.gamma0"));
    CHECK(has("sage-ground-plane", "point_to_plane.max_flatness"));
    CHECK(has("kiss-p2pl", "point_to_plane.min_points"));
    CHECK_FALSE(has("sage", "point_to_plane.min_points"));
    CHECK(has("sage", "adaptive_map.n2"));
    CHECK_FALSE(has("sage-no-avm", "adaptive_map.n2"));
    CHECK(has("sage-no-avm", "voxel_hash_map.spacing"));
    CHECK(has("sage", "dynamic_removal.theta0"));
    CHECK_FALSE(has("kiss", "dynamic_removal.theta0"));
    CHECK_FALSE(has("kiss", "labels.label_range"));
    // Dynamic removal is a stage chosen by type: sage-no-rdi has none of its settings.
    CHECK_FALSE(has("sage-no-rdi", "dynamic_removal.theta0"));
}

TEST_CASE("forEachSetting visits every key of the table once, in order", "[tools][config]") {
    sage_icp::visitConfiguration<LabelledPoint>("sage", {}, [&](auto &p) {
        auto config = p.config();
        std::vector<std::string> visited;
        sage_icp::forEachSetting(config, [&](const sage_icp::SettingInfo &info, auto *) {
            visited.push_back(info.key);
        });
        std::vector<std::string> table;
        for (const auto &info : sage_icp::settingKeys()) table.push_back(info.key);
        CHECK(visited == table);
    });
}
#endif  // SAGE_ICP_HAVE_YAML_CONFIG
