// Levelling KITTI's ground-truth heights where a drive revisits a place (see level_revisits.hpp).
#include "level_revisits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "grid_key.hpp"

namespace sage_icp::sim::detail {

// KITTI's ground truth (GPS/INS) disagrees in height by up to a few metres where a sequence
// revisits a place (00 at frame 1400 is 1.8 m below frame 550), so a world laid out along it
// could not look the same twice. Where a pose comes within 5 m of a pose driven at least 60 m
// earlier, its height is set to that pose's; in between, the correction ramps to zero over
// 150 m of path. Slopes change by well under 1 %; the written poses are the corrected ones.
void levelRevisits(std::vector<Eigen::Isometry3d> &poses) {
    const std::size_t n = poses.size();
    std::vector<double> cum(n, 0.0);
    for (std::size_t i = 1; i < n; ++i) {
        cum[i] =
            cum[i - 1] + (poses[i].translation() - poses[i - 1].translation()).head<2>().norm();
    }
    constexpr double kNear = 5.0, kApart = 60.0, kRamp = 150.0, kCell = 5.0;
    std::unordered_map<std::int64_t, std::vector<std::size_t>> grid;
    const auto key = [](double x, double y) {
        return gridKey(static_cast<std::int64_t>(std::floor(x / kCell)),
                       static_cast<std::int64_t>(std::floor(y / kCell)));
    };
    // For each pose, the nearest earlier pose (by path) that is a revisit of the same place.
    std::vector<std::ptrdiff_t> partner(n, -1);
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d p = poses[i].translation();
        double best = kNear;
        for (int dx = -1; dx <= 1; ++dx) {
            for (int dy = -1; dy <= 1; ++dy) {
                const auto it = grid.find(key(p.x() + dx * kCell, p.y() + dy * kCell));
                if (it == grid.end()) continue;
                for (const std::size_t j : it->second) {
                    const double d = (poses[j].translation() - p).head<2>().norm();
                    if (cum[i] - cum[j] > kApart && d < best) {
                        best = d;
                        partner[i] = static_cast<std::ptrdiff_t>(j);
                    }
                }
            }
        }
        grid[key(p.x(), p.y())].push_back(i);
    }
    std::vector<double> raw(n), delta(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) raw[i] = poses[i].translation().z();
    // Anchors depend on earlier corrected heights, which may ramp towards later anchors:
    // a few fixed-point sweeps settle it.
    for (int sweep = 0; sweep < 8; ++sweep) {
        std::vector<double> target(n, 0.0);
        for (std::size_t i = 0; i < n; ++i) {
            if (partner[i] >= 0)
                target[i] = raw[static_cast<std::size_t>(partner[i])] +
                            delta[static_cast<std::size_t>(partner[i])] - raw[i];
        }
        std::ptrdiff_t prev = -1;
        for (std::size_t i = 0; i < n; ++i) {
            if (partner[i] >= 0) {
                delta[i] = target[i];
                prev = static_cast<std::ptrdiff_t>(i);
                continue;
            }
            std::size_t next = i;
            while (next < n && partner[next] < 0 && cum[next] - cum[i] < kRamp) ++next;
            const bool has_prev = prev >= 0 && cum[i] - cum[static_cast<std::size_t>(prev)] < kRamp;
            const bool has_next = next < n && partner[next] >= 0;
            const double d_prev = has_prev ? target[static_cast<std::size_t>(prev)] : 0.0;
            const double d_next = has_next ? target[next] : 0.0;
            if (has_prev && has_next) {  // between two revisits: interpolate
                const double a = (cum[i] - cum[static_cast<std::size_t>(prev)]) /
                                 std::max(1e-9, cum[next] - cum[static_cast<std::size_t>(prev)]);
                delta[i] = (1.0 - a) * d_prev + a * d_next;
            } else if (has_prev) {  // ramp out
                delta[i] = d_prev * (1.0 - (cum[i] - cum[static_cast<std::size_t>(prev)]) / kRamp);
            } else if (has_next) {  // ramp in
                delta[i] = d_next * (1.0 - (cum[next] - cum[i]) / kRamp);
            } else {
                delta[i] = 0.0;
            }
        }
    }
    for (std::size_t i = 0; i < n; ++i) poses[i].translation().z() += delta[i];
}

}  // namespace sage_icp::sim::detail
