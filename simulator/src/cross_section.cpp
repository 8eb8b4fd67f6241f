// Per-preset road cross-sections, markings, lanes and terrain relief.
#include "sage_icp_sim/cross_section.hpp"

#include <algorithm>
#include <cmath>

#include "sage_icp_sim/labels.hpp"
#include "sage_icp_sim/rng.hpp"

namespace sage_icp::sim {

namespace {
double smoothstep(double x) {
    x = std::clamp(x, 0.0, 1.0);
    return x * x * (3.0 - 2.0 * x);
}
}  // namespace

CrossSection::CrossSection(Preset preset, std::uint64_t seed) : preset_(preset), seed_(seed) {
    Rng rng(hashKey({static_cast<std::int64_t>(seed), 0x73656374}));
    const auto solid = [](double u, double w) { return Marking{u, 0.5 * w, 1.0, 1.0}; };
    const auto dashed = [](double u, double w, double dash, double gap) {
        return Marking{u, 0.5 * w, dash, dash + gap};
    };
    switch (preset) {
        case Preset::kUrban:
            // 2 + 2 lanes (inner 3 m, outer 3.5 m); the ego keeps to the outer right lane.
            block_length_ = 60.0;
            ego_offset_ = 4.75;
            relief_ = 0.35;
            markings_ = {solid(0.11, 0.12), dashed(3.0, 0.12, 3.0, 6.0), solid(6.35, 0.15)};
            lanes_ = {{-4.75, 1}, {-1.5, 1}, {1.5, -1}, {4.75, -1}};
            break;
        case Preset::kHighway:
            // Median 1.5 m, inner shoulder 0.5, 3 lanes of 3.75 m, outer shoulder 2.5 m.
            block_length_ = 200.0;
            ego_offset_ = 7.625;
            relief_ = 0.8;
            slope_cap_ = 4.0;
            slope_edge_ = 17.75;
            markings_ = {solid(2.05, 0.2), dashed(5.75, 0.15, 6.0, 12.0),
                         dashed(9.5, 0.15, 6.0, 12.0), solid(13.3, 0.25)};
            lanes_ = {{-3.875, 1}, {-7.625, 1}, {-11.375, 1},
                      {3.875, -1}, {7.625, -1}, {11.375, -1}};
            break;
        case Preset::kCountry:
            block_length_ = 100.0;
            ego_offset_ = 1.625;
            relief_ = 1.2;
            slope_cap_ = 2.0;
            slope_edge_ = 5.0;
            markings_ = {dashed(0.0, 0.12, 3.0, 6.0), solid(3.1, 0.12)};
            lanes_ = {{-1.625, 1}, {1.625, -1}};
            break;
    }
    for (int i = 0; i < 4; ++i) {
        const double lambda = rng.uniform(18.0, 60.0), dir = rng.uniform(0.0, M_PI);
        const double k = 2.0 * M_PI / lambda;
        relief_waves_.push_back({relief_ * rng.uniform(0.3, 0.6), k * std::cos(dir),
                                 k * std::sin(dir), rng.uniform(0.0, 2.0 * M_PI)});
    }
    for (int i = 0; i < 2; ++i) {
        slope_waves_.push_back({rng.uniform(0.06, 0.12), 2.0 * M_PI / rng.uniform(150.0, 400.0),
                                0.0, rng.uniform(0.0, 2.0 * M_PI)});
    }
}

Section CrossSection::section(double s) const {
    const auto block = static_cast<std::int64_t>(std::floor(s / block_length_));
    const std::int64_t k = block - table_first_;
    if (k >= 0 && k < static_cast<std::int64_t>(table_.size()))
        return table_[static_cast<std::size_t>(k)];
    return computeSection(block);
}

void CrossSection::precompute(double s_lo, double s_hi) {
    table_.clear();
    table_first_ = static_cast<std::int64_t>(std::floor(s_lo / block_length_));
    const auto last = static_cast<std::int64_t>(std::floor(s_hi / block_length_));
    for (std::int64_t b = table_first_; b <= last; ++b) table_.push_back(computeSection(b));
}

double CrossSection::step(double abs_u, double s) const {
    const Section sec = section(s);
    return abs_u >= sec.parking && !(preset_ == Preset::kCountry && sec.variant == 1 &&
                                     abs_u < kCountryBayEdge && inBay(s))
               ? sec.curb
               : 0.0;
}

Section CrossSection::computeSection(std::int64_t block) const {
    Rng rng(hashKey({static_cast<std::int64_t>(seed_), 0x626c6f63, block}));
    Section sec;
    switch (preset_) {
        case Preset::kUrban: {
            const double r = rng.uniform();
            sec.road = 6.5;
            sec.curb = 0.12;
            if (r < 0.3) {  // parking lane, sidewalk, front yards
                sec.variant = 0;
                sec.parking = 8.5;
                sec.sidewalk = sec.other = 11.5;
            } else if (r < 0.7) {  // no parking lane: wide sidewalk (cars park on it), a plaza
                sec.variant = 1;
                sec.parking = 6.5;
                sec.sidewalk = 10.0;
                sec.other = r < 0.5 ? 13.0 : 10.0;
            } else {  // parking lane, narrow sidewalk, green front yards
                sec.variant = 2;
                sec.parking = 8.5;
                sec.sidewalk = sec.other = 10.5;
            }
            sec.zebra = rng.chance(0.2);
            break;
        }
        case Preset::kHighway:
            sec.median = 1.5;
            sec.road = sec.parking = sec.sidewalk = 15.75;
            sec.other = 16.75;
            break;
        case Preset::kCountry:
            sec.road = sec.parking = sec.sidewalk = 3.25;
            sec.other = 4.0;
            sec.variant = rng.uniform() < 0.2 ? 1 : 0;  // 1: a parking bay on this block
            break;
    }
    return sec;
}

bool CrossSection::inBay(double s) const {
    const double in_block = s - std::floor(s / block_length_) * block_length_;
    return in_block >= kCountryBayStart && in_block < kCountryBayEnd;
}

Surface CrossSection::surface(double abs_u, double s) const {
    const Section sec = section(s);
    Surface out;
    if (abs_u < sec.median) {
        out = {label::kTerrain, 0.0, 0.36f};
    } else if (abs_u < sec.road) {
        out = {label::kRoad, 0.0, 0.18f};
        for (const Marking &m : markings_) {
            if (std::abs(abs_u - m.u) < m.half_width &&
                (m.dash >= m.period ||
                 std::fmod(s - std::floor(s / m.period) * m.period, m.period) < m.dash)) {
                out = {label::kLaneMarking, 0.0, 0.78f};
            }
        }
        const double in_block = s - std::floor(s / block_length_) * block_length_;
        if (sec.zebra && in_block < 3.0 && abs_u < sec.road - 0.3 && std::fmod(abs_u, 1.0) < 0.5) {
            out = {label::kLaneMarking, 0.0, 0.8f};
        }
    } else if (abs_u < sec.parking || (preset_ == Preset::kCountry && sec.variant == 1 &&
                                       abs_u < kCountryBayEdge && inBay(s))) {
        out = {label::kParking, 0.0, 0.22f};
    } else if (abs_u < sec.sidewalk) {
        out = {label::kSidewalk, sec.curb, 0.3f};
    } else if (abs_u < sec.other) {
        out = {label::kOtherGround, sec.curb, 0.27f};
    } else {
        out = {label::kTerrain, sec.curb, 0.38f};
    }
    return out;
}

double CrossSection::terrainOffset(double abs_u, double s, double x, double y) const {
    const Section sec = section(s);
    const double beyond = abs_u - sec.other;
    if (beyond <= 0.0) return 0.0;
    double relief = 0.0;
    for (const Wave &w : relief_waves_) relief += w.amp * std::sin(w.kx * x + w.ky * y + w.phase);
    double offset = smoothstep(beyond / 6.0) * relief;
    if (slope_cap_ > 0.0) {
        double slope = 0.06;  // mostly cuttings: verges rise gently and stay in view
        for (const Wave &w : slope_waves_) slope += w.amp * std::sin(w.kx * s + w.phase);
        // Embankment (slope < 0) or cutting (> 0), from a fixed edge so blocks join smoothly.
        offset += std::clamp(slope * std::max(0.0, abs_u - slope_edge_), -slope_cap_, slope_cap_);
    }
    return offset;
}

}  // namespace sage_icp::sim
