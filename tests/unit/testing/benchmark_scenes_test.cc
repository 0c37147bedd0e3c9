// The benchmark scenes: about the requested number of points, labels that index their true shapes.
#include "tests/testing/benchmark_scenes.h"

#include <cmath>
#include <vector>

#include "gtest/gtest.h"

namespace primesh::testing {
namespace {

void ExpectWellFormed(const BenchmarkScene& s, size_t requested) {
  SCOPED_TRACE(s.name);
  EXPECT_NEAR(static_cast<double>(s.points.size()), static_cast<double>(requested),
              0.1 * requested);
  ASSERT_EQ(s.shapes.size(), s.scene.surfaces().size());
  std::vector<size_t> count(s.shapes.size(), 0);
  for (size_t i = 0; i < s.shapes.size(); ++i) EXPECT_EQ(s.shapes[i].label, static_cast<int>(i));
  for (size_t k = 0; k < s.points.size(); ++k) {
    const int label = s.points.label[k];
    ASSERT_LT(label, static_cast<int>(s.shapes.size()));
    EXPECT_EQ(s.points.is_outlier[k], label < 0 ? 1 : 0);
    if (label >= 0) ++count[label];
  }
  size_t seen = 0;
  for (size_t c : count) seen += c > 0;
  EXPECT_GE(seen, 4u);  // some faces are out of sight (a cabinet's back, window reveals)
}

TEST(BenchmarkScenesTest, EveryScenesHasAboutTheRequestedPoints) {
  ExpectWellFormed(IndoorRoomScene(50'000, 1), 50'000);
  ExpectWellFormed(StreetFacadeScene(50'000, 1), 50'000);
  ExpectWellFormed(PipeRackScene(50'000, 1), 50'000);
  ExpectWellFormed(CadPartScene(50'000, 0.02, 1), 50'000);
}

TEST(BenchmarkScenesTest, CadPartNoiseIsTwoPercentOfTheDiagonal) {
  const BenchmarkScene part = CadPartScene(20'000, 0.02, 3);
  const double diagonal = std::sqrt(160.0 * 160.0 + 90.0 * 90.0 + 80.0 * 80.0);  // noise-free part
  EXPECT_NEAR(part.points.true_sigma.front(), 0.02 * diagonal, 0.0005 * diagonal);
}

}  // namespace
}  // namespace primesh::testing
