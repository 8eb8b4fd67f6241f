// A sage_icp::Segmenter running a RangeNet++ / SalsaNext-style range-image network exported to
// ONNX, on the CPU through OpenCV's DNN module (ONNX Runtime is not packaged for this system).
//
//   auto segmenter = sage_icp::onnx::loadOnnxSegmenter("examples/onnx_segmenter/model");
//   sage_icp::SegmentingPipeline<decltype(pipeline)> chain(*segmenter, pipeline);
//   chain.registerFrame(scan.data(), scan.size());
//
// Per scan: spherical projection (range_projection.hpp), 5-channel normalisation with the config's
// mean and std (0 where a pixel is empty, as RangeNet++), one forward pass, arg-max per pixel,
// back-projection to every point, class index -> SemanticKITTI id through learning_map_inv.
// The network must take 1 x 5 x height x width and return 1 x C x height x width logits with C
// the number of learning_map_inv entries; this is checked once at load time.
// OpenCV is hidden behind a pointer to implementation: including this header needs no OpenCV.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sage_icp/segmenter.hpp"
#include "sage_icp_onnx/segmenter_config.hpp"

namespace sage_icp::onnx {

class OnnxSegmenter : public Segmenter {
  public:
    /// Reads `config.model_file`; throws std::runtime_error naming the file and the problem.
    explicit OnnxSegmenter(const SegmenterConfig &config);
    ~OnnxSegmenter() override;
    OnnxSegmenter(const OnnxSegmenter &) = delete;
    OnnxSegmenter &operator=(const OnnxSegmenter &) = delete;

    void segment(const SegmenterPoint *points,
                 std::size_t n,
                 std::vector<std::uint32_t> &labels) override;
    std::string name() const override;

    /// Class index per point of the last scan (-1 for points without range), before mapping to
    /// SemanticKITTI ids: what the mIoU is computed on.
    const std::vector<std::int32_t> &lastClasses() const;
    const RangeProjection &lastProjection() const;
    double lastInferenceMs() const;  ///< forward pass only
    const SegmenterConfig &config() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// MODEL_DIR/config.yaml -> a ready segmenter (what `sage_icp_kitti --labels onnx:MODEL_DIR` uses).
std::unique_ptr<OnnxSegmenter> loadOnnxSegmenter(const std::filesystem::path &model_dir);

}  // namespace sage_icp::onnx
