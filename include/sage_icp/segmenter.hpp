// The seam between a semantic segmentation network and SAGE-ICP. The pipeline consumes one
// SemanticKITTI label per point (paper Sec. III-A: "the semantic labels come from an off-the-shelf
// range-image network such as RangeNet++ / SalsaNext"); a `Segmenter` produces them from the raw
// scan, and `SegmentingPipeline` runs one ahead of any SageICP (or KissICP) instantiation.
//
// The library itself has no ML dependency: implementations live outside include/sage_icp/ (the
// OpenCV-DNN one is examples/onnx_segmenter/).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "sage_icp/point_traits.hpp"

namespace sage_icp {

/// What a segmenter sees of a point: position in the LiDAR frame [m] and remission (KITTI's
/// reflectance, nominally in [0, 1]; 0 when the point type carries none).
struct SegmenterPoint {
    float x, y, z, remission;
};

/// Contract of every Segmenter:
///  - `segment(points, n, labels)` resizes `labels` to exactly n and writes one label per point,
///    in the input order (label i belongs to point i). Nothing is dropped or reordered.
///  - a label is a SemanticKITTI semantic id in the low 16 bits (instance 0); 0 (unlabeled) is a
///    valid answer for points the segmenter cannot classify (e.g. no range, non-finite values).
///  - n == 0 is valid and yields no labels. Bad configuration is reported at construction; a
///    failure during inference throws std::runtime_error naming the segmenter.
///  - thread safety: `segment` is non-const and may reuse internal buffers and network state, so
///    one instance must not be called from two threads at once. Distinct instances are
///    independent. An implementation may use several threads inside one call.
class Segmenter {
  public:
    virtual ~Segmenter() = default;

    virtual void segment(const SegmenterPoint *points,
                         std::size_t n,
                         std::vector<std::uint32_t> &labels) = 0;

    /// Short human-readable description (model file, input size) for logs.
    virtual std::string name() const = 0;

    std::vector<std::uint32_t> segment(const std::vector<SegmenterPoint> &points) {
        std::vector<std::uint32_t> labels;
        segment(points.data(), points.size(), labels);
        return labels;
    }
};

namespace detail {
template <typename T, typename = void>
struct HasIntensity : std::false_type {};
template <typename T>
struct HasIntensity<T, std::void_t<decltype(std::declval<T>().intensity)>> : std::true_type {};
template <typename T, typename = void>
struct HasReflectance : std::false_type {};
template <typename T>
struct HasReflectance<T, std::void_t<decltype(std::declval<T>().reflectance)>> : std::true_type {};

/// Remission of a user point: member `intensity` or `reflectance` when there is one, else 0.
template <typename PointT>
float remissionOf(const PointT &p) {
    if constexpr (HasIntensity<PointT>::value) {
        return static_cast<float>(p.intensity);
    } else if constexpr (HasReflectance<PointT>::value) {
        return static_cast<float>(p.reflectance);
    } else {
        (void)p;
        return 0.0f;
    }
}
}  // namespace detail

/// Converts any point type with PointTraits into what a Segmenter reads.
template <typename PointT>
void toSegmenterPoints(const PointT *points, std::size_t n, std::vector<SegmenterPoint> &out) {
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const auto p = PointTraits<PointT>::position(points[i]);
        out[i] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()),
                  detail::remissionOf(points[i])};
    }
}

/// Runs a Segmenter ahead of a pipeline: each scan is labelled, then handed with its labels to
/// `pipeline.registerFrame(points, n, labels, times)`. Works with every SageICP instantiation
/// (the pipeline's LabelPolicy decides what the labels mean; KissICP ignores them). Both objects
/// are borrowed and must outlive the adapter; like the Segmenter, it is not thread-safe.
template <class Pipeline>
class SegmentingPipeline {
  public:
    SegmentingPipeline(Segmenter &segmenter, Pipeline &pipeline)
        : segmenter_(segmenter), pipeline_(pipeline) {}

    /// Labels the scan, then registers it. `times` (optional, one per point) is passed through.
    template <class PointT>
    auto registerFrame(const PointT *points, std::size_t n, const double *times = nullptr) {
        const auto t0 = std::chrono::steady_clock::now();
        toSegmenterPoints(points, n, scratch_);
        segmenter_.segment(scratch_.data(), n, labels_);
        if (labels_.size() != n) {
            throw std::runtime_error("SegmentingPipeline: segmenter '" + segmenter_.name() +
                                     "' returned " + std::to_string(labels_.size()) +
                                     " labels for " + std::to_string(n) + " points");
        }
        const auto t1 = std::chrono::steady_clock::now();
        segmentation_ms_ = std::chrono::duration<double, std::milli>(t1 - t0).count();
        return pipeline_.registerFrame(points, n, labels_.data(), times);
    }

    template <class Container>
    auto registerFrame(const Container &scan) {
        return registerFrame(scan.data(), scan.size());
    }

    /// The labels of the last scan (one per input point, input order).
    const std::vector<std::uint32_t> &lastLabels() const { return labels_; }
    /// Wall-clock time of the last segmentation (conversion + inference) [ms].
    double lastSegmentationMs() const { return segmentation_ms_; }
    Pipeline &pipeline() { return pipeline_; }

  private:
    Segmenter &segmenter_;
    Pipeline &pipeline_;
    std::vector<SegmenterPoint> scratch_;
    std::vector<std::uint32_t> labels_;
    double segmentation_ms_ = 0.0;
};

}  // namespace sage_icp
