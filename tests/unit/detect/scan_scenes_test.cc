// Detection on the benchmark's simulated scans (tests/testing/benchmark_scenes.h), for failures
// that only their size and clutter show: every true shape with at least ν points is found.
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "primesh/detect/efficient_ransac.h"
#include "primesh/estimate/estimate.h"
#include "tests/testing/benchmark_scenes.h"
#include "tests/testing/evaluation.h"

namespace primesh::detect {
namespace {

using testing::BenchmarkScene;

// The true shapes of at least ν points that detection missed, by name.
std::vector<std::string> Missed(const BenchmarkScene& scene) {
  RunContext context({.threads = 2});
  absl::StatusOr<estimate::PointEstimates> e =
      estimate::Estimate(scene.points.cloud, estimate::EstimateOptions{}, context);
  EXPECT_TRUE(e.ok()) << e.status();
  absl::StatusOr<Detection> d = Detect(scene.points.cloud, *e, DetectOptions{}, context);
  EXPECT_TRUE(d.ok()) << d.status();
  std::vector<ShapeType> types;
  for (const Primitive& p : d->primitives) types.push_back(TypeOf(p.shape));
  const testing::DetectionScore score = testing::ScoreDetection(
      scene.points.label, scene.shapes, d->labels, types, {.min_true_points = d->min_support});
  EXPECT_GE(score.precision, 0.9);
  std::vector<std::string> missed;
  for (const testing::TrueShapeReport& t : score.truth) {
    if (t.evaluated && t.matched < 0) missed.push_back(scene.shapes[t.label].name);
  }
  return missed;
}

// The panes sit 0.2 m behind the facade's openings, each with a thirtieth of the facade's points:
// a joint refit of a pane and the facade is the facade, which alone held 97 % of both, and a pane
// was taken into it and lost.
TEST(ScanScenesTest, EveryRecessedPaneOfTheFacadeIsFound) {
  EXPECT_EQ(Missed(testing::StreetFacadeScene(200'000, 1)), std::vector<std::string>{});
}

// At 600k points a column (1.2 ν) was missed: its candidates, unrefitted minimal-set shapes a few
// σ off, kept losing to inflated estimates of tori round it until detection stopped.
TEST(ScanScenesTest, BothColumnsOfTheRoomAreFoundAt600kPoints) {
  EXPECT_EQ(Missed(testing::IndoorRoomScene(600'000, 1)), std::vector<std::string>{});
}

// The elbow's torus (1.2 ν) next to its two pipes: candidates straight from minimal sets, a few σ
// off, never scored high enough to be extracted; refitted in their octree cell they do.
TEST(ScanScenesTest, EveryShapeOfThePipeRackIsFound) {
  EXPECT_EQ(Missed(testing::PipeRackScene(200'000, 1)), std::vector<std::string>{});
}

}  // namespace
}  // namespace primesh::detect
