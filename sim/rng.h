/// @file
/// Seedable random numbers: SplitMix64 for deriving seeds, xoshiro256** streams, and our own
/// uniform and normal samplers (std:: distributions differ between standard libraries).
#pragma once

#include <cstdint>
#include <string_view>

namespace mldm::sim {

/// SplitMix64 finalizer: a bijective 64-bit mix, used to derive independent seeds.
constexpr std::uint64_t Mix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// FNV-1a of a stream name; stable across builds and platforms.
constexpr std::uint64_t HashName(std::string_view name) {
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001B3ull;
  }
  return h;
}

/// The seed of the stream `name` split from `seed`.
constexpr std::uint64_t SplitSeed(std::uint64_t seed, std::string_view name) {
  return Mix64(seed ^ Mix64(HashName(name)));
}

/// xoshiro256** (Blackman and Vigna): small state, fast, copyable; a copy replays the stream.
class Rng {
 public:
  /// The stream of `seed`.
  explicit Rng(std::uint64_t seed = 0) { Seed(seed); }
  /// The stream `stream` split from `seed` (SplitSeed), independent of the other names'.
  Rng(std::uint64_t seed, std::string_view stream) { Seed(SplitSeed(seed, stream)); }

  /// Restarts the stream from `seed` (its state filled by SplitMix64; no spare deviate).
  void Seed(std::uint64_t seed);
  /// The next 64 random bits.
  std::uint64_t NextU64();
  /// Uniform on [0, 1) with 53 random bits.
  double Uniform();
  /// Uniform on [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Uniform integer on [0, n), n > 0, without modulo bias.
  std::uint64_t Below(std::uint64_t n);
  /// Standard normal by the Marsaglia polar method; the spare deviate is kept in the state.
  double Normal();
  /// N(mean, sigma^2): mean + sigma Normal().
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }
  /// True with probability `p`.
  bool Bernoulli(double p) { return Uniform() < p; }

  /// The same state: the two streams go on alike.
  bool operator==(const Rng&) const = default;

 private:
  std::uint64_t s_[4]{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace mldm::sim
