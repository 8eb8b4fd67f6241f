// The road's cross-section: what the ground is at lateral distance |u| from the road centre line
// and station s. The centre line runs between the two directions of traffic, so the section is
// symmetric and only |u| matters; it varies by blocks of s (urban: with or without a parking lane,
// wide sidewalks with plazas, zebra crossings). Also the lanes that carry traffic.
#pragma once

#include <cstdint>
#include <vector>

#include "sage_icp_sim/preset.hpp"

namespace sage_icp::sim {

/// One block's zones by |u|: [0, median) median, [median, road) road (with markings),
/// [road, parking) parking lane, [parking, sidewalk) sidewalk (raised by `curb`),
/// [sidewalk, other) other-ground, beyond: terrain (with relief).
struct Section {
    double median = 0.0;
    double road = 0.0;
    double parking = 0.0;
    double sidewalk = 0.0;
    double other = 0.0;
    double curb = 0.0;
    bool zebra = false;  ///< a zebra crossing in the first metres of the block
    int variant = 0;     ///< preset-specific layout variant of the block (0 = default)
};

/// Surface properties at a ground point.
struct Surface {
    std::uint16_t label = 0;
    double dz = 0.0;  ///< step above the road surface (curbs), not baked into the height field
    float intensity = 0.0f;
};

/// A lane of traffic, by its signed centre offset (left of the ego direction is positive).
struct Lane {
    double u = 0.0;
    int direction = 1;  ///< +1 drives along increasing s (the ego direction), -1 oncoming
};

class CrossSection {
  public:
    /// Country parking bays: |u| up to 6 m, stations 15..45 m into a bay block (variant 1).
    static constexpr double kCountryBayEdge = 6.0, kCountryBayStart = 15.0, kCountryBayEnd = 45.0;

    CrossSection(Preset preset, std::uint64_t seed);

    Preset preset() const { return preset_; }
    double blockLength() const { return block_length_; }
    /// The block containing station s.
    Section section(double s) const;
    /// Tabulates the blocks of [s_lo, s_hi] so section() is a lookup there (call before sharing
    /// the object between threads).
    void precompute(double s_lo, double s_hi);
    /// The curb step at |u|, s: surface(abs_u, s).dz, cheaper.
    double step(double abs_u, double s) const;
    /// Ground label, curb step and intensity at |u|, s.
    Surface surface(double abs_u, double s) const;
    /// The smooth height of the terrain above the road at (|u|, s, x, y): relief growing with the
    /// distance from the paved area, and embankments or cuttings (highway, country).
    double terrainOffset(double abs_u, double s, double x, double y) const;

    /// The ego lane's |u|: the ego path runs at u = -egoOffset().
    double egoOffset() const { return ego_offset_; }
    const std::vector<Lane> &lanes() const { return lanes_; }

  private:
    bool inBay(double s) const;
    struct Marking {
        double u, half_width, dash, period;  ///< dash == period: solid
    };
    struct Wave {
        double amp, kx, ky, phase;
    };
    Preset preset_;
    std::uint64_t seed_;
    double block_length_ = 60.0;
    double ego_offset_ = 0.0;
    double relief_ = 0.0;  ///< amplitude of the terrain relief [m]
    std::vector<Marking> markings_;
    std::vector<Lane> lanes_;
    std::vector<Wave> relief_waves_;
    std::vector<Wave> slope_waves_;  ///< embankment slope along s (kx only)
    double slope_cap_ = 0.0;
    std::int64_t table_first_ = 0;
    std::vector<Section> table_;
    Section computeSection(std::int64_t block) const;
    double slope_edge_ = 0.0;  ///< |u| where embankments start
};

}  // namespace sage_icp::sim
