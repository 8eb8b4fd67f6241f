// LabelPolicy of the SemanticKITTI label set (Behley et al., ICCV 2019), grouped as in SAGE-ICP's
// Table I. It implements the LabelPolicy concept documented in ignore_labels.hpp.
//
// classify(raw, range), in this order:
//  1. semantic id = low 16 bits of the `.label` word (the high 16 bits are the instance id).
//  2. range >= Setting::label_range (50 m, paper Sec. III-C): 0 (unlabeled), whatever the id.
//     Segmentation is unreliable there, so the label is discarded and the point kept as geometry;
//     this also applies to people, riders and outliers beyond that range.
//  3. ground-truth moving ids 252..259 fold onto their static class (252 moving-car -> 10 car,
//     ...): a single-scan network cannot tell moving from parked, and RDI must decide that
//     itself.
//  4. person 30, bicyclist 31, motorcyclist 32 and outlier 1 belong to no group of Table I. By
//     default (Setting::unassigned = kDrop) they return kDropPoint: removed before registration and
//     counted in PreprocessStats::label_dropped, as the reference code does (but counted). With
//     kUnlabeled they are kept as unlabeled (0) geometry instead.
//  5. an id that is not in the SemanticKITTI list (e.g. a network's extra class) becomes 0: no
//     semantic claim is made about it, so it behaves exactly like an unlabeled point.
//
// Groups (downsampling voxel sizes S_g of Table I), indexed by `Group`:
//   kRoad       40 road, 44 parking, 48 sidewalk, 49 other-ground
//   kPlant      70 vegetation, 72 terrain
//   kObject     60 lane-marking, 71 trunk, 80 pole, 81 traffic-sign, 99 other-object
//   kVehicle    10 car, 11 bicycle, 13 bus, 15 motorcycle, 16 on-rails, 18 truck,
//               20 other-vehicle
//   kBuilding   50 building, 51 fence, 52 other-structure (with buildings, as the reference code)
//   kUnlabeled  0 unlabeled (and every id that classify() maps to 0)
// Class properties (the LabelPolicy queries):
//   ordinary    (Algorithm 1; the reference code's list) 40 44 48 49 50 70 72
//   critical    every other non-zero class that survives classify()
//   dynamic     (RDI's C_d) the vehicle group
//   landmark    (where parked vehicles stand, RDI's P_ic) 44 parking, 48 sidewalk
//   vote group  (label_vote.hpp) the group, but 60 lane-marking votes with kRoad
#pragma once

#include <array>
#include <cstdint>

#include "sage_icp/detail/setting_check.hpp"
#include "sage_icp/labelled_cloud.hpp"

namespace sage_icp {

class SemanticKittiLabels {
  public:
    enum Group : int { kRoad = 0, kPlant, kObject, kVehicle, kBuilding, kUnlabeled, kNumGroups };

    /// What happens to person, bicyclist, motorcyclist and outlier points inside the label range.
    enum class Unassigned { kDrop, kUnlabeled };

    struct Setting {
        double label_range = 50.0;  ///< [m] >= 0, finite; labels at or beyond it become 0
        Unassigned unassigned = Unassigned::kDrop;
        /// Ground-truth moving ids 252..259: false folds them onto their static class (step 3);
        /// true drops them (kDropPoint) as the reference code does with ground-truth labels. Only
        /// ground truth carries these ids, so this is a comparison with the authors' setup, not
        /// something a segmentation network can give.
        bool drop_moving = false;

        /// Throws std::invalid_argument naming the invalid setting.
        void validate() const {
            detail::SettingCheck("semantic_kitti_labels.hpp")
                .nonNegative("label_range", label_range);
        }
    };

    static constexpr bool uses_labels = true;

    SemanticKittiLabels() = default;
    explicit SemanticKittiLabels(const Setting &setting) : setting_(setting) {
        setting_.validate();
    }

    Label classify(std::uint32_t raw, double range) const {
        if (!(range < setting_.label_range)) return 0;
        const std::uint32_t id = raw & 0xFFFFu;
        if (id >= kTableSize) return 0;
        if (setting_.drop_moving && id >= 252) return kDropPoint;
        const Entry &e = table()[id];
        if (e.flags & kUnassignedFlag) {
            return setting_.unassigned == Unassigned::kDrop ? kDropPoint : Label{0};
        }
        return e.label;
    }

    int group(Label l) const { return l < kTableSize ? int{table()[l].group} : int{kUnlabeled}; }
    int numGroups() const { return kNumGroups; }
    /// The label vote's groups (label_vote.hpp): Table I's, but a lane marking votes with the road
    /// it is painted on.
    static constexpr bool declares_vote_groups = true;
    int voteGroup(Label l) const { return l == 60 ? int{kRoad} : group(l); }
    bool isDynamic(Label l) const { return has(l, kDynamicFlag); }
    bool isLandmark(Label l) const { return has(l, kLandmarkFlag); }
    bool isOrdinary(Label l) const { return has(l, kOrdinaryFlag); }
    bool isCritical(Label l) const { return l != 0 && known(l) && !has(l, kOrdinaryFlag); }

    const Setting &setting() const { return setting_; }

  private:
    static constexpr std::uint32_t kTableSize = 260;  // ids 0..259
    enum Flag : std::uint8_t {
        kDynamicFlag = 1,
        kLandmarkFlag = 2,
        kOrdinaryFlag = 4,
        kUnassignedFlag = 8,
    };
    struct Entry {
        Label label = 0;  ///< what classify() returns (0 for ids outside the label set)
        std::uint8_t group = kUnlabeled;
        std::uint8_t flags = 0;
    };
    using Table = std::array<Entry, kTableSize>;

    static constexpr Table makeTable() {
        Table t{};
        const auto set = [&t](Label id, Label as, int group, std::uint8_t flags) {
            t[id].label = as;
            t[id].group = static_cast<std::uint8_t>(group);
            t[id].flags = flags;
        };
        set(1, 0, kUnlabeled, kUnassignedFlag);  // outlier
        for (Label id : {10, 11, 13, 15, 16, 18, 20}) set(id, id, kVehicle, kDynamicFlag);
        for (Label id : {30, 31, 32}) set(id, 0, kUnlabeled, kUnassignedFlag);  // person, riders
        set(40, 40, kRoad, kOrdinaryFlag);
        set(44, 44, kRoad, kOrdinaryFlag | kLandmarkFlag);
        set(48, 48, kRoad, kOrdinaryFlag | kLandmarkFlag);
        set(49, 49, kRoad, kOrdinaryFlag);
        set(50, 50, kBuilding, kOrdinaryFlag);
        set(51, 51, kBuilding, 0);
        set(52, 52, kBuilding, 0);
        for (Label id : {60, 71, 80, 81, 99}) set(id, id, kObject, 0);
        set(70, 70, kPlant, kOrdinaryFlag);
        set(72, 72, kPlant, kOrdinaryFlag);
        // Ground-truth moving classes, folded onto their static class.
        const Label moving[8][2] = {{252, 10}, {253, 31}, {254, 30}, {255, 32},
                                    {256, 16}, {257, 13}, {258, 18}, {259, 20}};
        for (const auto &m : moving) t[m[0]] = t[m[1]];
        return t;
    }
    static const Table &table() {
        static constexpr Table kTable = makeTable();
        return kTable;
    }
    /// Only ids that classify() can return (an id that maps onto itself) have properties.
    static bool known(Label l) { return l < kTableSize && table()[l].label == l; }
    static bool has(Label l, std::uint8_t flag) {
        return known(l) && (table()[l].flags & flag) != 0;
    }

    Setting setting_;
};

/// The names of the settings key labels.unassigned (settings.hpp).
inline constexpr detail::SettingName<SemanticKittiLabels::Unassigned> kUnassignedNames[] = {
    {"drop", SemanticKittiLabels::Unassigned::kDrop},
    {"unlabeled", SemanticKittiLabels::Unassigned::kUnlabeled}};
constexpr const auto &settingNames(SemanticKittiLabels::Unassigned) {
    return kUnassignedNames;
}

}  // namespace sage_icp
