// The Segmenter seam (include/sage_icp/segmenter.hpp), with stand-in segmenters: no OpenCV here.
// The ONNX example's tests are in test_onnx_segmenter.cpp.
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "sage_icp/sage_icp.hpp"
#include "sage_icp/segmenter.hpp"
#include "synthetic_scene.hpp"

namespace {

using sage_icp::SegmenterPoint;

/// Labels by height, so the test knows every expected label: ground (z < -1.2) road, else building.
class HeightSegmenter : public sage_icp::Segmenter {
  public:
    explicit HeightSegmenter(std::uint32_t above = 50, std::size_t drop = 0)
        : above_(above), drop_(drop) {}
    void segment(const SegmenterPoint *p, std::size_t n, std::vector<std::uint32_t> &out) override {
        out.resize(n - std::min(n, drop_));
        for (std::size_t i = 0; i < out.size(); ++i) out[i] = p[i].z < -1.2f ? 40u : above_;
        remissions.assign(n, 0.0f);
        for (std::size_t i = 0; i < n; ++i) remissions[i] = p[i].remission;
    }
    std::string name() const override { return "height"; }
    std::vector<float> remissions;

  private:
    std::uint32_t above_;
    std::size_t drop_;
};

}  // namespace

TEST_CASE("SegmentingPipeline hands one label per point, in order, to the pipeline",
          "[segmenter]") {
    const auto scene = sage_icp::test::syntheticScene(7, 2);
    HeightSegmenter seg;
    sage_icp::SageICP<sage_icp::test::LabelledPoint> sage;
    sage_icp::SegmentingPipeline<decltype(sage)> chain(seg, sage);
    const auto r = chain.registerFrame(scene.data(), scene.size());
    REQUIRE(chain.lastLabels().size() == scene.size());
    for (std::size_t i = 0; i < scene.size(); ++i) {
        REQUIRE(chain.lastLabels()[i] == (scene[i].z < -1.2f ? 40u : 50u));
    }
    CHECK(r.preprocess.input == scene.size());
    CHECK(r.preprocess.label_dropped == 0);
    CHECK(chain.lastSegmentationMs() >= 0.0);
}

TEST_CASE("SegmentingPipeline: the labels are the segmenter's, not the point's own",
          "[segmenter]") {
    // Person (30) is dropped by SemanticKittiLabels: every non-ground point must disappear,
    // although each synthetic point carries its own (non-person) label member.
    const auto scene = sage_icp::test::syntheticScene(7, 2);
    std::size_t above = 0;
    for (const auto &p : scene) above += p.z < -1.2f ? 0 : 1;
    REQUIRE(above > 0);
    HeightSegmenter person(30);
    sage_icp::SageICP<sage_icp::test::LabelledPoint> sage;
    sage_icp::SegmentingPipeline<decltype(sage)> chain(person, sage);
    CHECK(chain.registerFrame(scene).preprocess.label_dropped == above);

    // KISS-ICP ignores labels: the same segmenter drops nothing there (any instantiation works).
    sage_icp::KissICP<sage_icp::test::LabelledPoint> kiss;
    sage_icp::SegmentingPipeline<decltype(kiss)> plain(person, kiss);
    CHECK(plain.registerFrame(scene).preprocess.label_dropped == 0);
}

TEST_CASE("SegmentingPipeline rejects a segmenter that returns the wrong number of labels",
          "[segmenter]") {
    const auto scene = sage_icp::test::syntheticScene(7, 1);
    HeightSegmenter short_by_one(50, 1);
    sage_icp::SageICP<sage_icp::test::LabelledPoint> sage;
    sage_icp::SegmentingPipeline<decltype(sage)> chain(short_by_one, sage);
    REQUIRE_THROWS_WITH(chain.registerFrame(scene),
                        Catch::Contains("labels for") && Catch::Contains("height"));
}

TEST_CASE("toSegmenterPoints reads intensity or reflectance, else remission 0", "[segmenter]") {
    struct WithIntensity {
        float x, y, z, intensity;
    };
    struct WithReflectance {
        double x, y, z, reflectance;
    };
    struct Bare {
        float x, y, z;
    };
    std::vector<SegmenterPoint> out;
    const WithIntensity a[] = {{1, 2, 3, 0.25f}};
    sage_icp::toSegmenterPoints(a, 1, out);
    CHECK(out[0].x == 1.0f);
    CHECK(out[0].z == 3.0f);
    CHECK(out[0].remission == 0.25f);
    const WithReflectance b[] = {{1, 2, 3, 0.5}};
    sage_icp::toSegmenterPoints(b, 1, out);
    CHECK(out[0].remission == 0.5f);
    const Bare c[] = {{4, 5, 6}, {7, 8, 9}};
    sage_icp::toSegmenterPoints(c, 2, out);
    REQUIRE(out.size() == 2);
    CHECK(out[1].y == 8.0f);
    CHECK(out[1].remission == 0.0f);
}
