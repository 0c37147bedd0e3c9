// Internal to optimize: the curves as one flat vector of variables, the energy of §2.4 over them
// with its gradient, and the labels (regular, intersection, corner) its terms depend on.
#ifndef PRIMESH_OPTIMIZE_PROBLEM_H_
#define PRIMESH_OPTIMIZE_PROBLEM_H_

#include <memory>
#include <optional>
#include <vector>

#include "Eigen/Core"
#include "primesh/cloud/kd_tree.h"
#include "primesh/optimize/optimize.h"

namespace primesh::optimize::internal {

// One shape's data, projected onto it: the likelihood term's d_j with their σ_j.
struct ShapeData {
  std::vector<Eigen::Vector3f> position;
  std::vector<double> sigma;
  std::unique_ptr<cloud::KdTree> tree;  // over position
};

class Problem {
 public:
  Problem(const cloud::PointCloud& cloud, const estimate::PointEstimates& estimates,
          const detect::Detection& detection, const boundary::BoundaryCurves& loops,
          const OptimizeOptions& options);

  size_t size() const { return x_.size(); }
  std::vector<Eigen::Vector3d>& x() { return x_; }

  // Labels every point from the current positions: the shapes it is an intersection point of,
  // corners where the adjacent shape changes along a loop; corners are projected onto all their
  // shapes and held there.
  void Relabel();

  // E(x), and its gradient into `gradient` when not null (zero for held corners).
  double Energy(const std::vector<Eigen::Vector3d>& x,
                std::vector<Eigen::Vector3d>* gradient) const;

  // Moves each intersection point onto both its shapes and the corners of the same shapes, seen
  // from each of their curves, to one position. Returns how many corner points were merged.
  size_t SnapToEdges();

  std::vector<Curve> TakeCurves();

 private:
  size_t Offset(size_t curve) const { return offset_[curve]; }
  size_t Next(size_t i) const;
  size_t Previous(size_t i) const;
  // Makes corner v an intersection point of the adjacent shape nearest to it: the surface
  // nearest, or the shape with the nearest data point. By its points where the shapes share no
  // point near v, since a shape's surface goes on beyond its region: the CAD part's fillet, a
  // quarter of a torus tube, meets each through hole's wall 1.3 mm above the plate, 5 mm outside
  // the fillet's foot. A rim point there is within reach of the plate, the wall and the torus,
  // and one lying 0.7 mm above the plate (σ 1.2 mm) is nearer the torus's surface: it was pulled
  // up the wall to it. By the surface along a run of corners round one corner, which all their
  // shapes share.
  enum class Nearest { kSurface, kPoints };
  void DemoteToIntersection(size_t v, Nearest by);

  const detect::Detection& detection_;
  const OptimizeOptions& options_;
  std::vector<Curve> curves_;
  std::vector<size_t> offset_;      // first variable of each curve
  std::vector<size_t> curve_of_;    // per variable
  std::vector<double> radius_;      // per variable: ε_k
  std::vector<Eigen::Vector3d> x_;  // the variables
  std::vector<PointKind> kind_;
  std::vector<std::vector<int>> adjacent_;
  std::vector<ShapeData> data_;
};

// Whether q lies on every shape of `shapes`, to a thousandth of `reach`: where shapes have no
// common point, ProjectOntoAll ends between them.
bool OnAll(const std::vector<const detect::Shape*>& shapes, const Eigen::Vector3d& q, double reach);

// ProjectOntoAll from p when that lands on every shape within `reach` of p, else nullopt (no
// point the shapes share near p).
std::optional<Eigen::Vector3d> CommonPointNear(const std::vector<const detect::Shape*>& shapes,
                                               const Eigen::Vector3d& p, double reach);

// Projects p onto every shape of `shapes` at once (Gauss–Newton on their signed distances, damped
// towards p where they leave it free): a corner onto its three shapes, an edge point onto two.
Eigen::Vector3d ProjectOntoAll(const std::vector<const detect::Shape*>& shapes,
                               const Eigen::Vector3d& p);

}  // namespace primesh::optimize::internal

#endif  // PRIMESH_OPTIMIZE_PROBLEM_H_
