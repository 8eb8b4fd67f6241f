// libFuzzer harness for io::KittiSequence: the fuzz input chooses which files of a sequence
// directory exist (0-3 scans, labels, poses.txt or the ../../poses/NN.txt fallback, calib.txt,
// times.txt, stray files) and their contents. Properties: the constructor either throws a
// KittiFormatError naming a path inside the tree, or the sequence has one frame per regular .bin
// file, in name order, at least one pose and timestamp per scan when present, and every frame's
// scan and labels either read (one label per point) or fail with a KittiFormatError.
#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "fuzz_support.hpp"
#include "sage_icp/io/kitti_sequence.hpp"

namespace {

void writeString(const std::filesystem::path &file, const std::string &bytes) {
    std::filesystem::create_directories(file.parent_path());
    sage_icp::fuzz::writeFile(file, bytes.data(), bytes.size());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
    using namespace sage_icp;
    namespace fs = std::filesystem;
    static const fs::path root = [] {
        auto p = fuzz::scratchPath("sequence", "");
        fuzz::removeAtExit(p);
        return p;
    }();
    const fs::path dir = root / "sequences" / "00";
    fs::remove_all(root);
    fs::create_directories(dir / "velodyne");

    FuzzedDataProvider in(data, size);
    const auto flags = in.ConsumeIntegral<std::uint16_t>();
    const int num_scans = flags & 3;
    for (int i = 0; i < num_scans; ++i) {
        const std::string name = "00000" + std::to_string(i);
        writeString(dir / "velodyne" / (name + ".bin"), in.ConsumeRandomLengthString(1024));
        if (flags & 4) {
            writeString(dir / "labels" / (name + ".label"), in.ConsumeRandomLengthString(256));
        }
    }
    if (flags & 8) writeString(dir / "poses.txt", in.ConsumeRandomLengthString(2048));
    if (flags & 16) writeString(root / "sequences" / "poses" / "00.txt", "not a pose file\n");
    if (flags & 32) writeString(root / "poses" / "00.txt", in.ConsumeRandomLengthString(2048));
    if (flags & 64) writeString(dir / "calib.txt", in.ConsumeRandomLengthString(2048));
    if (flags & 128) writeString(dir / "times.txt", in.ConsumeRandomLengthString(1024));
    if (flags & 256) {  // things the scan listing must skip
        writeString(dir / "velodyne" / "README", "not a scan");
        fs::create_directories(dir / "velodyne" / "999999.bin");
    }
    // The constructor normalises a trailing separator; give it both forms.
    const fs::path given = (flags & 512) ? fs::path(dir.string() + "/") : dir;

    std::optional<io::KittiSequence> seq;
    if (!fuzz::readsOrRejects(root, [&] { seq.emplace(given); })) return 0;
    if (static_cast<int>(seq->size()) != num_scans) fuzz::finding("wrong number of frames");
    if (seq->directory() != dir) fuzz::finding("directory() is not the normalised path");
    for (std::size_t i = 0; i + 1 < seq->size(); ++i) {
        if (!(seq->scanPath(i) < seq->scanPath(i + 1))) fuzz::finding("scans not in name order");
    }
    try {
        seq->scanPath(seq->size());
        fuzz::finding("scanPath(size()) did not throw");
    } catch (const std::out_of_range &) {
    }
    if (seq->hasPoses() && seq->poses().size() < seq->size())
        fuzz::finding("fewer poses than scans");
    if (!seq->hasPoses() && fuzz::readsOrRejects(root, [&] { seq->poses(); })) {
        fuzz::finding("poses() without a poses file did not throw");
    }
    if (seq->hasTimes() && seq->times().size() < seq->size())
        fuzz::finding("fewer times than scans");
    if (seq->hasCalib() && !seq->Tr().matrix().allFinite()) fuzz::finding("Tr is not finite");
    for (std::size_t i = 0; i < seq->size(); ++i) {
        std::vector<io::KittiPoint> scan;
        const bool scan_ok = fuzz::readsOrRejects(root, [&] { scan = seq->scan(i); });
        std::vector<std::uint32_t> labels;
        const bool labels_ok = fuzz::readsOrRejects(root, [&] { labels = seq->labels(i); });
        if (labels_ok && (!scan_ok || labels.size() != scan.size())) {
            fuzz::finding("labels accepted for an unreadable scan or with a different count");
        }
    }
    return 0;
}
