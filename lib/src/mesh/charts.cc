#include "charts.h"

#include <cmath>
#include <numbers>

namespace primesh::mesh::internal {
namespace {

// A fixed orthonormal pair perpendicular to the unit n, with e1 × e2 = n.
void Frame(const Eigen::Vector3d& n, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
  const Eigen::Vector3d helper =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  e1 = n.cross(helper).normalized();
  e2 = n.cross(e1);
}

double Wrap(double angle, double ref) {
  return angle + 2.0 * std::numbers::pi * std::round((ref - angle) / (2.0 * std::numbers::pi));
}

}  // namespace

std::optional<Chart> Chart::For(const detect::Shape& shape,
                                const Eigen::Vector3d& region_direction) {
  Chart c;
  c.type_ = detect::TypeOf(shape);
  if (const auto* p = std::get_if<detect::Plane>(&shape)) {
    c.axis_ = p->normal.normalized();
    c.origin_ = -p->d * c.axis_;
  } else if (const auto* s = std::get_if<detect::Sphere>(&shape)) {
    c.origin_ = s->center;
    c.radius_ = s->radius;
    c.axis_ = region_direction.normalized();
  } else if (const auto* y = std::get_if<detect::Cylinder>(&shape)) {
    c.origin_ = y->axis_point;
    c.axis_ = y->axis.normalized();
    c.radius_ = y->radius;
    c.periodic_ = true;
  } else if (const auto* k = std::get_if<detect::Cone>(&shape)) {
    c.origin_ = k->apex;
    c.axis_ = k->axis.normalized();
    c.sine_ = std::sin(k->half_angle);
    c.cosine_ = std::cos(k->half_angle);
    c.periodic_ = true;
  } else if (const auto* t = std::get_if<detect::Torus>(&shape)) {
    c.origin_ = t->center;
    c.axis_ = t->axis.normalized();
    c.radius_ = t->major_radius;
    c.minor_ = t->minor_radius;
    c.periodic_ = true;
    // The angle about the axis is measured from the region's direction, so that a region short
    // of a full ring never meets the cut at ±π.
    Frame(c.axis_, c.e1_, c.e2_);
    const Eigen::Vector3d d = region_direction - region_direction.dot(c.axis_) * c.axis_;
    if (d.norm() > 1e-9) {
      c.e1_ = d.normalized();
      c.e2_ = c.axis_.cross(c.e1_);
    }
    return c;
  } else {
    return std::nullopt;
  }
  Frame(c.axis_, c.e1_, c.e2_);
  return c;
}

Chart Chart::RoundTheAxis(const detect::Torus& torus, double tube_angle) {
  Chart c;
  c.type_ = detect::ShapeType::kTorus;
  c.origin_ = torus.center;
  c.axis_ = torus.axis.normalized();
  c.radius_ = torus.major_radius;
  c.minor_ = torus.minor_radius;
  c.periodic_ = true;
  c.round_the_axis_ = true;
  c.tube_angle_ = tube_angle;
  // The circle about the axis through the band's middle; a spindle torus's inner sheet may come
  // near the axis there, and lengths along the angle are kept from vanishing.
  c.band_radius_ = std::max(c.radius_ + c.minor_ * std::cos(tube_angle), 0.1 * c.minor_);
  Frame(c.axis_, c.e1_, c.e2_);
  return c;
}

std::optional<Chart> Chart::CapOfTorus(const detect::Torus& torus, bool upper) {
  const double big = torus.major_radius, small = torus.minor_radius;
  if (!(small > big)) return std::nullopt;
  Chart c;
  c.type_ = detect::ShapeType::kTorus;
  c.origin_ = torus.center;
  c.axis_ = torus.axis.normalized();
  c.radius_ = big;
  c.minor_ = small;
  c.periodic_ = true;
  c.cap_ = true;
  // The tube circle meets the axis at height ±h; its tangent there leans from the axis by the
  // half-angle α of the pole's tangent cone, sin α = h / r.
  const double h = std::sqrt(small * small - big * big);
  c.pole_angle_ = (upper ? 1.0 : -1.0) * std::atan2(h, -big);
  c.sine_ = h / small;
  Frame(c.axis_, c.e1_, c.e2_);
  return c;
}

Eigen::Vector2d Chart::Raw(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = p - origin_;
  switch (type_) {
    case detect::ShapeType::kPlane:
      return {q.dot(e1_), q.dot(e2_)};
    case detect::ShapeType::kSphere: {
      // Stereographic projection from −axis onto the tangent plane at +axis, scaled so that it
      // is an isometry at the centre: 2R·tan(γ/2) from the centre.
      const Eigen::Vector3d u = q.normalized();
      const double f = 2.0 * radius_ / std::max(1.0 + u.dot(axis_), 1e-12);
      return {f * u.dot(e1_), f * u.dot(e2_)};
    }
    case detect::ShapeType::kCylinder:
      return {std::atan2(q.dot(e2_), q.dot(e1_)), q.dot(axis_)};
    case detect::ShapeType::kCone: {
      const double h = q.dot(axis_);
      const double r = (q - h * axis_).norm();
      // Distance from the apex along the generator through the projection.
      const double l = std::max(0.0, h * cosine_ + r * sine_);
      return {std::atan2(q.dot(e2_), q.dot(e1_)), l};
    }
    case detect::ShapeType::kTorus: {
      const double theta = std::atan2(q.dot(e2_), q.dot(e1_));
      const Eigen::Vector3d radial = std::cos(theta) * e1_ + std::sin(theta) * e2_;
      const Eigen::Vector3d w = q - radius_ * radial;
      const double psi = std::atan2(w.dot(axis_), w.dot(radial));
      if (round_the_axis_) return {theta, Wrap(psi, tube_angle_) - tube_angle_};
      if (cap_) return {theta, minor_ * std::abs(Wrap(psi, pole_angle_) - pole_angle_)};
      return {psi, theta};
    }
    default:
      return {0, 0};
  }
}

Chart Chart::Polar() const {
  Chart c = *this;
  c.polar_ = true;
  c.periodic_ = false;
  return c;
}

// (angle about the axis, distance from the apex along the surface) in the development of a cone
// whose half-angle has the sine sine_.
Eigen::Vector2d Chart::Developed(const Eigen::Vector2d& raw) const {
  const double beta = raw.x() * (polar_ ? 1.0 : sine_);
  return {raw.y() * std::cos(beta), raw.y() * std::sin(beta)};
}

Eigen::Vector2d Chart::Undeveloped(const Eigen::Vector2d& xy, double angle_ref) const {
  const double scale = polar_ ? 1.0 : sine_;
  const double beta = Wrap(std::atan2(xy.y(), xy.x()), angle_ref * scale);
  return {beta / scale, xy.norm()};
}

Eigen::Vector2d Chart::ToPlane(const Eigen::Vector2d& raw) const {
  switch (type_) {
    case detect::ShapeType::kCylinder:
      return {radius_ * raw.x(), raw.y()};
    case detect::ShapeType::kCone:
      return Developed(raw);
    case detect::ShapeType::kTorus:
      if (cap_) return Developed(raw);
      if (round_the_axis_) return {band_radius_ * raw.x(), minor_ * raw.y()};
      return {minor_ * raw.x(), radius_ * raw.y()};
    default:
      return raw;
  }
}

Eigen::Vector2d Chart::FromPlane(const Eigen::Vector2d& xy, double angle_ref) const {
  switch (type_) {
    case detect::ShapeType::kCylinder:
      return {xy.x() / radius_, xy.y()};
    case detect::ShapeType::kCone:
      return Undeveloped(xy, angle_ref);
    case detect::ShapeType::kTorus:
      if (cap_) return Undeveloped(xy, angle_ref);
      if (round_the_axis_) return {xy.x() / band_radius_, xy.y() / minor_};
      return {xy.x() / minor_, xy.y() / radius_};
    default:
      return xy;
  }
}

Eigen::Vector3d Chart::ToSurface(const Eigen::Vector2d& raw) const {
  switch (type_) {
    case detect::ShapeType::kPlane:
      return origin_ + raw.x() * e1_ + raw.y() * e2_;
    case detect::ShapeType::kSphere: {
      const Eigen::Vector2d x = raw / (2.0 * radius_);
      const double rho2 = x.squaredNorm();
      const Eigen::Vector3d u =
          (2.0 * x.x() * e1_ + 2.0 * x.y() * e2_ + (1.0 - rho2) * axis_) / (1.0 + rho2);
      return origin_ + radius_ * u;
    }
    case detect::ShapeType::kCylinder:
      return origin_ + raw.y() * axis_ +
             radius_ * (std::cos(raw.x()) * e1_ + std::sin(raw.x()) * e2_);
    case detect::ShapeType::kCone:
      return origin_ + raw.y() * (cosine_ * axis_ +
                                  sine_ * (std::cos(raw.x()) * e1_ + std::sin(raw.x()) * e2_));
    case detect::ShapeType::kTorus: {
      const double theta = round_the_axis_ || cap_ ? raw.x() : raw.y();
      double psi = round_the_axis_ ? raw.y() + tube_angle_ : raw.x();
      if (cap_) psi = pole_angle_ - std::copysign(raw.y() / minor_, pole_angle_);
      const Eigen::Vector3d radial = std::cos(theta) * e1_ + std::sin(theta) * e2_;
      return origin_ + radius_ * radial + minor_ * (std::cos(psi) * radial + std::sin(psi) * axis_);
    }
    default:
      return origin_;
  }
}

}  // namespace primesh::mesh::internal
