// The model directory's config.txt: what the network expects and what its outputs mean.
//
//   # comment
//   model model.onnx                  (relative to the config's directory)
//   height 64                         width 512
//   fov_up_deg 3.0                    fov_down_deg -25.0
//   mean R X Y Z REM                  std R X Y Z REM      (per-channel input normalisation)
//   learning_map_inv 10 18 ...        (class index -> SemanticKITTI id; one per network output)
//   learning_map 10:0 252:0 ...       (SemanticKITTI id -> class index, for evaluation; optional)
//   knn_window 5  knn_k 5  knn_cutoff_m 1.0                (optional back-projection settings)
//
// One key per line. Unknown keys, repeated keys, missing required keys and values that do not
// parse are errors that name the file, the line and the key.
#pragma once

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
}  // namespace detail

inline SegmenterConfig loadSegmenterConfig(const std::filesystem::path &file) {
    using detail::configError;
    using detail::parseValue;
    std::ifstream in(file);
    if (!in) configError(file, 0, "cannot open the file (missing?)");
    SegmenterConfig c;
    std::set<std::string> seen;
    const std::set<std::string> required = {"model",        "height", "width", "fov_up_deg",
                                            "fov_down_deg", "mean",   "std",   "learning_map_inv"};
    std::string text;
    for (int line = 1; std::getline(in, text); ++line) {
        if (const auto hash = text.find('#'); hash != std::string::npos) text.resize(hash);
        std::istringstream words(text);
        std::string key, w;
        if (!(words >> key)) continue;
        std::vector<std::string> v;
        while (words >> w) v.push_back(w);
        if (!seen.insert(key).second) configError(file, line, "'" + key + "' given twice");
        const auto need = [&](std::size_t count) {
            if (v.size() != count) {
                configError(file, line,
                            "'" + key + "' needs " + std::to_string(count) + " value(s), got " +
                                std::to_string(v.size()));
            }
        };
        if (key == "model") {
            need(1);
            c.model_file = file.parent_path() / v[0];
        } else if (key == "height" || key == "width" || key == "knn_window" || key == "knn_k") {
            need(1);
            const int x = parseValue<int>(v[0], file, line, key);
            if (x <= 0) configError(file, line, "'" + key + "' must be > 0");
            if (key == "height") c.projection.height = x;
            if (key == "width") c.projection.width = x;
            if (key == "knn_window") c.back_projection.window = x;
            if (key == "knn_k") c.back_projection.k = x;
        } else if (key == "fov_up_deg" || key == "fov_down_deg" || key == "knn_cutoff_m") {
            need(1);
            const double x = parseValue<double>(v[0], file, line, key);
            (key == "fov_up_deg"     ? c.projection.fov_up_deg
             : key == "fov_down_deg" ? c.projection.fov_down_deg
                                     : c.back_projection.cutoff) = x;
        } else if (key == "mean" || key == "std") {
            need(kNumChannels);
            for (int k = 0; k < kNumChannels; ++k) {
                const float x = parseValue<float>(v[static_cast<std::size_t>(k)], file, line, key);
                if (key == "std" && !(x > 0.0f)) configError(file, line, "'std' must be > 0");
                (key == "mean" ? c.mean : c.std)[static_cast<std::size_t>(k)] = x;
            }
        } else if (key == "learning_map_inv") {
            if (v.empty()) configError(file, line, "'learning_map_inv' needs at least one id");
            for (const auto &t : v) {
                c.class_to_id.push_back(parseValue<std::uint32_t>(t, file, line, key));
            }
        } else if (key == "learning_map") {
            for (const auto &t : v) {
                const auto colon = t.find(':');
                if (colon == std::string::npos) {
                    configError(file, line, "'learning_map' entries are ID:CLASS, got '" + t + "'");
                }
                const auto id = parseValue<std::uint32_t>(t.substr(0, colon), file, line, key);
                const int k = parseValue<int>(t.substr(colon + 1), file, line, key);
                // A repeated id would silently overwrite the first entry: refuse it.
                if (!c.id_to_class.emplace(id, k).second) {
                    configError(file, line,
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
