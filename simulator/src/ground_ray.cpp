// Ray-ground intersection through a column's height profile (see ground_ray.hpp).
#include "ground_ray.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sage_icp::sim::detail {

GroundProfile::GroundProfile(double max_range)
    : n_(static_cast<int>(std::ceil(max_range / kStep))),
      max_slope_(static_cast<std::size_t>(n_) + 1, -std::numeric_limits<double>::infinity()) {}

void GroundProfile::sample(const RoadField &road,
                           const Eigen::Vector3d &origin,
                           const Eigen::Vector2d &h) {
    origin_ = origin;
    double m = -std::numeric_limits<double>::infinity();
    for (int k = 1; k <= n_; ++k) {
        const double r = k * kStep;
        const double z = road.height(origin.x() + r * h.x(), origin.y() + r * h.y());
        if (std::isfinite(z)) m = std::max(m, (z - origin.z()) / r);
        max_slope_[static_cast<std::size_t>(k)] = m;
    }
}

bool GroundProfile::intersect(const RoadField &road,
                              const Eigen::Vector3d &d,
                              double min_t,
                              double max_t,
                              double &t,
                              GroundQuery &ground) const {
    const double hn = d.head<2>().norm();
    const double slope = d.z() / hn;
    if (!(max_slope_[static_cast<std::size_t>(n_)] > slope)) return false;  // above all ground
    int lo = 1, hi = n_;
    while (lo < hi) {
        const int mid = (lo + hi) / 2;
        if (max_slope_[static_cast<std::size_t>(mid)] > slope) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    const Eigen::Vector3d &o = origin_;
    const auto f = [&](double x) {  // height of the ray above the ground
        const double z = road.height(o.x() + x * d.x(), o.y() + x * d.y());
        return std::isfinite(z) ? o.z() + x * d.z() - z : 1e9;
    };
    const double step = kStep / hn;
    double t0 = (lo - 1) * step, t1 = lo * step;
    double f0 = f(t0), f1 = f(t1);
    // A tilted sensor's rays leave the column's vertical plane slightly: widen the bracket until
    // it straddles the surface.
    for (int i = 0; i < 6 && f0 <= 0.0 && t0 > 0.0; ++i) f0 = f(t0 = std::max(0.0, t0 - step));
    for (int i = 0; i < 6 && f1 >= 0.0; ++i) f1 = f(t1 += step);
    if (!(f0 > 0.0 && f1 < 0.0) || t0 >= max_t) return false;
    t = t1;
    int side = 0;
    for (int it = 0; it < 30 && t1 - t0 > 1e-3; ++it) {
        t = (t0 * f1 - t1 * f0) / (f1 - f0);
        const double ft = f(t);
        if (std::abs(ft) < 1e-4) break;
        if (ft > 0.0) {
            t0 = t;
            f0 = ft;
            if (side == 1) f1 *= 0.5;  // Illinois: halve the stale end
            side = 1;
        } else {
            t1 = t;
            f1 = ft;
            if (side == -1) f0 *= 0.5;
            side = -1;
        }
    }
    if (t >= max_t || t < min_t) return false;
    const double tq = std::min(t + 1e-3, t1);  // just under the surface: curb faces are sidewalk
    return road.query(o.x() + tq * d.x(), o.y() + tq * d.y(), ground);
}

}  // namespace sage_icp::sim::detail
