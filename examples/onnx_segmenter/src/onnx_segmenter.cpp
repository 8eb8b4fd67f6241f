// OnnxSegmenter's OpenCV side: loading and checking the network, and one forward pass per scan.
#include "sage_icp_onnx/onnx_segmenter.hpp"

#include <algorithm>
#include <chrono>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/dnn.hpp>
#include <sstream>
#include <stdexcept>

namespace sage_icp::onnx {

namespace {
std::string shapeString(const cv::Mat &m) {
    std::ostringstream s;
    for (int d = 0; d < m.dims; ++d) s << (d ? " x " : "") << m.size[d];
    return s.str();
}
}  // namespace

struct OnnxSegmenter::Impl {
    SegmenterConfig config;
    cv::dnn::Net net;
    cv::Mat blob, logits;
    RangeProjection projection;
    std::vector<std::int32_t> pixel_class, point_class;
    std::vector<float> best_logit;  // per pixel, the arg-max's running maximum
    double inference_ms = 0.0;

    void forward() {
        const auto t0 = std::chrono::steady_clock::now();
        net.setInput(blob);
        logits = net.forward();
        inference_ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
    }
};

OnnxSegmenter::OnnxSegmenter(const SegmenterConfig &config) : impl_(std::make_unique<Impl>()) {
    Impl &m = *impl_;
    m.config = config;
    const std::string file = config.model_file.string();
    if (!std::filesystem::is_regular_file(config.model_file)) {
        throw std::runtime_error("OnnxSegmenter: model file " + file + " not found");
    }
    try {
        m.net = cv::dnn::readNetFromONNX(file);
    } catch (const cv::Exception &e) {
        throw std::runtime_error("OnnxSegmenter: cannot read ONNX model " + file + ": " + e.what());
    }
    if (m.net.empty()) throw std::runtime_error("OnnxSegmenter: " + file + " holds no network");
    m.net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    m.net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);

    // One dry run on the configured input tells whether the shapes agree, before the first scan.
    const int H = config.projection.height, W = config.projection.width;
    const int in_shape[4] = {1, kNumChannels, H, W};
    m.blob.create(4, in_shape, CV_32F);
    m.blob.setTo(0.0f);
    const std::string expected_in = "1 x " + std::to_string(kNumChannels) + " x " +
                                    std::to_string(H) + " x " + std::to_string(W);
    try {
        m.forward();
    } catch (const cv::Exception &e) {
        throw std::runtime_error("OnnxSegmenter: model " + file + " does not accept the input " +
                                 expected_in +
                                 " (range, x, y, z, remission) set by the config: " + e.what());
    }
    const std::string expected_out = "1 x " + std::to_string(config.numClasses()) + " x " +
                                     std::to_string(H) + " x " + std::to_string(W);
    if (m.logits.dims != 4 || m.logits.size[0] != 1 || m.logits.size[1] != config.numClasses() ||
        m.logits.size[2] != H || m.logits.size[3] != W) {
        throw std::runtime_error("OnnxSegmenter: model " + file + " outputs " +
                                 shapeString(m.logits) + " for input " + expected_in +
                                 ", the config expects " + expected_out +
                                 " (one logit per learning_map_inv class per pixel)");
    }
}

OnnxSegmenter::~OnnxSegmenter() = default;

void OnnxSegmenter::segment(const SegmenterPoint *points,
                            std::size_t n,
                            std::vector<std::uint32_t> &labels) {
    Impl &m = *impl_;
    const SegmenterConfig &c = m.config;
    // The loops around the network run on OpenCV's thread pool, the network's own.
    const ForRange for_range = [](std::size_t count, const RangeBody &body) {
        cv::parallel_for_(cv::Range(0, static_cast<int>(count)), [&](const cv::Range &r) {
            body(static_cast<std::size_t>(r.start), static_cast<std::size_t>(r.end));
        });
    };
    project(points, n, c.projection, m.projection, for_range);
    const std::size_t plane = m.projection.owner.size();
    const std::int32_t *owner = m.projection.owner.data();
    float *in = m.blob.ptr<float>();
    for_range(plane, [&](std::size_t begin, std::size_t end) {
        for (int ch = 0; ch < kNumChannels; ++ch) {
            const float mean = c.mean[static_cast<std::size_t>(ch)];
            const float inv_std = 1.0f / c.std[static_cast<std::size_t>(ch)];
            const float *raw = m.projection.channels.data() + ch * plane;
            float *dst = in + ch * plane;
            for (std::size_t p = begin; p < end; ++p) {
                dst[p] = owner[p] >= 0 ? (raw[p] - mean) * inv_std : 0.0f;
            }
        }
    });
    try {
        m.forward();
    } catch (const cv::Exception &e) {
        throw std::runtime_error("OnnxSegmenter (" + name() + "): inference failed: " + e.what());
    }
    // Arg-max over classes, only where a point owns the pixel: class by class over a range of
    // pixels (contiguous, so it vectorises), strictly greater wins, so ties keep the lower class.
    const int C = c.numClasses();
    const float *logits = m.logits.ptr<float>();
    m.pixel_class.resize(plane);
    m.best_logit.resize(plane);
    std::int32_t *pixel_class = m.pixel_class.data();
    float *best = m.best_logit.data();
    for_range(plane, [&](std::size_t begin, std::size_t end) {
        std::copy(logits + begin, logits + end, best + begin);
        std::fill(pixel_class + begin, pixel_class + end, 0);
        for (int k = 1; k < C; ++k) {
            const float *row = logits + static_cast<std::size_t>(k) * plane;
            for (std::size_t p = begin; p < end; ++p) {
                if (row[p] > best[p]) {
                    best[p] = row[p];
                    pixel_class[p] = k;
                }
            }
        }
        for (std::size_t p = begin; p < end; ++p) {
            if (owner[p] < 0) pixel_class[p] = -1;
        }
    });
    backProject(m.projection, m.pixel_class.data(), C, c.back_projection, m.point_class, for_range);
    labels.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::int32_t k = m.point_class[i];
        labels[i] = k < 0 ? 0u : c.class_to_id[static_cast<std::size_t>(k)];
    }
}

std::string OnnxSegmenter::name() const {
    const auto &c = impl_->config;
    return "onnx:" + c.model_file.string() + " (" + std::to_string(c.projection.height) + " x " +
           std::to_string(c.projection.width) + ", " + std::to_string(c.numClasses()) + " classes)";
}

const std::vector<std::int32_t> &OnnxSegmenter::lastClasses() const {
    return impl_->point_class;
}
const RangeProjection &OnnxSegmenter::lastProjection() const {
    return impl_->projection;
}
double OnnxSegmenter::lastInferenceMs() const {
    return impl_->inference_ms;
}
const SegmenterConfig &OnnxSegmenter::config() const {
    return impl_->config;
}

std::unique_ptr<OnnxSegmenter> loadOnnxSegmenter(const std::filesystem::path &model_dir) {
    if (!std::filesystem::is_directory(model_dir)) {
        throw std::runtime_error("loadOnnxSegmenter: model directory " + model_dir.string() +
                                 " not found");
    }
    return std::make_unique<OnnxSegmenter>(loadSegmenterConfig(model_dir / "config.yaml"));
}

}  // namespace sage_icp::onnx
