#include "tests/testing/generators.h"

#include <cmath>
#include <functional>
#include <numbers>

#include "primesh/core/random.h"

namespace primesh::testing {
namespace {

// An orthonormal pair perpendicular to the unit vector n.
std::pair<Eigen::Vector3d, Eigen::Vector3d> Frame(const Eigen::Vector3d& n) {
  const Eigen::Vector3d helper =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d a = n.cross(helper).normalized();
  return {a, n.cross(a)};
}

void Push(LabeledCloud& c, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  c.cloud.positions.push_back(p.cast<float>());
  c.true_normals.push_back(n.cast<float>());
  c.true_sigma.push_back(0.0f);
  c.label.push_back(0);
  c.is_outlier.push_back(0);
}

}  // namespace

void LabeledCloud::Append(const LabeledCloud& other, int label_offset) {
  auto& p = cloud.positions;
  p.insert(p.end(), other.cloud.positions.begin(), other.cloud.positions.end());
  true_normals.insert(true_normals.end(), other.true_normals.begin(), other.true_normals.end());
  true_sigma.insert(true_sigma.end(), other.true_sigma.begin(), other.true_sigma.end());
  for (int l : other.label) label.push_back(l < 0 ? l : l + label_offset);
  is_outlier.insert(is_outlier.end(), other.is_outlier.begin(), other.is_outlier.end());
}

LabeledCloud SampleRectangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& u,
                             const Eigen::Vector3d& v, size_t count, uint64_t seed) {
  RandomStream rng(seed, "testing.rectangle");
  const Eigen::Vector3d n = u.cross(v).normalized();
  LabeledCloud c;
  for (size_t i = 0; i < count; ++i) {
    const double s = rng.UniformDouble(), t = rng.UniformDouble();
    Push(c, origin + s * u + t * v, n);
  }
  return c;
}

LabeledCloud SampleSphere(const Eigen::Vector3d& center, double radius, size_t count,
                          uint64_t seed) {
  RandomStream rng(seed, "testing.sphere");
  LabeledCloud c;
  for (size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d n =
        Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
    Push(c, center + radius * n, n);
  }
  return c;
}

LabeledCloud SampleCylinder(const Eigen::Vector3d& base, const Eigen::Vector3d& axis, double radius,
                            double height, size_t count, uint64_t seed) {
  RandomStream rng(seed, "testing.cylinder");
  const Eigen::Vector3d a = axis.normalized();
  const auto [e1, e2] = Frame(a);
  LabeledCloud c;
  for (size_t i = 0; i < count; ++i) {
    const double phi = 2.0 * std::numbers::pi * rng.UniformDouble();
    const double h = height * rng.UniformDouble();
    const Eigen::Vector3d n = std::cos(phi) * e1 + std::sin(phi) * e2;
    Push(c, base + h * a + radius * n, n);
  }
  return c;
}

LabeledCloud SampleLine(const Eigen::Vector3d& a, const Eigen::Vector3d& b, size_t count,
                        double sigma, uint64_t seed) {
  RandomStream rng(seed, "testing.line");
  LabeledCloud c;
  for (size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d p = a + rng.UniformDouble() * (b - a) +
                              sigma * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    Push(c, p, Eigen::Vector3d::Zero());
    c.true_sigma.back() = static_cast<float>(sigma);
  }
  return c;
}

LabeledCloud Figure1Surface(size_t count, double sigma_min, double sigma_max, uint64_t seed) {
  RandomStream rng(seed, "testing.figure1");
  LabeledCloud c;
  for (size_t i = 0; i < count; ++i) {
    // Inverse transform of the density ∝ 1/(1+x)² on [0, 5]: F(x) = (1 − 1/(1+x)) / (5/6).
    const double u = rng.UniformDouble() * 5.0 / 6.0;
    const double x = 1.0 / (1.0 - u) - 1.0;
    const double y = 5.0 * rng.UniformDouble();
    const double z = 0.25 * std::sin(0.8 * x) * std::cos(0.6 * y);
    const Eigen::Vector3d gradient(0.2 * std::cos(0.8 * x) * std::cos(0.6 * y),
                                   -0.15 * std::sin(0.8 * x) * std::sin(0.6 * y), 0.0);
    const Eigen::Vector3d n = Eigen::Vector3d(-gradient.x(), -gradient.y(), 1.0).normalized();
    const double sigma = sigma_min + (sigma_max - sigma_min) * y / 5.0;
    Push(c, {x, y, z + sigma * rng.Normal()}, n);
    c.true_sigma.back() = static_cast<float>(sigma);
  }
  return c;
}

void AddNormalNoise(LabeledCloud& c, double sigma, uint64_t seed) {
  RandomStream rng(seed, "testing.noise");
  for (size_t i = 0; i < c.size(); ++i) {
    c.cloud.positions[i] += static_cast<float>(sigma * rng.Normal()) * c.true_normals[i];
    c.true_sigma[i] = static_cast<float>(sigma);
  }
}

void AddUniformOutliers(LabeledCloud& c, size_t count, const Eigen::AlignedBox3d& box,
                        uint64_t seed) {
  RandomStream rng(seed, "testing.outliers");
  const Eigen::Vector3d extent = box.sizes();
  for (size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d p = box.min() + Eigen::Vector3d(rng.UniformDouble() * extent.x(),
                                                          rng.UniformDouble() * extent.y(),
                                                          rng.UniformDouble() * extent.z());
    Push(c, p, Eigen::Vector3d::Zero());
    c.label.back() = -1;
    c.is_outlier.back() = 1;
  }
}

LabeledCloud RoomScene(size_t count, double sigma, double outlier_fraction, uint64_t seed) {
  const double w = 8, d = 6, h = 3, column_r = 0.25, sphere_r = 0.5;
  struct Part {
    double area;
    std::function<LabeledCloud(size_t, uint64_t)> make;
  };
  using V = Eigen::Vector3d;
  const std::vector<Part> parts = {
      {w * d,
       [&](size_t n, uint64_t s) {
         return SampleRectangle({0, 0, 0}, {w, 0, 0}, {0, d, 0}, n, s);
       }},
      {w * d,
       [&](size_t n, uint64_t s) {
         return SampleRectangle({0, 0, h}, {0, d, 0}, {w, 0, 0}, n, s);
       }},
      {w * h,
       [&](size_t n, uint64_t s) {
         return SampleRectangle({0, 0, 0}, {0, 0, h}, {w, 0, 0}, n, s);
       }},
      {w * h,
       [&](size_t n, uint64_t s) {
         return SampleRectangle({0, d, 0}, {w, 0, 0}, {0, 0, h}, n, s);
       }},
      {d * h,
       [&](size_t n, uint64_t s) {
         return SampleRectangle({0, 0, 0}, {0, d, 0}, {0, 0, h}, n, s);
       }},
      {d * h,
       [&](size_t n, uint64_t s) {
         return SampleRectangle({w, 0, 0}, {0, 0, h}, {0, d, 0}, n, s);
       }},
      {2 * M_PI * column_r * h,
       [&](size_t n, uint64_t s) {
         return SampleCylinder(V(2, 2, 0), V::UnitZ(), column_r, h, n, s);
       }},
      {2 * M_PI * column_r * h,
       [&](size_t n, uint64_t s) {
         return SampleCylinder(V(6, 4, 0), V::UnitZ(), column_r, h, n, s);
       }},
      {4 * M_PI * sphere_r * sphere_r,
       [&](size_t n, uint64_t s) { return SampleSphere(V(4, 3, 1), sphere_r, n, s); }},
  };
  double total_area = 0;
  for (const Part& p : parts) total_area += p.area;
  LabeledCloud scene;
  for (size_t i = 0; i < parts.size(); ++i) {
    LabeledCloud part =
        parts[i].make(static_cast<size_t>(count * parts[i].area / total_area), seed * 100 + i);
    AddNormalNoise(part, sigma, seed * 100 + 50 + i);
    scene.Append(part, static_cast<int>(i));
  }
  AddUniformOutliers(scene, static_cast<size_t>(count * outlier_fraction),
                     Eigen::AlignedBox3d(V(0, 0, 0), V(w, d, h)), seed * 100 + 99);
  return scene;
}

LabeledCloud SampleCone(const Eigen::Vector3d& apex, const Eigen::Vector3d& axis, double half_angle,
                        double min_distance, double max_distance, size_t count, uint64_t seed) {
  RandomStream rng(seed, "testing.cone");
  const Eigen::Vector3d a = axis.normalized();
  const auto [e1, e2] = Frame(a);
  const double sin_a = std::sin(half_angle), cos_a = std::cos(half_angle);
  const double lo2 = min_distance * min_distance, hi2 = max_distance * max_distance;
  LabeledCloud c;
  for (size_t i = 0; i < count; ++i) {
    // The area element grows with the distance ℓ from the apex: ℓ² is uniform.
    const double l = std::sqrt(lo2 + (hi2 - lo2) * rng.UniformDouble());
    const double phi = 2.0 * std::numbers::pi * rng.UniformDouble();
    const Eigen::Vector3d radial = std::cos(phi) * e1 + std::sin(phi) * e2;
    Push(c, apex + l * (sin_a * radial + cos_a * a), cos_a * radial - sin_a * a);
  }
  return c;
}

LabeledCloud SampleTorus(const Eigen::Vector3d& center, const Eigen::Vector3d& axis, double major,
                         double minor, size_t count, uint64_t seed) {
  RandomStream rng(seed, "testing.torus");
  const Eigen::Vector3d a = axis.normalized();
  const auto [e1, e2] = Frame(a);
  LabeledCloud c;
  while (c.size() < count) {
    const double theta = 2.0 * std::numbers::pi * rng.UniformDouble();
    const double psi = 2.0 * std::numbers::pi * rng.UniformDouble();
    // The area element is ∝ the distance from the axis, major + minor·cos ψ: rejection sampling
    // (which also drops a spindle torus's inner part, where it is negative).
    const double rho = major + minor * std::cos(psi);
    if (rng.UniformDouble() * (major + minor) >= rho) continue;
    const Eigen::Vector3d radial = std::cos(theta) * e1 + std::sin(theta) * e2;
    const Eigen::Vector3d n = std::cos(psi) * radial + std::sin(psi) * a;
    Push(c, center + major * radial + minor * n, n);
  }
  return c;
}

}  // namespace primesh::testing
