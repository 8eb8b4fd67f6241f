// A vote of labels per voxel, before dynamic removal: a point whose label group holds less than
// min_share of its voxel's labelled points takes the label of the voxel's majority group (its
// first point's, in input order). Not in the paper, which trusts each label; on in `sage`, off in
// `sage-paper` (presets.hpp).
//
// Why: a segmenter's isolated mistakes cost more time than accuracy. Every wrong label in a
// voxel of another group is one more point kept by class-wise downsampling (one grid per group)
// and, when it says "vehicle", one more point for RDI to cluster. With 20 % uniformly wrong labels
// `sage` registered twice the ground-truth run's points (bench/RESULTS.md, 'Issue 15: a vote of
// label groups per voxel'). A real object in a voxel (a pole beside the road, a car's side)
// usually holds more than a fifth of its points, so the vote leaves it alone; with ground-truth
// labels it changes about 0.6 % of the points.
//
// Unlabeled points (0) make no claim: they neither vote nor change. The groups are the
// LabelPolicy's, or its vote groups where it declares them (concepts.hpp): SemanticKittiLabels
// lets lane markings vote with the road they are painted on, since a stripe is a minority in
// every voxel of road and no mistake (with ground-truth labels a 1 m vote by the plain groups
// relabelled 65 % of the lane-marking points). The tallies are exact counts, made in parts of
// consecutive points and merged in order, so the result depends on the input alone, not on the
// thread count.
#pragma once

#include <tsl/robin_map.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sage_icp/concepts.hpp"
#include "sage_icp/detail/parallel.hpp"
#include "sage_icp/detail/setting_check.hpp"
#include "sage_icp/labelled_cloud.hpp"
#include "sage_icp/voxel.hpp"

namespace sage_icp {

struct LabelVoteSetting {
    double voxel_size = 0.0;  ///< [m] edge of the voting voxels; 0: no vote
    /// A group holding less than this share of its voxel's labelled points is outvoted; (0, 1].
    double min_share = 0.2;

    /// Throws std::invalid_argument naming the invalid setting.
    void validate() const {
        const detail::SettingCheck check("label_vote.hpp");
        check.nonNegative("voxel_size", voxel_size, "no vote");
        check.inRange("min_share", min_share, 0.0, 1.0, /*open_low=*/true);
    }
    bool enabled() const { return voxel_size > 0.0; }
};

namespace detail {
/// One part of the cloud's tallies: its voxels numbered in order of their first point.
struct LabelVotePart {
    std::vector<std::uint32_t> dense;   ///< per cell of the box: voxel number, kNone between calls
    std::vector<std::uint64_t> cell;    ///< per voxel: its cell in `dense`
    std::vector<std::uint32_t> tally;   ///< per voxel and group: points (v * groups + g)
    std::vector<std::uint32_t> first;   ///< per voxel and group: its first point
    std::vector<std::uint32_t> total;   ///< per voxel: labelled points
    std::vector<std::uint32_t> global;  ///< per voxel: its number in part 0 after the merge
    std::size_t begin = 0, end = 0;     ///< the part's points

    /// A new voxel with empty tallies; its number.
    std::uint32_t grow(std::size_t groups) {
        const auto v = static_cast<std::uint32_t>(total.size());
        tally.resize(tally.size() + groups, 0);
        first.resize(first.size() + groups);
        total.push_back(0);
        return v;
    }
    /// The same for the box's cell `at`, recorded in `dense`.
    std::uint32_t addVoxel(std::uint64_t at, std::size_t groups) {
        const std::uint32_t v = grow(groups);
        dense[at] = v;
        cell.push_back(at);
        return v;
    }
};

/// Memory reused by voteLabels between frames.
struct LabelVoteScratch {
    /// per block: the box of its labelled points
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> bounds;
    std::vector<LabelVotePart> parts;                              ///< at most one per thread
    tsl::robin_map<Voxel, std::uint32_t, VoxelHash> voxel_number;  ///< for a box too large
    std::vector<std::uint32_t> voxel_of_point;  ///< per labelled point, in its part
    std::vector<Label> winner;         ///< per voxel (part 0's numbers): the label it gives
    std::vector<std::size_t> changed;  ///< per block
};
}  // namespace detail

/// Relabels `cloud` in place by the vote; returns how many points changed label. The same result
/// for any thread count.
template <class Labels>
std::size_t voteLabels(LabelledCloud &cloud,
                       const Labels &labels,
                       const LabelVoteSetting &setting,
                       detail::LabelVoteScratch &scratch,
                       int threads = 1) {
    if (!setting.enabled() || cloud.empty()) return 0;
    constexpr std::uint32_t kNone = ~std::uint32_t{0};
    const auto groups = static_cast<std::size_t>(labels.numGroups());
    const auto vote_group = [&](Label label) -> int {
        if constexpr (kDeclaresVoteGroups<Labels>) {
            return labels.voteGroup(label);
        } else {
            return labels.group(label);
        }
    };
    const auto group_of = [&](Label label) { return static_cast<std::size_t>(vote_group(label)); };
    const std::size_t n = cloud.size();
    constexpr std::size_t kBlock = 8192;
    const std::size_t blocks = (n + kBlock - 1) / kBlock;
    // 1. The box of the labelled points, in parallel; the groups checked (parallelFor rethrows the
    // lowest block's exception: the first invalid label's). The vote's own grid: a product
    // instead of toVoxel's quotient moves only points on a voxel boundary. floor(x * inverse) is
    // monotone in x, so the voxels of the box's corners bound every point's voxel.
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const double inverse = 1.0 / setting.voxel_size;
    const auto voxel_of = [&](const Eigen::Vector3d &p) {
        return Voxel(floorToInt(p.x() * inverse), floorToInt(p.y() * inverse),
                     floorToInt(p.z() * inverse));
    };
    scratch.bounds.resize(blocks);
    detail::parallelFor(blocks, threads, [&](std::size_t b) {
        Eigen::Vector3d low = Eigen::Vector3d::Constant(kInf), high = -low;
        for (std::size_t i = b * kBlock, end = std::min(n, i + kBlock); i < end; ++i) {
            const Label label = cloud.labels[i];
            if (label == 0) continue;
            const int g = vote_group(label);
            if (g < 0 || static_cast<std::size_t>(g) >= groups) {
                throw std::out_of_range("label_vote.hpp: label " + std::to_string(label) +
                                        " votes with group " + std::to_string(g) +
                                        ", outside [0, " + std::to_string(groups) + ")");
            }
            low = low.cwiseMin(cloud.points[i]);
            high = high.cwiseMax(cloud.points[i]);
        }
        scratch.bounds[b] = {low, high};
    });
    Eigen::Vector3d low = Eigen::Vector3d::Constant(kInf), high = -low;
    for (const auto &[block_low, block_high] : scratch.bounds) {
        low = low.cwiseMin(block_low);
        high = high.cwiseMax(block_high);
    }
    if (!(low.x() <= high.x())) return 0;  // nothing labelled
    const Voxel box_low = voxel_of(low), box_high = voxel_of(high);
    // 2. Every voxel's points per group and its first point of each. Through a dense array over
    // the box when it has at most a few cells per point (labels within a label range: the common
    // case), in parts of consecutive points tallied in parallel and merged in order, so that a
    // voxel's first point is the first of the earliest part that has one: the same tallies as one
    // pass, for any number of parts. Else through a hash map, in one part.
    std::array<std::uint64_t, 3> extent{};
    for (int a = 0; a < 3; ++a) {
        extent[a] = static_cast<std::uint64_t>(std::int64_t{box_high[a]} - box_low[a]) + 1;
    }
    const bool small = extent[0] < (1u << 21) && extent[1] < (1u << 21) && extent[2] < (1u << 21);
    const std::uint64_t cells = small ? extent[0] * extent[1] * extent[2] : 0;  // < 2^63
    const bool dense = small && cells <= 4 * std::uint64_t{n};
    // More parts cost a dense array each and a merge; two are most of the gain.
    const std::size_t num_parts =
        dense ? std::min<std::size_t>({static_cast<std::size_t>(std::max(threads, 1)), 4, blocks})
              : 1;
    auto &parts = scratch.parts;
    if (parts.size() < num_parts) parts.resize(num_parts);
    scratch.voxel_of_point.resize(n);
    const auto cell_of = [&](std::size_t i) {
        const Voxel v = voxel_of(cloud.points[i]);
        return (static_cast<std::uint64_t>(v.x() - box_low.x()) * extent[1] +
                static_cast<std::uint64_t>(v.y() - box_low.y())) *
                   extent[2] +
               static_cast<std::uint64_t>(v.z() - box_low.z());
    };
    const auto add_point = [&](detail::LabelVotePart &part, std::size_t i, std::uint32_t v) {
        scratch.voxel_of_point[i] = v;
        const std::size_t at = v * groups + group_of(cloud.labels[i]);
        if (part.tally[at]++ == 0) part.first[at] = static_cast<std::uint32_t>(i);
        ++part.total[v];
    };
    const std::size_t blocks_per_part = (blocks + num_parts - 1) / num_parts;
    for (std::size_t k = 0; k < num_parts; ++k) {
        auto &part = parts[k];
        part.begin = std::min(n, k * blocks_per_part * kBlock);
        part.end = std::min(n, (k + 1) * blocks_per_part * kBlock);
        part.cell.clear();
        part.tally.clear();
        part.first.clear();
        part.total.clear();
        if (dense && part.dense.size() < cells) part.dense.resize(cells, kNone);
    }
    try {
        if (dense) {
            detail::parallelFor(num_parts, threads, [&](std::size_t k) {
                // Filled as a local and moved back: the parts' vector headers share cache lines,
                // which two threads growing them in place would pass back and forth.
                detail::LabelVotePart part = std::move(parts[k]);
                for (std::size_t i = part.begin; i < part.end; ++i) {
                    if (cloud.labels[i] == 0) continue;
                    const std::uint64_t at = cell_of(i);
                    const std::uint32_t v = part.dense[at];
                    add_point(part, i, v != kNone ? v : part.addVoxel(at, groups));
                }
                parts[k] = std::move(part);
            });
            // Parts 1.. into part 0, in order.
            auto &into = parts[0];
            for (std::size_t k = 1; k < num_parts; ++k) {
                auto &part = parts[k];
                part.global.resize(part.total.size());
                for (std::uint32_t v = 0; v < part.total.size(); ++v) {
                    const std::uint64_t at = part.cell[v];
                    const std::uint32_t u = into.dense[at];
                    const std::uint32_t g = u != kNone ? u : into.addVoxel(at, groups);
                    part.global[v] = g;
                    for (std::size_t c = 0; c < groups; ++c) {
                        const std::uint32_t add = part.tally[v * groups + c];
                        if (add == 0) continue;
                        if (into.tally[g * groups + c] == 0) {
                            into.first[g * groups + c] = part.first[v * groups + c];
                        }
                        into.tally[g * groups + c] += add;
                    }
                    into.total[g] += part.total[v];
                }
            }
        } else {
            auto &part = parts[0];
            auto &number = scratch.voxel_number;
            number.clear();
            for (std::size_t i = 0; i < n; ++i) {
                if (cloud.labels[i] == 0) continue;
                const auto next = static_cast<std::uint32_t>(part.total.size());
                const auto [it, added] = number.insert({voxel_of(cloud.points[i]), next});
                if (added) part.grow(groups);
                add_point(part, i, it->second);
            }
        }
    } catch (...) {  // out of memory: the next call starts from cleared arrays
        for (auto &part : parts) part.dense.clear();
        throw;
    }
    for (std::size_t k = 0; dense && k < num_parts; ++k) {
        for (const std::uint64_t at : parts[k].cell) parts[k].dense[at] = kNone;
    }
    const auto &tallies = parts[0];
    const std::size_t voxels = tallies.total.size();
    scratch.winner.resize(voxels);
    for (std::size_t v = 0; v < voxels; ++v) {
        const std::uint32_t *t = tallies.tally.data() + v * groups;
        const std::size_t g = std::max_element(t, t + groups) - t;  // the lowest group among ties
        scratch.winner[v] = cloud.labels[tallies.first[v * groups + g]];
    }
    // 3. The outvoted points relabelled, in parallel.
    scratch.changed.resize(blocks);
    detail::parallelFor(blocks, threads, [&](std::size_t b) {
        std::size_t changed = 0;
        const std::size_t k = b / blocks_per_part;  // the block's part (one part: 0)
        const std::uint32_t *global = k == 0 || !dense ? nullptr : parts[k].global.data();
        for (std::size_t i = b * kBlock, end = std::min(n, i + kBlock); i < end; ++i) {
            const Label label = cloud.labels[i];
            if (label == 0) continue;
            const std::uint32_t local = scratch.voxel_of_point[i];
            const std::uint32_t v = global != nullptr ? global[local] : local;
            const double held = tallies.tally[v * groups + group_of(label)];
            if (held < setting.min_share * tallies.total[v] && label != scratch.winner[v]) {
                cloud.labels[i] = scratch.winner[v];
                ++changed;
            }
        }
        scratch.changed[b] = changed;
    });
    std::size_t changed = 0;
    for (const std::size_t c : scratch.changed) changed += c;
    return changed;
}

}  // namespace sage_icp
