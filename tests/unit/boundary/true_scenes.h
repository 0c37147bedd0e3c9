// Scenes with their true detection (true shapes, true labels, estimated ε and σ), so that the
// boundary and optimisation tests judge those steps alone.
#ifndef PRIMESH_TESTS_UNIT_BOUNDARY_TRUE_SCENES_H_
#define PRIMESH_TESTS_UNIT_BOUNDARY_TRUE_SCENES_H_

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <vector>

#include "gtest/gtest.h"
#include "primesh/boundary/boundary.h"
#include "primesh/core/run_context.h"
#include "primesh/detect/efficient_ransac.h"
#include "primesh/estimate/estimate.h"
#include "tests/testing/generators.h"

namespace primesh::boundary_test {

using testing::LabeledCloud;

struct Truth {
  LabeledCloud cloud;
  detect::Detection detection;
  estimate::PointEstimates estimates;
};

// Adds `noise` (a fraction of the bounding-box diagonal) and estimates; the detection holds the
// given shapes with the generator's labels.
inline Truth Prepare(LabeledCloud cloud, const std::vector<detect::Shape>& shapes, double noise,
                     uint64_t seed) {
  Truth t;
  const double diagonal = cloud.cloud.BoundingBox().diagonal().norm();
  testing::AddNormalNoise(cloud, noise * diagonal, seed);
  t.cloud = std::move(cloud);
  RunContext context({.threads = 2});
  t.estimates = *estimate::Estimate(t.cloud.cloud, estimate::EstimateOptions{}, context);
  for (const detect::Shape& s : shapes) t.detection.primitives.push_back({s, 0, 0.0});
  t.detection.labels.assign(t.cloud.label.begin(), t.cloud.label.end());
  for (size_t k = 0; k < t.cloud.size(); ++k) {
    if (t.estimates.outlier[k]) t.detection.labels[k] = -1;
  }
  return t;
}

inline boundary::BoundaryCurves Find(const Truth& t, int threads = 2) {
  RunContext context({.threads = threads});
  absl::StatusOr<boundary::BoundaryCurves> curves = boundary::FindBoundaries(
      t.cloud.cloud, t.estimates, t.detection, boundary::BoundaryOptions{}, context);
  EXPECT_TRUE(curves.ok()) << curves.status();
  return curves.ok() ? *curves : boundary::BoundaryCurves{};
}

inline LabeledCloud UnitBox(uint64_t seed, std::vector<detect::Shape>* shapes) {
  LabeledCloud c;
  const Eigen::Vector3d x(1, 0, 0), y(0, 1, 0), z(0, 0, 1), o(0, 0, 0);
  const std::vector<std::tuple<Eigen::Vector3d, Eigen::Vector3d, Eigen::Vector3d>> faces = {
      {o, y, x}, {o + z, x, y}, {o, x, z}, {o + y, z, x}, {o, z, y}, {o + x, y, z}};
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto& [origin, u, v] = faces[f];
    c.Append(testing::SampleRectangle(origin, u, v, 4000, seed * 10 + f), static_cast<int>(f));
    const Eigen::Vector3d n = u.cross(v).normalized();
    shapes->push_back(detect::Plane{n, -n.dot(origin)});
  }
  return c;
}

// Every box edge point lies on two faces: its distance to the nearest box edge line.
inline double BoxEdgeDistance(const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    for (double ea : {0.0, 1.0}) {
      for (double eb : {0.0, 1.0}) {
        const double along = std::clamp(p[axis], 0.0, 1.0);
        best = std::min(best, std::sqrt(std::pow(p[a] - ea, 2) + std::pow(p[b] - eb, 2) +
                                        std::pow(p[axis] - along, 2)));
      }
    }
  }
  return best;
}

// The CAD part (testing::CadPartScene) in the plate's top and bottom faces: the distance in the
// plane from p to the nearest rim — the through holes' (r 15 round x 25 and x 135) or the
// fillet's foot (r 35 round the boss, x 80).
inline double CadPartRimDistance(const Eigen::Vector3d& p) {
  return std::min({std::abs(std::hypot(p.x() - 25, p.y() - 45) - 15),
                   std::abs(std::hypot(p.x() - 135, p.y() - 45) - 15),
                   std::abs(std::hypot(p.x() - 80, p.y() - 45) - 35)});
}

// A plane with the cylinder's footprint cut out (a scanner does not see under it) and the
// cylinder's wall.
inline LabeledCloud CylinderOnPlane(uint64_t seed) {
  LabeledCloud c;
  const LabeledCloud plane =
      testing::SampleRectangle({-1, -1, 0}, {2, 0, 0}, {0, 2, 0}, 12000, seed);
  for (size_t k = 0; k < plane.size(); ++k) {
    if (plane.cloud.positions[k].head<2>().norm() < 0.3f) continue;
    c.cloud.positions.push_back(plane.cloud.positions[k]);
    c.true_normals.push_back(plane.true_normals[k]);
    c.true_sigma.push_back(0);
    c.label.push_back(0);
    c.is_outlier.push_back(0);
  }
  c.Append(testing::SampleCylinder({0, 0, 0}, {0, 0, 1}, 0.3, 1.2, 10000, seed + 1), 1);
  return c;
}

// A wall (z = 0, 2 × 2) with a square opening of side 0.8 and, `depth` behind it, the window pane
// that a scanner in front sees through the opening (label 1); the reveals between the two, seen
// edge-on, have no points. The two planes are parallel: they share no edge.
inline LabeledCloud WallWithRecessedPane(double depth, uint64_t seed) {
  LabeledCloud c;
  const LabeledCloud wall =
      testing::SampleRectangle({-1, -1, 0}, {2, 0, 0}, {0, 2, 0}, 12000, seed);
  for (size_t k = 0; k < wall.size(); ++k) {
    if (wall.cloud.positions[k].head<2>().cwiseAbs().maxCoeff() < 0.4f) continue;
    c.cloud.positions.push_back(wall.cloud.positions[k]);
    c.true_normals.push_back(wall.true_normals[k]);
    c.true_sigma.push_back(0);
    c.label.push_back(0);
    c.is_outlier.push_back(0);
  }
  c.Append(testing::SampleRectangle({-0.4, -0.4, -depth}, {0.8, 0, 0}, {0, 0.8, 0}, 2000, seed + 1),
           1);
  return c;
}

}  // namespace primesh::boundary_test

#endif  // PRIMESH_TESTS_UNIT_BOUNDARY_TRUE_SCENES_H_
