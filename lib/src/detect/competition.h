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

// Whether the working-set points `support` support `shape` in at least `ratio` × their number.
bool SupportsShare(const Shape& shape, std::span<const uint32_t> support, const WorkingSet& points,
                   double ratio);

// The simplest enabled shape of lower degrees of freedom than `shape` that the working-set points
// `support` support in at least `ratio` × their number, or nullopt. `enabled[t]` tells whether
// ShapeType t may be used.
std::optional<Shape> SimplerShape(const Shape& shape, std::span<const uint32_t> support,
                                  const WorkingSet& points, double ratio,
                                  const bool (&enabled)[kShapeTypeCount]);

// The cylinder round the torus's axis at the mean radius of the working-set points `support`,
// refitted on them, or nullopt. At 1 % noise a hole's wall makes a torus whose barrel also holds
// the rims of the faces round the hole; once the rims are left to those faces, what remains hugs
// a straight wall round the axis, whose cone (the torus's usual way down to a cylinder) has an
// apex too far off to fit.
std::optional<Shape> CylinderRoundAxis(const Torus& torus, std::span<const uint32_t> support,
                                       const WorkingSet& points);

// The bounds of ExplainingPlanes; their values, and why, are in efficient_ransac.cc.
struct PlanesTest {
  int max_planes;
  // The share of the curved shape's support the planes must support.
  double ratio;
  // Over the points the planes support, their squared distances may sum to this many times the
  // shape's …
  double fit_margin;
  // … and the squared sines of the angles between point normal and surface normal to this many
  // times the shape's; or, where the planes fit the points closer than the shape by this factor
  // of squared distances, to that many times.
  double normal_margin;
  double close_fit_margin;
  double close_normal_margin;
  // Sampled tangent planes per plane.
  int trials;
};

// The planes, best first, that explain the working-set points `support` of the curved `shape`,
// or none: at most `test.max_planes` planes that together support at least `test.ratio` of the
// points and fit them about as closely as the shape does, in position and in normal, each point
// judged against its nearest plane (each plane found by sampling: a point's own tangent plane,
// refitted by least squares on the points it supports, the best of `test.trials`; then the next
// on the rest). At high noise a curved shape laid over sharp edges — a cylinder round a box or a
// plate's edge, a cone over two faces, a sphere in a corner — holds the blurred bands of several
// faces and outscores each face's own plane; such a shape is the faces, not a surface of its own:
// it fits their points no better than they do, and their normals, which stay with each face,
// worse. A real curved surface is not explained: at a radius of a few σ a ring of planes may fit
// its points as closely, but its normals turn with the surface, several times further from each
// plane's than from the surface's. Deterministic for the same `seed`.
std::vector<Plane> ExplainingPlanes(const Shape& shape, std::span<const uint32_t> support,
                                    const WorkingSet& points, const PlanesTest& test,
                                    uint64_t seed);

}  // namespace primesh::detect::internal

#endif  // PRIMESH_DETECT_COMPETITION_H_
