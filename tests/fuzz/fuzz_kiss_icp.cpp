// libFuzzer harness: fuzz bytes as a point cloud through two frames of KissICP (layout and
// properties in fuzz_pipeline.hpp).
#include "fuzz_pipeline.hpp"
#include "sage_icp/kiss_icp.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
    sage_icp::fuzz::runTwoFrames<sage_icp::KissICP<sage_icp::io::KittiPoint>>(data, size);
    return 0;
}
