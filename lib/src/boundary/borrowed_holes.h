// Internal to boundary: the holes of a plane that its own candidates cannot show.
//
// Where a hole through a plane — or the foot of a boss standing on it — is narrow against the
// plane's ε (at 1 % noise a hole of radius 15 in a part whose ε is 6.5), every point round its rim
// sees the far rim within its 2ε neighbourhood, no rim point passes the sector test, and the
// plane's region closes over the hole. The shape that bounds the hole still has its own loop
// round it, and that loop lies on the plane: a hole's wall ends in the plane. Such a loop becomes
// a hole of the plane when it lies inside the plane's region, away from the plane's own loops,
// round a disc the plane's points leave (mostly) empty. Optimisation then shares it with the loop
// it came from, as it shares any cylinder's foot with the plane's hole round it.
#ifndef PRIMESH_BOUNDARY_BORROWED_HOLES_H_
#define PRIMESH_BOUNDARY_BORROWED_HOLES_H_

#include <cstdint>
#include <vector>

#include "primesh/boundary/boundary.h"
#include "primesh/cloud/point_cloud.h"
#include "primesh/detect/shapes.h"

namespace primesh::boundary::internal {

// The holes plane `primitive` gains from the loops of curved shapes: `own` are its loops, its
// points those `labels` give it, `others` the loops of the curved shapes. Each hole is that loop
// projected onto the plane, run with the plane's points on its left (clockwise about its normal),
// with the loop's ε and σ.
std::vector<BoundaryLoop> BorrowedHoles(const detect::Plane& plane, int32_t primitive,
                                        const cloud::PointCloud& cloud,
                                        const std::vector<int32_t>& labels,
                                        const std::vector<BoundaryLoop>& own,
                                        const std::vector<const BoundaryLoop*>& others);

}  // namespace primesh::boundary::internal

#endif  // PRIMESH_BOUNDARY_BORROWED_HOLES_H_
