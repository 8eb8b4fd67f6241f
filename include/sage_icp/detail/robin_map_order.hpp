// The order in which a tsl::robin_map visits its keys, computed without the table. KISS-ICP's
// downsampling emits voxels in that order, and which points the next pass keeps depends on it, so
// reproducing KISS-ICP means reproducing the order; building the sparse table for it (2 n buckets
// for n input points, about 5 MB per KITTI frame) costs more than finding the voxels.
//
// The emulated table: power-of-two bucket count B, linear probing with robin-hood swaps exactly
// as tsl::robin_hash::insert_impl / insert_value_impl (a new key passes keys of equal or larger
// distance from their home bucket and takes the first bucket whose key is nearer its home, or an
// empty one; a displaced key moves on, taking a bucket only from a key strictly nearer its home),
// insertions only, no rehash (fewer than B keys), iteration in bucket order. (tsl also rehashes
// when a probe runs past 8192 buckets, which only a pathological pile-up of hash collisions
// reaches; there the order would differ from KISS-ICP's, still deterministically.)
//
// Why it can be done per cluster (maximal run of occupied buckets): with insertions only, a bucket
// once occupied stays occupied, so every probe of a key stays inside the run it ends in. Keys of
// one run never touch another run, and the set of occupied buckets does not depend on the
// insertion order (linear probing fills `max(home, previous + 1)` along the keys sorted by home).
// Within a run the layout is replayed with the keys of that run in insertion order.
#pragma once

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace sage_icp::detail {

struct HomedKey {
    std::uint64_t home;   ///< bucket the key hashes to, in [0, B)
    std::uint32_t index;  ///< insertion rank (distinct per key)
};

class RobinMapOrder {
  public:
    /// `keys`: distinct keys sorted by (home, index). Rewrites them in the table's iteration order.
    void apply(std::vector<HomedKey> &keys, std::uint64_t bucket_count) {
        const std::size_t m = keys.size();
        if (m == 0) return;
        if (m >= bucket_count) throw std::logic_error("RobinMapOrder: more keys than buckets");
        const auto B = static_cast<std::int64_t>(bucket_count);
        // Occupied buckets, linearised: pos[i] >= home[i], increasing; past B means wrapped.
        pos_.resize(m);
        std::int64_t prev = -1;
        for (std::size_t i = 0; i < m; ++i) {
            prev = pos_[i] = std::max(static_cast<std::int64_t>(keys[i].home), prev + 1);
        }
        // Keys pushed past the last bucket occupy the first ones and push the keys homed there;
        // repeat while that push reaches the end again.
        for (bool wrapped_again = pos_[m - 1] >= B; wrapped_again;) {
            wrapped_again = false;
            prev = pos_[m - 1] - B;
            for (std::size_t i = 0; i < m; ++i) {
                const std::int64_t p = std::max(static_cast<std::int64_t>(keys[i].home), prev + 1);
                if (p == pos_[i]) break;
                prev = pos_[i] = p;
                wrapped_again = i == m - 1;
            }
        }
        // Start at a key whose previous bucket is empty: a run start that no probe crosses.
        std::size_t start = 0;
        while ((start == 0 ? pos_[m - 1] - B : pos_[start - 1]) + 1 == pos_[start]) ++start;
        // Rotated and linearised: keys before `start` (after the wrap) move up by B.
        rotated_.clear();
        for (std::size_t r = 0; r < m; ++r) {
            const std::size_t i = (start + r) % m;
            const std::int64_t shift = i < start ? B : 0;
            rotated_.push_back(
                {static_cast<std::int64_t>(keys[i].home) + shift, pos_[i] + shift, keys[i].index});
        }
        for (std::size_t a = 0; a < m;) {
            std::size_t b = a + 1;
            while (b < m && rotated_[b].pos == rotated_[b - 1].pos + 1) ++b;
            if (b - a > 1) replayRun(a, b);
            a = b;
        }
        // Bucket order: what lies past B (buckets 0, 1, ...) first, then the rest.
        const auto first_wrapped =
            static_cast<std::size_t>(std::find_if(rotated_.begin(), rotated_.end(),
                                                  [B](const Slot &s) { return s.pos >= B; }) -
                                     rotated_.begin());
        for (std::size_t r = 0; r < m; ++r) {
            const Slot &s = rotated_[(first_wrapped + r) % m];
            keys[r] = {static_cast<std::uint64_t>(s.home % B), s.index};
        }
    }

  private:
    struct Slot {
        std::int64_t home, pos;
        std::uint32_t index;
    };
    struct Entry {
        std::int64_t dist;  ///< -1: empty (as tsl's empty bucket)
        Slot key;
    };

    /// Replays the insertions of the run rotated_[a, b) in insertion order; writes the layout back.
    void replayRun(std::size_t a, std::size_t b) {
        const std::int64_t first = rotated_[a].pos;
        order_.assign(rotated_.begin() + static_cast<std::ptrdiff_t>(a),
                      rotated_.begin() + static_cast<std::ptrdiff_t>(b));
        std::sort(order_.begin(), order_.end(),
                  [](const Slot &x, const Slot &y) { return x.index < y.index; });
        run_.assign(b - a, Entry{-1, {}});
        for (Slot key : order_) {
            auto bucket = static_cast<std::size_t>(key.home - first);
            std::int64_t dist = 0;
            while (run_.at(bucket).dist >= dist) {  // insert_impl: pass nearer-or-equal keys
                ++bucket;
                ++dist;
            }
            while (run_.at(bucket).dist >= 0) {  // insert_value_impl: steal, carry the other on
                if (dist > run_[bucket].dist) {
                    std::swap(dist, run_[bucket].dist);
                    std::swap(key, run_[bucket].key);
                }
                ++bucket;
                ++dist;
            }
            run_[bucket] = {dist, key};
        }
        for (std::size_t k = 0; k < run_.size(); ++k) {
            rotated_[a + k].home = run_[k].key.home;
            rotated_[a + k].index = run_[k].key.index;
        }
    }

    std::vector<std::int64_t> pos_;
    std::vector<Slot> rotated_, order_;
    std::vector<Entry> run_;
};

}  // namespace sage_icp::detail
