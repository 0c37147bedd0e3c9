// The shape primitives of detection (paper §2.2 and its extension): plane, sphere, cylinder, cone
// and torus, each with what Efficient RANSAC needs of it — the distance and normal at a point, a
// 2D parameterisation for the connectivity bitmap, construction from a minimal set of oriented
// points and a least-squares refit.
//
//   std::optional<Cylinder> c = FitCylinder(points, normals);      // two oriented points
//   if (c) {
//     double d = Distance(*c, q);                                  // input units
//     Eigen::Vector3d n = NormalAt(*c, q);                         // unit
//     Eigen::Vector2d uv = Parameterize(*c, q);                    // lengths on the surface
//     std::optional<Cylinder> better = RefitCylinder(*c, support_points, support_normals);
//   }
//
// All geometry is in double and in the input's units. Every fit returns nullopt for a degenerate
// configuration (coincident points, parallel normals, a radius that is not finite) instead of a
// shape with NaNs.
#ifndef PRIMESH_DETECT_SHAPES_H_
#define PRIMESH_DETECT_SHAPES_H_

#include <cmath>
#include <optional>
#include <span>
#include <string_view>
#include <variant>

#include "Eigen/Core"

namespace primesh::detect {

// normal · x + d = 0, |normal| = 1.
struct Plane {
  Eigen::Vector3d normal;
  double d;
};

struct Sphere {
  Eigen::Vector3d center;
  double radius;
};

// The points at distance `radius` from the line through axis_point along the unit `axis`.
// axis_point is the foot of the perpendicular from the origin, so that the representation is
// unique up to the sign of the axis.
struct Cylinder {
  Eigen::Vector3d axis_point;
  Eigen::Vector3d axis;
  double radius;
};

// The cone with its apex at `apex`, opening along the unit `axis` (pointing into the cone) with
// half_angle in (0, π/2) radians. One nappe only: points behind the apex (whose projection onto
// the generator's line falls behind it) measure their distance to the apex.
struct Cone {
  Eigen::Vector3d apex;
  Eigen::Vector3d axis;
  double half_angle;
};

// The points at distance minor_radius from the circle of major_radius around `center` in the
// plane perpendicular to the unit `axis`. major_radius > 0, minor_radius > 0 (spindle tori with
// minor ≥ major are allowed: their surface is the outer part, which ends in two cusps on the axis;
// the inner "lemon", where the far side's tube crosses the axis, is not part of it, and Distance
// measures to the cusps there). The axis's sign is immaterial.
struct Torus {
  Eigen::Vector3d center;
  Eigen::Vector3d axis;
  double major_radius;
  double minor_radius;
};

using Shape = std::variant<Plane, Sphere, Cylinder, Cone, Torus>;

enum class ShapeType { kPlane = 0, kSphere, kCylinder, kCone, kTorus };
inline constexpr int kShapeTypeCount = 5;

ShapeType TypeOf(const Shape& shape);
// "plane", "sphere", "cylinder", "cone", "torus".
std::string_view ShapeTypeName(ShapeType type);
// How many oriented points FitMinimal needs: plane 3, sphere 2, cylinder 2, cone 3, torus 4.
int MinimalSetSize(ShapeType type);
// The number of parameters (degrees of freedom), for comparing shapes of different complexity:
// plane 3, sphere 4, cylinder 5, cone 6, torus 7.
int DegreesOfFreedom(ShapeType type);

// The unsigned Euclidean distance from p to the surface.
// (A plane's three are inline: they are most of the calls when candidates are scored.)
inline double SignedDistance(const Plane& s, const Eigen::Vector3d& p);
inline double Distance(const Plane& s, const Eigen::Vector3d& p) {
  return std::abs(SignedDistance(s, p));
}
double Distance(const Sphere& s, const Eigen::Vector3d& p);
double Distance(const Cylinder& s, const Eigen::Vector3d& p);
double Distance(const Cone& s, const Eigen::Vector3d& p);
double Distance(const Torus& s, const Eigen::Vector3d& p);
double Distance(const Shape& s, const Eigen::Vector3d& p);

// The signed distance: positive on the side NormalAt points to (away from the centre, axis or
// torus circle; the normal's side for a plane), so that Distance = |SignedDistance|. A shape that
// fits its points leaves signed residuals of mean zero everywhere; a wrong one that still lies
// within the noise band (a wide cylinder across a flat face) leaves them biased.
inline double SignedDistance(const Plane& s, const Eigen::Vector3d& p) {
  return s.normal.dot(p) + s.d;
}
double SignedDistance(const Sphere& s, const Eigen::Vector3d& p);
double SignedDistance(const Cylinder& s, const Eigen::Vector3d& p);
double SignedDistance(const Cone& s, const Eigen::Vector3d& p);
double SignedDistance(const Torus& s, const Eigen::Vector3d& p);
double SignedDistance(const Shape& s, const Eigen::Vector3d& p);

// The unit surface normal at the point of the surface closest to p: the plane's normal; pointing
// away from the centre / axis / torus circle for the others (arbitrary but finite where p lies on
// the axis or at the centre).
inline Eigen::Vector3d NormalAt(const Plane& s, const Eigen::Vector3d&) { return s.normal; }
Eigen::Vector3d NormalAt(const Sphere& s, const Eigen::Vector3d& p);
Eigen::Vector3d NormalAt(const Cylinder& s, const Eigen::Vector3d& p);
Eigen::Vector3d NormalAt(const Cone& s, const Eigen::Vector3d& p);
Eigen::Vector3d NormalAt(const Torus& s, const Eigen::Vector3d& p);
Eigen::Vector3d NormalAt(const Shape& s, const Eigen::Vector3d& p);

// Coordinates (u, v) of the projection of p in the shape's 2D parameter domain, in length units
// on the surface (so that a bitmap cell of size ε covers about ε × ε of surface):
//   plane: coordinates in a fixed orthonormal frame of the plane (a function of the normal only,
//          Duff et al. 2017's basis; an isometry of the plane);
//   sphere: (radius · longitude, radius · latitude) about the world z axis through the centre,
//           u in (−π·radius, π·radius] with the seam on the centre's −x side — stretched by
//           1/cos(latitude) in u away from the equator, which only makes the bitmap more
//           permissive there;
//   cylinder: (radius · angle, height along the axis from axis_point), the angle in (−π, π]
//             from a reference direction that is a function of the axis only; an isometry of the
//             unrolled surface;
//   cone: the cone developed into the plane, an isometry away from the seam: with ℓ the
//         projection's distance from the apex along the surface and φ in (−π, π] its angle about
//         the axis from a reference direction that is a function of the axis only,
//         (u, v) = ℓ·(sin β, cos β), β = φ·sin(half_angle) — to first order in φ
//         (ℓ·φ·sin(half_angle), ℓ); (0, 0) behind the apex; the seam is the generator at φ = π;
//   torus: (major_radius · θ, minor_radius · ψ), θ in (−π, π] about the axis from a reference
//          direction that is a function of the axis only, ψ in (−π, π] about the tube from the
//          outer equator (ψ > 0 towards +axis): v is arc length on the surface, u arc length on
//          the centre circle (along a parallel, the surface's times R / (R + r·cos ψ)).
// The frames are fixed functions of the shape's parameters (same shape → same coordinates).
Eigen::Vector2d Parameterize(const Plane& s, const Eigen::Vector3d& p);
Eigen::Vector2d Parameterize(const Sphere& s, const Eigen::Vector3d& p);
Eigen::Vector2d Parameterize(const Cylinder& s, const Eigen::Vector3d& p);
Eigen::Vector2d Parameterize(const Cone& s, const Eigen::Vector3d& p);
Eigen::Vector2d Parameterize(const Torus& s, const Eigen::Vector3d& p);
Eigen::Vector2d Parameterize(const Shape& s, const Eigen::Vector3d& p);

// The periods of the parameter domain in u and v (0 = not periodic): plane (0, 0); sphere
// (2π·radius, 0); cylinder (2π·radius, 0); cone: the development is a sector of angle
// 2π·sin(half_angle), not a periodic strip, so (0, 0) is reported and the seam is left to the
// bitmap's seam tolerance (a nearly flat cone's sector nearly closes); torus
// (2π·major_radius, 2π·minor_radius).
Eigen::Vector2d DomainPeriods(const Shape& s);

// Minimal-set construction (Schnabel et al. 2007), `points` and `normals` of equal length
// MinimalSetSize(type), normals unit length (their sign is ignored):
//   plane from 3 points; sphere from 2 oriented points; cylinder from 2 oriented points; cone from
//   3 oriented points; torus from 4 oriented points.
// None of them checks the points' normals against the shape with the detector's angle α (nor
// their distances with ε): that compatibility test is the caller's. FitPlane does not use the
// normals at all (they may be empty) and rejects nearly collinear points (|e1 × e2| ≤ 1e-9 ×
// longest edge²). FitSphere and FitCylinder reject normals within a sine of 1e-4 of parallel and
// pairs whose distances to the constructed centre / axis differ by more than a factor 1.5;
// FitCylinder gives the axis a canonical sign (z > 0, then y > 0, then x > 0). Radii must be
// finite, positive and at most 1e6 × the distance between the points.
// FitCone intersects the three tangent planes — rejected when |n1 · (n2 × n3)| < 1e-6 (normals
// of a plane, a cylinder, or two points on one generator) — and rejects an apex beyond 1e6 × the
// points' bounding-box diagonal, a point within 1e-9 diagonals of the apex and half angles
// outside (1°, 89°); the axis points into the cone. FitTorus takes the axis among the common
// transversals of the four normal lines and rejects sets whose lines have a whole family of them
// (points on one parallel or one meridian, a sphere's or a plane's points), and sets that the
// constructed and polished torus does not reproduce with every point within 0.5 × minor_radius
// and every normal within 45° (a loose gate: the detector's α and ε decide); the axis has
// FitCylinder's canonical sign; radii as above, against the bounding-box diagonal.
std::optional<Plane> FitPlane(std::span<const Eigen::Vector3d> points,
                              std::span<const Eigen::Vector3d> normals);
std::optional<Sphere> FitSphere(std::span<const Eigen::Vector3d> points,
                                std::span<const Eigen::Vector3d> normals);
std::optional<Cylinder> FitCylinder(std::span<const Eigen::Vector3d> points,
                                    std::span<const Eigen::Vector3d> normals);
std::optional<Cone> FitCone(std::span<const Eigen::Vector3d> points,
                            std::span<const Eigen::Vector3d> normals);
std::optional<Torus> FitTorus(std::span<const Eigen::Vector3d> points,
                              std::span<const Eigen::Vector3d> normals);
std::optional<Shape> FitMinimal(ShapeType type, std::span<const Eigen::Vector3d> points,
                                std::span<const Eigen::Vector3d> normals);

// Least-squares refit of the geometric distance over a support (any number of points ≥ the
// minimal set size; normals may be used for robustness or ignored), starting from `initial`.
// Returns nullopt when the problem is degenerate or the solver diverges.
// Plane, sphere and cylinder ignore the normals, so they need at least DegreesOfFreedom points
// (3, 4, 5), not MinimalSetSize; they return nullopt for non-finite input, a support that does
// not determine the shape (collinear points for a plane; points on one circle for a sphere; on
// one line for a cylinder), a solve that does not converge within 100 iterations, or a radius
// that is not finite, not positive or beyond 1e6 × the support's bounding-box diagonal. The plane
// is exact (total least squares); sphere and cylinder run Levenberg–Marquardt from `initial`,
// which must be near enough (a RANSAC candidate) — the cylinder's axis must turn by < 90°. The
// refitted plane's normal and cylinder's axis keep the sign of initial's.
// Cone and torus also ignore the normals and need at least 6 and 7 points; Levenberg–Marquardt on
// the signed geometric distance from `initial`, nullopt as above (a support on one circle
// determines neither) and for a half angle leaving (0, π/2) or an apex or torus centre beyond
// 1e6 × the diagonal from the support's centroid. The cone's axis keeps pointing into the cone,
// the torus's keeps initial's sign.
std::optional<Plane> RefitPlane(const Plane& initial, std::span<const Eigen::Vector3d> points,
                                std::span<const Eigen::Vector3d> normals);
std::optional<Sphere> RefitSphere(const Sphere& initial, std::span<const Eigen::Vector3d> points,
                                  std::span<const Eigen::Vector3d> normals);
std::optional<Cylinder> RefitCylinder(const Cylinder& initial,
                                      std::span<const Eigen::Vector3d> points,
                                      std::span<const Eigen::Vector3d> normals);
std::optional<Cone> RefitCone(const Cone& initial, std::span<const Eigen::Vector3d> points,
                              std::span<const Eigen::Vector3d> normals);
std::optional<Torus> RefitTorus(const Torus& initial, std::span<const Eigen::Vector3d> points,
                                std::span<const Eigen::Vector3d> normals);
std::optional<Shape> Refit(const Shape& initial, std::span<const Eigen::Vector3d> points,
                           std::span<const Eigen::Vector3d> normals);

}  // namespace primesh::detect

#endif  // PRIMESH_DETECT_SHAPES_H_
