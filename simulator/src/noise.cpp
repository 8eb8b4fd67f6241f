// Label-noise models (see noise.hpp for what each one does and why).
#include "sage_icp_sim/noise.hpp"

#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include "sage_icp_sim/labels.hpp"
#include "sage_icp_sim/rng.hpp"

namespace sage_icp::sim {

namespace {

/// The class a network tends to mistake `id` for, and how often per patch at strength 1
/// (0: no typical confusion).
struct Confusion {
    std::uint16_t to;
    double rate;
    double patch;  ///< patch size [m]; 0: per instance
};

Confusion typicalConfusion(std::uint16_t id) {
    using namespace label;
    switch (id) {
        case kTruck:
            return {kBuilding, 0.6, 0.0};
        case kOtherVehicle:
            return {kBuilding, 0.5, 0.0};
        case kVegetation:
            return {kTerrain, 0.3, 2.0};
        case kTerrain:
            return {kVegetation, 0.3, 2.0};
        case kSidewalk:
            return {kRoad, 0.18, 2.0};
        case kRoad:
            return {kSidewalk, 0.18, 2.0};
        case kParking:
            return {kRoad, 0.35, 2.0};
        case kOtherGround:
            return {kTerrain, 0.3, 2.0};
        case kFence:
            return {kBuilding, 0.2, 2.0};
        case kPole:
            return {kTrunk, 0.35, 1.0};
        case kTrunk:
            return {kPole, 0.35, 1.0};
        case kTrafficSign:
            return {kPole, 0.2, 1.0};
        case kLaneMarking:
            return {kRoad, 0.45, 2.0};
        default:
            return {0, 0.0, 0.0};
    }
}

constexpr double kVanHeight = 1.8;  // cars taller than this are vans
constexpr double kVanRate = 0.35;

std::uint16_t otherClass(Rng &rng, std::uint16_t id) {
    constexpr int n =
        static_cast<int>(sizeof(label::kStaticClasses) / sizeof(label::kStaticClasses[0]));
    for (;;) {
        const std::uint16_t c = label::kStaticClasses[rng.integer(0, n - 1)];
        if (c != id) return c;
    }
}

std::int64_t cell(double v, double size) {
    return static_cast<std::int64_t>(std::floor(v / size));
}

}  // namespace

NoiseModel NoiseModel::parse(const std::string &spec) {
    const auto colon = spec.find(':');
    const std::string kind = spec.substr(0, colon);
    NoiseModel m;
    if (kind == "uniform") {
        m.kind = Kind::kUniform;
    } else if (kind == "confusion") {
        m.kind = Kind::kConfusion;
        m.rate = 1.0;
    } else if (kind == "range") {
        m.kind = Kind::kRange;
    } else if (kind == "dropout") {
        m.kind = Kind::kDropout;
    } else {
        throw std::invalid_argument("noise model '" + spec +
                                    "': expected uniform:P, confusion[:S], range:P or dropout:P");
    }
    if (colon == std::string::npos) {
        if (m.kind != Kind::kConfusion) {
            throw std::invalid_argument("noise model '" + spec + "': needs a rate, e.g. " + kind +
                                        ":0.2");
        }
        return m;
    }
    std::size_t used = 0;
    try {
        m.rate = std::stod(spec.substr(colon + 1), &used);
    } catch (const std::exception &) {
        used = 0;
    }
    if (used == 0 || used != spec.size() - colon - 1 || !(m.rate >= 0.0) ||
        (m.kind != Kind::kConfusion && m.rate > 1.0) || m.rate > 2.0) {
        throw std::invalid_argument("noise model '" + spec +
                                    "': the rate must be a number in [0, 1]" +
                                    (m.kind == Kind::kConfusion ? " (strength up to 2)" : ""));
    }
    return m;
}

std::string NoiseModel::name() const {
    const int pct = static_cast<int>(std::lround(rate * 100.0));
    switch (kind) {
        case Kind::kUniform:
            return "uniform_" + std::to_string(pct);
        case Kind::kConfusion:
            return pct == 100 ? "confusion" : "confusion_" + std::to_string(pct);
        case Kind::kRange:
            return "range_" + std::to_string(pct);
        case Kind::kDropout:
            return "dropout_" + std::to_string(pct);
    }
    return "unknown";
}

std::vector<std::uint32_t> applyNoise(const NoiseModel &model,
                                      const Scan &scan,
                                      std::uint64_t seed,
                                      std::int64_t frame) {
    const auto key = static_cast<std::int64_t>(
        hashKey({static_cast<std::int64_t>(seed),
                 static_cast<std::int64_t>(hashName(model.name().c_str())), frame}));
    std::vector<std::uint32_t> out(scan.size());
    // Per-instance decisions need each vehicle's height (vans are tall cars).
    std::unordered_map<std::uint16_t, std::pair<float, float>> z_range;
    if (model.kind == NoiseModel::Kind::kConfusion) {
        for (std::size_t i = 0; i < scan.size(); ++i) {
            const std::uint16_t inst = label::instance(scan.labels[i]);
            if (inst == 0) continue;
            auto it =
                z_range.emplace(inst, std::make_pair(scan.points[i].z, scan.points[i].z)).first;
            it->second.first = std::min(it->second.first, scan.points[i].z);
            it->second.second = std::max(it->second.second, scan.points[i].z);
        }
    }
    for (std::size_t i = 0; i < scan.size(); ++i) {
        const std::uint16_t truth = label::toStatic(label::semantic(scan.labels[i]));
        const Point &p = scan.points[i];
        std::uint16_t id = truth;
        Rng rng({key, static_cast<std::int64_t>(i)});
        switch (model.kind) {
            case NoiseModel::Kind::kUniform:
                if (rng.chance(model.rate)) id = otherClass(rng, truth);
                break;
            case NoiseModel::Kind::kDropout:
                if (rng.chance(model.rate)) id = label::kUnlabeled;
                break;
            case NoiseModel::Kind::kRange: {
                const double r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
                if (rng.chance(std::min(0.9, model.rate * (r / 50.0) * (r / 50.0)))) {
                    const Confusion c = typicalConfusion(truth);
                    id = c.to != 0 ? c.to : otherClass(rng, truth);
                }
                break;
            }
            case NoiseModel::Kind::kConfusion: {
                Confusion c = typicalConfusion(truth);
                const std::uint16_t inst = label::instance(scan.labels[i]);
                if (truth == label::kCar && inst != 0) {
                    const auto &zr = z_range[inst];
                    if (zr.second - zr.first > kVanHeight) c = {label::kBuilding, kVanRate, 0.0};
                }
                if (c.to == 0) break;
                // One decision per instance, or per patch of the given size and class.
                Rng decide =
                    c.patch > 0.0
                        ? Rng({key, truth, cell(p.x, c.patch), cell(p.y, c.patch), cell(p.z, 4.0)})
                        : Rng({key, truth, 0x696e7374, inst});
                if (decide.chance(std::min(1.0, c.rate * model.rate))) id = c.to;
                break;
            }
        }
        out[i] = id;
    }
    return out;
}

}  // namespace sage_icp::sim
