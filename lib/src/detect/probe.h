// Internal to lib/src/detect: a shape's signed distance and normal at a point, inline and from
// one decomposition of the point. Scoring a candidate asks both of every point of a subset; the
// out-of-line forms of shapes.h repeat a cone's or torus's decomposition and a cone's sine and
// cosine on every call (a fifth of a real scan's detection went there). shapes.h's
// SignedDistance, Distance and NormalAt are defined through these, so the two agree bit for bit.
//
//   const Probe<Cone> probe(cone);             // the shape's constants, once
//   double distance;                           // unsigned
//   Eigen::Vector3d normal;
//   if (probe.Near(p, tolerance, &distance, &normal)) Use(distance, normal);
#ifndef PRIMESH_SRC_DETECT_PROBE_H_
#define PRIMESH_SRC_DETECT_PROBE_H_

#include <cmath>
#include <limits>
#include <variant>

#include "Eigen/Core"
#include "least_squares.h"
#include "primesh/detect/shapes.h"

namespace primesh::detect::internal {

// p relative to an axis through `origin` along the unit `axis`: its height along the axis, its
// distance from it and the unit direction from the axis towards p (a fixed choice on the axis).
struct AxialParts {
  double h;
  double rho;
  Eigen::Vector3d radial;
};

inline AxialParts Decompose(const Eigen::Vector3d& origin, const Eigen::Vector3d& axis,
                            const Eigen::Vector3d& p) {
  const Eigen::Vector3d v = p - origin;
  const double h = v.dot(axis);
  // Twice (Gram–Schmidt's second pass): near the axis the first difference is rounding of |v|,
  // which is not perpendicular to the axis.
  Eigen::Vector3d w = v - h * axis;
  w -= w.dot(axis) * axis;
  const double rho = w.norm();
  if (rho > 0.0) return {h, rho, w / rho};
  Eigen::Vector3d b1, b2;
  PerpendicularBasis(axis, &b1, &b2);
  return {h, rho, b1};
}

// The nearest point of a torus's profile to the meridian point (ρ, h): its signed distance
// (positive outside the tube) and the unit direction (cos ψ, sin ψ), in (ρ, h), from the tube's
// centre (major, 0) to it.
struct ProfileFoot {
  double distance;
  double cos_psi, sin_psi;
};

inline ProfileFoot NearestOnProfile(double major, double minor, double rho, double h) {
  const double dr = rho - major;
  const double length = std::sqrt(dr * dr + h * h);  // not std::hypot: slower, and no overflow here
  // At the tube's centre every point of the circle is nearest; the outer equator is a fixed pick
  // that belongs to the torus for every major > 0.
  if (!(length > 0.0)) return {-minor, 1.0, 0.0};
  const double c = dr / length, s = h / length;
  if (major + minor * c >= 0.0) return {length - minor, c, s};
  // A spindle torus whose radial projection falls across the axis: the nearest point of the arc
  // is its end on the axis, at height ±√(minor² − major²) (minor > major here, since c ≥ −1).
  const double end = std::copysign(std::sqrt(minor * minor - major * major), h);
  // Inside the spindle's lemon the foot is still the arc's end; the sign says which side.
  const double d = std::sqrt(rho * rho + (h - end) * (h - end));
  return {length < minor ? -d : d, -major / minor, end / minor};
}

// Probe<S> for each shape type and for Shape:
//   double SignedDistance(p) const;         // shapes.h's SignedDistance
//   Eigen::Vector3d NormalAt(p) const;      // shapes.h's NormalAt
//   bool Near(p, limit, &distance, &normal) const;
//       whether |signed distance| < limit; then also that distance and the normal
//   bool DistanceIsExact() const;
//       whether |SignedDistance| is the Euclidean distance to the surface, hence changes by at
//       most |p − q| between p and q
template <class S>
class Probe;

template <>
class Probe<Plane> {
 public:
  explicit Probe(const Plane& s) : s_(s) {}
  double SignedDistance(const Eigen::Vector3d& p) const { return s_.normal.dot(p) + s_.d; }
  Eigen::Vector3d NormalAt(const Eigen::Vector3d&) const { return s_.normal; }
  bool Near(const Eigen::Vector3d& p, double limit, double* distance,
            Eigen::Vector3d* normal) const {
    *distance = std::abs(SignedDistance(p));
    if (!(*distance < limit)) return false;
    *normal = s_.normal;
    return true;
  }

  bool DistanceIsExact() const { return true; }

 private:
  Plane s_;
};

template <>
class Probe<Sphere> {
 public:
  explicit Probe(const Sphere& s) : s_(s) {}
  double SignedDistance(const Eigen::Vector3d& p) const {
    return (p - s_.center).norm() - s_.radius;
  }
  Eigen::Vector3d NormalAt(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d w = p - s_.center;
    return Direction(w, w.norm());
  }
  bool Near(const Eigen::Vector3d& p, double limit, double* distance,
            Eigen::Vector3d* normal) const {
    const Eigen::Vector3d w = p - s_.center;
    const double length = w.norm();
    *distance = std::abs(length - s_.radius);
    if (!(*distance < limit)) return false;
    *normal = Direction(w, length);
    return true;
  }

  bool DistanceIsExact() const { return true; }

 private:
  static Eigen::Vector3d Direction(const Eigen::Vector3d& w, double length) {
    return length > 0.0 ? Eigen::Vector3d(w / length) : Eigen::Vector3d::UnitZ();
  }
  Sphere s_;
};

template <>
class Probe<Cylinder> {
 public:
  explicit Probe(const Cylinder& s) : s_(s) {}
  double SignedDistance(const Eigen::Vector3d& p) const { return Radial(p).norm() - s_.radius; }
  Eigen::Vector3d NormalAt(const Eigen::Vector3d& p) const { return NormalFrom(Radial(p), p); }
  bool Near(const Eigen::Vector3d& p, double limit, double* distance,
            Eigen::Vector3d* normal) const {
    const Eigen::Vector3d radial = Radial(p);
    *distance = std::abs(radial.norm() - s_.radius);
    if (!(*distance < limit)) return false;
    *normal = NormalFrom(radial, p);
    return true;
  }

  bool DistanceIsExact() const { return true; }

 private:
  // p − axis_point without its component along the axis.
  Eigen::Vector3d Radial(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d w = p - s_.axis_point;
    return w - w.dot(s_.axis) * s_.axis;
  }
  Eigen::Vector3d NormalFrom(Eigen::Vector3d radial, const Eigen::Vector3d& p) const {
    // Removing the axial part twice keeps a short radial vector perpendicular to the axis: after
    // one pass its rounding error, ~ε·|p|, may point anywhere.
    radial -= radial.dot(s_.axis) * s_.axis;
    const double length = radial.norm();
    const double rounding =
        64.0 * std::numeric_limits<double>::epsilon() * (p.norm() + s_.axis_point.norm());
    if (length > rounding) return radial / length;
    Eigen::Vector3d b1, b2;  // on the axis: any radial direction, a fixed one
    PerpendicularBasis(s_.axis, &b1, &b2);
    return b1;
  }
  Cylinder s_;
};

// In the half-plane through the axis and p the cone is the ray from the apex at half_angle α
// from the axis: with h the height of p − apex along the axis and ρ its distance from the axis,
// the ray's direction is (ρ, h) = (sin α, cos α) and its outward normal (cos α, −sin α).
template <>
class Probe<Cone> {
 public:
  explicit Probe(const Cone& s)
      : s_(s), sin_a_(std::sin(s.half_angle)), cos_a_(std::cos(s.half_angle)) {}
  // Projection onto the generator's line: in front of the apex the distance is the offset from
  // the line, behind it the distance to the apex (outside the cone).
  double SignedDistance(const Eigen::Vector3d& p) const {
    return SignedDistanceOf(Decompose(s_.apex, s_.axis, p));
  }
  // The normal of the generator in p's half-plane. Behind the apex (nearest point: the apex,
  // where the cone has no normal) and on the axis (any half-plane) this is still a unit vector,
  // as the interface asks, and continuous from the nappe's side.
  Eigen::Vector3d NormalAt(const Eigen::Vector3d& p) const {
    return NormalOf(Decompose(s_.apex, s_.axis, p));
  }
  bool Near(const Eigen::Vector3d& p, double limit, double* distance,
            Eigen::Vector3d* normal) const {
    const AxialParts q = Decompose(s_.apex, s_.axis, p);
    *distance = std::abs(SignedDistanceOf(q));
    if (!(*distance < limit)) return false;
    *normal = NormalOf(q);
    return true;
  }

  bool DistanceIsExact() const { return true; }

 private:
  double SignedDistanceOf(const AxialParts& q) const {
    if (q.rho * sin_a_ + q.h * cos_a_ < 0.0) return std::sqrt(q.rho * q.rho + q.h * q.h);
    return q.rho * cos_a_ - q.h * sin_a_;
  }
  Eigen::Vector3d NormalOf(const AxialParts& q) const {
    return cos_a_ * q.radial - sin_a_ * s_.axis;
  }
  Cone s_;
  double sin_a_, cos_a_;
};

template <>
class Probe<Torus> {
 public:
  explicit Probe(const Torus& s) : s_(s) {}
  double SignedDistance(const Eigen::Vector3d& p) const {
    const AxialParts m = Decompose(s_.center, s_.axis, p);
    return NearestOnProfile(s_.major_radius, s_.minor_radius, m.rho, m.h).distance;
  }
  Eigen::Vector3d NormalAt(const Eigen::Vector3d& p) const {
    const AxialParts m = Decompose(s_.center, s_.axis, p);
    return NormalOf(m, NearestOnProfile(s_.major_radius, s_.minor_radius, m.rho, m.h));
  }
  bool Near(const Eigen::Vector3d& p, double limit, double* distance,
            Eigen::Vector3d* normal) const {
    const AxialParts m = Decompose(s_.center, s_.axis, p);
    const ProfileFoot f = NearestOnProfile(s_.major_radius, s_.minor_radius, m.rho, m.h);
    *distance = std::abs(f.distance);
    if (!(*distance < limit)) return false;
    *normal = NormalOf(m, f);
    return true;
  }

  // A spindle torus's distance inside its lemon is to the cusps, which may be further than the
  // outer surface.
  bool DistanceIsExact() const { return s_.minor_radius < s_.major_radius; }

 private:
  Eigen::Vector3d NormalOf(const AxialParts& m, const ProfileFoot& f) const {
    return f.cos_psi * m.radial + f.sin_psi * s_.axis;
  }
  Torus s_;
};

// Any shape: one dispatch per call (loops over many points of one shape should visit the Shape
// once and use the typed probe).
template <>
class Probe<Shape> {
 public:
  explicit Probe(const Shape& s)
      : probe_(std::visit([](const auto& t) { return Any(Probe<std::decay_t<decltype(t)>>(t)); },
                          s)) {}
  double SignedDistance(const Eigen::Vector3d& p) const {
    return std::visit([&](const auto& q) { return q.SignedDistance(p); }, probe_);
  }
  Eigen::Vector3d NormalAt(const Eigen::Vector3d& p) const {
    return std::visit([&](const auto& q) { return q.NormalAt(p); }, probe_);
  }
  bool Near(const Eigen::Vector3d& p, double limit, double* distance,
            Eigen::Vector3d* normal) const {
    return std::visit([&](const auto& q) { return q.Near(p, limit, distance, normal); }, probe_);
  }

  bool DistanceIsExact() const {
    return std::visit([](const auto& q) { return q.DistanceIsExact(); }, probe_);
  }

 private:
  using Any = std::variant<Probe<Plane>, Probe<Sphere>, Probe<Cylinder>, Probe<Cone>, Probe<Torus>>;
  Any probe_;
};

}  // namespace primesh::detect::internal

#endif  // PRIMESH_SRC_DETECT_PROBE_H_
