// libFuzzer harness for io::readKittiScan (Velodyne `.bin`: 16-byte records of float32 x, y, z,
// reflectance). Properties: the reader accepts exactly the non-empty files whose size is a
// multiple of 16 and then returns their bytes unchanged; everything else is a KittiFormatError.
#include <cstdint>
#include <cstring>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
    using namespace sage_icp;
    static const std::filesystem::path file = [] {
        auto p = fuzz::scratchPath("scan", ".bin");
        fuzz::removeAtExit(p);
        return p;
    }();
    fuzz::writeFile(file, data, size);

    std::vector<io::KittiPoint> scan;
    const bool accepted = fuzz::readsOrRejects(file, [&] { scan = io::readKittiScan(file); });
    const bool well_formed = size > 0 && size % sizeof(io::KittiPoint) == 0;
    if (accepted != well_formed) fuzz::finding("accepted a malformed .bin or rejected a valid one");
    if (accepted && (scan.size() * sizeof(io::KittiPoint) != size ||
                     std::memcmp(scan.data(), data, size) != 0)) {
        fuzz::finding("the points read differ from the file's bytes");
    }
    return 0;
}
