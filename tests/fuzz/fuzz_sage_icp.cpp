// libFuzzer harness: fuzz bytes as a labelled point cloud through two frames of the default
// SageICP (SemanticKITTI labels, class-wise downsampling, semantic association, adaptive voxel
// map, dynamic instance removal); layout and properties in fuzz_pipeline.hpp.
#include "fuzz_pipeline.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
    sage_icp::fuzz::runTwoFrames<sage_icp::SageICP<sage_icp::io::KittiPoint>>(data, size);
    return 0;
}
