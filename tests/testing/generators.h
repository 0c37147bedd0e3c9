// Ground truth for tests and benchmarks: seeded samplings of analytic surfaces with known
// normals, noise and outliers. Everything is deterministic in its seed.
//
//   LabeledCloud s = SampleSphere({0, 0, 0}, 1.0, 20000, /*seed=*/7);
//   AddNormalNoise(s, 0.01, /*seed=*/8);             // along the true normals
//   AddUniformOutliers(s, 2000, box, /*seed=*/9);    // label −1, flagged in s.is_outlier
#ifndef PRIMESH_TESTS_TESTING_GENERATORS_H_
#define PRIMESH_TESTS_TESTING_GENERATORS_H_

#include <cstdint>
#include <vector>

#include "Eigen/Core"
#include "Eigen/Geometry"
#include "primesh/cloud/point_cloud.h"

namespace primesh::testing {

// A cloud with, per point, its true unit normal, the true noise σ it was given, a shape label
// (−1 for outliers) and an outlier flag.
struct LabeledCloud {
  cloud::PointCloud cloud;
  std::vector<Eigen::Vector3f> true_normals;
  std::vector<float> true_sigma;
  std::vector<int> label;
  std::vector<uint8_t> is_outlier;

  size_t size() const { return cloud.size(); }
  // Appends `other`, offsetting its non-negative labels by `label_offset`.
  void Append(const LabeledCloud& other, int label_offset = 0);
};

// Uniform on the rectangle origin + s·u + t·v, s, t in [0, 1]; normal u × v (normalised).
LabeledCloud SampleRectangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& u,
                             const Eigen::Vector3d& v, size_t count, uint64_t seed);

// Uniform on the sphere; outward normals.
LabeledCloud SampleSphere(const Eigen::Vector3d& center, double radius, size_t count,
                          uint64_t seed);

// Uniform on the lateral surface of the cylinder from `base` along the unit `axis` for `height`;
// outward normals.
LabeledCloud SampleCylinder(const Eigen::Vector3d& base, const Eigen::Vector3d& axis,
                            double radius, double height, size_t count, uint64_t seed);

// Points along the segment a–b with isotropic Gaussian scatter `sigma` (a scan line).
LabeledCloud SampleLine(const Eigen::Vector3d& a, const Eigen::Vector3d& b, size_t count,
                        double sigma, uint64_t seed);

// The paper's Figure 1: the height field z = 0.25·sin(0.8x)·cos(0.6y) over [0, 5]², with point
// density falling along x (density ∝ 1/(1 + x)², x drawn by inverse transform) and Gaussian noise
// along z whose σ grows linearly along y from sigma_min at y = 0 to sigma_max at y = 5.
// true_sigma holds the σ each point was given.
LabeledCloud Figure1Surface(size_t count, double sigma_min, double sigma_max, uint64_t seed);

// Moves every point along its true normal by N(0, sigma²) and records sigma as its true σ.
void AddNormalNoise(LabeledCloud& c, double sigma, uint64_t seed);

// Appends `count` points uniform in `box`, labelled −1 and flagged as outliers (their normals are
// zero).
void AddUniformOutliers(LabeledCloud& c, size_t count, const Eigen::AlignedBox3d& box,
                        uint64_t seed);

// An indoor room for benchmarks: floor, ceiling and four walls of an 8 × 6 × 3 box, two
// columns (radius 0.25) and a sphere (radius 0.5), `count` points spread by area with Gaussian
// noise `sigma` along the normals, plus `outlier_fraction` · count uniform outliers in the room.
// Labels: 0–5 the box faces, 6–7 the columns, 8 the sphere, −1 outliers.
LabeledCloud RoomScene(size_t count, double sigma, double outlier_fraction, uint64_t seed);

// Uniform on the lateral surface of the cone with its apex at `apex`, opening along the unit
// `axis` with `half_angle` (radians), between distances min_distance and max_distance from the
// apex along the surface; normals outward (away from the axis).
LabeledCloud SampleCone(const Eigen::Vector3d& apex, const Eigen::Vector3d& axis, double half_angle,
                        double min_distance, double max_distance, size_t count, uint64_t seed);

// Uniform on the torus of primesh::detect::Torus (the points at distance `minor` from the circle
// of radius `major` around `center` perpendicular to the unit `axis`; for a spindle torus,
// minor > major, only the outer part); normals outward from the centre circle.
LabeledCloud SampleTorus(const Eigen::Vector3d& center, const Eigen::Vector3d& axis, double major,
                         double minor, size_t count, uint64_t seed);

}  // namespace primesh::testing

#endif  // PRIMESH_TESTS_TESTING_GENERATORS_H_
