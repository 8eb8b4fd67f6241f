// The three kinds of road the simulator lays along a trajectory.
#pragma once

#include <stdexcept>
#include <string>

namespace sage_icp::sim {

enum class Preset {
    kUrban,    ///< 2+2 lanes, parking lanes, sidewalks, facades, trees, poles, signs, parked cars
    kHighway,  ///< 3+3 lanes, median and guard rails, heavy traffic, few structures, scarce poles
    kCountry,  ///< 1+1 lanes, fields with relief, hedges, tree rows, farm houses, light traffic
};

inline const char *toString(Preset p) {
    switch (p) {
        case Preset::kUrban:
            return "urban";
        case Preset::kHighway:
            return "highway";
        case Preset::kCountry:
            return "country";
    }
    return "unknown";
}

inline Preset parsePreset(const std::string &name) {
    if (name == "urban") return Preset::kUrban;
    if (name == "highway") return Preset::kHighway;
    if (name == "country") return Preset::kCountry;
    throw std::invalid_argument("unknown preset '" + name +
                                "' (expected urban, highway or country)");
}

}  // namespace sage_icp::sim
