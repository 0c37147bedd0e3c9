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
#include <span>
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
// (`plane_label`), its axis the cylinder's: the radius whose rounded profile fits the corner's
// points best, sampled from half their median tolerance up to the cylinder's radius, with the two
// shapes refitted without the points of its quarter. Its support: the
// working-set points labelled either shape or none (`labels`) inside the corner's quarter that
// support it (WorkingSet::Supports) and lie closer to it than to the shape they are labelled.
// nullopt when the shapes do not meet square (within 5°), or no radius gathers `min_support`
// points.
std::optional<Fillet> FilletBetween(const Plane& plane, int32_t plane_label,
                                    const Cylinder& cylinder, int32_t cylinder_label,
                                    const std::vector<int32_t>& labels, const WorkingSet& points,
                                    size_t min_support);

// Which neighbour of the fillet `fillet` rounding the corner of `plane` and `cylinder` the point
// p lies beyond: 0 inside the quarter, 1 past the tangent line on the plane (its foot), 2 past the
// one on the cylinder. The torus's surface goes on round the tube beyond both (the final
// assignment's bitmap cells, an ε wide, reach over the CAD part's plate towards a hole's rim,
// where the torus meets the hole's wall); past its tangent lines the neighbour is the model.
int BeyondQuarter(const Torus& fillet, const Plane& plane, const Cylinder& cylinder,
                  const Eigen::Vector3d& p);

// Tangency is lost to the last refits of a fillet's plane and cylinder (on their final points the
// CAD part's plate face tilted 0.3° against its fillet, which then dipped 0.17 mm through it on one
// side and missed it on the other), and near a tangent contact a small offset moves where the
// surfaces meet a lot: a dip δ splits the contact into two circles √(8ρδ) apart (3.6 mm there),
// a miss leaves them no common point. Exact tangency to both needs one axis for all three; a
// fillet means the cylinder stands square on the plane, so its axis is held to the normal.

// `cylinder` refitted by least squares on `points` with its axis held along the unit `axis`, or
// nullopt (fewer than 3 points, a degenerate fit).
std::optional<Cylinder> RefitAlong(const Cylinder& cylinder, const Eigen::Vector3d& axis,
                                   std::span<const Eigen::Vector3d> points);

// `fillet`, with its radius and the corner's quadrant it rounds, made tangent to `plane` along
// its foot circle and to a cylinder of `cylinder`'s radius round the line along the plane's normal
// through the point where `cylinder`'s axis meets the plane: exactly tangent to both when that is
// `cylinder`'s axis (RefitAlong).
Torus TangentFillet(const Torus& fillet, const Plane& plane, const Cylinder& cylinder);

}  // namespace primesh::detect::internal

#endif  // PRIMESH_DETECT_FILLETS_H_
