// The KISS-ICP composition on the real KITTI frames of sequence 00 (../shared/data).
#include <catch2/catch.hpp>

#include "sage_icp/io/kitti.hpp"
#include "sage_icp/io/kitti_sequence.hpp"
#include "sage_icp/kiss_icp.hpp"
#include "test_support.hpp"

using namespace sage_icp;

namespace {

std::vector<Eigen::Isometry3d> runKiss(const io::KittiSequence &seq, int threads) {
    KissICP<io::KittiPoint>::Config config;
    config.pipeline.preprocess.kitti_vertical_correction = true;
    config.pipeline.num_threads = threads;
    KissICP<io::KittiPoint> icp(config);
    std::vector<Eigen::Isometry3d> poses;
    for (std::size_t i = 0; i < seq.size(); ++i) {
        const FrameResult r = icp.registerFrame(seq.scan(i));
        CHECK((i == 0 ? r.status == FrameStatus::kFirstFrame : r.status == FrameStatus::kOk));
        poses.push_back(r.pose);
    }
    return poses;
}

}  // namespace

TEST_CASE("kiss on real KITTI 00 frames follows the ground truth and KISS-ICP 1.2.3",
          "[kitti][data]") {
    SAGE_ICP_REQUIRE_DATA("kitti/sequences/00/velodyne");
    const io::KittiSequence seq(test::dataDir() / "kitti/sequences/00");
    REQUIRE(seq.size() == 11);
    const auto poses = runKiss(seq, 0);
    const auto gt = io::toLidarFrame(
        std::vector<Eigen::Isometry3d>(seq.poses().begin(), seq.poses().begin() + 11), seq.Tr());

    // Steps of KISS-ICP 1.2.3 itself on these frames (its Python pipeline, KITTI correction on).
    // Within 3 cm (issue 16's tolerance), not 1 cm: the downsampling emits its points in its own
    // order, not in KISS-ICP's hash-table order, which changes which points the 1.5 v pass keeps
    // (bench/run_kiss_equivalence.py measures the poses against KISS-ICP itself).
    const double kiss_steps[] = {0.701, 0.727, 0.705, 0.738, 0.743,
                                 0.763, 0.772, 0.805, 0.813, 0.805};
    for (std::size_t i = 1; i < poses.size(); ++i) {
        const Eigen::Isometry3d step = poses[i - 1].inverse() * poses[i];
        const Eigen::Isometry3d gt_step = gt[i - 1].inverse() * gt[i];
        INFO("frame " << i << " step " << step.translation().norm());
        // The ground truth advances a constant 0.86 m here while the car accelerates (data README).
        CHECK((step.translation() - gt_step.translation()).norm() < 0.2);
        CHECK(step.translation().norm() == Approx(kiss_steps[i - 1]).margin(0.03));
    }
    CHECK((poses.back().translation() - gt.back().translation()).norm() < 1.5);
}

TEST_CASE("real KITTI poses are bit-identical across runs and thread counts",
          "[kitti][data][determinism]") {
    SAGE_ICP_REQUIRE_DATA("kitti/sequences/00/velodyne");
    const io::KittiSequence seq(test::dataDir() / "kitti/sequences/00");
    const auto one = runKiss(seq, 1);
    const auto two = runKiss(seq, 2);
    REQUIRE(one.size() == two.size());
    for (std::size_t i = 0; i < one.size(); ++i) CHECK(one[i].matrix() == two[i].matrix());
}
