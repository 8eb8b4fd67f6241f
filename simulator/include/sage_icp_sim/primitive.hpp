// The analytic shapes the world is made of: boxes rotated about z (buildings, facade relief,
// vehicles, fences, sign plates), vertical cylinders (poles, trunks) and ellipsoids with a vertical
// axis (tree crowns, bushes). Vegetation is porous: a ray that enters it travels an exponentially
// distributed depth before it returns, or passes through.
#pragma once

#include <cmath>
#include <cstdint>

namespace sage_icp::sim {

enum class Shape : std::uint8_t { kBox, kCylinder, kEllipsoid };

struct Primitive {
    Shape shape = Shape::kBox;
    std::uint16_t label = 0;
    std::uint16_t instance = 0;
    float intensity = 0.3f;
    /// Mean free path inside the shape [m]; 0: solid.
    float porosity = 0.0f;
    double cx = 0.0, cy = 0.0;  ///< centre (x, y) [m]
    double cos_yaw = 1.0, sin_yaw = 0.0;
    /// Box: half extents along its own x and y; cylinder: radius in hx; ellipsoid: horizontal
    /// radius in hx.
    double hx = 0.0, hy = 0.0;
    double z0 = 0.0, z1 = 0.0;  ///< vertical extent (ellipsoid: centre (z0 + z1) / 2)
    /// Velocity (x, y) [m/s] of moving vehicles, used for motion distortion within a sweep.
    double vx = 0.0, vy = 0.0;

    /// Radius of the vertical cylinder around (cx, cy) that contains the shape.
    double footprintRadius() const {
        return shape == Shape::kBox ? std::sqrt(hx * hx + hy * hy) : hx;
    }
};

/// Where a primitive stands: (x, y) [m], in the world or, for Layout, in an anchor's frame.
struct Offset {
    double x = 0.0, y = 0.0;
};
/// Half extents along the shape's own x and y [m]; the round shapes have their radius in both.
struct HalfSize {
    double x = 0.0, y = 0.0;
};
/// Vertical extent [m] (an ellipsoid's centre is halfway).
struct Span {
    double bottom = 0.0, top = 0.0;
};
/// What a ray that hits the primitive returns.
struct Look {
    std::uint16_t label = 0;
    float intensity = 0.3f;
    float porosity = 0.0f;  ///< mean free path inside [m]; 0: solid
};

/// A primitive centred at `centre`, turned by `yaw` about z (boxes; round shapes ignore it).
inline Primitive makePrimitive(
    Shape shape, Offset centre, double yaw, HalfSize half, Span span, Look look) {
    Primitive p;
    p.shape = shape;
    p.cx = centre.x;
    p.cy = centre.y;
    if (shape == Shape::kBox) {
        p.cos_yaw = std::cos(yaw);
        p.sin_yaw = std::sin(yaw);
    }
    p.hx = half.x;
    p.hy = half.y;
    p.z0 = span.bottom;
    p.z1 = span.top;
    p.label = look.label;
    p.intensity = look.intensity;
    p.porosity = look.porosity;
    return p;
}

/// Entry and exit distances of the ray o + t d (o relative to the primitive's centre, i.e.
/// o = origin - (cx, cy, 0)) through the shape; false when it misses or lies behind.
inline bool intersect(const Primitive &p,
                      double ox,
                      double oy,
                      double oz,
                      double dx,
                      double dy,
                      double dz,
                      double &t_in,
                      double &t_out) {
    constexpr double kInf = 1e30;
    double lo = 0.0, hi = kInf;
    switch (p.shape) {
        case Shape::kBox: {
            // Rotate into the box frame, then slabs.
            const double lx = p.cos_yaw * ox + p.sin_yaw * oy,
                         ly = -p.sin_yaw * ox + p.cos_yaw * oy;
            const double ldx = p.cos_yaw * dx + p.sin_yaw * dy,
                         ldy = -p.sin_yaw * dx + p.cos_yaw * dy;
            const auto slab = [&](double o, double d, double a, double b) {
                if (std::abs(d) < 1e-12) return o >= a && o <= b;
                const double inv = 1.0 / d;
                double t0 = (a - o) * inv, t1 = (b - o) * inv;
                if (t0 > t1) std::swap(t0, t1);
                lo = std::max(lo, t0);
                hi = std::min(hi, t1);
                return lo <= hi;
            };
            if (!slab(lx, ldx, -p.hx, p.hx) || !slab(ly, ldy, -p.hy, p.hy) ||
                !slab(oz, dz, p.z0, p.z1)) {
                return false;
            }
            break;
        }
        case Shape::kCylinder: {
            const double a = dx * dx + dy * dy;
            if (a < 1e-12) return false;
            const double b = ox * dx + oy * dy, c = ox * ox + oy * oy - p.hx * p.hx;
            const double disc = b * b - a * c;
            if (disc < 0.0) return false;
            const double sq = std::sqrt(disc);
            lo = std::max(lo, (-b - sq) / a);
            hi = std::min(hi, (-b + sq) / a);
            if (std::abs(dz) < 1e-12) {
                if (oz < p.z0 || oz > p.z1) return false;
            } else {
                double t0 = (p.z0 - oz) / dz, t1 = (p.z1 - oz) / dz;
                if (t0 > t1) std::swap(t0, t1);
                lo = std::max(lo, t0);
                hi = std::min(hi, t1);
            }
            if (lo > hi) return false;
            break;
        }
        case Shape::kEllipsoid: {
            // Scale z so the ellipsoid becomes a sphere of radius hx.
            const double zc = 0.5 * (p.z0 + p.z1), k = p.hx / (0.5 * (p.z1 - p.z0));
            const double sz = (oz - zc) * k, sdz = dz * k;
            const double a = dx * dx + dy * dy + sdz * sdz;
            const double b = ox * dx + oy * dy + sz * sdz;
            const double c = ox * ox + oy * oy + sz * sz - p.hx * p.hx;
            const double disc = b * b - a * c;
            if (disc < 0.0) return false;
            const double sq = std::sqrt(disc);
            lo = std::max(lo, (-b - sq) / a);
            hi = (-b + sq) / a;
            if (lo > hi) return false;
            break;
        }
    }
    t_in = lo;
    t_out = hi;
    return true;
}

}  // namespace sage_icp::sim
