#include "fillets.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "least_squares.h"

namespace primesh::detect::internal {
namespace {

// The cylinder's axis and the plane's normal within this angle: a boss standing on its face.
constexpr double kSquareDegrees = 5.0;
// Radii tried: from half the points' median tolerance up to the cylinder's radius or this many
// tolerances, whichever is less (it bounds the corner's points and the trials on a cylinder of
// huge radius), each this factor above the last.
constexpr double kMaxRadiusTolerances = 100.0;
constexpr double kRadiusStep = 1.05;
// A fillet of radius ρ explains the corner's points better than the sharp corner (ρ = 0) by at
// least kMinGain in all and kMinMeanGain per point of its quarter, in squared distances to the
// profile, each truncated at the point's tolerance and in units of its square. On the CAD part
// (four seeds each) its fillet gains 205–700 in all, 0.06–0.14 per point at 0.5 % noise, 90–117
// and 0.020–0.024 at 1 %; its sharp hole rims gain at most 0.3 at any radius. The bound per point
// keeps a slight misfit of the two shapes, summed over a large scan, from passing for a fillet.
constexpr double kMinGain = 10.0;
constexpr double kMinMeanGain = 0.005;

// A point near the corner, in the corner's frame: `across` its height above the plane towards
// the cylinder's side, `out` its distance from the cylinder's wall towards the plane's side.
struct CornerPoint {
  uint32_t index;
  double across;
  double out;
};

// The distance in the corner's frame from (across, out) to the corner's profile rounded with
// radius `rho`: the plane (across 0) from out = ρ on, the wall (out 0) from across = ρ on, and
// between them the quarter circle of radius ρ round (ρ, ρ). ρ = 0 is the sharp corner.
double ProfileDistance(double across, double out, double rho) {
  double d = std::min(std::hypot(across, std::max(rho - out, 0.0)),
                      std::hypot(out, std::max(rho - across, 0.0)));
  if (rho > 0.0 && across <= rho && out <= rho) {
    d = std::min(d, std::abs(std::hypot(across - rho, out - rho) - rho));
  }
  return d;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto middle = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), middle, v.end());
  return *middle;
}

// The corner where `cylinder` meets `plane`, with the points near it and the radius whose
// rounded profile fits them best.
struct Corner {
  Eigen::Vector3d centre;  // where the axis pierces the plane
  Eigen::Vector3d axis;    // the cylinder's, along the plane's normal
  double up = 1.0;         // the side of the plane the cylinder rises on (±1 along its normal)
  double outward = 1.0;    // the side of the wall the plane extends to (+1: away from the axis)
  std::vector<CornerPoint> points;
  double rho = 0.0;   // the best radius, 0 when no radius fits better than the sharp corner
  double gain = 0.0;  // its gain over the sharp corner (see kMinGain)

  // Between the two tangent lines of the fillet of radius rho, off neither shape by more than
  // the point's tolerance t.
  bool InQuarter(const CornerPoint& c, double t) const {
    return c.across <= rho && c.out <= rho && c.across >= -t && c.out >= -t;
  }
};

std::optional<Corner> FitCorner(const Plane& plane, int32_t plane_label, const Cylinder& cylinder,
                                int32_t cylinder_label, const std::vector<int32_t>& labels,
                                const WorkingSet& points) {
  const Eigen::Vector3d& n = plane.normal;
  Corner corner;
  corner.axis =
      cylinder.axis.dot(n) < 0.0 ? Eigen::Vector3d(-cylinder.axis) : Eigen::Vector3d(cylinder.axis);
  const Eigen::Vector3d& u = corner.axis;
  if (u.dot(n) < std::cos(kSquareDegrees * std::numbers::pi / 180.0)) return std::nullopt;
  const double r = cylinder.radius;
  corner.centre = cylinder.axis_point - SignedDistance(plane, cylinder.axis_point) / u.dot(n) * u;
  std::vector<double> cylinder_side, plane_side, tolerance;
  for (uint32_t i = 0; i < points.size(); ++i) {
    const int32_t label = labels[i];
    if (label != plane_label && label != cylinder_label && label >= 0) continue;
    const Eigen::Vector3d d = points.position[i] - corner.centre;
    const double height = SignedDistance(plane, points.position[i]);
    const double wall = (d - d.dot(u) * u).norm() - r;
    const double t = points.tolerance[i];
    const double reach = std::min(r, kMaxRadiusTolerances * t) + t;
    if (std::abs(height) > reach || std::abs(wall) > reach) continue;
    corner.points.push_back({i, height, wall});
    tolerance.push_back(t);
    if (label == cylinder_label) cylinder_side.push_back(height);
    if (label == plane_label) plane_side.push_back(wall);
  }
  if (cylinder_side.empty() || plane_side.empty()) return std::nullopt;
  // The cylinder rises from the plane on one side of it, and the plane extends from the wall
  // outwards (a boss, a hole's rim) or inwards (a counterbore's floor): the fillet's tube sits in
  // that quadrant, tangent to both.
  corner.up = Median(cylinder_side) < 0.0 ? -1.0 : 1.0;
  corner.outward = Median(plane_side) < 0.0 ? -1.0 : 1.0;
  for (CornerPoint& c : corner.points) c.across *= corner.up, c.out *= corner.outward;
  // Per radius, the squared distances to the rounded profile, each truncated at the point's
  // tolerance and in units of it, against the sharp corner's.
  auto misfit = [&](const CornerPoint& c, double rho) {
    const double t = points.tolerance[c.index];
    return std::min(std::pow(ProfileDistance(c.across, c.out, rho) / t, 2), 1.0);
  };
  const double typical = Median(tolerance);
  if (!(typical > 0.0)) return std::nullopt;
  std::vector<double> sharp;
  sharp.reserve(corner.points.size());
  for (const CornerPoint& c : corner.points) sharp.push_back(misfit(c, 0.0));
  const double largest = std::min(r, kMaxRadiusTolerances * typical);
  for (double rho = 0.5 * typical; rho <= largest; rho *= kRadiusStep) {
    double gain = 0.0;
    for (size_t k = 0; k < corner.points.size(); ++k)
      gain += sharp[k] - misfit(corner.points[k], rho);
    if (gain > corner.gain) corner.gain = gain, corner.rho = rho;
  }
  return corner;
}

// `shape` refitted on the points labelled `label` outside the corner's quarter, which its
// extraction took in and which lean it into the fillet (at 1 % noise the CAD part's plate face
// rose by 0.25 mm and its boss tilted by 0.8°, and the best radius came out 1 mm short).
template <class S>
S RefitOutsideQuarter(const S& shape, int32_t label, const Corner& corner,
                      const std::vector<int32_t>& labels, const WorkingSet& points) {
  std::vector<uint8_t> in_quarter(points.size(), 0);
  for (const CornerPoint& c : corner.points) {
    in_quarter[c.index] = corner.InQuarter(c, points.tolerance[c.index]);
  }
  std::vector<Eigen::Vector3d> p, normals;
  for (uint32_t i = 0; i < points.size(); ++i) {
    if (labels[i] != label || in_quarter[i]) continue;
    p.push_back(points.position[i]);
    normals.push_back(points.normal[i]);
  }
  const std::optional<Shape> refit = Refit(Shape(shape), p, normals);
  const S* same = refit ? std::get_if<S>(&*refit) : nullptr;
  return same ? *same : shape;
}

// x = (s, t, r): the axis through c + s·b1 + t·b2 along the fixed unit a, (b1, b2) ⟂ a.
struct AxisHeldCylinderProblem {
  std::span<const Eigen::Vector3d> points;
  Eigen::Vector3d a, b1, b2, c;

  bool Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* jacobian) const {
    if (!(x[2] > 0.0)) return false;
    const Eigen::Vector3d q = c + x[0] * b1 + x[1] * b2;
    r->resize(static_cast<Eigen::Index>(points.size()));
    if (jacobian) jacobian->resize(r->size(), 3);
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d w = points[i] - q;
      const Eigen::Vector3d d = w - w.dot(a) * a;
      const double rho = d.norm();
      const auto row = static_cast<Eigen::Index>(i);
      (*r)[row] = rho - x[2];
      if (jacobian) {
        const Eigen::Vector3d dir = rho > 0.0 ? Eigen::Vector3d(d / rho) : Eigen::Vector3d::Zero();
        jacobian->row(row) << -dir.dot(b1), -dir.dot(b2), -1.0;
      }
    }
    return true;
  }
};

}  // namespace

std::optional<Cylinder> RefitAlong(const Cylinder& cylinder, const Eigen::Vector3d& axis,
                                   std::span<const Eigen::Vector3d> points) {
  if (points.size() < 3 || !(cylinder.radius > 0.0) || !axis.allFinite()) return std::nullopt;
  AxisHeldCylinderProblem problem{points, axis, {}, {}, cylinder.axis_point};
  PerpendicularBasis(axis, &problem.b1, &problem.b2);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(3);
  x0[2] = cylinder.radius;
  const LeastSquaresResult fit = MinimizeLeastSquares(problem, x0);
  if (!fit.converged || !(fit.reciprocal_condition >= kMinReciprocalCondition)) {
    return std::nullopt;
  }
  const Eigen::Vector3d point = problem.c + fit.x[0] * problem.b1 + fit.x[1] * problem.b2;
  const Eigen::Vector3d oriented = cylinder.axis.dot(axis) < 0.0 ? -axis : axis;
  return Cylinder{point - point.dot(axis) * axis, oriented, fit.x[2]};
}

int BeyondQuarter(const Torus& fillet, const Plane& plane, const Cylinder& cylinder,
                  const Eigen::Vector3d& p) {
  const Eigen::Vector3d& a = fillet.axis;
  const Eigen::Vector3d d = p - fillet.center;
  const double height = d.dot(a);
  const double out = (d - height * a).norm() - fillet.major_radius;
  // The tube's centre lies `up` above the plane and `outward` of the wall.
  const double up = plane.normal.dot(fillet.center) + plane.d < 0.0 ? -1.0 : 1.0;
  const double outward = fillet.major_radius < cylinder.radius ? -1.0 : 1.0;
  if (out * outward > 0.0) return 1;
  if (height * up * (plane.normal.dot(a) < 0.0 ? -1.0 : 1.0) > 0.0) return 2;
  return 0;
}

Torus TangentFillet(const Torus& fillet, const Plane& plane, const Cylinder& cylinder) {
  const Eigen::Vector3d& n = plane.normal;
  const Eigen::Vector3d& a = cylinder.axis;
  const Eigen::Vector3d foot =
      cylinder.axis_point - SignedDistance(plane, cylinder.axis_point) / a.dot(n) * a;
  const double rho = fillet.minor_radius;
  const double up = n.dot(fillet.center - foot) < 0.0 ? -1.0 : 1.0;
  const double outward = fillet.major_radius < cylinder.radius ? -1.0 : 1.0;
  return Torus{foot + up * rho * n, fillet.axis.dot(n) < 0.0 ? Eigen::Vector3d(-n) : n,
               cylinder.radius + outward * rho, rho};
}

std::optional<Fillet> FilletBetween(const Plane& plane, int32_t plane_label,
                                    const Cylinder& cylinder, int32_t cylinder_label,
                                    const std::vector<int32_t>& labels, const WorkingSet& points,
                                    size_t min_support) {
  std::optional<Corner> corner =
      FitCorner(plane, plane_label, cylinder, cylinder_label, labels, points);
  if (!corner || !(corner->rho > 0.0)) return std::nullopt;
  const Plane plane_fit = RefitOutsideQuarter(plane, plane_label, *corner, labels, points);
  const Cylinder cylinder_fit =
      RefitOutsideQuarter(cylinder, cylinder_label, *corner, labels, points);
  corner = FitCorner(plane_fit, plane_label, cylinder_fit, cylinder_label, labels, points);
  if (!corner || !(corner->rho > 0.0)) return std::nullopt;
  size_t quarter = 0;
  for (const CornerPoint& c : corner->points) {
    quarter += corner->InQuarter(c, points.tolerance[c.index]) ? 1 : 0;
  }
  if (corner->gain < kMinGain || corner->gain < kMinMeanGain * static_cast<double>(quarter)) {
    return std::nullopt;
  }
  const double rho = corner->rho;
  Fillet fillet{Torus{corner->centre + corner->up * rho * plane_fit.normal, corner->axis,
                      cylinder_fit.radius + corner->outward * rho, rho},
                {},
                plane_fit,
                cylinder_fit};
  // Its support: the quarter's points that support the torus and lie closer to it than to the
  // shape they are labelled.
  for (const CornerPoint& c : corner->points) {
    if (!corner->InQuarter(c, points.tolerance[c.index]) ||
        !points.Supports(fillet.torus, c.index)) {
      continue;
    }
    const double d = Distance(fillet.torus, points.position[c.index]);
    const int32_t label = labels[c.index];
    if ((label == plane_label && d >= std::abs(c.across)) ||
        (label == cylinder_label && d >= std::abs(c.out))) {
      continue;
    }
    fillet.support.push_back(c.index);
  }
  if (fillet.support.size() < min_support) return std::nullopt;
  return fillet;
}

}  // namespace primesh::detect::internal
