// Internal to boundary: §2.3's first steps on one shape — its points projected onto it, the
// boundary candidates by the angular-sector test, pruning, and the moving-least-squares
// smoothing that gives each candidate its position and tangent.
#ifndef PRIMESH_BOUNDARY_CANDIDATES_H_
#define PRIMESH_BOUNDARY_CANDIDATES_H_

#include <cstdint>
#include <vector>

#include "Eigen/Core"
#include "primesh/boundary/boundary.h"
#include "primesh/detect/shapes.h"

namespace primesh::boundary::internal {

// One shape's points, projected onto the shape (§2.3: noise removal).
struct ShapePoints {
  std::vector<Eigen::Vector3d> position;  // on the shape
  std::vector<Eigen::Vector3d> normal;    // the shape's unit normal there
  std::vector<float> radius;              // ε_k
  std::vector<float> sigma;               // σ_k

  size_t size() const { return position.size(); }
};

// The points labelled `primitive`, in cloud order.
ShapePoints ProjectOntoShape(const detect::Shape& shape, const cloud::PointCloud& cloud,
                             const estimate::PointEstimates& estimates,
                             const std::vector<int32_t>& labels, int32_t primitive);

struct Candidate {
  Eigen::Vector3d position;  // smoothed, on the shape
  Eigen::Vector3d normal;    // the shape's unit normal there
  // Unit, along the boundary, oriented so that the shape's points lie on its left:
  // normal × tangent points into the data.
  Eigen::Vector3d tangent;
  float radius = 0;  // ε_k and σ_k of the point it came from
  float sigma = 0;
};

struct CandidateSet {
  std::vector<Candidate> candidates;
  size_t pruned = 0;
};

// §2.3's candidates of one shape: the sector test over the neighbours within
// neighbor_radius_factor · ε_k, pruning, then smoothing.
CandidateSet FindCandidates(const detect::Shape& shape, const ShapePoints& points,
                            const BoundaryOptions& options);

}  // namespace primesh::boundary::internal

#endif  // PRIMESH_BOUNDARY_CANDIDATES_H_
