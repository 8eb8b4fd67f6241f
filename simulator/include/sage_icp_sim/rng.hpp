// Deterministic randomness. Everything random in the simulator is a pure function of a key
// (seed, what, where): world content of (seed, slot), each ray of (seed, frame, row, column).
// No std:: distributions (their output differs between standard libraries) and no shared
// generator state, so results do not depend on thread count, platform or evaluation order.
#pragma once

#include <cmath>
#include <cstdint>
#include <initializer_list>

namespace sage_icp::sim {

/// SplitMix64 finaliser (Steele et al. 2014): a bijective, well-mixing 64-bit hash.
inline constexpr std::uint64_t mix64(std::uint64_t z) {
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/// Hash of a tuple of integers (order matters). Negative values are fine (two's complement).
inline std::uint64_t hashKey(std::initializer_list<std::int64_t> parts) {
    std::uint64_t h = 0x243F6A8885A308D3ull;
    for (const std::int64_t p : parts) h = mix64(h ^ static_cast<std::uint64_t>(p));
    return h;
}

/// Stable 64-bit hash of a string (FNV-1a), to derive seeds from names.
inline std::uint64_t hashName(const char *s) {
    std::uint64_t h = 0xCBF29CE484222325ull;
    for (; *s != 0; ++s) h = (h ^ static_cast<unsigned char>(*s)) * 0x100000001B3ull;
    return h;
}

/// A small counter-based generator: a stream of numbers derived from one key.
class Rng {
  public:
    explicit Rng(std::uint64_t key) : state_(key) {}
    Rng(std::initializer_list<std::int64_t> parts) : state_(hashKey(parts)) {}

    std::uint64_t next() {
        state_ += 0x9E3779B97F4A7C15ull;
        return mix64(state_);
    }
    /// Uniform in [0, 1) with 53 random bits.
    double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    /// Uniform integer in [lo, hi].
    int integer(int lo, int hi) {
        return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1));
    }
    bool chance(double p) { return uniform() < p; }
    /// Standard normal by Box-Muller (one value per call; deterministic, no cached spare).
    double normal() {
        const double u1 = 1.0 - uniform();  // (0, 1]
        const double u2 = uniform();
        return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
    }
    double exponential(double mean) { return -mean * std::log(1.0 - uniform()); }

  private:
    std::uint64_t state_;
};

}  // namespace sage_icp::sim
