// Resampling of the ego path at whole-metre stations. Stations are aligned to integers of the
// global arc length so that a sub-range of a sequence samples exactly the same points as the whole.
#include "sage_icp_sim/path.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "grid_key.hpp"

namespace sage_icp::sim {

namespace {
constexpr double kGridCell = 8.0;
constexpr int kTangentHalfWindow = 3;  // m: heading from p(s+3) - p(s-3), robust to GT jitter
constexpr int kHeightHalfWindow = 6;   // m: road height smoothed over +-6 m
}  // namespace

std::int64_t Path::cellKey(const Eigen::Vector2d &p) {
    const auto ix = static_cast<std::int64_t>(std::floor(p.x() / kGridCell));
    const auto iy = static_cast<std::int64_t>(std::floor(p.y() / kGridCell));
    return detail::gridKey(ix, iy);
}

Path::Path(const std::vector<Eigen::Vector3d> &points,
           const std::vector<double> &stations,
           const std::vector<double> &banks) {
    if (points.size() != stations.size() || (!banks.empty() && banks.size() != points.size())) {
        throw std::invalid_argument("sim::Path: " + std::to_string(points.size()) + " points but " +
                                    std::to_string(stations.size()) + " stations and " +
                                    std::to_string(banks.size()) + " banks");
    }
    // Stations as given (not re-accumulated here: a sub-range must sample the same points as the
    // whole); standstill repeats are skipped.
    std::vector<Eigen::Vector3d> pts;
    std::vector<double> cum, bank;
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (!cum.empty() && !(stations[i] > cum.back() + 1e-6)) continue;
        pts.push_back(points[i]);
        cum.push_back(stations[i]);
        bank.push_back(banks.empty() ? 0.0 : banks[i]);
    }
    if (pts.size() < 2 || cum.back() - cum.front() < 2.0) {
        throw std::invalid_argument("sim::Path: the trajectory covers less than 2 m");
    }
    s0_ = std::ceil(cum.front());
    const int n = static_cast<int>(std::floor(cum.back()) - s0_) + 1;
    std::vector<Eigen::Vector3d> raw(static_cast<std::size_t>(n));
    std::vector<double> raw_bank(static_cast<std::size_t>(n));
    std::size_t j = 0;
    for (int k = 0; k < n; ++k) {
        const double s = s0_ + k;
        while (j + 2 < cum.size() && cum[j + 1] < s) ++j;
        const double span = cum[j + 1] - cum[j];
        const double a = std::clamp((s - cum[j]) / span, 0.0, 1.0);
        raw[static_cast<std::size_t>(k)] = (1.0 - a) * pts[j] + a * pts[j + 1];
        raw_bank[static_cast<std::size_t>(k)] = (1.0 - a) * bank[j] + a * bank[j + 1];
    }
    frames_.resize(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
        const auto idx = [&](int i) { return static_cast<std::size_t>(std::clamp(i, 0, n - 1)); };
        Frame &f = frames_[static_cast<std::size_t>(k)];
        f.position = raw[idx(k)].head<2>();
        Eigen::Vector2d t =
            raw[idx(k + kTangentHalfWindow)].head<2>() - raw[idx(k - kTangentHalfWindow)].head<2>();
        if (t.norm() < 1e-6) t = Eigen::Vector2d::UnitX();
        f.tangent = t.normalized();
        f.normal = {-f.tangent.y(), f.tangent.x()};
        double z = 0.0, b = 0.0;
        for (int i = -kHeightHalfWindow; i <= kHeightHalfWindow; ++i) {
            z += raw[idx(k + i)].z();
            b += raw_bank[idx(k + i)];
        }
        f.z = z / (2 * kHeightHalfWindow + 1);
        f.bank = b / (2 * kHeightHalfWindow + 1);
        grid_[cellKey(f.position)].push_back(k);
    }
}

Path::Frame Path::at(double s) const {
    const double x = std::clamp(s - s0_, 0.0, static_cast<double>(frames_.size() - 1));
    const auto k = std::min(static_cast<std::size_t>(x), frames_.size() - 2);
    const double a = x - static_cast<double>(k);
    const Frame &f0 = frames_[k];
    const Frame &f1 = frames_[k + 1];
    Frame f;
    f.position = (1.0 - a) * f0.position + a * f1.position;
    Eigen::Vector2d t = (1.0 - a) * f0.tangent + a * f1.tangent;
    f.tangent = t.norm() > 1e-9 ? t.normalized() : f0.tangent;
    f.normal = {-f.tangent.y(), f.tangent.x()};
    f.z = (1.0 - a) * f0.z + a * f1.z;
    f.bank = (1.0 - a) * f0.bank + a * f1.bank;
    return f;
}

double Path::distanceToPath(const Eigen::Vector2d &p, double cap) const {
    double best = cap;
    const auto ix = static_cast<std::int64_t>(std::floor(p.x() / kGridCell));
    const auto iy = static_cast<std::int64_t>(std::floor(p.y() / kGridCell));
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
        for (std::int64_t dy = -1; dy <= 1; ++dy) {
            const auto it = grid_.find(detail::gridKey(ix + dx, iy + dy));
            if (it == grid_.end()) continue;
            for (const int k : it->second) {
                // Segment k -> k+1 (the last sample is a point).
                const Eigen::Vector2d a = frames_[static_cast<std::size_t>(k)].position;
                const std::size_t k1 =
                    std::min(frames_.size() - 1, static_cast<std::size_t>(k) + 1);
                const Eigen::Vector2d ab = frames_[k1].position - a;
                const double l2 = ab.squaredNorm();
                const double lambda = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
                best = std::min(best, (p - a - lambda * ab).norm());
            }
        }
    }
    return best;
}

}  // namespace sage_icp::sim
