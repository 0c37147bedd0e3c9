// SignedDistance of every shape: a point moved by s along the outward normal of the surface lies at
// signed distance s, and Distance is its absolute value.
#include <vector>

#include "gtest/gtest.h"
#include "primesh/core/random.h"
#include "primesh/detect/shapes.h"
#include "shape_test_support.h"
#include "tests/testing/generators.h"

namespace primesh::detect {
namespace {

// `offset_scale` bounds |s| well below the shape's smallest radius of curvature, so that the
// moved point still has its foot where it started.
void ExpectSignedOffsets(const Shape& shape, const testing::LabeledCloud& surface,
                         double offset_scale) {
  RandomStream rng(5, "signed_distance_test");
  const shape_test::Samples samples = shape_test::ToDouble(surface);
  for (size_t i = 0; i < samples.points.size(); ++i) {
    const double s = offset_scale * (2.0 * rng.UniformDouble() - 1.0);
    const Eigen::Vector3d p = samples.points[i] + s * samples.normals[i];
    ASSERT_NEAR(SignedDistance(shape, p), s, 1e-5)
        << ShapeTypeName(TypeOf(shape)) << " point " << i;
    ASSERT_DOUBLE_EQ(Distance(shape, p), std::abs(SignedDistance(shape, p)));
  }
}

TEST(SignedDistanceTest, PlaneIsPositiveOnTheNormalsSide) {
  ExpectSignedOffsets(Plane{{0, 0, 1}, -0.5},
                      testing::SampleRectangle({0, 0, 0.5}, {1, 0, 0}, {0, 1, 0}, 500, 1), 0.3);
}

TEST(SignedDistanceTest, SphereIsPositiveOutside) {
  ExpectSignedOffsets(Sphere{{0.2, 0.1, -0.3}, 0.8},
                      testing::SampleSphere({0.2, 0.1, -0.3}, 0.8, 500, 2), 0.2);
}

TEST(SignedDistanceTest, CylinderIsPositiveAwayFromTheAxis) {
  ExpectSignedOffsets(Cylinder{{0, 0, 0}, {0, 0, 1}, 0.3},
                      testing::SampleCylinder({0, 0, 0}, {0, 0, 1}, 0.3, 1.2, 500, 3), 0.1);
}

TEST(SignedDistanceTest, ConeIsPositiveAwayFromTheAxis) {
  const Eigen::Vector3d apex(0.1, -0.2, 1.0), axis = Eigen::Vector3d(0.2, 0.1, -1).normalized();
  ExpectSignedOffsets(Cone{apex, axis, 0.5}, testing::SampleCone(apex, axis, 0.5, 0.5, 1.5, 500, 4),
                      0.1);
}

TEST(SignedDistanceTest, TorusIsPositiveOutsideTheTube) {
  const Eigen::Vector3d center(0.3, 0.2, 0.1), axis = Eigen::Vector3d(0.3, -0.2, 1).normalized();
  ExpectSignedOffsets(Torus{center, axis, 1.0, 0.3},
                      testing::SampleTorus(center, axis, 1.0, 0.3, 500, 5), 0.1);
}

}  // namespace
}  // namespace primesh::detect
