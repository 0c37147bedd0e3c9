// Internal to optimize: making neighbouring curves meet in the same points. Where shape A's
// curve runs along shape B (a run of intersection points between corners, or a whole loop round a
// cylinder's foot) and B's curve runs along A, the two runs are merged into one sequence of points
// on both shapes, which both curves then hold — in opposite directions, as each has its own shape
// on its left. A mesh stitched along them has the same vertices on both sides.
#ifndef PRIMESH_OPTIMIZE_SHARED_RUNS_H_
#define PRIMESH_OPTIMIZE_SHARED_RUNS_H_

#include <vector>

#include "primesh/detect/efficient_ransac.h"
#include "primesh/optimize/optimize.h"

namespace primesh::optimize::internal {

// Merges every pair of matching runs (within `reach` of each other, in input units); returns the
// number of points in merged runs.
size_t ShareRuns(std::vector<Curve>& curves, const detect::Detection& detection, double reach);

}  // namespace primesh::optimize::internal

#endif  // PRIMESH_OPTIMIZE_SHARED_RUNS_H_
