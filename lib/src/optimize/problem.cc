#include "problem.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "Eigen/Cholesky"

namespace primesh::optimize::internal {
namespace {

// σ_j below this fraction of ε_j is raised to it, as in detection: quantised or noise-free data
// would otherwise make the data term infinitely stiff.
constexpr double kMinSigmaFraction = 0.05;

Eigen::Vector3d Project(const detect::Shape& shape, const Eigen::Vector3d& p) {
  return p - detect::SignedDistance(shape, p) * detect::NormalAt(shape, p);
}

// Whether shapes a and b meet within `reach` of p: the point on both nearest p is near, and is
// on both. Two parallel planes closer than `reach` (a wall and the window pane recessed behind
// its opening, whose reveals the scanner did not see) are both near p but have no intersection
// line: a boundary point between them lies on no neighbour, and pulling it onto both would
// leave it halfway between the two, on neither.
bool MeetNear(const detect::Shape& a, const detect::Shape& b, const Eigen::Vector3d& p,
              double reach) {
  return CommonPointNear({&a, &b}, p, reach).has_value();
}

}  // namespace

bool OnAll(const std::vector<const detect::Shape*>& shapes, const Eigen::Vector3d& q,
           double reach) {
  const double on = 1e-3 * reach;
  return std::all_of(shapes.begin(), shapes.end(), [&](const detect::Shape* s) {
    return std::abs(detect::SignedDistance(*s, q)) <= on;
  });
}

std::optional<Eigen::Vector3d> CommonPointNear(const std::vector<const detect::Shape*>& shapes,
                                               const Eigen::Vector3d& p, double reach) {
  const Eigen::Vector3d q = ProjectOntoAll(shapes, p);
  if ((q - p).norm() > reach || !OnAll(shapes, q, reach)) return std::nullopt;
  return q;
}

Eigen::Vector3d ProjectOntoAll(const std::vector<const detect::Shape*>& shapes,
                               const Eigen::Vector3d& p) {
  // A tiny pull towards p fixes the directions the shapes leave free (along an edge line).
  constexpr double kDamping = 1e-6;
  Eigen::Vector3d x = p;
  for (int iteration = 0; iteration < 30; ++iteration) {
    Eigen::Matrix3d a = kDamping * Eigen::Matrix3d::Identity();
    Eigen::Vector3d b = -kDamping * (x - p);
    for (const detect::Shape* s : shapes) {
      const Eigen::Vector3d n = detect::NormalAt(*s, x);
      const double r = detect::SignedDistance(*s, x);
      a += n * n.transpose();
      b -= r * n;
    }
    const Eigen::Vector3d step = a.ldlt().solve(b);
    if (!step.allFinite()) break;
    x += step;
    if (step.norm() <= 1e-13 * (1.0 + x.norm())) break;
  }
  return x;
}

Problem::Problem(const cloud::PointCloud& cloud, const estimate::PointEstimates& estimates,
                 const detect::Detection& detection, const boundary::BoundaryCurves& loops,
                 const OptimizeOptions& options)
    : detection_(detection), options_(options), data_(detection.primitives.size()) {
  for (const boundary::BoundaryLoop& loop : loops.loops) {
    Curve curve;
    curve.primitive = loop.primitive;
    curve.outer = loop.outer;
    offset_.push_back(x_.size());
    for (size_t k = 0; k < loop.points.size(); ++k) {
      curve_of_.push_back(curves_.size());
      radius_.push_back(loop.radius[k]);
      x_.push_back(loop.points[k]);
    }
    curves_.push_back(std::move(curve));
  }
  offset_.push_back(x_.size());
  kind_.assign(x_.size(), PointKind::kRegular);
  adjacent_.assign(x_.size(), {});
  for (size_t k = 0; k < cloud.size(); ++k) {
    const int32_t i = detection.labels[k];
    if (i < 0) continue;
    const Eigen::Vector3d q =
        Project(detection.primitives[i].shape, cloud.positions[k].cast<double>());
    data_[i].position.push_back(q.cast<float>());
    data_[i].sigma.push_back(
        std::max<double>(estimates.sigma[k], kMinSigmaFraction * estimates.radius[k]));
  }
  for (ShapeData& d : data_) {
    if (!d.position.empty()) d.tree = std::make_unique<cloud::KdTree>(d.position);
  }
}

size_t Problem::Next(size_t i) const {
  const size_t c = curve_of_[i];
  return i + 1 < offset_[c + 1] ? i + 1 : offset_[c];
}

size_t Problem::Previous(size_t i) const {
  const size_t c = curve_of_[i];
  return i > offset_[c] ? i - 1 : offset_[c + 1] - 1;
}

void Problem::Relabel() {
  std::vector<Eigen::Vector3f> p(x_.size());
  for (size_t v = 0; v < x_.size(); ++v) p[v] = x_[v].cast<float>();
  const cloud::KdTree tree(p);
  std::vector<cloud::Neighbor> near;
  for (size_t v = 0; v < x_.size(); ++v) {
    const int i = curves_[curve_of_[v]].primitive;
    const double reach = options_.intersection_radius_factor * radius_[v];
    tree.Radius(p[v], static_cast<float>(reach), near, cloud::NeighborOrder::kAny);
    std::vector<int> adjacent;
    for (const cloud::Neighbor& nb : near) {
      const int j = curves_[curve_of_[nb.index]].primitive;
      if (j == i || std::find(adjacent.begin(), adjacent.end(), j) != adjacent.end()) continue;
      const detect::Shape& other = detection_.primitives[j].shape;
      if (std::abs(detect::SignedDistance(other, x_[v])) < reach &&
          MeetNear(detection_.primitives[i].shape, other, x_[v], reach)) {
        adjacent.push_back(j);
      }
    }
    std::sort(adjacent.begin(), adjacent.end());
    adjacent_[v] = std::move(adjacent);
    kind_[v] = adjacent_[v].empty()       ? PointKind::kRegular
               : adjacent_[v].size() == 1 ? PointKind::kIntersection
                                          : PointKind::kCorner;
  }
  // Where the neighbouring shape changes from one intersection point to the next, the second is
  // a corner of both.
  for (size_t c = 0; c < curves_.size(); ++c) {
    for (size_t v = offset_[c]; v < offset_[c + 1]; ++v) {
      const size_t u = Previous(v);
      if (kind_[u] == PointKind::kIntersection && kind_[v] == PointKind::kIntersection &&
          adjacent_[u] != adjacent_[v]) {
        std::vector<int> both = {adjacent_[u][0], adjacent_[v][0]};
        std::sort(both.begin(), both.end());
        adjacent_[v] = both;
        kind_[v] = PointKind::kCorner;
      }
    }
  }
  // A run of corner points round one corner keeps its middle one, which goes onto all its shapes;
  // the others are intersection points of the neighbour they are closest to. Unless the shapes
  // meet far from here (nearly parallel ones) or not at all (a plane's edge ten millimetres from
  // a hole through it, both within reach of the hole's rim): then there is no corner, and the
  // whole run is intersection points of the neighbour nearest by its points.
  auto corner_shapes = [&](size_t v) {
    std::vector<const detect::Shape*> shapes = {
        &detection_.primitives[curves_[curve_of_[v]].primitive].shape};
    for (int j : adjacent_[v]) shapes.push_back(&detection_.primitives[j].shape);
    return shapes;
  };
  for (size_t c = 0; c < curves_.size(); ++c) {
    const size_t begin = offset_[c], end = offset_[c + 1], n = end - begin;
    std::vector<uint8_t> seen(n, 0);
    for (size_t s = 0; s < n; ++s) {
      const size_t v = begin + s;
      if (seen[s] || kind_[v] != PointKind::kCorner) continue;
      // Extend the run both ways over corner points with the same shapes.
      size_t first = v, last = v, length = 1;
      while (length < n && kind_[Previous(first)] == PointKind::kCorner &&
             adjacent_[Previous(first)] == adjacent_[v]) {
        first = Previous(first), ++length;
      }
      while (length < n && kind_[Next(last)] == PointKind::kCorner &&
             adjacent_[Next(last)] == adjacent_[v]) {
        last = Next(last), ++length;
      }
      size_t middle = first;
      for (size_t step = 0; step < length / 2; ++step) middle = Next(middle);
      const std::optional<Eigen::Vector3d> corner = CommonPointNear(
          corner_shapes(middle), x_[middle], options_.intersection_radius_factor * radius_[middle]);
      for (size_t u = first, step = 0; step < length; u = Next(u), ++step) {
        seen[u - begin] = 1;
        if (!corner) {
          DemoteToIntersection(u, Nearest::kPoints);
        } else if (u != middle) {
          DemoteToIntersection(u, Nearest::kSurface);
        } else {
          x_[u] = *corner;
        }
      }
    }
  }
}

void Problem::DemoteToIntersection(size_t v, Nearest by) {
  int closest = adjacent_[v][0];
  double best = std::numeric_limits<double>::infinity();
  std::vector<cloud::Neighbor> nearest;
  for (int j : adjacent_[v]) {
    double d = std::abs(detect::SignedDistance(detection_.primitives[j].shape, x_[v]));
    if (by == Nearest::kPoints && data_[j].tree) {
      data_[j].tree->Knn(x_[v].cast<float>(), 1, nearest);
      if (!nearest.empty()) d = std::sqrt(static_cast<double>(nearest[0].squared_distance));
    }
    if (d < best) best = d, closest = j;
  }
  adjacent_[v] = {closest};
  kind_[v] = PointKind::kIntersection;
}

double Problem::Energy(const std::vector<Eigen::Vector3d>& x,
                       std::vector<Eigen::Vector3d>* gradient) const {
  if (gradient) gradient->assign(x.size(), Eigen::Vector3d::Zero());
  double energy = 0.0;
  std::vector<cloud::Neighbor> nearest;
  for (size_t v = 0; v < x.size(); ++v) {
    if (kind_[v] == PointKind::kCorner) continue;  // held, and no smoothness across a corner
    const int i = curves_[curve_of_[v]].primitive;
    // Laplacian smoothness.
    const size_t a = Previous(v), b = Next(v);
    const Eigen::Vector3d u = x[v] - 0.5 * (x[a] + x[b]);
    const double w_lap = 1.0 / std::pow(options_.laplacian_sigma_factor * radius_[v], 2);
    energy += 0.5 * w_lap * u.squaredNorm();
    // The shape terms: the own shape, and at an intersection point the neighbour's too.
    const double w_prim = 1.0 / std::pow(options_.primitive_sigma_factor * radius_[v], 2);
    Eigen::Vector3d g = w_lap * u;
    auto shape_term = [&](int s) {
      const detect::Shape& shape = detection_.primitives[s].shape;
      const double t = detect::SignedDistance(shape, x[v]);
      energy += 0.5 * w_prim * t * t;
      g += w_prim * t * detect::NormalAt(shape, x[v]);
    };
    shape_term(i);
    for (int j : adjacent_[v]) shape_term(j);
    // Likelihood of the nearest data point. Not for intersection points: the shape's data end
    // about one ε short of the shared edge, where the neighbour's term places them.
    if (kind_[v] == PointKind::kRegular && data_[i].tree) {
      data_[i].tree->Knn(x[v].cast<float>(), 1, nearest);
      const Eigen::Vector3d d = x[v] - data_[i].position[nearest[0].index].cast<double>();
      const double w_data = 1.0 / std::pow(data_[i].sigma[nearest[0].index], 2);
      energy += 0.5 * w_data * d.squaredNorm();
      g += w_data * d;
    }
    if (gradient) {
      (*gradient)[v] += g;
      (*gradient)[a] -= 0.5 * w_lap * u;
      (*gradient)[b] -= 0.5 * w_lap * u;
    }
  }
  if (gradient) {
    for (size_t v = 0; v < x.size(); ++v) {
      if (kind_[v] == PointKind::kCorner) (*gradient)[v].setZero();
    }
  }
  return energy;
}

size_t Problem::SnapToEdges() {
  auto primitive = [&](size_t v) { return curves_[curve_of_[v]].primitive; };
  auto shapes_of = [&](size_t v) {
    std::vector<const detect::Shape*> s = {&detection_.primitives[primitive(v)].shape};
    for (int j : adjacent_[v]) s.push_back(&detection_.primitives[j].shape);
    return s;
  };
  size_t shared = 0;
  for (size_t v = 0; v < x_.size(); ++v) {
    if (kind_[v] != PointKind::kIntersection) continue;
    const Eigen::Vector3d q = ProjectOntoAll(shapes_of(v), x_[v]);
    if ((q - x_[v]).norm() <= options_.intersection_radius_factor * radius_[v]) x_[v] = q;
  }
  // Corners of the same shapes seen from each of their curves: one position.
  std::vector<size_t> corners;
  for (size_t v = 0; v < x_.size(); ++v) {
    if (kind_[v] == PointKind::kCorner) corners.push_back(v);
  }
  auto set_of = [&](size_t v) {
    std::vector<int> s = adjacent_[v];
    s.push_back(primitive(v));
    std::sort(s.begin(), s.end());
    return s;
  };
  std::vector<uint8_t> merged(x_.size(), 0);
  for (size_t a = 0; a < corners.size(); ++a) {
    const size_t v = corners[a];
    if (merged[v]) continue;
    const std::vector<int> key = set_of(v);
    std::vector<size_t> group = {v};
    for (size_t b = a + 1; b < corners.size(); ++b) {
      const size_t u = corners[b];
      if (!merged[u] && set_of(u) == key &&
          (x_[u] - x_[v]).norm() < 2.0 * options_.intersection_radius_factor * radius_[v]) {
        group.push_back(u);
      }
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (size_t u : group) mean += x_[u];
    const std::vector<const detect::Shape*> shapes = shapes_of(v);
    const Eigen::Vector3d q = ProjectOntoAll(shapes, mean / static_cast<double>(group.size()));
    const double reach = 2.0 * options_.intersection_radius_factor * radius_[v];
    if ((q - x_[v]).norm() > reach || !OnAll(shapes, q, reach)) continue;
    for (size_t u : group) {
      x_[u] = q;
      merged[u] = 1;
    }
    if (group.size() > 1) shared += group.size();
  }
  return shared;
}

std::vector<Curve> Problem::TakeCurves() {
  for (size_t c = 0; c < curves_.size(); ++c) {
    Curve& curve = curves_[c];
    for (size_t v = offset_[c]; v < offset_[c + 1]; ++v) {
      curve.points.push_back(x_[v]);
      curve.kinds.push_back(kind_[v]);
      curve.adjacent.push_back(adjacent_[v]);
    }
  }
  return std::move(curves_);
}

}  // namespace primesh::optimize::internal
