// The model directory's config.yaml: what the network expects and what its outputs mean.
//
//   # comment
//   model: model.onnx                 (relative to the config's directory)
//   height: 64                        width: 512
//   fov_up_deg: 3.0                   fov_down_deg: -25.0
//   mean: [R, X, Y, Z, REM]           std: [R, X, Y, Z, REM]  (per-channel input normalisation)
//   learning_map_inv: [10, 18, ...]   (class index -> SemanticKITTI id; one per network output)
//   learning_map: {10: 0, 252: 0, ...} (SemanticKITTI id -> class index, for evaluation; optional)
//   knn_window: 5  knn_k: 5  knn_cutoff_m: 1.0             (optional back-projection settings)
//
// A YAML map (yaml-cpp), one key per entry. Unknown keys, repeated keys or ids, missing required
// keys, malformed YAML and values that do not parse are errors that name the file, the line and
// the key: "segmenter config <file>:<line>: <problem>".
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "sage_icp_onnx/range_projection.hpp"

namespace sage_icp::onnx {

struct SegmenterConfig {
    std::filesystem::path model_file;  ///< absolute (resolved against the config's directory)
    ProjectionSetting projection;
    BackProjectionSetting back_projection;
    std::array<float, kNumChannels> mean{}, std{};
    std::vector<std::uint32_t> class_to_id;    ///< learning_map_inv
    std::map<std::uint32_t, int> id_to_class;  ///< learning_map (may be empty)
    int numClasses() const { return static_cast<int>(class_to_id.size()); }
};

namespace detail {
[[noreturn]] inline void configError(const std::filesystem::path &file,
                                     int line,
                                     const std::string &what) {
    throw std::runtime_error("segmenter config " + file.string() +
                             (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what);
}

inline int lineOf(const YAML::Mark &mark) {
    return mark.line >= 0 ? mark.line + 1 : 0;
}

template <class T>
T parseValue(const std::string &token,
             const std::filesystem::path &file,
             int line,
             const std::string &key) {
    std::istringstream in(token);
    T value{};
    char extra = 0;
    // An istream reads "-1" into an unsigned as 2^32 - 1: a negative id is an error, not a wrap.
    const bool negative_unsigned = std::is_unsigned_v<T> && token.find('-') != std::string::npos;
    if (negative_unsigned || !(in >> value) || (in >> extra)) {
        configError(file, line, "'" + key + "': cannot parse '" + token + "'");
    }
    return value;
}

/// One plain value of `key`.
template <class T>
T scalar(const YAML::Node &node,
         const std::filesystem::path &file,
         int line,
         const std::string &key) {
    if (!node.IsScalar()) configError(file, line, "'" + key + "' needs one value");
    return parseValue<T>(node.Scalar(), file, lineOf(node.Mark()), key);
}

/// A list of `key`: exactly `count` values, or at least one when count is 0.
template <class T>
std::vector<T> list(const YAML::Node &node,
                    const std::filesystem::path &file,
                    int line,
                    const std::string &key,
                    std::size_t count = 0) {
    if (!node.IsSequence()) configError(file, line, "'" + key + "' needs a list [a, b, ...]");
    std::vector<T> out;
    for (const YAML::Node &v : node) out.push_back(scalar<T>(v, file, line, key));
    if (count > 0 && out.size() != count) {
        configError(file, line,
                    "'" + key + "' needs " + std::to_string(count) + " value(s), got " +
                        std::to_string(out.size()));
    }
    if (out.empty()) configError(file, line, "'" + key + "' needs at least one value");
    return out;
}
}  // namespace detail

inline SegmenterConfig loadSegmenterConfig(const std::filesystem::path &file) {
    using detail::configError;
    std::ifstream in(file);
    if (!in) configError(file, 0, "cannot open the file (missing?)");
    std::stringstream text;
    text << in.rdbuf();
    YAML::Node root;
    try {
        root = YAML::Load(text.str());
    } catch (const YAML::Exception &e) {
        configError(file, detail::lineOf(e.mark), "malformed YAML: " + e.msg);
    }
    if (!root.IsMap()) configError(file, 0, "not a map of keys (model:, height:, ...)");
    SegmenterConfig c;
    std::set<std::string> seen;
    const std::set<std::string> required = {"model",        "height", "width", "fov_up_deg",
                                            "fov_down_deg", "mean",   "std",   "learning_map_inv"};
    for (const auto &kv : root) {
        const int line = detail::lineOf(kv.first.Mark());
        if (!kv.first.IsScalar()) configError(file, line, "a key must be a name");
        const std::string key = kv.first.Scalar();
        const YAML::Node &v = kv.second;
        if (!seen.insert(key).second) configError(file, line, "'" + key + "' given twice");
        if (key == "model") {
            if (!v.IsScalar()) configError(file, line, "'model' needs one file name");
            c.model_file = file.parent_path() / v.Scalar();
        } else if (key == "height" || key == "width" || key == "knn_window" || key == "knn_k") {
            const int x = detail::scalar<int>(v, file, line, key);
            if (x <= 0) configError(file, line, "'" + key + "' must be > 0");
            if (key == "height") c.projection.height = x;
            if (key == "width") c.projection.width = x;
            if (key == "knn_window") c.back_projection.window = x;
            if (key == "knn_k") c.back_projection.k = x;
        } else if (key == "fov_up_deg" || key == "fov_down_deg" || key == "knn_cutoff_m") {
            const double x = detail::scalar<double>(v, file, line, key);
            (key == "fov_up_deg"     ? c.projection.fov_up_deg
             : key == "fov_down_deg" ? c.projection.fov_down_deg
                                     : c.back_projection.cutoff) = x;
        } else if (key == "mean" || key == "std") {
            const auto x = detail::list<float>(v, file, line, key, kNumChannels);
            for (std::size_t k = 0; k < x.size(); ++k) {
                if (key == "std" && !(x[k] > 0.0f)) configError(file, line, "'std' must be > 0");
                (key == "mean" ? c.mean : c.std)[k] = x[k];
            }
        } else if (key == "learning_map_inv") {
            c.class_to_id = detail::list<std::uint32_t>(v, file, line, key);
        } else if (key == "learning_map") {
            if (!v.IsMap()) configError(file, line, "'learning_map' needs a map {ID: CLASS, ...}");
            for (const auto &entry : v) {
                const auto id = detail::scalar<std::uint32_t>(entry.first, file, line, key);
                const int k = detail::scalar<int>(entry.second, file, line, key);
                // A repeated id would silently overwrite the first entry: refuse it.
                if (!c.id_to_class.emplace(id, k).second) {
                    configError(file, detail::lineOf(entry.first.Mark()),
                                "'learning_map' lists id " + std::to_string(id) + " twice");
                }
            }
        } else {
            configError(file, line, "unknown key '" + key + "'");
        }
    }
    for (const auto &key : required) {
        if (!seen.count(key)) configError(file, 0, "missing required key '" + key + "'");
    }
    if (!(c.projection.fov_up_deg > c.projection.fov_down_deg)) {
        configError(file, 0, "need fov_up_deg > fov_down_deg");
    }
    for (const auto &[id, k] : c.id_to_class) {
        if (k < 0 || k >= c.numClasses()) {
            configError(file, 0,
                        "learning_map sends id " + std::to_string(id) + " to class " +
                            std::to_string(k) + ", outside 0.." +
                            std::to_string(c.numClasses() - 1));
        }
    }
    if (c.back_projection.window % 2 == 0) configError(file, 0, "'knn_window' must be odd");
    return c;
}

}  // namespace sage_icp::onnx
