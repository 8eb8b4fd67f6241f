// Configuration files (yaml-cpp): the settings.hpp keys as a YAML document, nested by their dots
// as KISS-ICP's config/*.yaml are, plus an optional top-level `configuration: NAME` and
// KISS-ICP's top-level `out_dir: DIR` (its results folder):
//
//   configuration: sage
//   out_dir: "results"
//   data:
//     max_range: 80.0
//     deskew: true
//   registration:
//     kernel: sigma
//   downsampling:
//     voxel_size:
//       road: 2.0
//   point_to_plane:
//     classes: [40, 44, 48, 49]
//
// A dotted key at any level means the same as the nesting ("data.max_range: 80.0"). Values are
// plain scalars: true / false, an integer, or a number; a quoted scalar is a string, which only
// the keys that take a name accept (SettingKind::kName, e.g. registration.kernel: sigma, quoted
// or not). The keys that take a list of integers (SettingKind::kIntegerList, e.g.
// point_to_plane.classes) take a YAML sequence of integers, flow ([40, 44], [] for none) or block
// style; no other key takes a list. Every error is a ConfigFileError whose message starts with
// "<file>:<line>: " (or "<file>: " when yaml-cpp gives no position), then names the key: an
// unknown key, a bad value, a key the chosen composition does not have, a key given twice,
// malformed YAML, a missing file. configYaml() writes the document back (shortest round-trip
// numbers), so a dump read again gives the same settings.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sage_icp/detail/setting_check.hpp"
#include "sage_icp/settings.hpp"

namespace sage_icp::tools {

/// A bad configuration file; what() starts with "<file>:<line>: " or "<file>: ".
class ConfigFileError : public std::invalid_argument {
  public:
    ConfigFileError(const std::filesystem::path &file, int line, const std::string &problem)
        : std::invalid_argument(file.string() + (line > 0 ? ":" + std::to_string(line) : "") +
                                ": " + problem) {}
};

/// One `key: value` of a file, with its 1-based line (0: unknown).
struct ConfigEntry {
    std::string key;
    SettingValue value;
    int line = 0;
};

struct ConfigFile {
    std::filesystem::path path;
    std::string configuration;  ///< the top-level `configuration:`, empty when not given
    int configuration_line = 0;
    /// The top-level `out_dir:` (KISS-ICP's key): the results folder, used as --output-dir when
    /// that flag is not given; empty when not given.
    std::string out_dir;
    int out_dir_line = 0;
    std::vector<ConfigEntry> settings;
};

/// The top-level key that names the composition (not a setting).
inline constexpr const char *kConfigurationKey = "configuration";
/// The top-level key of the results folder (not a setting; KISS-ICP's config/*.yaml have it).
inline constexpr const char *kOutDirKey = "out_dir";

namespace detail {

inline int lineOf(const YAML::Node &node) {
    const YAML::Mark mark = node.Mark();
    return mark.line >= 0 ? mark.line + 1 : 0;
}

/// A plain scalar as a SettingValue (YAML 1.2 core schema: true/false in three spellings,
/// decimal integers, floats); anything else names the key and the text.
inline SettingValue scalarValue(const YAML::Node &node,
                                const std::string &key,
                                const ConfigFile &file) {
    const std::string text = node.Scalar();
    const int line = lineOf(node);
    const auto fail = [&](const std::string &problem) {
        throw ConfigFileError(file.path, line, "setting '" + key + "': " + problem);
    };
    if (node.Tag() == "!") fail("must be a number or a bool, got the string \"" + text + "\"");
    if (text == "true" || text == "True" || text == "TRUE") return true;
    if (text == "false" || text == "False" || text == "FALSE") return false;
    const char *begin = text.c_str();
    char *end = nullptr;
    const bool integer =
        !text.empty() && text.find_first_not_of("+-0123456789") == std::string::npos;
    errno = 0;
    if (integer) {
        const long long v = std::strtoll(begin, &end, 10);
        if (end != begin && *end == '\0') {
            if (errno == ERANGE) fail("integer out of range: " + text);
            return v;
        }
    } else {
        const double v = std::strtod(begin, &end);
        if (end != begin && *end == '\0') return v;
    }
    fail("must be a number or a bool, got '" + text + "'");
    return false;  // not reached
}

/// A YAML sequence of integers as a SettingValue list (point_to_plane.classes: [40, 44]).
inline SettingValue integerListValue(const YAML::Node &node,
                                     const std::string &key,
                                     const ConfigFile &file) {
    std::vector<long long> out;
    for (std::size_t i = 0; i < node.size(); ++i) {
        const YAML::Node element = node[i];
        const int line = lineOf(element) > 0 ? lineOf(element) : lineOf(node);
        const std::string problem =
            "setting '" + key + "': element " + std::to_string(i) + " must be an integer";
        if (!element.IsScalar()) throw ConfigFileError(file.path, line, problem);
        const std::string text = element.Scalar();
        if (element.Tag() == "!") {
            throw ConfigFileError(file.path, line, problem + ", got the string \"" + text + "\"");
        }
        char *end = nullptr;
        errno = 0;
        const long long v = std::strtoll(text.c_str(), &end, 10);
        if (text.empty() || text.find_first_not_of("+-0123456789") != std::string::npos ||
            *end != '\0') {
            throw ConfigFileError(file.path, line, problem + ", got '" + text + "'");
        }
        if (errno == ERANGE) {
            throw ConfigFileError(file.path, line,
                                  "setting '" + key + "': integer out of range: " + text);
        }
        out.push_back(v);
    }
    return out;
}

inline void flatten(const YAML::Node &node,
                    const std::string &prefix,
                    ConfigFile &file,
                    std::map<std::string, int> &seen) {
    for (const auto &kv : node) {
        const std::string name = kv.first.as<std::string>();
        const std::string key = prefix.empty() ? name : prefix + "." + name;
        const YAML::Node &value = kv.second;
        const int line = lineOf(kv.first);
        if (prefix.empty() && name == kConfigurationKey) {
            if (!value.IsScalar()) {
                throw ConfigFileError(file.path, line,
                                      "'configuration' must be a configuration name");
            }
            file.configuration = value.Scalar();
            file.configuration_line = line;
            continue;
        }
        if (prefix.empty() && name == kOutDirKey) {
            if (!value.IsScalar()) {
                throw ConfigFileError(file.path, line, "'out_dir' must be a folder name");
            }
            file.out_dir = value.Scalar();
            file.out_dir_line = line;
            continue;
        }
        if (value.IsMap()) {
            flatten(value, key, file, seen);
            continue;
        }
        if (!seen.emplace(key, line).second) {
            throw ConfigFileError(file.path, line,
                                  "setting '" + key + "': given twice (first on line " +
                                      std::to_string(seen[key]) + ")");
        }
        if (value.IsNull()) {
            throw ConfigFileError(file.path, line, "setting '" + key + "': no value");
        }
        const SettingInfo *info = findSetting(key);
        // An unknown key is named as such, whatever its value (not as a value of the wrong type).
        if (info == nullptr) throw ConfigFileError(file.path, line, unknownSetting(key).what());
        const SettingKind kind = info->kind;
        if (kind == SettingKind::kIntegerList) {
            if (!value.IsSequence()) {
                throw ConfigFileError(
                    file.path, line,
                    "setting '" + key + "': must be a list of integers ([40, 44], [] for none)");
            }
            file.settings.push_back({key, integerListValue(value, key, file), line});
            continue;
        }
        if (!value.IsScalar()) {
            throw ConfigFileError(
                file.path, line,
                "setting '" + key + "': must be " +
                    (kind == SettingKind::kName ? "a name" : "a number or a bool") +
                    ", got a list");
        }
        if (kind == SettingKind::kName) {
            file.settings.push_back({key, value.Scalar(), line});  // applySetting checks the name
            continue;
        }
        file.settings.push_back({key, scalarValue(value, key, file), line});
    }
}

inline std::string yamlNumber(double v) {
    std::string s = sage_icp::detail::settingValue(v);
    // A float always reads back as a float ("100.0", not the integer "100").
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
}

}  // namespace detail

/// Reads `path`. Throws ConfigFileError for a missing or unreadable file, malformed YAML, a top
/// level that is not a map, an empty value, a list for a key that takes none (or no list for one
/// that does, or a list element that is not an integer), an unparsable scalar or a key given
/// twice.
/// Keys are not checked here (that needs the composition): see applyConfigFile.
inline ConfigFile readConfigFile(const std::filesystem::path &path) {
    ConfigFile file;
    file.path = path;
    std::ifstream in(path);
    if (!in) throw ConfigFileError(path, 0, "cannot open the configuration file (missing?)");
    std::stringstream text;
    text << in.rdbuf();
    YAML::Node root;
    try {
        root = YAML::Load(text.str());
    } catch (const YAML::Exception &e) {
        throw ConfigFileError(path, e.mark.line >= 0 ? e.mark.line + 1 : 0,
                              "malformed YAML: " + e.msg);
    }
    if (root.IsNull()) return file;  // an empty file: the preset as it is
    if (!root.IsMap()) {
        throw ConfigFileError(path, detail::lineOf(root),
                              "the top level must be a map of sections (data:, mapping:, ...)");
    }
    std::map<std::string, int> seen;
    try {
        detail::flatten(root, "", file, seen);
    } catch (const YAML::Exception &e) {
        // e.g. a map used as a key: yaml-cpp cannot convert it to a string.
        throw ConfigFileError(path, e.mark.line >= 0 ? e.mark.line + 1 : 0,
                              "malformed configuration: " + e.msg);
    }
    return file;
}

/// Applies every setting of `file` to `config`; a SettingError (unknown key, wrong type, out of
/// bounds, not in this composition) becomes a ConfigFileError at the key's line, naming
/// `configuration` when the key does not apply to it.
template <class Config>
void applyConfigFile(const ConfigFile &file, const std::string &configuration, Config &config) {
    for (const ConfigEntry &entry : file.settings) {
        SettingValue present;
        bool known = true, has = false;
        try {
            has = getSetting(config, entry.key, present);
        } catch (const SettingError &) {
            known = false;
        }
        if (known && !has) {
            throw ConfigFileError(file.path, entry.line,
                                  "setting '" + entry.key + "': not part of configuration '" +
                                      configuration + "' (its module is not in the composition)");
        }
        try {
            applySetting(config, entry.key, entry.value);
        } catch (const SettingError &e) {
            throw ConfigFileError(file.path, entry.line, e.what());
        }
    }
}

/// `config` (of composition `configuration`) as a document readConfigFile reads back to the same
/// settings: every key the composition has, each with its description as a comment.
template <class Config>
std::string configYaml(const Config &config, const std::string &configuration) {
    std::string out = std::string(kConfigurationKey) + ": " + configuration + "\n";
    std::vector<std::string> open;  // the sections of the previous key
    for (const SettingInfo &info : settingKeys()) {
        SettingValue value;
        if (!getSetting(config, info.key, value)) continue;
        std::vector<std::string> parts;
        std::stringstream key(info.key);
        for (std::string part; std::getline(key, part, '.');) parts.push_back(part);
        std::size_t common = 0;
        while (common + 1 < parts.size() && common < open.size() && open[common] == parts[common]) {
            ++common;
        }
        for (std::size_t d = common; d + 1 < parts.size(); ++d) {
            out += std::string(2 * d, ' ') + parts[d] + ":\n";
        }
        open.assign(parts.begin(), parts.end() - 1);
        std::string text;
        if (const bool *b = std::get_if<bool>(&value)) text = *b ? "true" : "false";
        if (const long long *i = std::get_if<long long>(&value)) text = std::to_string(*i);
        if (const double *d = std::get_if<double>(&value)) text = detail::yamlNumber(*d);
        if (const std::string *name = std::get_if<std::string>(&value)) text = *name;
        if (const auto *list = std::get_if<std::vector<long long>>(&value)) {
            text = "[";
            for (std::size_t i = 0; i < list->size(); ++i) {
                text += (i ? ", " : "") + std::to_string((*list)[i]);
            }
            text += "]";
        }
        out += std::string(2 * (parts.size() - 1), ' ') + parts.back() + ": " + text + "  # " +
               info.description + "\n";
    }
    return out;
}

}  // namespace sage_icp::tools
