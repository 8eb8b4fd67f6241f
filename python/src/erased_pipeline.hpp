// The Python module's view of a pipeline: one abstract interface over every configuration
// (presets.hpp) and every NumPy point layout the module reads without a copy. Each layout's
// instantiations live in their own translation unit (pipeline_<layout>.cpp) so that they compile
// in parallel.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sage_icp/io/kitti.hpp"
#include "sage_icp/labelled_cloud.hpp"
#include "sage_icp/pipeline.hpp"
#include "sage_icp/presets.hpp"
#include "sage_icp/settings.hpp"

namespace sage_icp::python {

/// Rows of a C-contiguous (N, 3) or (N, 4) float32 / float64 array.
struct Float32x3 {
    float x, y, z;
};
struct Float64x3 {
    double x, y, z;
};
struct Float64x4 {
    double x, y, z, w;
};
using Float32x4 = io::KittiPoint;  // x, y, z, intensity: the tool's own point type
static_assert(sizeof(Float32x3) == 12 && sizeof(Float64x3) == 24 && sizeof(Float64x4) == 32 &&
                  sizeof(Float32x4) == 16,
              "point structs must match NumPy rows");

enum class Layout { kFloat32x3, kFloat32x4, kFloat64x3, kFloat64x4 };

inline const char *toString(Layout l) {
    switch (l) {
        case Layout::kFloat32x3:
            return "float32 (N, 3)";
        case Layout::kFloat32x4:
            return "float32 (N, 4)";
        case Layout::kFloat64x3:
            return "float64 (N, 3)";
        case Layout::kFloat64x4:
            return "float64 (N, 4)";
    }
    return "unknown";
}

using Settings = std::vector<std::pair<std::string, SettingValue>>;

class ErasedPipeline {
  public:
    virtual ~ErasedPipeline() = default;
    /// `points` holds n rows of the layout the pipeline was made for.
    virtual FrameResult registerFrame(const void *points,
                                      std::size_t n,
                                      const std::uint32_t *labels,
                                      const double *times) = 0;
    virtual LabelledCloud localMap() const = 0;
    virtual Settings settings() const = 0;
    virtual void setMotionPrior(const Eigen::Isometry3d &delta) = 0;
};

template <class Point, class Pipeline>
class ErasedPipelineImpl final : public ErasedPipeline {
  public:
    explicit ErasedPipelineImpl(const typename Pipeline::Config &config) : pipeline_(config) {}
    FrameResult registerFrame(const void *points,
                              std::size_t n,
                              const std::uint32_t *labels,
                              const double *times) override {
        return pipeline_.registerFrame(static_cast<const Point *>(points), n, labels, times);
    }
    LabelledCloud localMap() const override { return pipeline_.map().points(); }
    void setMotionPrior(const Eigen::Isometry3d &delta) override {
        pipeline_.setMotionPrior(delta);
    }
    Settings settings() const override {
        Settings out;
        for (const SettingInfo &info : settingKeys()) {
            SettingValue v;
            if (getSetting(pipeline_.config(), info.key, v)) out.emplace_back(info.key, v);
        }
        return out;
    }

  private:
    Pipeline pipeline_;
};

/// The configuration `name` with `settings` applied on top of its preset values, for points of
/// type Point. Throws std::invalid_argument (SettingError for settings) for bad names and values.
template <class Point>
std::unique_ptr<ErasedPipeline> makeErasedPipeline(const std::string &name,
                                                   const Settings &settings) {
    std::unique_ptr<ErasedPipeline> out;
    visitConfiguration<Point>(name, PresetOptions{}, [&](auto &preset) {
        using Pipeline = std::decay_t<decltype(preset)>;
        typename Pipeline::Config config = preset.config();
        for (const auto &[key, value] : settings) applySetting(config, key, value);
        out = std::make_unique<ErasedPipelineImpl<Point, Pipeline>>(config);
    });
    return out;
}

std::unique_ptr<ErasedPipeline> makeFloat32x3(const std::string &name, const Settings &settings);
std::unique_ptr<ErasedPipeline> makeFloat32x4(const std::string &name, const Settings &settings);
std::unique_ptr<ErasedPipeline> makeFloat64x3(const std::string &name, const Settings &settings);
std::unique_ptr<ErasedPipeline> makeFloat64x4(const std::string &name, const Settings &settings);

inline std::unique_ptr<ErasedPipeline> makePipeline(Layout layout,
                                                    const std::string &name,
                                                    const Settings &settings) {
    switch (layout) {
        case Layout::kFloat32x3:
            return makeFloat32x3(name, settings);
        case Layout::kFloat32x4:
            return makeFloat32x4(name, settings);
        case Layout::kFloat64x3:
            return makeFloat64x3(name, settings);
        case Layout::kFloat64x4:
            return makeFloat64x4(name, settings);
    }
    return nullptr;
}

}  // namespace sage_icp::python
