// libFuzzer harness for io::readKittiCalibTr (the `Tr:` line of a KITTI odometry `calib.txt`).
// Properties of an accepted file: it contains a "Tr:" token, the transform is finite and its
// homogeneous row is exactly (0 0 0 1).
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
    using namespace sage_icp;
    static const std::filesystem::path file = [] {
        auto p = fuzz::scratchPath("calib", ".txt");
        fuzz::removeAtExit(p);
        return p;
    }();
    fuzz::writeFile(file, data, size);

    Eigen::Isometry3d Tr;
    if (!fuzz::readsOrRejects(file, [&] { Tr = io::readKittiCalibTr(file); })) return 0;
    const std::string text(reinterpret_cast<const char *>(data), size);
    if (text.find("Tr:") == std::string::npos) fuzz::finding("accepted a file without 'Tr:'");
    if (!Tr.matrix().allFinite()) fuzz::finding("Tr is not finite");
    if (Tr.matrix().row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
        fuzz::finding("the homogeneous row of Tr is not (0 0 0 1)");
    }
    return 0;
}
