// Scoring a detection by point IoU, one-to-one, same type (issue 3's benchmark rule).
#include "tests/testing/evaluation.h"

#include <vector>

#include "gtest/gtest.h"

namespace primesh::testing {
namespace {

using detect::ShapeType;

const std::vector<TrueShape> kTruth = {
    {0, detect::Plane{{0, 0, 1}, 0}, "floor"},
    {1, detect::Sphere{{0, 0, 1}, 1}, "ball"},
    {2, detect::Cylinder{{0, 0, 0}, {0, 0, 1}, 1}, "column"},
};

// 100 points per true shape, in label order, then 10 outliers.
std::vector<int> TrueLabels() {
  std::vector<int> labels;
  for (int l = 0; l < 3; ++l) labels.insert(labels.end(), 100, l);
  labels.insert(labels.end(), 10, -1);
  return labels;
}

TEST(ScoreDetectionTest, PerfectDetection) {
  const std::vector<int> truth = TrueLabels();
  const std::vector<int32_t> detected(truth.begin(), truth.end());
  const std::vector<ShapeType> types = {ShapeType::kPlane, ShapeType::kSphere,
                                        ShapeType::kCylinder};
  const DetectionScore s = ScoreDetection(truth, kTruth, detected, types);
  EXPECT_EQ(s.matched, 3u);
  EXPECT_DOUBLE_EQ(s.recall, 1.0);
  EXPECT_DOUBLE_EQ(s.precision, 1.0);
  EXPECT_DOUBLE_EQ(s.truth[1].best_iou, 1.0);
}

TEST(ScoreDetectionTest, WrongTypeOversplitAndMissedShapes) {
  const std::vector<int> truth = TrueLabels();
  std::vector<int32_t> detected(truth.size(), -1);
  for (int k = 0; k < 100; ++k) detected[k] = 0;    // the floor, right
  for (int k = 100; k < 200; ++k) detected[k] = 1;  // the ball as a plane
  for (int k = 200; k < 240; ++k) detected[k] = 2;  // the column split 40 / 60
  for (int k = 240; k < 300; ++k) detected[k] = 3;
  for (int k = 300; k < 310; ++k) detected[k] = 0;  // outliers dilute the floor
  const std::vector<ShapeType> types = {ShapeType::kPlane, ShapeType::kPlane, ShapeType::kCylinder,
                                        ShapeType::kCylinder};
  const DetectionScore s = ScoreDetection(truth, kTruth, detected, types);
  EXPECT_EQ(s.true_shapes, 3u);
  EXPECT_EQ(s.matched, 2u);  // floor (IoU 100/110) and the column's larger piece (0.6)
  EXPECT_EQ(s.truth[0].matched, 0);
  EXPECT_NEAR(s.truth[0].best_iou, 100.0 / 110.0, 1e-12);
  EXPECT_EQ(s.truth[1].matched, -1);
  EXPECT_EQ(s.truth[1].best_detected, 1);
  EXPECT_EQ(s.truth[2].matched, 3);
  EXPECT_EQ(s.truth[2].pieces, 2);
  EXPECT_NEAR(s.recall, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(s.precision, 2.0 / 4.0, 1e-12);
  EXPECT_EQ(s.detected[1].dominant_label, 1);
  EXPECT_EQ(s.detected[2].matched_label, -1);
}

TEST(ScoreDetectionTest, SmallTrueShapesAreLeftOutOfRecall) {
  const std::vector<int> truth = TrueLabels();
  std::vector<int32_t> detected(truth.size(), -1);
  for (int k = 0; k < 100; ++k) detected[k] = 0;
  const std::vector<ShapeType> types = {ShapeType::kPlane};
  std::vector<int> fewer = truth;
  for (int k = 150; k < 200; ++k) fewer[k] = -1;  // the ball has 50 points only
  const DetectionScore s = ScoreDetection(fewer, kTruth, detected, types, {.min_true_points = 60});
  EXPECT_EQ(s.true_shapes, 2u);
  EXPECT_EQ(s.ignored_true_shapes, 1u);
  EXPECT_DOUBLE_EQ(s.recall, 0.5);
  EXPECT_DOUBLE_EQ(s.precision, 1.0);
}

}  // namespace
}  // namespace primesh::testing
