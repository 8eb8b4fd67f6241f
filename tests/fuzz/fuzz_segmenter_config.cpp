// libFuzzer harness for onnx::loadSegmenterConfig, the reader of examples/onnx_segmenter's
// model/config.txt (header-only, no OpenCV: only the parser is fuzzed, not the network).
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

/// The config as a config file: doubles to 17 and floats to 9 significant digits (both exact).
std::string write(const SegmenterConfig &c) {
    std::string s = "model " + c.model_file.string() + "\n";
    s += "height " + std::to_string(c.projection.height) + "\n";
    s += "width " + std::to_string(c.projection.width) + "\n";
    s += "fov_up_deg " + number("%.17g", c.projection.fov_up_deg) + "\n";
    s += "fov_down_deg " + number("%.17g", c.projection.fov_down_deg) + "\n";
    s += "mean";
    for (float x : c.mean) s += " " + number("%.9g", x);
    s += "\nstd";
    for (float x : c.std) s += " " + number("%.9g", x);
    s += "\nlearning_map_inv";
    for (std::uint32_t id : c.class_to_id) s += " " + std::to_string(id);
    if (!c.id_to_class.empty()) {
        s += "\nlearning_map";
        for (const auto &[id, k] : c.id_to_class) {
            s += " " + std::to_string(id) + ":" + std::to_string(k);
        }
    }
    s += "\nknn_window " + std::to_string(c.back_projection.window) + "\n";
    s += "knn_k " + std::to_string(c.back_projection.k) + "\n";
    s += "knn_cutoff_m " + number("%.17g", c.back_projection.cutoff) + "\n";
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

/// Whether a learning_map_inv / learning_map line of `text` has a '-' in a value: a negative id
/// does not parse as an unsigned SemanticKITTI id and must be refused, not wrapped to 2^32 - n.
bool hasNegativeId(const std::uint8_t *data, std::size_t size) {
    std::istringstream text(std::string(reinterpret_cast<const char *>(data), size));
    std::string line;
    while (std::getline(text, line)) {
        if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
        std::istringstream words(line);
        std::string key;
        if ((words >> key) && (key == "learning_map_inv" || key == "learning_map") &&
            line.find('-') != std::string::npos) {
            return true;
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
    const fs::path file = dir / "config.txt";
    const fs::path copy = dir / "written.txt";
    fuzz::writeFile(file, data, size);

    SegmenterConfig config;
    if (!readsOrRejects(file, config)) return 0;
    checkAccepted(config);
    if (hasNegativeId(data, size)) fuzz::finding("accepted a negative id (wrapped to unsigned)");

    const std::string text = write(config);
    fuzz::writeFile(copy, text.data(), text.size());
    SegmenterConfig again;
    if (!readsOrRejects(copy, again)) fuzz::finding("a written config does not read back");
    if (!same(config, again)) fuzz::finding("writing and reading a config changed it");
    return 0;
}
