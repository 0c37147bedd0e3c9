// Internal to mesh: runs of intersection points that the neighbour's curve does not answer.
// §2.4 merges each pair of matching runs (shape A's curve along B and B's along A) into one
// sequence both curves hold, so that the two sides of a shared curve get the same vertices. A run
// it found no partner for stays as it was, and its mesh edges have no face across (cracks). Three
// kinds of them can be settled before triangulating, from the curves alone:
//
// * Retraces. Where noise folds a loop back over an edge it already ran along (a loop that runs
//   along a column's head, away round the column's shadow on the ceiling and back along part of
//   the same arc; or curls round once more along a reducer's rim), the second pass lies on the
//   first, whose run is answered. It is a zero-width slit or lobe of the region: its points are
//   dropped, and the loop goes straight from the point before it to the point after.
// * Stubs. A run of a few points that the neighbour's curve does not run along at all (its loop
//   is free there, a few centimetres off): the neighbour has no edge to meet, so the run's edges
//   are the region's free boundary, which is what the points are relabelled as.
// * Dents. A gap of a few free points between two answered runs on the same neighbour: noise
//   took the loop a few centimetres off the edge and back, on each side on its own, which left a
//   hole. The gap's points (each within the tolerance of the line across) are dropped, so the
//   loop runs along the neighbour straight across.
//
// Longer unanswered runs are left to zipping (repair.h).
#ifndef PRIMESH_SRC_MESH_UNANSWERED_H_
#define PRIMESH_SRC_MESH_UNANSWERED_H_

#include <vector>

#include "primesh/optimize/optimize.h"

namespace primesh::mesh::internal {

struct UnansweredStats {
  size_t retraces = 0;  // runs dropped
  size_t stubs = 0;     // runs relabelled free
  size_t dents = 0;     // gaps between two answered runs on one neighbour closed
};

// A run is answered when at least half its points are held, exactly, by the neighbour's curves
// as points on this shape. A retrace lies within `tolerance` (input units) on average of an
// answered run of the same shape along the same neighbour; a stub, and a dent, has at most
// `max_stub` points.
UnansweredStats SettleUnansweredRuns(std::vector<optimize::Curve>& curves, double tolerance,
                                     size_t max_stub = 3);

}  // namespace primesh::mesh::internal

#endif  // PRIMESH_SRC_MESH_UNANSWERED_H_
