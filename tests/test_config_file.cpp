// Configuration files (examples/tool_support/yaml_config.hpp) against the settings table: every
// preset written as YAML reads back to the same settings (every key, names and lists included)
// and, for kiss and sage, the same poses; each module's keys exist exactly where the module is;
// names, lists and KISS-ICP's out_dir are read, and bad ones refused naming the line and key.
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

/// Changes every setting `config` has (bools flipped, numbers moved, an enumeration to its next
/// name, a list emptied or given an element), bounds ignored: a file that sets every key must undo
/// all of it.
template <class Config>
void perturb(Config &config) {
    sage_icp::forEachSetting(config, [](const sage_icp::SettingInfo &, auto *field) {
        if (field == nullptr) return;
        using T = std::remove_pointer_t<decltype(field)>;
        if constexpr (std::is_same_v<T, bool>) {
            *field = !*field;
        } else if constexpr (std::is_enum_v<T>) {
            const auto &names = settingNames(T{});
            std::size_t at = 0;
            while (names[at].value != *field) ++at;
            *field = names[(at + 1) % std::size(names)].value;
        } else if constexpr (sage_icp::detail::IsIntegerList<T>::value) {
            if (field->empty()) {
                field->push_back(1);
            } else {
                field->clear();
            }
        } else {
            *field = *field + 1;
        }
    });
}

/// What `yaml` reads to (the file is written to `dir`), or the ConfigFileError's message.
sage_icp::tools::ConfigFile readYaml(const fs::path &dir, const std::string &yaml) {
    const fs::path file = dir / "config.yaml";
    sage_icp::test::writeBytes(file, yaml);
    return sage_icp::tools::readConfigFile(file);
}
std::string readError(const fs::path &dir, const std::string &yaml) {
    return sage_icp::test::errorOf<sage_icp::tools::ConfigFileError>([&] { readYaml(dir, yaml); });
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
            // Every key is changed, so one the dump lacks keeps its perturbed value below.
            const auto preset_settings = allSettings(preset.config());
            const auto perturbed = allSettings(config);
            REQUIRE(perturbed.size() == preset_settings.size());
            for (std::size_t k = 0; k < perturbed.size(); ++k) {
                INFO(perturbed[k].first);
                CHECK(perturbed[k] != preset_settings[k]);
            }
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
    CHECK(has("sage", "adaptive_map.prune_by"));
    CHECK_FALSE(has("sage-no-avm", "adaptive_map.prune_by"));
    CHECK_FALSE(has("kiss", "adaptive_map.prune_by"));
    CHECK(has("kiss", "registration.kernel"));
    CHECK(has("sage", "registration.kernel"));
    CHECK(has("sage", "labels.unassigned"));
    CHECK_FALSE(has("kiss", "labels.unassigned"));
    CHECK(has("sage-ground-plane", "point_to_plane.classes"));
    CHECK(has("kiss-p2pl", "point_to_plane.classes"));
    CHECK_FALSE(has("sage", "point_to_plane.classes"));
    CHECK(has("sage", "dynamic_removal.rule"));
    CHECK_FALSE(has("sage-no-rdi", "dynamic_removal.rule"));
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

TEST_CASE("each key's SettingKind is what its field takes", "[tools][config][settings]") {
    using sage_icp::SettingKind;
    for (const std::string &name : sage_icp::configurationNames()) {
        INFO(name);
        sage_icp::visitConfiguration<LabelledPoint>(name, {}, [&](auto &preset) {
            auto config = preset.config();
            sage_icp::forEachSetting(config, [&](const sage_icp::SettingInfo &info, auto *field) {
                INFO(info.key);
                using T = std::remove_pointer_t<decltype(field)>;
                const SettingKind expected = std::is_enum_v<T> ? SettingKind::kName
                                             : sage_icp::detail::IsIntegerList<T>::value
                                                 ? SettingKind::kIntegerList
                                                 : SettingKind::kScalar;
                CHECK(info.kind == expected);
            });
        });
    }
}

TEST_CASE("a configuration file sets names and lists of label ids", "[tools][config]") {
    sage_icp::test::TempDir tmp("config_file");
    const auto file = readYaml(tmp.path,
                               "configuration: sage-ground-plane\n"
                               "registration:\n  kernel: sigma_third\n"
                               "labels:\n  unassigned: \"unlabeled\"\n"
                               "point_to_plane:\n  classes: [40, 48]\n"
                               "adaptive_map.prune_by: first_point\n"
                               "dynamic_removal:\n  rule: reference_count\n");
    REQUIRE(file.settings.size() == 5);
    CHECK(file.settings[0].value == SettingValue(std::string("sigma_third")));
    CHECK(file.settings[0].line == 3);
    CHECK(file.settings[2].value == SettingValue(std::vector<long long>{40, 48}));
    using GroundPlane = sage_icp::SageGroundPlane<LabelledPoint>;
    {
        auto config = sage_icp::presetConfig<GroundPlane>("sage-ground-plane", {});
        sage_icp::tools::applyConfigFile(file, "sage-ground-plane", config);
        CHECK(config.pipeline.registration.kernel == sage_icp::KernelScale::kSigmaThird);
        CHECK(config.labels.unassigned == sage_icp::SemanticKittiLabels::Unassigned::kUnlabeled);
        CHECK(config.association.classes == std::vector<sage_icp::Label>{40, 48});
        CHECK(config.map.prune_by == sage_icp::AdaptiveVoxelMap::PruneBy::kFirstPoint);
        CHECK(config.dynamic_removal.rule ==
              sage_icp::DynamicRemovalSetting::Rule::kReferenceCount);
        // The dump writes them back as it read them.
        const std::string yaml = sage_icp::tools::configYaml(config, "sage-ground-plane");
        CHECK_THAT(yaml, Catch::Contains("  kernel: sigma_third  # ") &&
                             Catch::Contains("  unassigned: unlabeled  # ") &&
                             Catch::Contains("  classes: [40, 48]  # ") &&
                             Catch::Contains("  prune_by: first_point  # ") &&
                             Catch::Contains("  rule: reference_count  # "));
    }
    // A block sequence and an empty one (every point given a plane).
    const auto block = readYaml(tmp.path, "point_to_plane:\n  classes:\n    - 44\n    - 49\n");
    REQUIRE(block.settings.size() == 1);
    CHECK(block.settings[0].value == SettingValue(std::vector<long long>{44, 49}));
    const auto empty = readYaml(tmp.path, "point_to_plane.classes: []\n");
    REQUIRE(empty.settings.size() == 1);
    CHECK(empty.settings[0].value == SettingValue(std::vector<long long>{}));
    {
        auto config = sage_icp::presetConfig<GroundPlane>("sage-ground-plane", {});
        REQUIRE_FALSE(config.association.classes.empty());
        sage_icp::tools::applyConfigFile(empty, "sage-ground-plane", config);
        CHECK(config.association.classes.empty());
        CHECK_THAT(sage_icp::tools::configYaml(config, "sage-ground-plane"),
                   Catch::Contains("  classes: []  # "));
    }
}

TEST_CASE("a configuration file refuses bad names and lists naming the line and key",
          "[tools][config]") {
    sage_icp::test::TempDir tmp("config_file");
    using Catch::Contains;
    // Read-time errors: the text itself is not a value of the key's kind.
    CHECK_THAT(readError(tmp.path, "data:\n  max_range: abc\n"),
               Contains("config.yaml:2: setting 'data.max_range': must be a number or a bool, "
                        "got 'abc'"));
    CHECK_THAT(readError(tmp.path, "data:\n  max_range: [80]\n"),
               Contains(":2: setting 'data.max_range': must be a number or a bool, got a list"));
    CHECK_THAT(readError(tmp.path, "registration:\n  kernel: [sigma]\n"),
               Contains(":2: setting 'registration.kernel': must be a name, got a list"));
    CHECK_THAT(readError(tmp.path, "point_to_plane:\n  classes: 40\n"),
               Contains(":2: setting 'point_to_plane.classes': must be a list of integers"));
    CHECK_THAT(readError(tmp.path, "point_to_plane:\n  classes: [40, 4.5]\n"),
               Contains(":2: setting 'point_to_plane.classes': element 1 must be an integer, "
                        "got '4.5'"));
    CHECK_THAT(readError(tmp.path, "point_to_plane:\n  classes:\n    - 40\n    - road\n"),
               Contains(":4: setting 'point_to_plane.classes': element 1 must be an integer, "
                        "got 'road'"));
    CHECK_THAT(readError(tmp.path, "point_to_plane:\n  classes: [40, \"44\"]\n"),
               Contains(":2: setting 'point_to_plane.classes': element 1 must be an integer, "
                        "got the string \"44\""));
    CHECK_THAT(readError(tmp.path, "point_to_plane:\n  classes: [[40]]\n"),
               Contains(":2: setting 'point_to_plane.classes': element 0 must be an integer"));
    // An unknown key is called unknown whatever its value (not a value of the wrong type).
    CHECK_THAT(readError(tmp.path, "data:\n  max_range: 80\n  out_dir: results\n"),
               Contains(":3: setting 'data.out_dir': unknown (known: data.max_range"));
    CHECK_THAT(readError(tmp.path, "mapping:\n  voxel: [1]\n"),
               Contains(":2: setting 'mapping.voxel': unknown (known: "));
    // Apply-time errors: a name the enumeration lacks, a label id out of range.
    const auto applyError = [&](const std::string &name, const std::string &yaml) {
        const auto file = readYaml(tmp.path, yaml);
        std::string message;
        sage_icp::visitConfiguration<LabelledPoint>(name, {}, [&](auto &preset) {
            auto config = preset.config();
            message = sage_icp::test::errorOf<sage_icp::tools::ConfigFileError>(
                [&] { sage_icp::tools::applyConfigFile(file, name, config); });
        });
        return message;
    };
    CHECK_THAT(applyError("kiss", "registration:\n  kernel: sigma_half\n"),
               Contains(":2: setting 'registration.kernel': unknown name 'sigma_half' "
                        "(accepted: sigma, sigma_third)"));
    CHECK_THAT(applyError("kiss", "registration:\n  kernel: 3\n"),
               Contains(":2: setting 'registration.kernel': unknown name '3'"));
    CHECK_THAT(applyError("sage", "adaptive_map:\n  prune_by: centre\n"),
               Contains(":2: setting 'adaptive_map.prune_by': unknown name 'centre' "
                        "(accepted: voxel_centre, first_point)"));
    CHECK_THAT(applyError("sage-ground-plane", "point_to_plane:\n  classes: [40, -1]\n"),
               Contains(":2: setting 'point_to_plane.classes': element 1 must be in [0, 65535]"));
    CHECK_THAT(applyError("sage", "point_to_plane:\n  classes: [40]\n"),
               Contains(":2: setting 'point_to_plane.classes': not part of configuration 'sage'"));
}

TEST_CASE("a configuration file's out_dir (KISS-ICP's results folder) is read", "[tools][config]") {
    sage_icp::test::TempDir tmp("config_file");
    const auto file = readYaml(tmp.path, "data:\n  max_range: 80\nout_dir: \"results\"\n");
    CHECK(file.out_dir == "results");
    CHECK(file.out_dir_line == 3);
    REQUIRE(file.settings.size() == 1);  // not a setting
    CHECK(file.settings[0].key == "data.max_range");
    const auto none = readYaml(tmp.path, "data:\n  max_range: 80\n");
    CHECK(none.out_dir.empty());
    CHECK(none.out_dir_line == 0);
    CHECK_THAT(readError(tmp.path, "out_dir: [a, b]\n"),
               Catch::Contains(":1: 'out_dir' must be a folder name"));
    // Only at the top level: inside a section it is a setting (which does not take a string).
    CHECK_THAT(readError(tmp.path, "data:\n  out_dir: results\n"),
               Catch::Contains(":2: setting 'data.out_dir': "));
}
#endif  // SAGE_ICP_HAVE_YAML_CONFIG
