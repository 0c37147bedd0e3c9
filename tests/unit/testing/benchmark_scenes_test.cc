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

// The reference lies exactly on the true surfaces, denser than the scan, over the same part of the
// scene: every shape the scan saw is in it.
void ExpectNoiseFreeReference(const BenchmarkScene& s) {
  SCOPED_TRACE(s.name);
  const LabeledCloud reference = NoiseFreeReference(s, 2.0, 5);
  EXPECT_GT(reference.size(), 3 * s.points.size());
  EXPECT_LT(reference.size(), 5 * s.points.size());
  std::vector<size_t> scan_count(s.shapes.size(), 0), reference_count(s.shapes.size(), 0);
  for (int label : s.points.label) {
    if (label >= 0) ++scan_count[label];
  }
  for (size_t k = 0; k < reference.size(); ++k) {
    const int label = reference.label[k];
    ASSERT_GE(label, 0);  // no mixed pixels
    ++reference_count[label];
    const detect::Shape& shape = s.shapes[label].shape;
    const Eigen::Vector3d p = reference.cloud.positions[k].cast<double>();
    double distance = 0.0;
    if (const auto* plane = std::get_if<detect::Plane>(&shape)) {
      distance = std::abs(plane->normal.dot(p) + plane->d);
    } else if (const auto* sphere = std::get_if<detect::Sphere>(&shape)) {
      distance = std::abs((p - sphere->center).norm() - sphere->radius);
    } else if (const auto* cylinder = std::get_if<detect::Cylinder>(&shape)) {
      const Eigen::Vector3d d = p - cylinder->axis_point;
      distance = std::abs((d - d.dot(cylinder->axis) * cylinder->axis).norm() - cylinder->radius);
    } else {
      continue;  // cones and tori: covered by the ray-intersection tests
    }
    ASSERT_LT(distance, 1e-4 * (1.0 + p.norm())) << s.shapes[label].name;
  }
  for (size_t i = 0; i < s.shapes.size(); ++i) {
    if (scan_count[i] >= 50) {
      EXPECT_GT(reference_count[i], 2 * scan_count[i]) << s.shapes[i].name;
    }
  }
}

TEST(BenchmarkScenesTest, NoiseFreeReferenceCastsTheSameSensorDenserAndWithoutNoise) {
  ExpectNoiseFreeReference(IndoorRoomScene(30'000, 1));
  ExpectNoiseFreeReference(StreetFacadeScene(30'000, 1));
  ExpectNoiseFreeReference(PipeRackScene(30'000, 1));
  ExpectNoiseFreeReference(CadPartScene(30'000, 0.02, 1));
}

}  // namespace
}  // namespace primesh::testing
