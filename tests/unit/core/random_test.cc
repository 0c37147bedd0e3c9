#include "primesh/core/random.h"

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <random>
#include <vector>

#include "gtest/gtest.h"

namespace primesh {
namespace {

static_assert(std::uniform_random_bit_generator<RandomStream>);

std::vector<uint64_t> Draw(RandomStream rng, int count) {
  std::vector<uint64_t> out(count);
  for (uint64_t& v : out) v = rng();
  return out;
}

TEST(RandomStreamTest, SameKeyGivesTheSameSequence) {
  EXPECT_EQ(Draw(RandomStream(7, "stage", 3), 1000), Draw(RandomStream(7, "stage", 3), 1000));
}

TEST(RandomStreamTest, DifferentSeedStageOrChunkGiveDifferentSequences) {
  const std::vector<uint64_t> base = Draw(RandomStream(7, "stage", 3), 8);
  EXPECT_NE(base, Draw(RandomStream(8, "stage", 3), 8));
  EXPECT_NE(base, Draw(RandomStream(7, "stagf", 3), 8));
  EXPECT_NE(base, Draw(RandomStream(7, "", 3), 8));
  EXPECT_NE(base, Draw(RandomStream(7, "stage", 4), 8));
  EXPECT_NE(base, Draw(RandomStream(7, "stage", 0), 8));
}

TEST(RandomStreamTest, NeighbouringChunksShareNoOutputs) {
  // Streams of consecutive chunks must not be shifted copies of each other.
  std::vector<uint64_t> all;
  for (uint64_t chunk = 0; chunk < 64; ++chunk) {
    std::vector<uint64_t> d = Draw(RandomStream(1, "chunks", chunk), 64);
    all.insert(all.end(), d.begin(), d.end());
  }
  std::sort(all.begin(), all.end());
  EXPECT_EQ(std::adjacent_find(all.begin(), all.end()), all.end());
}

// Golden values of xoshiro256++ seeded through SplitMix64 from (2024, "golden", 7), computed by an
// independent implementation: a change of the generator or of its seeding changes every result
// downstream, so it must be deliberate.
TEST(RandomStreamTest, GoldenValues) {
  RandomStream rng(2024, "golden", 7);
  EXPECT_EQ(rng(), 0x0f3f98a26721c6baULL);
  EXPECT_EQ(rng(), 0x8757e433f9648267ULL);
  EXPECT_EQ(rng(), 0x8b12d5689fd92b09ULL);
  EXPECT_EQ(RandomStream(1, "estimate.normals", 0xdeadbeef)(), 0xe94c490562dd54d9ULL);
  RandomStream doubles(2024, "golden", 7);
  EXPECT_DOUBLE_EQ(doubles.UniformDouble(), 0.05956415142930549);
  EXPECT_DOUBLE_EQ(doubles.UniformDouble(), 0.5286848666086303);
  EXPECT_DOUBLE_EQ(doubles.UniformDouble(), 0.5432561283522302);
}

TEST(RandomStreamTest, UniformDoubleIsInUnitIntervalWithMeanOneHalf) {
  constexpr int kSamples = 100000;
  RandomStream rng(11, "uniform");
  double sum = 0.0, sum_sq = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const double u = rng.UniformDouble();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum_sq += u * u;
  }
  const double mean = sum / kSamples;
  EXPECT_NEAR(mean, 0.5, 0.01);  // σ of the mean ≈ 0.0009
  EXPECT_NEAR(sum_sq / kSamples - mean * mean, 1.0 / 12.0, 0.005);
}

TEST(RandomStreamTest, UniformIndexIsInRange) {
  RandomStream rng(12, "index");
  for (uint64_t n : {uint64_t{1}, uint64_t{2}, uint64_t{3}, uint64_t{1000}, uint64_t{1} << 40,
                     (uint64_t{1} << 63) + 1, ~uint64_t{0}}) {
    for (int i = 0; i < 2000; ++i) ASSERT_LT(rng.UniformIndex(n), n) << n;
  }
  for (int i = 0; i < 100; ++i) EXPECT_EQ(rng.UniformIndex(1), 0u);
}

TEST(RandomStreamTest, UniformIndexIsRoughlyUniform) {
  constexpr uint64_t kBins = 10;
  constexpr int kSamples = 100000;
  RandomStream rng(13, "index.chi2");
  std::vector<int> counts(kBins, 0);
  for (int i = 0; i < kSamples; ++i) ++counts[rng.UniformIndex(kBins)];
  const double expected = static_cast<double>(kSamples) / kBins;
  double chi2 = 0.0;
  for (int c : counts) chi2 += (c - expected) * (c - expected) / expected;
  // 9 degrees of freedom: P(χ² > 40) ≈ 7e-6.
  EXPECT_LT(chi2, 40.0);
}

TEST(RandomStreamTest, UniformIndexIsUnbiasedForALargeRange) {
  // For n = 3·2^62 both shortcuts are visibly biased: x mod n puts half of the draws below 2^62
  // (instead of a third), and the multiply-shift without rejection makes multiples of 3 half of
  // the draws (instead of a third).
  constexpr uint64_t kN = uint64_t{3} << 62;
  constexpr int kSamples = 30000;
  RandomStream rng(14, "index.large");
  int low = 0, multiple_of_3 = 0;
  for (int i = 0; i < kSamples; ++i) {
    const uint64_t r = rng.UniformIndex(kN);
    ASSERT_LT(r, kN);
    low += r < (uint64_t{1} << 62);
    multiple_of_3 += r % 3 == 0;
  }
  EXPECT_NEAR(static_cast<double>(low) / kSamples, 1.0 / 3.0, 0.02);  // σ ≈ 0.003
  EXPECT_NEAR(static_cast<double>(multiple_of_3) / kSamples, 1.0 / 3.0, 0.02);
}

TEST(RandomStreamTest, NormalHasMeanZeroAndUnitVariance) {
  constexpr int kSamples = 100000;
  RandomStream rng(15, "normal");
  double sum = 0.0, sum_sq = 0.0;
  int within_one_sigma = 0;
  for (int i = 0; i < kSamples; ++i) {
    const double x = rng.Normal();
    ASSERT_TRUE(std::isfinite(x));
    sum += x;
    sum_sq += x * x;
    within_one_sigma += std::abs(x) < 1.0;
  }
  const double mean = sum / kSamples;
  EXPECT_NEAR(mean, 0.0, 0.02);                             // σ ≈ 0.003
  EXPECT_NEAR(sum_sq / kSamples - mean * mean, 1.0, 0.03);  // σ ≈ 0.0045
  EXPECT_NEAR(static_cast<double>(within_one_sigma) / kSamples, 0.6827, 0.01);
}

TEST(RandomStreamTest, NormalPairsAreUncorrelated) {
  // The polar method returns its values in pairs; the two halves must be independent.
  constexpr int kPairs = 50000;
  RandomStream rng(16, "normal.pairs");
  double sum_xy = 0.0;
  for (int i = 0; i < kPairs; ++i) {
    const double x = rng.Normal();
    const double y = rng.Normal();
    sum_xy += x * y;
  }
  EXPECT_NEAR(sum_xy / kPairs, 0.0, 0.03);  // σ ≈ 0.0045
}

TEST(RandomStreamTest, DrivesStandardDistributions) {
  RandomStream rng(17, "std");
  std::uniform_int_distribution<int> dice(1, 6);
  for (int i = 0; i < 1000; ++i) {
    const int d = dice(rng);
    ASSERT_GE(d, 1);
    ASSERT_LE(d, 6);
  }
}

}  // namespace
}  // namespace primesh
