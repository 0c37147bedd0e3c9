// Exact ray intersections with the bounded surfaces of analytic_scene.h. Each returns the smallest
// s in (s_min, s_max] with origin + s·direction on the surface, or nullopt. The direction must be
// of unit length; the origin should lie near the surface (Scene::Cast moves it to the ray's closest
// approach to the surface's bounding sphere), which keeps the roots small and accurate.
#ifndef PRIMESH_TESTS_TESTING_RAY_INTERSECTION_H_
#define PRIMESH_TESTS_TESTING_RAY_INTERSECTION_H_

#include <optional>

#include "Eigen/Core"
#include "tests/testing/analytic_scene.h"

namespace primesh::testing {

std::optional<double> FirstHit(const PlanarRegion& g, const Eigen::Vector3d& origin,
                               const Eigen::Vector3d& direction, double s_min, double s_max);
std::optional<double> FirstHit(const SphereSurface& g, const Eigen::Vector3d& origin,
                               const Eigen::Vector3d& direction, double s_min, double s_max);
std::optional<double> FirstHit(const CylinderSurface& g, const Eigen::Vector3d& origin,
                               const Eigen::Vector3d& direction, double s_min, double s_max);
std::optional<double> FirstHit(const ConeSurface& g, const Eigen::Vector3d& origin,
                               const Eigen::Vector3d& direction, double s_min, double s_max);
// The quartic's real roots are isolated between the critical points of the polynomial (found by
// bisection between the roots of its second derivative, which are closed-form), and each root is
// bisected on the torus's exact signed distance, so that grazing rays and nearby roots are handled
// and the hit is accurate to rounding.
std::optional<double> FirstHit(const TorusSurface& g, const Eigen::Vector3d& origin,
                               const Eigen::Vector3d& direction, double s_min, double s_max);

// Whether the point (x, y) of the region's plane lies inside it (even-odd over its rings).
bool Contains(const PlanarRegion& g, const Eigen::Vector2d& xy);
// Whether `angle` lies in [begin, begin + extent] modulo 2π.
bool InAngularRange(double angle, double begin, double extent);

}  // namespace primesh::testing

#endif  // PRIMESH_TESTS_TESTING_RAY_INTERSECTION_H_
