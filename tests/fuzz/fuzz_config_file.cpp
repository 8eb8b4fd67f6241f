// libFuzzer harness for sage_icp_kitti's --config-file reader (examples/tool_support/
// yaml_config.hpp over yaml-cpp) against the settings table, on the kiss and sage compositions.
// Properties: the only failure is a tools::ConfigFileError whose message starts with the file's
// path; every setting an accepted file gives is in the configuration afterwards, with that value
// (a number as the double it parsed to); and the configuration written back with configYaml reads
// back to the same settings.
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "sage_icp/presets.hpp"
#include "yaml_config.hpp"

namespace {

namespace fs = std::filesystem;
using sage_icp::tools::ConfigFile;

struct Point {
    float x, y, z;
    std::uint32_t label;
};

template <class Config>
std::vector<std::pair<std::string, sage_icp::SettingValue>> settings(const Config &c) {
    std::vector<std::pair<std::string, sage_icp::SettingValue>> out;
    for (const auto &info : sage_icp::settingKeys()) {
        sage_icp::SettingValue v;
        if (sage_icp::getSetting(c, info.key, v)) out.emplace_back(info.key, v);
    }
    return out;
}

/// The value a setting holds after `given` was applied to it (an integer given to a number is
/// stored as a double).
bool holds(const sage_icp::SettingValue &stored, const sage_icp::SettingValue &given) {
    if (stored.index() == given.index()) return stored == given;
    const auto *d = std::get_if<double>(&stored);
    const auto *i = std::get_if<long long>(&given);
    return d != nullptr && i != nullptr && *d == static_cast<double>(*i);
}

bool readsOrRejects(const fs::path &file, ConfigFile &out) {
    try {
        out = sage_icp::tools::readConfigFile(file);
        return true;
    } catch (const sage_icp::tools::ConfigFileError &e) {
        if (std::string(e.what()).rfind(file.string(), 0) != 0) {
            sage_icp::fuzz::finding("a config file error does not start with the file's path");
        }
        return false;
    }
}

template <class Config>
void check(const ConfigFile &file, const std::string &name, Config config, const fs::path &copy) {
    using sage_icp::fuzz::finding;
    try {
        sage_icp::tools::applyConfigFile(file, name, config);
    } catch (const sage_icp::tools::ConfigFileError &e) {
        if (std::string(e.what()).rfind(file.path.string(), 0) != 0) {
            finding("an applyConfigFile error does not start with the file's path");
        }
        return;
    }
    for (const auto &entry : file.settings) {
        sage_icp::SettingValue v;
        if (!sage_icp::getSetting(config, entry.key, v) || !holds(v, entry.value)) {
            finding("an accepted setting is not in the configuration with its value");
        }
    }
    const std::string text = sage_icp::tools::configYaml(config, name);
    sage_icp::fuzz::writeFile(copy, text.data(), text.size());
    ConfigFile again;
    if (!readsOrRejects(copy, again)) finding("a written configuration does not read back");
    Config base;  // a default-constructed one: every key must come from the file
    sage_icp::tools::applyConfigFile(again, name, base);
    if (settings(base) != settings(config)) finding("writing and reading changed the settings");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
    using namespace sage_icp;
    static const fs::path dir = [] {
        auto p = fuzz::scratchPath("config_file", "");
        fs::create_directories(p);
        fuzz::removeAtExit(p);
        return p;
    }();
    const fs::path file = dir / "config.yaml";
    fuzz::writeFile(file, data, size);
    ConfigFile read;
    if (!readsOrRejects(file, read)) return 0;
    for (const std::string name : {"kiss", "sage"}) {
        visitConfiguration<Point>(name, PresetOptions{}, [&](auto &preset) {
            check(read, name, preset.config(), dir / "written.yaml");
        });
    }
    return 0;
}
