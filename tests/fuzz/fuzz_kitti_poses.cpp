// libFuzzer harness for io::readKittiPoses and io::writeKittiPoses (`poses.txt`: one 3x4
// row-major matrix per line). Properties of an accepted file: at least one and at most one pose
// per line, every entry finite, the homogeneous row exactly (0 0 0 1); and writing the poses and
// reading them back returns them to 10 significant digits (the writer's %.9e).
#include <cmath>
#include <cstdint>

#include "fuzz_kitti_text.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
    using namespace sage_icp;
    static const std::filesystem::path file = [] {
        auto p = fuzz::scratchPath("poses", ".txt");
        fuzz::removeAtExit(p);
        return p;
    }();
    static const std::filesystem::path copy = [] {
        auto p = fuzz::scratchPath("poses_written", ".txt");
        fuzz::removeAtExit(p);
        return p;
    }();
    fuzz::writeFile(file, data, size);

    std::vector<Eigen::Isometry3d> poses;
    if (!fuzz::readsOrRejects(file, [&] { poses = io::readKittiPoses(file); })) return 0;
    if (poses.empty() || poses.size() > fuzz::lineCount(data, size)) {
        fuzz::finding("pose count is not between 1 and the number of lines");
    }
    bool representable = true;  // see the round trip below
    for (const auto &T : poses) {
        if (!T.matrix().allFinite()) fuzz::finding("a pose entry is not finite");
        if (T.matrix().row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
            fuzz::finding("the homogeneous row of a pose is not (0 0 0 1)");
        }
        // %.9e rounds to 10 significant digits: a value within 5e-10 of DBL_MAX rounds up past it
        // and its text no longer reads as a finite double. Such poses are not round-tripped.
        representable = representable && T.matrix().cwiseAbs().maxCoeff() < 1.7976931340e308;
    }
    if (!representable) return 0;

    io::writeKittiPoses(copy, poses);
    std::vector<Eigen::Isometry3d> again;
    if (!fuzz::readsOrRejects(copy, [&] { again = io::readKittiPoses(copy); })) {
        fuzz::finding("writeKittiPoses wrote a file that readKittiPoses rejects");
    }
    if (again.size() != poses.size()) fuzz::finding("the round trip changed the pose count");
    for (std::size_t i = 0; i < poses.size(); ++i) {
        const Eigen::Array<double, 4, 4> a = poses[i].matrix().array();
        const Eigen::Array<double, 4, 4> b = again[i].matrix().array();
        // 10 significant digits: relative error <= 5e-10; tiny absolute slack for subnormals.
        if (((a - b).abs() > 1e-9 * a.abs() + 1e-300).any()) {
            fuzz::finding("the round trip changed a pose by more than %.9e rounding");
        }
    }
    return 0;
}
