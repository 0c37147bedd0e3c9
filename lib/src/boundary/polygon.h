// Internal to boundary: a closed polygon in a shape's 2D parameter domain.
#ifndef PRIMESH_BOUNDARY_POLYGON_H_
#define PRIMESH_BOUNDARY_POLYGON_H_

#include <vector>

#include "Eigen/Core"

namespace primesh::boundary::internal {

// Its corners in order; the last joins the first.
using Polygon = std::vector<Eigen::Vector2d>;

// The shoelace area: positive when the polygon runs counter-clockwise.
inline double SignedArea(const Polygon& p) {
  double twice = 0.0;
  for (size_t k = 0; k < p.size(); ++k) {
    const Eigen::Vector2d& a = p[k];
    const Eigen::Vector2d& b = p[(k + 1) % p.size()];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * twice;
}

}  // namespace primesh::boundary::internal

#endif  // PRIMESH_BOUNDARY_POLYGON_H_
