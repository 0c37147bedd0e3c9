// Random shapes and samples in double precision for the shape tests (plane, sphere, cylinder):
// the generators of tests/testing are float, which is fine for noisy refits but not for checking
// minimal-set fits to 1e-9.
#ifndef PRIMESH_TESTS_UNIT_DETECT_SHAPE_TEST_SUPPORT_H_
#define PRIMESH_TESTS_UNIT_DETECT_SHAPE_TEST_SUPPORT_H_

#include <cmath>
#include <vector>

#include "Eigen/Core"
#include "Eigen/Geometry"
#include "primesh/core/random.h"
#include "tests/testing/generators.h"

namespace primesh::detect::shape_test {

inline Eigen::Vector3d RandomUnit(RandomStream& rng) {
  return Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
}

inline Eigen::Vector3d RandomGaussian(RandomStream& rng, double sigma) {
  return sigma * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
}

// Log-uniform in [lo, hi]: sizes over four decades are each drawn as often.
inline double LogUniform(RandomStream& rng, double lo, double hi) {
  return lo * std::pow(hi / lo, rng.UniformDouble());
}

inline double RandomSign(RandomStream& rng) { return rng.UniformDouble() < 0.5 ? -1.0 : 1.0; }

// A random orthonormal pair perpendicular to the unit n (not the library's frame, on purpose).
inline void RandomFrame(const Eigen::Vector3d& n, RandomStream& rng, Eigen::Vector3d* e1,
                        Eigen::Vector3d* e2) {
  Eigen::Vector3d t;
  do {
    t = RandomUnit(rng);
    t -= t.dot(n) * n;
  } while (t.norm() < 0.1);
  *e1 = t.normalized();
  *e2 = n.cross(*e1);
}

// The unit v turned by `angle` radians about a random direction perpendicular to it.
inline Eigen::Vector3d Tilt(const Eigen::Vector3d& v, double angle, RandomStream& rng) {
  Eigen::Vector3d e1, e2;
  RandomFrame(v, rng, &e1, &e2);
  return std::cos(angle) * v + std::sin(angle) * e1;
}

inline double AngleBetweenLines(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), std::abs(a.dot(b)));
}

struct Samples {
  std::vector<Eigen::Vector3d> points, normals;
};

inline Samples ToDouble(const testing::LabeledCloud& c) {
  Samples s;
  for (size_t i = 0; i < c.size(); ++i) {
    s.points.push_back(c.cloud.positions[i].cast<double>());
    s.normals.push_back(c.true_normals[i].cast<double>());
  }
  return s;
}

}  // namespace primesh::detect::shape_test

#endif  // PRIMESH_TESTS_UNIT_DETECT_SHAPE_TEST_SUPPORT_H_
