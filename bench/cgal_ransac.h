// CGAL's Efficient RANSAC as the benchmarks run it (cgal_ransac_bench, cgal_peers): every shape
// type primesh detects, probability 0.01, normal threshold 0.9 (CGAL's default, about primesh's
// 25°), and the shape type of each result.
//
//   EfficientRansac ransac;
//   DetectAllTypes(ransac, points, min_points, 0.001 * diagonal, 0.01 * diagonal);
//   for (const auto& shape : ransac.shapes()) Use(CgalShapeType<Traits>(shape.get()));
#ifndef PRIMESH_BENCH_CGAL_RANSAC_H_
#define PRIMESH_BENCH_CGAL_RANSAC_H_

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Shape_detection/Efficient_RANSAC.h>
#include <CGAL/property_map.h>

#include <cstddef>
#include <tuple>
#include <vector>

#include "primesh/detect/shapes.h"

namespace primesh::bench {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
// Point, normal and the point's index in the input: Efficient RANSAC and mst_orient_normals
// reorder their range, results are mapped back through the index.
using Pwn = std::tuple<Kernel::Point_3, Kernel::Vector_3, size_t>;
using PwnVector = std::vector<Pwn>;
using PointMap = CGAL::Nth_of_tuple_property_map<0, Pwn>;
using NormalMap = CGAL::Nth_of_tuple_property_map<1, Pwn>;
using Traits =
    CGAL::Shape_detection::Efficient_RANSAC_traits<Kernel, PwnVector, PointMap, NormalMap>;
using EfficientRansac = CGAL::Shape_detection::Efficient_RANSAC<Traits>;

template <typename Traits>
detect::ShapeType CgalShapeType(
    const typename CGAL::Shape_detection::Efficient_RANSAC<Traits>::Shape* shape) {
  namespace sd = CGAL::Shape_detection;
  if (dynamic_cast<const sd::Plane<Traits>*>(shape)) return detect::ShapeType::kPlane;
  if (dynamic_cast<const sd::Sphere<Traits>*>(shape)) return detect::ShapeType::kSphere;
  if (dynamic_cast<const sd::Cylinder<Traits>*>(shape)) return detect::ShapeType::kCylinder;
  if (dynamic_cast<const sd::Cone<Traits>*>(shape)) return detect::ShapeType::kCone;
  return detect::ShapeType::kTorus;
}

// Runs detection on `points` (which CGAL may reorder) with ε and cluster ε in input units.
template <typename Traits>
void DetectAllTypes(CGAL::Shape_detection::Efficient_RANSAC<Traits>& ransac,
                    typename Traits::Input_range& points, size_t min_points, double epsilon,
                    double cluster_epsilon) {
  namespace sd = CGAL::Shape_detection;
  ransac.set_input(points);
  ransac.template add_shape_factory<sd::Plane<Traits>>();
  ransac.template add_shape_factory<sd::Sphere<Traits>>();
  ransac.template add_shape_factory<sd::Cylinder<Traits>>();
  ransac.template add_shape_factory<sd::Cone<Traits>>();
  ransac.template add_shape_factory<sd::Torus<Traits>>();
  typename sd::Efficient_RANSAC<Traits>::Parameters parameters;
  parameters.probability = 0.01;
  parameters.min_points = min_points;
  parameters.epsilon = epsilon;
  parameters.cluster_epsilon = cluster_epsilon;
  parameters.normal_threshold = 0.9;
  ransac.detect(parameters);
}

}  // namespace primesh::bench

#endif  // PRIMESH_BENCH_CGAL_RANSAC_H_
