// Helpers shared by the tests: where the real data is, and skipping when it is absent.
#pragma once

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace sage_icp::test {

/// ../shared/data beside the project, or $SAGE_ICP_DATA_DIR.
inline std::filesystem::path dataDir() {
    if (const char *env = std::getenv("SAGE_ICP_DATA_DIR")) return env;
    return SAGE_ICP_DEFAULT_DATA_DIR;
}

inline bool haveData(const std::filesystem::path &relative) {
    return std::filesystem::exists(dataDir() / relative);
}

}  // namespace sage_icp::test

/// Ends the current test case with a visible warning when the shared data is missing (a user's
/// clone has no ../shared). In CI the data is present and the test runs.
#define SAGE_ICP_REQUIRE_DATA(relative)                                                          \
    do {                                                                                         \
        if (!::sage_icp::test::haveData(relative)) {                                             \
            WARN("SKIPPED: " << (::sage_icp::test::dataDir() / (relative)).string()              \
                             << " not found (set SAGE_ICP_DATA_DIR or clone beside ../shared)"); \
            return;                                                                              \
        }                                                                                        \
    } while (false)
