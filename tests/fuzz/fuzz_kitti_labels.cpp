// libFuzzer harness for io::readSemanticKittiLabels, without and with the expected-count check.
// Properties: the plain reader accepts exactly the non-empty files whose size is a multiple of 4
// and returns their words unchanged; the checked reader additionally throws a KittiFormatError
// naming the scan when the count differs. The expected count is taken from the first byte
// (n - 1, n, n + 1, or an arbitrary 32-bit value), so both outcomes are explored.
#include <cstdint>
#include <cstring>
#include <string>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
    using namespace sage_icp;
    static const std::filesystem::path file = [] {
        auto p = fuzz::scratchPath("labels", ".label");
        fuzz::removeAtExit(p);
        return p;
    }();
    fuzz::writeFile(file, data, size);

    std::vector<std::uint32_t> labels;
    const bool accepted =
        fuzz::readsOrRejects(file, [&] { labels = io::readSemanticKittiLabels(file); });
    const bool well_formed = size > 0 && size % sizeof(std::uint32_t) == 0;
    if (accepted != well_formed)
        fuzz::finding("accepted a malformed .label or rejected a valid one");
    if (accepted && (labels.size() * sizeof(std::uint32_t) != size ||
                     std::memcmp(labels.data(), data, size) != 0)) {
        fuzz::finding("the labels read differ from the file's bytes");
    }

    const std::size_t n = size / sizeof(std::uint32_t);
    std::size_t expected = n;
    if (size > 0) {
        const std::uint8_t mode = data[0] % 4;
        if (mode == 0 && n > 0) expected = n - 1;
        if (mode == 1) expected = n + 1;
        if (mode == 3 && size >= 4) {
            std::uint32_t word = 0;
            std::memcpy(&word, data, sizeof(word));
            expected = word;
        }
    }
    const std::filesystem::path scan_file = (size % 2) ? "velodyne/000042.bin" : "";
    std::vector<std::uint32_t> checked;
    try {
        checked = io::readSemanticKittiLabels(file, expected, scan_file);
        if (!accepted || expected != n) fuzz::finding("the count check accepted a wrong count");
        if (checked != labels) fuzz::finding("the checked reader returned different labels");
    } catch (const io::KittiFormatError &e) {
        if (e.file() != file) fuzz::finding("the count error does not name the label file");
        if (accepted && expected == n) fuzz::finding("the count check rejected a correct count");
        const std::string what = e.what();
        if (accepted && !scan_file.empty() && what.find(scan_file.string()) == std::string::npos) {
            fuzz::finding("the count error does not name the scan file");
        }
        if (accepted && what.find(std::to_string(expected)) == std::string::npos) {
            fuzz::finding("the count error does not state the expected count");
        }
    }
    return 0;
}
