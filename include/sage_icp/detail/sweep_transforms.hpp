// Deskewing's transform once per distinct point time of a scan. A spinning LiDAR fires its lasers
// in groups (a simulated 64 x 2048 sweep has 2048 distinct times for about 120k points), and the
// transform of a time is a pure function of it, so a point that looks its time up gets exactly the
// transform it would compute itself: poses are bit-identical with and without the table.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <cstring>
#include <vector>

namespace sage_icp::detail {

class SweepTransforms {
  public:
    /// Distinct times kept; a scan with more (a sensor with a time per point) computes per point.
    static constexpr std::size_t kMaxTimes = 8192;

    /// Forgets the previous scan's times.
    void clear() {
        if (slots_.empty()) slots_.resize(kSlots);
        for (const std::uint32_t i : used_slots_) slots_[i].index = kEmpty;  // not all 16384
        used_slots_.clear();
        times_.clear();
        overflow_ = false;
    }

    /// Records a (finite) time of the scan.
    void insert(double t) {
        if (overflow_) return;
        for (std::size_t i = slotOf(t);; i = (i + 1) & (kSlots - 1)) {
            Slot &s = slots_[i];
            if (s.index == kEmpty) {
                if (times_.size() == kMaxTimes) {
                    overflow_ = true;
                    return;
                }
                s = Slot{bitsOf(t), static_cast<std::uint32_t>(times_.size())};
                used_slots_.push_back(static_cast<std::uint32_t>(i));
                times_.push_back(t);
                return;
            }
            if (s.bits == bitsOf(t)) return;
        }
    }

    /// Computes transform_of(t) for every recorded time.
    template <class F>
    void compute(F &&transform_of) {
        transforms_.resize(overflow_ ? 0 : times_.size());
        for (std::size_t i = 0; i < transforms_.size(); ++i)
            transforms_[i] = transform_of(times_[i]);
    }

    /// The transform of a recorded time, or nullptr (not recorded, or too many times).
    const Eigen::Isometry3d *find(double t) const {
        if (overflow_) return nullptr;
        for (std::size_t i = slotOf(t);; i = (i + 1) & (kSlots - 1)) {
            const Slot &s = slots_[i];
            if (s.index == kEmpty) return nullptr;
            if (s.bits == bitsOf(t)) return &transforms_[s.index];
        }
    }

  private:
    static constexpr std::size_t kSlots = 2 * kMaxTimes;  // a power of two, at most half full
    static constexpr std::uint32_t kEmpty = 0xffffffffU;

    struct Slot {
        std::uint64_t bits = 0;
        std::uint32_t index = kEmpty;
    };

    static std::uint64_t bitsOf(double t) {
        std::uint64_t bits;
        std::memcpy(&bits, &t, sizeof bits);
        return bits;
    }
    static std::size_t slotOf(double t) {
        const std::uint64_t h = (bitsOf(t) ^ (bitsOf(t) >> 32)) * 0x9E3779B97F4A7C15ULL;
        return static_cast<std::size_t>(h >> 50) & (kSlots - 1);  // the top 14 bits
    }

    std::vector<Slot> slots_;
    std::vector<std::uint32_t> used_slots_;  // the slots clear() empties
    std::vector<double> times_;
    std::vector<Eigen::Isometry3d> transforms_;
    bool overflow_ = false;
};

}  // namespace sage_icp::detail
