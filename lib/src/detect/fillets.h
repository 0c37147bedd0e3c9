// Internal to detect: the fillet where a cylinder meets a plane square — a boss's foot rounded
// into the face it stands on, a hole's rounded rim — once both are found.
//
// A fillet is tangent to both shapes it joins, so near each tangent line its points lie in their
// bands with their normals: the larger shapes, extracted first, take both edges of it and leave a
// strip too small for ν. The CAD part's fillet (5 352 points, a quarter of a torus tube of
// radius 10 round a boss of radius 25) kept 395 points at 0.5 % noise, the plate's face and the
// boss holding 2 765 and 2 190 of the rest. With both neighbours known a fillet has one free
// parameter, its radius, and the corner's points tell it apart from a sharp crease by their
// normals, which turn through the quarter instead of keeping to one side or the other.
#ifndef PRIMESH_DETECT_FILLETS_H_
#define PRIMESH_DETECT_FILLETS_H_

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "primesh/detect/shapes.h"
#include "working_set.h"

namespace primesh::detect::internal {

struct Fillet {
  Torus torus;
  std::vector<uint32_t> support;  // working-set points, ascending
  // The two shapes refitted without the points of the fillet's quarter, which they held at
  // extraction; the torus is tangent to these.
  Plane plane;
  Cylinder cylinder;
};

// The torus rounding the corner where `cylinder` (labelled `cylinder_label`) meets `plane`
// (`plane_label`), its axis along the plane's normal: sampled over radii from one point
// tolerance to the cylinder's radius, the best refitted by least squares. Its support: the
// working-set points labelled either shape or none (`labels`) inside the corner's quarter that
// support it (WorkingSet::Supports) and lie closer to it than to the shape they are labelled.
// nullopt when the shapes do not meet square (within 5°), or no radius gathers `min_support`
// points.
std::optional<Fillet> FilletBetween(const Plane& plane, int32_t plane_label,
                                    const Cylinder& cylinder, int32_t cylinder_label,
                                    const std::vector<int32_t>& labels, const WorkingSet& points,
                                    size_t min_support);

}  // namespace primesh::detect::internal

#endif  // PRIMESH_DETECT_FILLETS_H_
