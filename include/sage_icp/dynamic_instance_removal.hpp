// RDI, SAGE-ICP's removal of dynamic instances (paper Sec. III-B), run before downsampling and
// registration. Parked vehicles stand where the label set's "landmark" classes are (SemanticKITTI:
// parking, sidewalk); a vehicle surrounded by other static classes (road, ...) may move.
//  1. Split the labelled points into dynamic-capable C_d (LabelPolicy::isDynamic, the vehicles) and
//     static C_s (every other NON-ZERO label). Unlabeled points carry no evidence and are in
//     neither.
//  2. Euclidean-cluster C_d into instances (tolerance 0.5 m, at least 5 points; see
//     detail/euclidean_clustering.hpp). Smaller clusters are removed by default, as in the
//     reference code: a few vehicle points cannot be verified as parked.
//  3. Gather the static points near any vehicle point into a grid (a nanoflann k-d tree for
//     kReferenceCount): points farther than the search radius from every vehicle point cannot be
//     found by any query, so leaving them out changes nothing but the cost (see
//     detail/dynamic_removal_search.hpp).
//  4. Rule::kLandmarkRatio (the paper, eq. 1): P_r = the static points within d_r of ANY point of
//     the instance (each counted once), P_ic = its landmark points, theta = |P_ic| / |P_r|.
//     Rule::kReferenceCount (the reference code): for each instance point count the landmark points
//     within reference_radius, with multiplicity; theta = that sum / instance size.
//     The instance is parked (kept) iff theta > theta0; otherwise it is removed.
//  5. theta is undefined when no static point lies within d_r (|P_r| = 0): typically a vehicle
//     inside the sensor's blind ring (an HDL-64E sees no ground closer than ~3.7 m), or one seen
//     only above an occluder. The radius is then doubled, up to max_search_radius (2 m), until some
//     static point is found; with none even then, theta = 0 and the instance is removed: nothing
//     says it is parked. (An extension of the paper, which does not say; it changes nothing for
//     instances the paper's rule can decide.)
// d_r defaults to 0.5 m, the radius the reference code searches around each cluster point: the
// ground right beside and under a vehicle's lowest points says where it stands, while a wider
// radius reaches across a parking strip into the traffic lane next to it. The 0.5 m default, the
// widening of step 5 and kLandmarkRatio as the default rule are measured: bench/RESULTS.md,
// 'Measurements behind design choices'. A row of parked cars right beside the ego, whose visible
// ground is the road, can still be removed. Vehicles stopped on the road are removed by design
// (paper Sec. III-B).
//  6. The motion check (`motion_check`, an extension; off in the paper's form): an instance that
//     step 4 calls moving is kept when the previous scan shows it standing still: at least
//     `min_support` of its points, and of each of its ends, moved into the previous scan by the
//     predicted ego motion, have a vehicle point of the previous scan within `motion_gate`. The
//     labels say what may move; the previous scan says whether it did. A parked car on the road
//     is no longer removed; anything that moved more than about the gate in one frame still is.
//     Without a previous scan (the first frame) step 4 decides alone. Off in the setting's default
//     (the paper's form), on in the `sage` preset (presets.hpp says why).
#pragma once

#include <nanoflann.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "sage_icp/detail/dynamic_removal_search.hpp"
#include "sage_icp/detail/euclidean_clustering.hpp"
#include "sage_icp/detail/parallel.hpp"
#include "sage_icp/detail/setting_check.hpp"
#include "sage_icp/dynamic_removal_result.hpp"
#include "sage_icp/labelled_cloud.hpp"

namespace sage_icp {

/// Every number finite. RemoveDynamicInstances (the pipeline's stage) validates these settings at
/// construction; detectDynamicInstances validates them on every call.
struct DynamicRemovalSetting {
    enum class Rule { kLandmarkRatio, kReferenceCount };

    double cluster_tolerance = 0.5;  ///< [m] > 0, Euclidean clustering distance
    int min_cluster_size = 5;        ///< >= 1; smaller clusters are not instances
    bool remove_small_clusters = true;
    double search_radius = 0.5;  ///< d_r [m] > 0 (kLandmarkRatio)
    /// kLandmarkRatio only: when no static point lies within d_r, theta is undefined; the radius
    /// is doubled up to this value [m] before giving up. <= search_radius: no widening.
    double max_search_radius = 2.0;
    double theta0 = 0.5;  ///< in [0, 1]; Table I
    Rule rule = Rule::kLandmarkRatio;
    double reference_radius = 0.5;  ///< [m] > 0, per-point search radius of kReferenceCount
    /// Step 6 of the header comment: keep a "moving" instance that the previous scan shows
    /// standing still. Off in the paper's form, on in the `sage` preset (presets.hpp).
    bool motion_check = false;
    double motion_gate = 0.2;  ///< [m] > 0; a point within it of the previous scan is supported
    double min_support = 0.9;  ///< in [0, 1]; the supported fraction that keeps an instance

    /// Throws std::invalid_argument naming the first invalid setting. With a finite `max_range`
    /// (the pipeline's), also refuses cells so small that voxel indices of points within it
    /// would overflow int (clustering cells of edge cluster_tolerance / sqrt(3), search cells of
    /// edge the radius).
    void validate(double max_range = std::numeric_limits<double>::infinity()) const {
        const detail::SettingCheck check("dynamic_instance_removal.hpp");
        check.positive("cluster_tolerance", cluster_tolerance);
        check.atLeast("min_cluster_size", min_cluster_size, 1);
        check.positive("search_radius", search_radius);
        check.finite("max_search_radius", max_search_radius);
        check.inRange("theta0", theta0, 0.0, 1.0);
        check.positive("reference_radius", reference_radius);
        check.positive("motion_gate", motion_gate);
        check.inRange("min_support", min_support, 0.0, 1.0);
        if (std::isfinite(max_range)) {
            check.indexable("cluster_tolerance", cluster_tolerance,
                            cluster_tolerance / std::sqrt(3.0), max_range);
            check.indexable("search_radius", search_radius, search_radius, max_range);
            check.indexable("reference_radius", reference_radius, reference_radius, max_range);
            check.indexable("motion_gate", motion_gate, motion_gate, max_range);
        }
    }
    /// The largest radius any query uses.
    double radius() const {
        return rule == Rule::kLandmarkRatio ? std::max(search_radius, max_search_radius)
                                            : reference_radius;
    }
};

/// The names of the settings key dynamic_removal.rule (settings.hpp).
inline constexpr detail::SettingName<DynamicRemovalSetting::Rule> kDynamicRemovalRuleNames[] = {
    {"landmark_ratio", DynamicRemovalSetting::Rule::kLandmarkRatio},
    {"reference_count", DynamicRemovalSetting::Rule::kReferenceCount}};
constexpr const auto &settingNames(DynamicRemovalSetting::Rule) {
    return kDynamicRemovalRuleNames;
}

/// What the motion check (step 6) needs of the previous scan.
struct PreviousScan {
    /// Its vehicle points (vehiclePoints()), in its own coordinates. Vehicles only: the ground
    /// under a moving car's wheels, or a wall it drives past, says nothing about the car.
    const std::vector<Eigen::Vector3d> &points;
    /// The predicted motion from the previous scan to this one: a point p of this scan is at
    /// `motion * p` in the previous scan's coordinates.
    Eigen::Isometry3d motion;
};

namespace detail {
/// The dynamic-capable points of `cloud` and their indices, in input order, into `buffers`:
/// counted per block, then copied per block, in parallel.
template <class Labels>
void gatherVehiclePoints(const LabelledCloud &cloud,
                         const Labels &labels,
                         int num_threads,
                         DynamicRemovalBuffers &buffers) {
    constexpr std::size_t kBlock = 8192;
    const std::size_t n = cloud.size(), blocks = (n + kBlock - 1) / kBlock;
    auto &offsets = buffers.block_offsets;
    offsets.assign(blocks + 1, 0);
    parallelFor(blocks, num_threads, [&](std::size_t b) {
        std::size_t count = 0;
        for (std::size_t i = b * kBlock, end = std::min(n, i + kBlock); i < end; ++i) {
            count += labels.isDynamic(cloud.labels[i]) ? 1 : 0;
        }
        offsets[b + 1] = count;
    });
    for (std::size_t b = 0; b < blocks; ++b) offsets[b + 1] += offsets[b];
    buffers.vehicle.resize(offsets[blocks]);
    buffers.vehicle_points.resize(offsets[blocks]);
    parallelFor(blocks, num_threads, [&](std::size_t b) {
        std::size_t k = offsets[b];
        for (std::size_t i = b * kBlock, end = std::min(n, i + kBlock); i < end; ++i) {
            if (!labels.isDynamic(cloud.labels[i])) continue;
            buffers.vehicle[k] = static_cast<std::uint32_t>(i);
            buffers.vehicle_points[k] = cloud.points[i];
            ++k;
        }
    });
}
}  // namespace detail

/// Decides, for every vehicle instance of `cloud`, whether it is parked; see the header comment.
/// `previous` (may be null) enables step 6 when `setting.motion_check` is on. `buffers` (may be
/// null) lend storage kept from the last call, which a sequence of calls then reuses; they then
/// also hold this call's vehicle points (`buffers->vehicle_points`, what vehiclePoints() returns).
template <class Labels>
DynamicRemovalResult detectDynamicInstances(const LabelledCloud &cloud,
                                            const Labels &labels,
                                            const DynamicRemovalSetting &setting,
                                            int num_threads = 1,
                                            const PreviousScan *previous = nullptr,
                                            detail::DynamicRemovalBuffers *buffers = nullptr) {
    setting.validate();
    detail::DynamicRemovalBuffers own_buffers;
    detail::DynamicRemovalBuffers &kept = buffers != nullptr ? *buffers : own_buffers;
    DynamicRemovalResult result;
    result.removed.assign(cloud.size(), false);
    detail::gatherVehiclePoints(cloud, labels, num_threads, kept);
    const std::vector<std::uint32_t> &vehicle = kept.vehicle;
    const std::vector<Eigen::Vector3d> &vehicle_points = kept.vehicle_points;
    result.vehicle_points = vehicle.size();
    if (vehicle.empty()) return result;

    const detail::Clusters clusters = detail::euclideanClusters(
        vehicle_points, setting.cluster_tolerance, num_threads, kept.clusters);
    const auto min_size = static_cast<std::size_t>(setting.min_cluster_size);
    // Members of each cluster, in input order.
    std::vector<std::vector<Eigen::Vector3d>> members(clusters.count());
    std::vector<std::size_t> first(clusters.count(), cloud.size());
    for (std::size_t k = 0; k < vehicle.size(); ++k) {
        const std::uint32_t c = clusters.id[k];
        if (clusters.size[c] < min_size) continue;
        if (members[c].empty()) first[c] = vehicle[k];
        members[c].push_back(vehicle_points[k]);
    }

    // Static points near the instances only (small clusters need no evidence), at the first
    // radius; a second, wider neighbourhood is built only around instances it leaves undecided.
    const bool ratio = setting.rule == DynamicRemovalSetting::Rule::kLandmarkRatio;
    // Step 5 may widen the search around instances the first radius leaves undecided.
    const bool widens = ratio && setting.max_search_radius > setting.search_radius;
    bool around_all = false;  // kept.around_all holds the static points at that radius
    struct InstancePoints {
        std::vector<Eigen::Vector3d> points;
        std::vector<std::uint32_t> instance;  ///< of each point: its index into `cluster`
        std::vector<std::uint32_t> cluster;   ///< of each instance
    };
    const auto pointsOf = [&](auto &&selected) {
        InstancePoints out;
        for (std::size_t c = 0; c < clusters.count(); ++c) {
            if (members[c].empty() || !selected(c)) continue;
            out.points.insert(out.points.end(), members[c].begin(), members[c].end());
            out.instance.insert(out.instance.end(), members[c].size(),
                                static_cast<std::uint32_t>(out.cluster.size()));
            out.cluster.push_back(static_cast<std::uint32_t>(c));
        }
        return out;
    };
    std::vector<DynamicInstance> decided(clusters.count());
    const auto decide = [&](DynamicInstance &inst) {
        inst.theta =
            ratio ? (inst.static_points == 0 ? 0.0
                                             : static_cast<double>(inst.landmark_points) /
                                                   static_cast<double>(inst.static_points))
                  : static_cast<double>(inst.landmark_points) / static_cast<double>(inst.size);
        inst.parked = inst.theta > setting.theta0;
    };
    // The paper's counts of `of`'s instances at radius r, all at once.
    const auto countAt = [&](const detail::StaticNeighbourhood &near, const InstancePoints &of,
                             double r) {
        std::vector<std::size_t> num_static(of.cluster.size()), num_landmark(of.cluster.size());
        near.countUnique(of.points, of.instance, r, num_threads, num_static, num_landmark);
        for (std::size_t j = 0; j < of.cluster.size(); ++j) {
            DynamicInstance &inst = decided[of.cluster[j]];
            inst.static_points = num_static[j];
            inst.landmark_points = num_landmark[j];
            inst.search_radius = r;
        }
    };
    {
        const double r = ratio ? setting.search_radius : setting.reference_radius;
        const InstancePoints all = pointsOf([](std::size_t) { return true; });
        detail::StaticNeighbourhood &near = kept.near;
        if (widens) {
            // The pass over the scan also keeps the static points at the widest radius, where
            // the wider neighbourhood below gathers from (unless they are most of the scan).
            around_all = near.build(cloud, labels, all.points, r, kept.around_all,
                                    setting.max_search_radius, num_threads);
        } else {
            near.build(cloud, labels, all.points, r, !ratio, num_threads);
        }
        for (const std::uint32_t c : all.cluster) {
            decided[c].first_point = first[c];
            decided[c].size = members[c].size();
            decided[c].search_radius = r;
        }
        if (ratio) {
            countAt(near, all, r);
        } else {
            detail::parallelFor(all.cluster.size(), num_threads, [&](std::size_t j) {
                DynamicInstance &inst = decided[all.cluster[j]];
                near.countWithMultiplicity(members[all.cluster[j]], r, inst.static_points,
                                           inst.landmark_points);
            });
        }
        for (const std::uint32_t c : all.cluster) decide(decided[c]);
    }
    // Step 5: the radius doubled for the instances without a static point, all at once per radius.
    if (widens) {
        const auto undecided = [&](std::size_t c) { return decided[c].static_points == 0; };
        const InstancePoints wide_points = pointsOf(undecided);
        if (!wide_points.points.empty()) {
            detail::StaticNeighbourhood &wide = kept.wide;
            if (around_all) {
                wide.build(kept.around_all, wide_points.points, setting.max_search_radius, false,
                           num_threads);
            } else {
                wide.build(cloud, labels, wide_points.points, setting.max_search_radius, false,
                           num_threads);
            }
            double r = setting.search_radius;
            while (r < setting.max_search_radius) {
                r = std::min(2.0 * r, setting.max_search_radius);
                const InstancePoints still = pointsOf(undecided);
                if (still.points.empty()) break;
                countAt(wide, still, r);
            }
            for (const std::uint32_t c : wide_points.cluster) decide(decided[c]);
        }
    }

    if (setting.motion_check && previous != nullptr && !previous->points.empty()) {
        const detail::PreviousScanNeighbourhood before(previous->points, setting.motion_gate,
                                                       kept.previous);
        // The instances step 4 calls moving, their points moved into the previous scan in one
        // array, whose points are checked in parallel blocks: one large instance would otherwise
        // be one thread's work.
        std::vector<std::uint32_t> checked;
        std::vector<std::size_t> start{0};
        for (std::uint32_t c = 0; c < clusters.count(); ++c) {
            if (members[c].empty() || decided[c].parked) continue;
            checked.push_back(c);
            start.push_back(start.back() + members[c].size());
        }
        std::vector<Eigen::Vector3d> moved;
        moved.reserve(start.back());
        for (const std::uint32_t c : checked) {
            for (const auto &p : members[c]) moved.push_back(previous->motion * p);
        }
        std::vector<std::uint8_t> supported(moved.size());
        constexpr std::size_t kBlock = 512;
        detail::parallelFor((moved.size() + kBlock - 1) / kBlock, num_threads, [&](std::size_t b) {
            detail::CellCandidates near(before.grid());
            for (std::size_t k = b * kBlock, end = std::min(moved.size(), k + kBlock); k < end;
                 ++k) {
                supported[k] = before.supports(moved[k], near) ? 1 : 0;
            }
        });
        detail::parallelFor(checked.size(), num_threads, [&](std::size_t j) {
            const std::size_t first_point = start[j], n = start[j + 1] - start[j];
            const auto fraction = [](std::size_t hits, std::size_t of) {
                return static_cast<double>(hits) / static_cast<double>(of);
            };
            std::size_t hits = 0;
            for (std::size_t k = first_point; k < first_point + n; ++k) hits += supported[k];
            double support = fraction(hits, n);
            // A vehicle moving along its length slides over its own sides and roof, which
            // then stay supported; its leading end does not. The support is the least of the
            // whole instance's and each end's.
            for (const auto &end : detail::endsOf(moved.data() + first_point, n, 0.5)) {
                std::size_t end_hits = 0;
                for (const std::uint32_t k : end) end_hits += supported[first_point + k];
                support = std::min(support, end.empty() ? 0.0 : fraction(end_hits, end.size()));
            }
            DynamicInstance &inst = decided[checked[j]];
            inst.support = support;
            inst.parked = support >= setting.min_support;
        });
    }
    for (std::size_t c = 0; c < clusters.count(); ++c) {
        if (!members[c].empty()) result.instances.push_back(decided[c]);
    }
    for (std::size_t k = 0; k < vehicle.size(); ++k) {
        const std::uint32_t c = clusters.id[k];
        bool remove = false;
        if (clusters.size[c] < min_size) {
            ++result.small_cluster_points;
            remove = setting.remove_small_clusters;
        } else {
            remove = !decided[c].parked;
        }
        if (remove) {
            result.removed[vehicle[k]] = true;
            ++result.removed_points;
        }
    }
    return result;
}

/// The dynamic-capable (vehicle) points of `cloud`, for the next frame's PreviousScan.
template <class Labels>
void vehiclePoints(const LabelledCloud &cloud,
                   const Labels &labels,
                   std::vector<Eigen::Vector3d> &out) {
    out.clear();
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        if (labels.isDynamic(cloud.labels[i])) out.push_back(cloud.points[i]);
    }
}

/// Erases the points of `cloud` flagged in `removed`, keeping the others in order.
inline void removeFlagged(LabelledCloud &cloud, const std::vector<bool> &removed) {
    if (removed.size() != cloud.size()) {
        throw std::invalid_argument(
            "dynamic_instance_removal.hpp: " + std::to_string(removed.size()) + " flags for " +
            std::to_string(cloud.size()) + " points");
    }
    // Moves each run of kept points with one copy; the points before the first flagged one stay.
    auto &points = cloud.points;
    auto &labels = cloud.labels;
    std::ptrdiff_t kept = 0;
    for (auto run = removed.begin(); run != removed.end();) {
        const auto run_end = std::find(run, removed.end(), true);
        const std::ptrdiff_t first = run - removed.begin(), last = run_end - removed.begin();
        if (first != kept) {
            std::copy(points.begin() + first, points.begin() + last, points.begin() + kept);
            std::copy(labels.begin() + first, labels.begin() + last, labels.begin() + kept);
        }
        kept += last - first;
        run = std::find(run_end, removed.end(), false);
    }
    points.resize(static_cast<std::size_t>(kept));
    labels.resize(static_cast<std::size_t>(kept));
}

/// The points of `cloud` not flagged in `removed`, in order.
inline LabelledCloud withoutRemoved(const LabelledCloud &cloud, const std::vector<bool> &removed) {
    LabelledCloud out = cloud;
    removeFlagged(out, removed);
    return out;
}

}  // namespace sage_icp
