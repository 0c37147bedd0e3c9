// The type-independent parts of shapes.h: names, sizes and dispatch over the Shape variant.
#include "primesh/detect/shapes.h"

#include <numbers>

namespace primesh::detect {

ShapeType TypeOf(const Shape& shape) { return static_cast<ShapeType>(shape.index()); }

std::string_view ShapeTypeName(ShapeType type) {
  static constexpr std::string_view kNames[kShapeTypeCount] = {"plane", "sphere", "cylinder",
                                                               "cone", "torus"};
  return kNames[static_cast<int>(type)];
}

int MinimalSetSize(ShapeType type) {
  static constexpr int kSizes[kShapeTypeCount] = {3, 2, 2, 3, 4};
  return kSizes[static_cast<int>(type)];
}

int DegreesOfFreedom(ShapeType type) {
  static constexpr int kDof[kShapeTypeCount] = {3, 4, 5, 6, 7};
  return kDof[static_cast<int>(type)];
}

double SignedDistance(const Shape& s, const Eigen::Vector3d& p) {
  return std::visit([&](const auto& shape) { return SignedDistance(shape, p); }, s);
}

double Distance(const Shape& s, const Eigen::Vector3d& p) {
  return std::visit([&](const auto& shape) { return Distance(shape, p); }, s);
}

Eigen::Vector3d NormalAt(const Shape& s, const Eigen::Vector3d& p) {
  return std::visit([&](const auto& shape) { return NormalAt(shape, p); }, s);
}

Eigen::Vector2d Parameterize(const Shape& s, const Eigen::Vector3d& p) {
  return std::visit([&](const auto& shape) { return Parameterize(shape, p); }, s);
}

Eigen::Vector2d DomainPeriods(const Shape& s) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  switch (TypeOf(s)) {
    case ShapeType::kSphere:
      return {kTwoPi * std::get<Sphere>(s).radius, 0.0};
    case ShapeType::kCylinder:
      return {kTwoPi * std::get<Cylinder>(s).radius, 0.0};
    case ShapeType::kTorus: {
      const Torus& t = std::get<Torus>(s);
      return {kTwoPi * t.major_radius, kTwoPi * t.minor_radius};
    }
    case ShapeType::kPlane:
    case ShapeType::kCone:
      break;
  }
  return {0.0, 0.0};
}

std::optional<Shape> FitMinimal(ShapeType type, std::span<const Eigen::Vector3d> points,
                                std::span<const Eigen::Vector3d> normals) {
  auto wrap = [](const auto& fit) -> std::optional<Shape> {
    if (!fit) return std::nullopt;
    return Shape(*fit);
  };
  switch (type) {
    case ShapeType::kPlane:
      return wrap(FitPlane(points, normals));
    case ShapeType::kSphere:
      return wrap(FitSphere(points, normals));
    case ShapeType::kCylinder:
      return wrap(FitCylinder(points, normals));
    case ShapeType::kCone:
      return wrap(FitCone(points, normals));
    case ShapeType::kTorus:
      return wrap(FitTorus(points, normals));
  }
  return std::nullopt;
}

std::optional<Shape> Refit(const Shape& initial, std::span<const Eigen::Vector3d> points,
                           std::span<const Eigen::Vector3d> normals) {
  auto wrap = [](const auto& fit) -> std::optional<Shape> {
    if (!fit) return std::nullopt;
    return Shape(*fit);
  };
  return std::visit(
      [&](const auto& shape) -> std::optional<Shape> {
        using T = std::decay_t<decltype(shape)>;
        if constexpr (std::is_same_v<T, Plane>) return wrap(RefitPlane(shape, points, normals));
        if constexpr (std::is_same_v<T, Sphere>) return wrap(RefitSphere(shape, points, normals));
        if constexpr (std::is_same_v<T, Cylinder>) {
          return wrap(RefitCylinder(shape, points, normals));
        }
        if constexpr (std::is_same_v<T, Cone>) return wrap(RefitCone(shape, points, normals));
        if constexpr (std::is_same_v<T, Torus>) return wrap(RefitTorus(shape, points, normals));
      },
      initial);
}

}  // namespace primesh::detect
