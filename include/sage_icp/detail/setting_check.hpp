// Checks of setting values, run when a policy or the pipeline is constructed. Every refusal is a
// std::invalid_argument naming the header, the setting and the bad value, e.g.
//   voxel_hash_map.hpp: max_points_per_voxel must be >= 1, got 0
// Every number must be finite; where 0 means "inherit from the pipeline", the rule says so.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace sage_icp::detail {

/// The shortest %g form of v that reads back as v ("0.1", not "0.10000000000000001").
inline std::string settingValue(double v) {
    char buffer[32];
    for (int precision = 6; precision <= 17; ++precision) {
        std::snprintf(buffer, sizeof(buffer), "%.*g", precision, v);
        if (std::strtod(buffer, nullptr) == v) break;
    }
    return buffer;
}
inline std::string settingValue(long long v) {
    return std::to_string(v);
}

/// One value of an enumeration setting with its name in the settings table (settings.hpp), e.g.
/// {"sigma", KernelScale::kSigma}. A header that defines such an enumeration E also defines
/// `settingNames(E)` beside it (found by argument-dependent lookup), returning the array of every
/// value's name; names are lower_snake_case.
template <class E>
struct SettingName {
    const char *name;
    E value;
};

/// The checks of one header's settings: SettingCheck check("voxel_hash_map.hpp");
class SettingCheck {
  public:
    explicit SettingCheck(const char *header) : header_(header) {}

    /// Throws "<header>: <name> must be <rule>, got <got>".
    [[noreturn]] void refuse(const std::string &name,
                             const std::string &rule,
                             const std::string &got) const {
        throw std::invalid_argument(header_ + ": " + name + " must be " + rule + ", got " + got);
    }

    void finite(const std::string &name, double v) const {
        if (!std::isfinite(v)) refuse(name, "finite", settingValue(v));
    }
    /// Finite and > 0.
    void positive(const std::string &name, double v) const {
        finite(name, v);
        if (!(v > 0.0)) refuse(name, "> 0", settingValue(v));
    }
    /// Finite and >= 0; `zero_means` (e.g. "the pipeline's voxel size") is named in the message.
    void nonNegative(const std::string &name, double v, const char *zero_means = nullptr) const {
        finite(name, v);
        if (!(v >= 0.0)) {
            refuse(name, zero_means ? std::string(">= 0 (0: ") + zero_means + ")" : ">= 0",
                   settingValue(v));
        }
    }
    /// Finite and in [low, high], or (low, high] when `open_low`.
    void inRange(
        const std::string &name, double v, double low, double high, bool open_low = false) const {
        finite(name, v);
        if (!((open_low ? v > low : v >= low) && v <= high)) {
            refuse(name,
                   std::string("in ") + (open_low ? "(" : "[") + settingValue(low) + ", " +
                       settingValue(high) + "]",
                   settingValue(v));
        }
    }
    /// `name` is 0, so it inherits `inherited` (e.g. "the pipeline's voxel size"), which must then
    /// be finite and > 0 (a policy built outside a pipeline gets it from its caller).
    void inheritedPositive(const std::string &name, const char *inherited, double v) const {
        if (!(std::isfinite(v) && v > 0.0)) {
            throw std::invalid_argument(header_ + ": " + name + " is 0 (inherit), so " + inherited +
                                        " must be finite and > 0, got " + settingValue(v));
        }
    }
    /// For a setting where 0 means "inherit": replaces a 0 `value` with `inherited` (named
    /// `inherited_name`, e.g. "the pipeline's voxel size"), which inheritedPositive checks first.
    /// The maps' static validated() resolves their settings with it before any member uses them.
    void inherit(double &value,
                 const std::string &name,
                 const char *inherited_name,
                 double inherited) const {
        if (value != 0.0) return;
        inheritedPositive(name, inherited_name, inherited);
        value = inherited;
    }
    void atLeast(const std::string &name, long long v, long long min) const {
        if (v < min) refuse(name, ">= " + std::to_string(min), settingValue(v));
    }
    /// Voxel indices are int: every coordinate within `max_range` must index within +-2^30 cells
    /// of edge `cell`, which the setting `name` = `value` gives.
    void indexable(const std::string &name, double value, double cell, double max_range) const {
        if (max_range / cell >= 1073741824.0) {
            refuse(name, "large enough that max_range / cell stays below 2^30 (int voxel indices)",
                   settingValue(value) + " with max_range " + settingValue(max_range));
        }
    }

  private:
    std::string header_;
};

}  // namespace sage_icp::detail
