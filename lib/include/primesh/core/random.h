// Seeded random streams keyed by (seed, stage, chunk): every random choice in primesh draws from
// one, so the same input and seed give the same output for any thread count.
//
//   RandomStream rng(options.seed, "detect.candidates", chunk);
//   size_t first = rng.UniformIndex(cloud.size());
//   double u = rng.UniformDouble();
#ifndef PRIMESH_CORE_RANDOM_H_
#define PRIMESH_CORE_RANDOM_H_

#include <cstdint>
#include <limits>
#include <string_view>

namespace primesh {

// xoshiro256++ (Blackman & Vigna), seeded through SplitMix64. Satisfies
// UniformRandomBitGenerator, so it also drives <random> distributions; the members below are
// preferred where results must not depend on the standard library's implementation.
class RandomStream {
 public:
  using result_type = uint64_t;

  RandomStream(uint64_t seed, std::string_view stage, uint64_t chunk = 0);

  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return std::numeric_limits<result_type>::max(); }
  result_type operator()();

  // Uniform in [0, 1), 53 random bits.
  double UniformDouble() { return static_cast<double>((*this)() >> 11) * 0x1.0p-53; }
  // Uniform in [0, n), unbiased (Lemire's method). n must be positive.
  uint64_t UniformIndex(uint64_t n);
  // Standard normal (Marsaglia's polar method).
  double Normal();

 private:
  uint64_t s_[4];
  double spare_normal_ = 0.0;
  bool has_spare_normal_ = false;
};

}  // namespace primesh

#endif  // PRIMESH_CORE_RANDOM_H_
