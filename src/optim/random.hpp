// Counter-based random numbers (Philox4x32-10, Salmon et al., SC'11).
//
// Every particle / individual draws from its own stream, addressed by
// (seed, purpose, step, index), so results do not depend on the number of
// threads or on the order in which particles are processed (DESIGN.md).
// Written by hand: <random>'s engines are sequential, and their distributions
// differ between standard libraries.
#pragma once

#include <array>
#include <cstdint>

namespace vitruvian::optim {

/// What a stream is used for; part of the key, so streams of different
/// purposes never overlap.
enum class Purpose : std::uint32_t {
  kInitialize = 1,
  kSelect = 2,
  kPredict = 3,
  kRecover = 4,
  kMutate = 5,
  kCrossover = 6,
  kRestart = 7,
  kUser = 100,
};

class Rng {
 public:
  using result_type = std::uint32_t;

  /// The stream for one particle `index` at one `step` of a run with `seed`.
  Rng(std::uint64_t seed, Purpose purpose, std::uint64_t step, std::uint64_t index);
  /// A stream keyed by seed and an arbitrary 64-bit stream id.
  Rng(std::uint64_t seed, std::uint64_t stream);

  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return 0xffffffffu; }
  result_type operator()();

  /// Uniform in [0, 1), 53 random bits.
  double uniform();
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n).
  std::uint64_t below(std::uint64_t n);
  /// Standard normal (Box-Muller).
  double normal();
  double normal(double mean, double sd) { return mean + sd * normal(); }

  /// Number of 32-bit words drawn so far (the position in the stream).
  std::uint64_t position() const { return drawn_; }

 private:
  void refill();
  std::array<std::uint32_t, 2> key_{};
  std::array<std::uint32_t, 4> counter_{};
  std::array<std::uint32_t, 4> block_{};
  int next_ = 4;
  std::uint64_t drawn_ = 0;
  bool has_spare_normal_ = false;
  double spare_normal_ = 0.0;
};

/// The Philox4x32-10 bijection itself (exposed for known-answer tests).
std::array<std::uint32_t, 4> philox4x32_10(std::array<std::uint32_t, 4> counter,
                                           std::array<std::uint32_t, 2> key);

/// SplitMix64 finaliser: a good 64-bit mixing function for deriving seeds.
std::uint64_t mix64(std::uint64_t x);

}  // namespace vitruvian::optim
