#include "server/curves.h"

namespace primesh::server {
namespace {

v1::Curves::PointKind ToKind(optimize::PointKind kind) {
  switch (kind) {
    case optimize::PointKind::kRegular:
      return v1::Curves::REGULAR;
    case optimize::PointKind::kIntersection:
      return v1::Curves::INTERSECTION;
    case optimize::PointKind::kCorner:
      return v1::Curves::CORNER;
  }
  return v1::Curves::POINT_KIND_UNSPECIFIED;
}

}  // namespace

v1::Curves ToCurvesMessage(const optimize::OptimizedCurves& curves) {
  v1::Curves out;
  uint32_t points = 0;
  uint32_t adjacent = 0;
  out.add_curve_offsets(0);
  out.add_adjacent_offsets(0);
  for (const optimize::Curve& curve : curves.curves) {
    for (size_t i = 0; i < curve.points.size(); ++i) {
      const Eigen::Vector3d& p = curve.points[i];
      out.add_positions(static_cast<float>(p.x()));
      out.add_positions(static_cast<float>(p.y()));
      out.add_positions(static_cast<float>(p.z()));
      out.add_point_kinds(i < curve.kinds.size() ? ToKind(curve.kinds[i])
                                                 : v1::Curves::POINT_KIND_UNSPECIFIED);
      if (i < curve.adjacent.size()) {
        for (int a : curve.adjacent[i]) out.add_adjacent_primitives(a);
        adjacent += static_cast<uint32_t>(curve.adjacent[i].size());
      }
      out.add_adjacent_offsets(adjacent);
    }
    points += static_cast<uint32_t>(curve.points.size());
    out.add_curve_offsets(points);
    out.add_primitive_ids(curve.primitive);
    out.add_outer(curve.outer);
  }
  return out;
}

}  // namespace primesh::server
