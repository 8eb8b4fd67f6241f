// Shared by the text-file harnesses (poses.txt, calib.txt, times.txt): line counting for the
// "at most one record per line" property.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace sage_icp::fuzz {

/// Lines as std::getline sees them: one per '\n', plus a last one without '\n'.
inline std::size_t lineCount(const std::uint8_t *data, std::size_t size) {
    const auto newlines = static_cast<std::size_t>(std::count(data, data + size, '\n'));
    return newlines + ((size > 0 && data[size - 1] != '\n') ? 1 : 0);
}

}  // namespace sage_icp::fuzz
