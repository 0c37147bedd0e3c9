// ClaimOutliers on a hand-made detection: a flagged point on a shape among its points joins it
// with its neighbours' estimates; one off the shape, or among unlabelled points, stays an outlier.
#include "primesh/detect/claim_outliers.h"

#include <cmath>

#include "gtest/gtest.h"

namespace primesh::detect {
namespace {

// Two 20 × 20 grids of spacing 0.05 in z = 0: x in [0, 1) labelled as the plane (primitive 0),
// x in [2, 3) unlabelled; every grid point an inlier with normal +z, ε 0.1, σ 0.01.
struct Fixture {
  cloud::PointCloud cloud;
  estimate::PointEstimates estimates;
  Detection detection;

  Fixture() {
    for (int patch = 0; patch < 2; ++patch) {
      for (int i = 0; i < 20; ++i) {
        for (int j = 0; j < 20; ++j) {
          Add({2.0f * patch + 0.05f * i, 0.05f * j, 0.0f}, false, patch == 0 ? 0 : -1);
        }
      }
    }
    detection.primitives.push_back({Plane{{0, 0, 1}, 0}, 400, 0.0});
  }
  // Returns the point's index.
  size_t Add(const Eigen::Vector3f& p, bool outlier, int32_t label) {
    cloud.positions.push_back(p);
    estimates.radius.push_back(outlier ? 1.7f : 0.1f);
    estimates.sigma.push_back(outlier ? 0.0f : 0.01f);
    estimates.normals.push_back(outlier ? Eigen::Vector3f(1, 0, 0) : Eigen::Vector3f(0, 0, 1));
    estimates.outlier.push_back(outlier ? 1 : 0);
    estimates.level.push_back(outlier ? 7 : 2);
    detection.labels.push_back(label);
    return cloud.size() - 1;
  }
  absl::StatusOr<size_t> Claim(int threads = 2) {
    RunContext context({.threads = threads});
    return ClaimOutliers(cloud, DetectOptions{}, estimates, detection, context);
  }
};

TEST(ClaimOutliersTest, AFlaggedPointOnTheShapeAmongItsPointsJoinsIt) {
  Fixture f;
  const size_t on = f.Add({0.5f, 0.5f, 0.02f}, true, -1);  // within 3σ = 0.03 of the plane
  ASSERT_EQ(*f.Claim(), 1u);
  EXPECT_EQ(f.detection.labels[on], 0);
  EXPECT_EQ(f.estimates.outlier[on], 0);
  EXPECT_NEAR(f.estimates.normals[on].z(), 1.0f, 1e-6f) << "the shape's normal, signed like theirs";
  EXPECT_NEAR(f.estimates.radius[on], 0.1f, 1e-6f);
  EXPECT_NEAR(f.estimates.sigma[on], 0.01f, 1e-6f);
  EXPECT_EQ(f.estimates.level[on], 2);
  EXPECT_EQ(f.detection.primitives[0].point_count, 401u);
  // One point in 401 is too few to fit the plane again on.
  EXPECT_EQ(std::get<Plane>(f.detection.primitives[0].shape).d, 0.0);
  EXPECT_NEAR(f.detection.primitives[0].rms, std::sqrt(0.02 * 0.02 / 401), 1e-6);
  EXPECT_EQ(f.detection.claimed_outliers, 1u);
}

TEST(ClaimOutliersTest, TheShapeIsFittedAgainOnTheClaimedPointsToo) {
  // High noise on a solid's face: estimation kept the points noise moved out (z = +σ) and flagged
  // those it moved in (z = −σ), so the plane fitted on the inliers lies σ off the surface.
  Fixture f;
  for (size_t k = 0; k < 400; ++k) {
    const bool in = (k / 20 + k % 20) % 2 == 1;
    f.cloud.positions[k].z() = in ? -0.01f : 0.01f;
    if (!in) continue;
    f.estimates.outlier[k] = 1;
    f.estimates.radius[k] = 1.7f;
    f.detection.labels[k] = -1;
  }
  f.detection.primitives[0] = {Plane{{0, 0, 1}, -0.01}, 200, 0.0};
  ASSERT_EQ(*f.Claim(), 200u);
  const auto& plane = std::get<Plane>(f.detection.primitives[0].shape);
  EXPECT_NEAR(plane.d, 0.0, 1e-6) << "on the surface, between the two halves";
  EXPECT_NEAR(plane.normal.z(), 1.0, 1e-6);
  EXPECT_EQ(f.detection.primitives[0].point_count, 400u);
  EXPECT_NEAR(f.detection.primitives[0].rms, 0.01, 1e-6);
}

TEST(ClaimOutliersTest, OffTheShapeOrAmongUnlabelledPointsItStaysAnOutlier) {
  Fixture f;
  const size_t off = f.Add({0.5f, 0.5f, 0.05f}, true, -1);        // 5σ off the plane
  const size_t unlabelled = f.Add({2.5f, 0.5f, 0.0f}, true, -1);  // on z = 0, but no shape there
  const size_t far = f.Add({0.5f, 5.0f, 0.0f}, true, -1);  // on the plane, far off its points
  ASSERT_EQ(*f.Claim(), 0u);
  for (size_t k : {off, unlabelled, far}) {
    EXPECT_EQ(f.detection.labels[k], -1) << k;
    EXPECT_EQ(f.estimates.outlier[k], 1) << k;
  }
  EXPECT_EQ(f.detection.primitives[0].point_count, 400u);
}

TEST(ClaimOutliersTest, AFlaggedPointBetweenTwoShapesNeedsMostOfItsNeighboursOnOne) {
  Fixture f;
  // Relabel the right half of the first grid as a second plane, coincident with the first: at
  // the seam a point's eight nearest are split four to four.
  f.detection.primitives.push_back({Plane{{0, 0, 1}, 0}, 0, 0.0});
  for (size_t k = 0; k < 400; ++k) {
    if (f.cloud.positions[k].x() > 0.47f) f.detection.labels[k] = 1;
  }
  const size_t seam = f.Add({0.475f, 0.475f, 0.0f}, true, -1);
  const size_t inside = f.Add({0.8f, 0.5f, 0.0f}, true, -1);
  ASSERT_EQ(*f.Claim(), 1u);
  EXPECT_EQ(f.detection.labels[seam], -1);
  EXPECT_EQ(f.detection.labels[inside], 1);
}

TEST(ClaimOutliersTest, MismatchedSizesAreInvalidArguments) {
  Fixture f;
  f.detection.labels.pop_back();
  EXPECT_EQ(f.Claim().status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(ClaimOutliersTest, ALabelOfNoPrimitiveIsAnInvalidArgument) {
  Fixture f;
  f.detection.labels[3] = 1;  // one primitive only
  EXPECT_EQ(f.Claim().status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace primesh::detect
