// Shared by the libFuzzer harnesses: the KITTI readers take paths, so every input is written to a
// temp file first. One file (or directory) per process, named with the pid, so `-jobs`/`-fork`
// workers never share one; it is removed when the process exits.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sage_icp/io/kitti.hpp"

namespace sage_icp::fuzz {

/// A per-process scratch path under the system temp dir, e.g. /tmp/sage_icp_fuzz_scan_1234.bin.
inline std::filesystem::path scratchPath(const std::string &name, const std::string &extension) {
    return std::filesystem::temp_directory_path() /
           ("sage_icp_fuzz_" + name + "_" + std::to_string(::getpid()) + extension);
}

/// Removes `path` (file or directory tree) at exit; any number of paths per harness.
inline void removeAtExit(const std::filesystem::path &path) {
    static std::vector<std::filesystem::path> to_remove;
    if (to_remove.empty()) {
        std::atexit([] {
            std::error_code ec;
            for (const auto &p : to_remove) std::filesystem::remove_all(p, ec);
        });
    }
    to_remove.push_back(path);
}

/// Overwrites `file` with exactly `size` bytes; a failure here is the harness's, not a finding.
inline void writeFile(const std::filesystem::path &file, const void *data, std::size_t size) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(static_cast<const char *>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) {
        std::fprintf(stderr, "fuzz harness: cannot write %s\n", file.c_str());
        std::abort();
    }
}

/// A violated property of a reader's result: abort so libFuzzer saves the input as a crash.
[[noreturn]] inline void finding(const char *what) {
    std::fprintf(stderr, "FINDING: %s\n", what);
    std::abort();
}

/// Runs `read`; a KittiFormatError (the documented failure) is accepted and must name `file` or,
/// for a directory, a path inside it. Any other exception escapes to libFuzzer, which reports it
/// as a crash ("deadly signal" after std::terminate).
template <class Read>
bool readsOrRejects(const std::filesystem::path &file, Read &&read) {
    try {
        read();
        return true;
    } catch (const io::KittiFormatError &e) {
        if (e.file().string().rfind(file.string(), 0) != 0) {
            finding("KittiFormatError does not name the file that was read");
        }
        if (std::string(e.what()).rfind(e.file().string() + ": ", 0) != 0) {
            finding("KittiFormatError::what() does not start with '<path>: '");
        }
        return false;
    }
}

}  // namespace sage_icp::fuzz
