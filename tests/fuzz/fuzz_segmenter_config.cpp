// libFuzzer harness for onnx::loadSegmenterConfig, the reader of examples/onnx_segmenter's
// model/config.yaml (header-only over yaml-cpp, no OpenCV: only the parser is fuzzed, not the
// network).
// Properties: the only failure is a std::runtime_error whose message starts with
// "segmenter config <file>"; an accepted config satisfies what the reader promises (positive
// image size and k, odd positive window, fov_up > fov_down, finite values, std > 0, at least one
// class, every learning_map class in range, no negative id, an absolute model path); and writing
// it back as a config file and reading that returns the same config.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>

#include <yaml-cpp/yaml.h>

#include "fuzz_support.hpp"
#include "sage_icp_onnx/segmenter_config.hpp"

namespace {

namespace fs = std::filesystem;
using sage_icp::onnx::SegmenterConfig;

bool readsOrRejects(const fs::path &file, SegmenterConfig &config) {
    try {
        config = sage_icp::onnx::loadSegmenterConfig(file);
        return true;
    } catch (const std::runtime_error &e) {
        if (std::string(e.what()).rfind("segmenter config " + file.string(), 0) != 0) {
            sage_icp::fuzz::finding("a config error does not start with 'segmenter config <file>'");
        }
        return false;
    }
}

std::string number(const char *format, double value) {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), format, value);
    return buffer;
}

/// The config as a config file: doubles to 17 and floats to 9 significant digits (both exact);
/// the model path double-quoted with \\x escapes, since a fuzzed name may hold any character.
std::string write(const SegmenterConfig &c) {
    std::string path;
    for (const unsigned char ch : c.model_file.string()) {
        char escaped[8];
        std::snprintf(escaped, sizeof(escaped), "\\x%02x", ch);
        // Bytes >= 0x80 pass through as they came in (\x would re-encode them as UTF-8).
        const bool plain = ch >= 0x80 || (ch >= 0x20 && ch != 0x7f && ch != '"' && ch != '\\');
        path += plain ? std::string(1, static_cast<char>(ch)) : std::string(escaped);
    }
    std::string s = "model: \"" + path + "\"\n";
    s += "height: " + std::to_string(c.projection.height) + "\n";
    s += "width: " + std::to_string(c.projection.width) + "\n";
    s += "fov_up_deg: " + number("%.17g", c.projection.fov_up_deg) + "\n";
    s += "fov_down_deg: " + number("%.17g", c.projection.fov_down_deg) + "\n";
    const auto list = [&](const char *key, const auto &values, const char *format) {
        s += std::string(key) + ": [";
        for (std::size_t k = 0; k < values.size(); ++k) {
            s += (k ? ", " : "") + number(format, static_cast<double>(values[k]));
        }
        s += "]\n";
    };
    list("mean", c.mean, "%.9g");
    list("std", c.std, "%.9g");
    list("learning_map_inv", c.class_to_id, "%.0f");
    if (!c.id_to_class.empty()) {
        s += "learning_map: {";
        bool first = true;
        for (const auto &[id, k] : c.id_to_class) {
            s += (first ? "" : ", ") + std::to_string(id) + ": " + std::to_string(k);
            first = false;
        }
        s += "}\n";
    }
    s += "knn_window: " + std::to_string(c.back_projection.window) + "\n";
    s += "knn_k: " + std::to_string(c.back_projection.k) + "\n";
    s += "knn_cutoff_m: " + number("%.17g", c.back_projection.cutoff) + "\n";
    return s;
}

bool same(const SegmenterConfig &a, const SegmenterConfig &b) {
    return a.model_file == b.model_file && a.projection.height == b.projection.height &&
           a.projection.width == b.projection.width &&
           a.projection.fov_up_deg == b.projection.fov_up_deg &&
           a.projection.fov_down_deg == b.projection.fov_down_deg &&
           a.back_projection.window == b.back_projection.window &&
           a.back_projection.k == b.back_projection.k &&
           a.back_projection.cutoff == b.back_projection.cutoff && a.mean == b.mean &&
           a.std == b.std && a.class_to_id == b.class_to_id && a.id_to_class == b.id_to_class;
}

void checkAccepted(const SegmenterConfig &c) {
    using sage_icp::fuzz::finding;
    const auto &p = c.projection;
    const auto &bp = c.back_projection;
    if (p.height <= 0 || p.width <= 0) finding("accepted an image size <= 0");
    if (bp.k <= 0 || bp.window <= 0 || bp.window % 2 == 0) {
        finding("accepted knn_k <= 0 or a knn_window that is not odd and positive");
    }
    if (!std::isfinite(p.fov_up_deg) || !std::isfinite(p.fov_down_deg) ||
        !std::isfinite(bp.cutoff)) {
        finding("accepted a non-finite fov or knn_cutoff_m");
    }
    if (!(p.fov_up_deg > p.fov_down_deg)) finding("accepted fov_up_deg <= fov_down_deg");
    for (int k = 0; k < sage_icp::onnx::kNumChannels; ++k) {
        const auto i = static_cast<std::size_t>(k);
        if (!std::isfinite(c.mean[i]) || !std::isfinite(c.std[i])) finding("non-finite mean/std");
        if (!(c.std[i] > 0.0f)) finding("accepted std <= 0");
    }
    if (c.numClasses() < 1) finding("accepted a config without classes");
    for (const auto &[id, k] : c.id_to_class) {
        if (k < 0 || k >= c.numClasses()) finding("accepted a learning_map class out of range");
    }
    // model_file = (config's directory) / token: absolute, as the config's directory is.
    if (!c.model_file.is_absolute()) finding("the model path is not resolved to an absolute one");
}

/// Whether the document's learning_map_inv or learning_map has an id with a '-': a negative id
/// does not parse as an unsigned SemanticKITTI id and must be refused, not wrapped to 2^32 - n.
/// (Read with yaml-cpp, as the reader does: only called for a document it accepted.)
bool hasNegativeId(const fs::path &file) {
    const YAML::Node root = YAML::LoadFile(file.string());
    for (const auto &kv : root) {
        const std::string key = kv.first.Scalar();
        if (key == "learning_map_inv") {
            for (const auto &id : kv.second) {
                if (id.Scalar().find('-') != std::string::npos) return true;
            }
        } else if (key == "learning_map") {
            for (const auto &entry : kv.second) {
                if (entry.first.Scalar().find('-') != std::string::npos) return true;
            }
        }
    }
    return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
    using namespace sage_icp;
    static const fs::path dir = [] {
        auto p = fuzz::scratchPath("segmenter_config", "");
        fs::create_directories(p);
        fuzz::removeAtExit(p);
        return p;
    }();
    const fs::path file = dir / "config.yaml";
    const fs::path copy = dir / "written.yaml";
    fuzz::writeFile(file, data, size);

    SegmenterConfig config;
    if (!readsOrRejects(file, config)) return 0;
    checkAccepted(config);
    if (hasNegativeId(file)) fuzz::finding("accepted a negative id (wrapped to unsigned)");

    const std::string text = write(config);
    fuzz::writeFile(copy, text.data(), text.size());
    SegmenterConfig again;
    if (!readsOrRejects(copy, again)) fuzz::finding("a written config does not read back");
    if (!same(config, again)) fuzz::finding("writing and reading a config changed it");
    return 0;
}
