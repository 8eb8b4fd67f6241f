// LabelPolicy that ignores semantics: every point is unlabeled (0). With it the pipeline is
// plain KISS-ICP whatever labels the scan carries.
//
// The LabelPolicy concept, which every label set (SemanticKITTI, nuScenes, your own) implements:
//   struct Setting;                                   // constructor argument
//   static constexpr bool uses_labels;                // false: the pipeline skips label work
//   Label classify(std::uint32_t raw, double range) const;  // kDropPoint removes the point
//   int group(Label) const;  int numGroups() const;   // downsampling groups
//   bool isDynamic(Label), isLandmark(Label), isOrdinary(Label), isCritical(Label) const;
// and, optionally (declared: concepts.hpp), `int voteGroup(Label) const` for the label vote.
#pragma once

#include <cstdint>

#include "sage_icp/labelled_cloud.hpp"

namespace sage_icp {

struct IgnoreLabels {
    struct Setting {};
    static constexpr bool uses_labels = false;

    IgnoreLabels() = default;
    explicit IgnoreLabels(const Setting &) {}

    Label classify(std::uint32_t /*raw*/, double /*range*/) const { return 0; }
    int group(Label) const { return 0; }
    int numGroups() const { return 1; }
    bool isDynamic(Label) const { return false; }
    bool isLandmark(Label) const { return false; }
    bool isOrdinary(Label) const { return false; }
    bool isCritical(Label) const { return false; }
};

}  // namespace sage_icp
