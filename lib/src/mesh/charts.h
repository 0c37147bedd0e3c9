// 2D charts of the shapes, in which regions are triangulated: a plane's frame, the unrolled
// cylinder, the developed cone (both isometries; their angle is periodic and a band is cut along
// a seam), a stereographic chart of the sphere about a region's centre (conformal, so good
// triangles stay good; no seam, the pole of the projection lies outside the region), and the
// torus's angles (tube angle ψ periodic like a cylinder's, the angle θ about the axis from the
// region's direction; (minor · ψ, major · θ) stretches lengths along θ by (R + r·cos ψ) / R, so
// triangles on an elbow of R = 3r stay within a factor 4/3 of their shape). A torus region that
// goes all the way round the axis — a fillet round a boss — gets the chart with the roles swapped
// (RoundTheAxis); one that does both, a whole ring, is not supported. A region that closes over a
// pole — a cone's apex, or the point where a spindle torus (minor radius above the major) meets its
// axis — is meshed in the development of the pole's tangent cone (the cone's own; CapOfTorus), or,
// where that development is a sector nearly closed round the pole, in polar coordinates about it
// (Polar).
#ifndef PRIMESH_SRC_MESH_CHARTS_H_
#define PRIMESH_SRC_MESH_CHARTS_H_

#include <optional>

#include "Eigen/Core"
#include "Eigen/Geometry"
#include "primesh/detect/shapes.h"

namespace primesh::mesh::internal {

class Chart {
 public:
  // `region_direction`: from a sphere's or torus's centre towards the region.
  static std::optional<Chart> For(const detect::Shape& shape,
                                  const Eigen::Vector3d& region_direction);
  // The torus as a band round its axis: raw coordinates (angle about the axis, periodic; tube
  // angle from `tube_angle`, within π of it), mapped to the plane as lengths on the circle about
  // the axis at `tube_angle` and along the tube. The tube angle is measured in the plane of the
  // axis and a radial direction from the tube circle: 0 outward, π/2 along the axis.
  static Chart RoundTheAxis(const detect::Torus& torus, double tube_angle);
  // A spindle torus (minor radius above the major) round the point where it meets its axis, on
  // the side of +axis (`upper`) or −axis: raw coordinates (angle about the axis, periodic; arc
  // length from that pole along the tube), mapped to the plane as a cone's development.
  static std::optional<Chart> CapOfTorus(const detect::Torus& torus, bool upper);

  // True when Raw().x() is an angle of period 2π (cylinder, cone, torus: its tube angle).
  bool periodic() const { return periodic_; }
  // True when raw coordinates (angle, 0) are one point, the pole (a cone's apex, CapOfTorus).
  bool has_pole() const { return type_ == detect::ShapeType::kCone || cap_; }
  // The sine of the half-angle of the cone that touches the shape at its pole (has_pole()): the
  // development of a region round the pole is a sector of 2π times it.
  double pole_sine() const { return sine_; }
  // This chart (has_pole()) as polar coordinates about the pole in the plane: the raw distance
  // from the pole at the raw angle, not periodic; lengths along the circles round the pole
  // stretch by 1 / pole_sine().
  Chart Polar() const;
  // The raw coordinates of p's projection: (angle, height) on a cylinder, (angle, distance from
  // the apex) on a cone, (tube angle, angle about the axis) on a torus, the chart's plane
  // coordinates otherwise.
  Eigen::Vector2d Raw(const Eigen::Vector3d& p) const;
  // Raw coordinates (the angle unwrapped by the caller) to the plane the triangulation sees.
  Eigen::Vector2d ToPlane(const Eigen::Vector2d& raw) const;
  // Back: raw coordinates, the angle within π of angle_ref.
  Eigen::Vector2d FromPlane(const Eigen::Vector2d& xy, double angle_ref) const;
  Eigen::Vector3d ToSurface(const Eigen::Vector2d& raw) const;

 private:
  Eigen::Vector2d Developed(const Eigen::Vector2d& raw) const;
  Eigen::Vector2d Undeveloped(const Eigen::Vector2d& xy, double angle_ref) const;

  detect::ShapeType type_ = detect::ShapeType::kPlane;
  bool periodic_ = false;
  Eigen::Vector3d origin_, axis_, e1_, e2_;
  double radius_ = 0, minor_ = 0, sine_ = 0, cosine_ = 0;
  bool round_the_axis_ = false;  // a torus chart from RoundTheAxis
  double tube_angle_ = 0, band_radius_ = 0;
  bool cap_ = false;       // a torus chart from CapOfTorus: sine_ scales its angle as a cone's,
  double pole_angle_ = 0;  // the pole's tube angle
  bool polar_ = false;     // from Polar()
};

}  // namespace primesh::mesh::internal

#endif  // PRIMESH_SRC_MESH_CHARTS_H_
