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

// True when at most `max_planes` planes together support at least `ratio` of the working-set
// points `support` of the curved `shape`, and fit the points they support about as closely as the
// shape does: their squared distances sum to at most `fit_margin` times the shape's (each plane
// found by sampling: a point's own tangent plane, refitted by least squares on the points it
// supports, the best of `trials`; then the next on the rest). At high noise a curved shape laid
// over sharp edges — a cylinder round a box or a plate's edge, a cone over two faces, a sphere in a
// corner — holds the blurred bands of several faces and outscores each face's own plane; such a
// shape is the faces, not a surface of its own, and fits them no better than they do. A real
// curved surface is not explained: a plane covers only the arc whose sagitta stays inside its ±3σ
// band, and fits it worse than the surface does. Deterministic for the same `seed`.
bool ExplainedByPlanes(const Shape& shape, std::span<const uint32_t> support,
                       const WorkingSet& points, int max_planes, double ratio, double fit_margin,
                       int trials, uint64_t seed);

}  // namespace primesh::detect::internal

#endif  // PRIMESH_DETECT_COMPETITION_H_
