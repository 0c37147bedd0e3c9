// Internal to detect: shape competition — a detected shape gives way to a simpler one (fewer
// degrees of freedom) that explains the same points about as well: a huge sphere or cylinder that
// is really a plane, a cone of tiny angle that is really a cylinder, a torus that is a sphere.
#ifndef PRIMESH_DETECT_COMPETITION_H_
#define PRIMESH_DETECT_COMPETITION_H_

#include <optional>
#include <span>
#include <vector>

#include "primesh/detect/shapes.h"
#include "working_set.h"

namespace primesh::detect::internal {

// The simpler enabled shapes (lower degrees of freedom than `shape`) fitted by least squares to
// the working-set points `support`, simplest first: the contenders against `shape`.
std::vector<Shape> SimplerContenders(const Shape& shape, std::span<const uint32_t> support,
                                     const WorkingSet& points,
                                     const bool (&enabled)[kShapeTypeCount]);

// The simplest enabled shape of lower degrees of freedom than `shape` that the working-set points
// `support` support in at least `ratio` × their number, or nullopt. `enabled[t]` tells whether
// ShapeType t may be used.
std::optional<Shape> SimplerShape(const Shape& shape, std::span<const uint32_t> support,
                                  const WorkingSet& points, double ratio,
                                  const bool (&enabled)[kShapeTypeCount]);

}  // namespace primesh::detect::internal

#endif  // PRIMESH_DETECT_COMPETITION_H_
