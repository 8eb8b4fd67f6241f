// libFuzzer harness for io::readKittiTimes (`times.txt`: one timestamp per line). Properties of an
// accepted file: between one and (number of lines) timestamps, all finite. The reader does not
// require increasing times; the harness does not either (see the pipeline tests for what repeated
// or out-of-order times do).
#include <cmath>
#include <cstdint>

#include "fuzz_kitti_text.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
    using namespace sage_icp;
    static const std::filesystem::path file = [] {
        auto p = fuzz::scratchPath("times", ".txt");
        fuzz::removeAtExit(p);
        return p;
    }();
    fuzz::writeFile(file, data, size);

    std::vector<double> times;
    if (!fuzz::readsOrRejects(file, [&] { times = io::readKittiTimes(file); })) return 0;
    if (times.empty() || times.size() > fuzz::lineCount(data, size)) {
        fuzz::finding("timestamp count is not between 1 and the number of lines");
    }
    for (double t : times) {
        if (!std::isfinite(t)) fuzz::finding("a timestamp is not finite");
    }
    return 0;
}
