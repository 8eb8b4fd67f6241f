// Internal: the toolbox the per-preset layouts use to place objects along the path. Objects are
// positioned at (station s, offset u from the road centre line) and oriented along the road;
// before anything is placed its footprint is claimed: every footprint sample must lie on an
// allowed ground class, away from the ego path and from everything placed before.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <unordered_set>
#include <vector>

#include "sage_icp_sim/labels.hpp"
#include "sage_icp_sim/rng.hpp"
#include "sage_icp_sim/vehicle.hpp"
#include "sage_icp_sim/world.hpp"

namespace sage_icp::sim::detail {

/// A local frame on the road: x along the driving direction, y to its left.
struct Anchor {
    Eigen::Vector2d p, t, n;
    double yaw = 0.0;
    Eigen::Vector2d local(double lx, double ly) const { return p + lx * t + ly * n; }
};

class Layout {
  public:
    Layout(const WorldConfig &config,
           const Path &path,
           const CrossSection &section,
           const RoadField &road,
           std::vector<Primitive> &out);

    double sLo() const { return path_.sMin(); }
    double sHi() const { return path_.sMax(); }
    const CrossSection &section() const { return section_; }
    /// A generator keyed on what is placed, on which side and in which slot (not on order).
    Rng rng(std::int64_t kind, std::int64_t side, std::int64_t slot) const {
        return Rng({static_cast<std::int64_t>(config_.seed), kind, side, slot});
    }
    /// First slot index whose station k * length is >= sLo(), and the last one <= sHi().
    std::int64_t firstSlot(double length) const;
    std::int64_t lastSlot(double length) const;

    Anchor at(double s, double u) const;
    /// Ground height at a point (NaN outside the band); lowest ground under a footprint.
    double groundZ(const Eigen::Vector2d &p) const;
    double minGroundZ(const Anchor &a, double lx, double ly, double hx, double hy) const;

    /// Claims the rectangle centred at a.local(lx, ly), half extents (hx along the road, hy
    /// across), if each sample is on one of the `allowed` ground classes, unclaimed, and more
    /// than `clearance` from the ego path (1.6 m: the ego's half width and a margin).
    bool claim(const Anchor &a,
               double lx,
               double ly,
               double hx,
               double hy,
               std::initializer_list<std::uint16_t> allowed,
               double clearance = kClearance);
    /// Vehicles keep farther from the ego path, as parked cars keep from passing traffic.
    bool claimVehicle(const Anchor &a,
                      const VehicleSpec &v,
                      std::initializer_list<std::uint16_t> allowed) {
        return claim(a, 0.0, 0.0, 0.5 * v.length, 0.5 * v.width, allowed, kVehicleClearance);
    }
    static constexpr double kClearance = 1.6, kVehicleClearance = 1.8;

    // Primitives in the anchor's frame (z absolute): placed at `at`, `half` its half extents
    // along the anchor's x and y, a vertical `span`, with the `look` a ray returns from it.
    void box(const Anchor &a, Offset at, HalfSize half, Span span, Look look) {
        add(Shape::kBox, a, at, half, span, look);
    }
    void cylinder(const Anchor &a, Offset at, double radius, Span span, Look look) {
        add(Shape::kCylinder, a, at, HalfSize{radius, radius}, span, look);
    }
    /// Its centre is halfway up the span.
    void ellipsoid(const Anchor &a, Offset at, double radius, Span span, Look look) {
        add(Shape::kEllipsoid, a, at, HalfSize{radius, radius}, span, look);
    }
    /// A parked or stopped vehicle centred at station s, offset u (static id). Its instance id is
    /// a function of (s, u), so it is the same in any world built over this place.
    void vehicle(const VehicleSpec &spec, double s, double u, double yaw_offset);

    // Composite objects.
    void tree(const Anchor &a, double lx, double ly, Rng &rng, double scale = 1.0);
    void bush(const Anchor &a, double lx, double ly, Rng &rng);
    void streetLight(const Anchor &a, double lx, double ly, double arm_direction, Rng &rng);
    void sign(const Anchor &a, double lx, double ly, Rng &rng);
    /// A fence or guard rail from s0 to s1 at offset u, in pieces that follow the road's curve.
    /// `rail`: a guard rail (beam at 0.45-0.8 m on posts), else a fence of `height`.
    void fence(double s0,
               double s1,
               double u,
               double height,
               bool rail,
               std::uint16_t label,
               bool corridor = true);

  private:
    const WorldConfig &config_;
    const Path &path_;
    const CrossSection &section_;
    const RoadField &road_;
    void add(Shape shape, const Anchor &a, Offset at, HalfSize half, Span span, Look look) {
        const Eigen::Vector2d c = a.local(at.x, at.y);
        out_.push_back(makePrimitive(shape, {c.x(), c.y()}, a.yaw, half, span, look));
    }
    std::vector<Primitive> &out_;
    std::unordered_set<std::int64_t> occupied_;  ///< 0.5 m cells
};

/// The per-preset layouts.
void layoutUrban(Layout &layout);
void layoutHighway(Layout &layout);
void layoutCountry(Layout &layout);

}  // namespace sage_icp::sim::detail
