#include "primesh/estimate/estimate.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>

#include "local_fit.h"
#include "orientation.h"
#include "primesh/cloud/spatial_order.h"
#include "primesh/cloud/tree_pyramid.h"
#include "primesh/core/parallel.h"
#include "primesh/core/status_macros.h"

namespace primesh::estimate {
namespace {

using cloud::Neighbor;
using internal::PcaFit;

constexpr size_t kGrain = 1024;
// Edges per point of the orientation graph: the nearest few, and as many strided over the rest of
// the converged ε-neighbourhood, so that the graph also bridges the gaps between scan lines.
constexpr size_t kNearEdges = 5;
constexpr size_t kSpreadEdges = 5;
constexpr size_t kGraphDegree = kNearEdges + kSpreadEdges;
constexpr uint32_t kNoEdge = std::numeric_limits<uint32_t>::max();

// Fits over more neighbours than this use an evenly strided subset of them: the covariance and
// the height field are sums that a uniform subset estimates without bias.
constexpr size_t kMaxFitPoints = 256;
// A query that would return more points than this is answered on a coarser level of the
// TreePyramid, so that no search walks through thousands of points, however dense the cloud is
// relative to the neighbourhood a point needs.
constexpr size_t kMaxNeighborhood = 2048;
// One fetch covers the next level too (growth 1.5), with room for its 1.5² times as many points.
constexpr double kLookahead = 1.5;
constexpr size_t kLookaheadLimit = 3 * kMaxNeighborhood;

// The vectors a Neighborhood works in, kept by the caller across points so that a chunk of
// points allocates them once.
struct NeighborhoodBuffers {
  std::vector<Neighbor> list;
  std::vector<Neighbor> selected;
  std::vector<float> distances;
};

// The neighbours of one point, grown on demand: the list holds every point of the current
// pyramid level closer than √covered_, in no particular order once it has been refetched by
// radius. Levels only get coarser as the radius grows.
class Neighborhood {
 public:
  // Starts with one radius query of `guess` when that finds at least `initial` points (the point
  // included), else with the `initial` nearest neighbours; later levels fetch by radius. A guess
  // from the previous point in spatial order usually spares the k-NN query; it never changes a
  // result, since every query below returns all points within its radius.
  Neighborhood(const cloud::TreePyramid& pyramid, const cloud::KdTree& tree,
               const Eigen::Vector3f& center, size_t initial, double guess,
               NeighborhoodBuffers& buffers)
      : pyramid_(pyramid),
        tree_(tree),
        center_(center),
        list_(buffers.list),
        selected_(buffers.selected),
        distances_(buffers.distances) {
    if (guess > 0.0 &&
        tree_.RadiusAtMost(center, static_cast<float>(guess), kMaxNeighborhood, list_) &&
        list_.size() >= initial) {
      covered_ = static_cast<float>(guess * guess);
      return;
    }
    tree_.Knn(center, initial, list_);
    sorted_ = true;
    covered_ = list_.size() < initial ? std::numeric_limits<float>::infinity()
                                      : list_.back().squared_distance;
  }

  // The pyramid level the neighbours come from now.
  int level() const { return level_; }

  // ε⁰: the distance to the k-th nearest other point (index k counting the point itself), or,
  // when the k + 1 nearest coincide with the point, to the nearest point elsewhere among them.
  double InitialRadius(size_t k) {
    if (list_.size() <= k) return 0.0;
    float d2;
    if (sorted_) {
      d2 = list_[k].squared_distance;
    } else {
      // The (k+1)-th smallest distance, as nth_element would find it, from the k + 1 smallest
      // kept sorted: k is small and few distances displace one, far cheaper than a selection
      // over the whole list.
      distances_.assign(k + 1, std::numeric_limits<float>::infinity());
      float* smallest = distances_.data();
      for (const Neighbor& n : list_) {
        const float d = n.squared_distance;
        if (!(d < smallest[k])) continue;
        size_t i = k;
        for (; i > 0 && d < smallest[i - 1]; --i) smallest[i] = smallest[i - 1];
        smallest[i] = d;
      }
      d2 = smallest[k];
    }
    if (d2 > 0.0f) return std::sqrt(d2);
    std::vector<Neighbor> nearest;  // rare: the fallback reads the k-NN list, whatever was fetched
    tree_.Knn(center_, k + 1, nearest);
    for (const Neighbor& n : nearest) {
      if (n.squared_distance > 0.0f) return std::sqrt(n.squared_distance);
    }
    return 0.0;
  }

  // The neighbours strictly closer than r, at most kMaxFitPoints of them (evenly strided). Valid
  // until the next call. Empty when even the coarsest level holds too many.
  std::span<const Neighbor> Within(double r) {
    if (!Collect(r)) return {};
    if (selected_count_ > kMaxFitPoints) {
      const size_t n = selected_count_;
      for (size_t i = 0; i < kMaxFitPoints; ++i) selected_[i] = selected_[i * n / kMaxFitPoints];
      selected_count_ = kMaxFitPoints;
    }
    return Selected();
  }

  // Every neighbour strictly closer than r, the `nearest` closest first in (distance, index)
  // order, the rest in no particular order. Valid until the next call.
  std::span<const Neighbor> NearestFirstWithin(double r, size_t nearest) {
    if (!Collect(r)) selected_count_ = 0;
    const auto begin = selected_.begin();
    const auto end = begin + static_cast<std::ptrdiff_t>(selected_count_);
    std::partial_sort(begin,
                      begin + static_cast<std::ptrdiff_t>(std::min(nearest, selected_count_)), end,
                      [](const Neighbor& a, const Neighbor& b) {
                        return a.squared_distance < b.squared_distance ||
                               (a.squared_distance == b.squared_distance && a.index < b.index);
                      });
    return Selected();
  }

 private:
  std::span<const Neighbor> Selected() const { return {selected_.data(), selected_count_}; }

  // Selects the neighbours closer than r; false when no level holds them within bounds. The
  // level for r is the finest (from the current one on) with at most kMaxNeighborhood points
  // within r: a function of r alone, whatever the earlier queries fetched, so that the result
  // does not depend on the guess, hence not on how the points are split into chunks.
  bool Collect(double r) {
    const float r2 = static_cast<float>(r * r);
    for (;;) {
      if (covered_ < r2 && !Fetch(static_cast<float>(r))) return false;
      // Branch-free: about half of a fetched list lies within r, so a branch would mispredict
      // on every other point.
      // selected_ only grows, so that it is not filled with zeros again on every call.
      if (selected_.size() < list_.size()) selected_.resize(list_.size());
      size_t count = 0;
      for (const Neighbor& n : list_) {
        selected_[count] = n;
        count += n.squared_distance < r2 ? 1 : 0;
      }
      selected_count_ = count;
      if (count <= kMaxNeighborhood) return true;
      if (++level_ >= pyramid_.levels()) return false;
      covered_ = 0.0f;  // refetch on the coarser level
    }
  }

  // Fetches at least the points within `need` on the finest level from the current one on that
  // holds at most kMaxNeighborhood of them, the next level of the iteration too (growth 1.5) when
  // that stays bounded (it then needs no query).
  bool Fetch(float need) {
    const float ahead = static_cast<float>(kLookahead * need);
    for (; level_ < pyramid_.levels(); ++level_) {
      if (pyramid_.RadiusAtMost(level_, center_, ahead, kLookaheadLimit, list_)) {
        covered_ = ahead * ahead;
        return true;
      }
      if (pyramid_.RadiusAtMost(level_, center_, need, kMaxNeighborhood, list_)) {
        covered_ = need * need;
        return true;
      }
    }
    return false;
  }

  const cloud::TreePyramid& pyramid_;
  const cloud::KdTree& tree_;
  Eigen::Vector3f center_;
  std::vector<Neighbor>& list_;
  std::vector<Neighbor>& selected_;  // its first selected_count_ entries
  size_t selected_count_ = 0;
  std::vector<float>& distances_;
  float covered_;
  int level_ = 0;
  bool sorted_ = false;
};

// The options' bounds for a surface-like neighbourhood.
internal::SurfaceTest SurfaceTestOf(const EstimateOptions& options) {
  return {.max_ratio = options.max_eigenvalue_ratio,
          .min_planarity = options.min_planarity,
          .min_count = options.min_level_neighbors};
}

// The result of the level iteration for one point.
struct PointResult {
  float radius = 0;
  float sigma = 0;
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
  float initial_radius = 0;  // ε⁰
  uint8_t level = 0;
  uint8_t pyramid_level = 0;  // of the neighbourhood at convergence
  bool converged = false;
  bool off_surface = false;  // converged, but far off the surface its neighbours form
  uint32_t edges[kGraphDegree];
};

// `guess`: a radius likely to hold the neighbourhoods the iteration needs (0 = none).
PointResult EstimatePoint(const cloud::TreePyramid& pyramid, const cloud::KdTree& tree, size_t k,
                          const EstimateOptions& options, double guess,
                          NeighborhoodBuffers& buffers) {
  PointResult result;
  std::fill(std::begin(result.edges), std::end(result.edges), kNoEdge);
  const std::span<const Eigen::Vector3f> points = tree.points();
  const Eigen::Vector3f& center = points[k];
  const size_t k0 = static_cast<size_t>(options.initial_neighbors);
  Neighborhood hood(pyramid, tree, center, k0 + 1, guess, buffers);
  const double r0 = hood.InitialRadius(k0);
  result.initial_radius = static_cast<float>(r0);
  result.level = static_cast<uint8_t>(options.max_level);
  if (!(r0 > 0.0)) return result;

  const internal::SurfaceTest test = SurfaceTestOf(options);
  PcaFit previous;
  bool previous_surface = false;
  double r = r0;
  for (int level = 0; level <= options.max_level; ++level, r *= options.growth) {
    const std::span<const Neighbor> within = hood.Within(r);
    if (within.empty()) break;  // not even the coarsest level bounds it
    if (within.size() < static_cast<size_t>(options.min_level_neighbors)) {
      result.radius = static_cast<float>(r);  // too few to be a surface: no need to fit
      previous_surface = false;
      continue;
    }
    const PcaFit fit = internal::WeightedPca(points, center, within, r);
    const bool surface = internal::IsSurfaceLike(fit, test);
    result.radius = static_cast<float>(r);
    result.normal = fit.e2.cast<float>();
    if (previous_surface && surface &&
        std::abs(previous.e2.dot(fit.e2)) > options.min_normal_agreement) {
      // Levels level−1 and level agree: ε_k is the smaller radius; the normal and frame come from
      // the larger neighbourhood, the one the noise fit uses with the paper's factors.
      const double epsilon = r / options.growth;
      result.converged = true;
      result.level = static_cast<uint8_t>(level - 1);
      result.radius = static_cast<float>(epsilon);
      result.pyramid_level = static_cast<uint8_t>(hood.level());
      const double noise_r = options.noise_radius_factor * epsilon;
      const internal::HeightFieldFit field =
          internal::FitHeightField(points, center, hood.Within(noise_r), fit, noise_r);
      result.sigma = static_cast<float>(field.sigma);
      result.off_surface = options.max_offset_sigmas > 0.0 &&
                           field.center_distance > options.max_offset_sigmas * field.sigma;
      const std::span<const Neighbor> nearest = hood.NearestFirstWithin(epsilon, kNearEdges + 1);
      const size_t near = std::min(nearest.size(), kNearEdges + 1);
      size_t e = 0;
      for (size_t j = 0; j < near && e < kNearEdges; ++j) {
        if (nearest[j].index != k) result.edges[e++] = nearest[j].index;
      }
      const size_t rest = nearest.size() - near;
      for (size_t s = 0; s < kSpreadEdges && s < rest; ++s) {
        result.edges[e++] = nearest[near + (2 * s + 1) * rest / (2 * kSpreadEdges)].index;
      }
      return result;
    }
    previous = fit;
    previous_surface = surface;
  }
  return result;
}

// The paper's reciprocity test: true when ε_k exceeds `ratio` × the median ε of its converged
// neighbours. The neighbours are the point's orientation-graph edges, a sample of its
// ε_k-neighbourhood (its nearest points and points strided over the rest), which spares a radius
// query per point.
bool FailsReciprocity(size_t k, std::span<const uint32_t> edges, const std::vector<float>& radius,
                      const std::vector<uint8_t>& outlier, double ratio) {
  float values[kGraphDegree];
  size_t count = 0;
  for (uint32_t j : edges) {
    if (j != kNoEdge && !outlier[j]) values[count++] = radius[j];
  }
  if (count == 0) return false;
  std::nth_element(values, values + count / 2, values + count);
  return radius[k] > ratio * values[count / 2];
}

// The converged neighbour whose estimates point k (which did not converge) takes, or nullopt: see
// EstimateOptions::adopt_converged_fraction. `hood` returns k's nearest points.
std::optional<uint32_t> AdoptionSource(
    std::span<const Eigen::Vector3f> points, const cloud::KdTree& tree, size_t k,
    const std::vector<uint8_t>& outlier, const std::vector<Eigen::Vector3f>& normals,
    const std::vector<float>& sigma, const std::vector<float>& radius,
    const EstimateOptions& options, std::vector<Neighbor>& hood, std::vector<Neighbor>& within) {
  const size_t want = 2 * static_cast<size_t>(options.initial_neighbors);
  tree.Knn(points[k], want + 1, hood);
  std::optional<uint32_t> nearest;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  size_t count = 0;
  for (const Neighbor& nb : hood) {
    if (nb.index == k || outlier[nb.index]) continue;
    if (!nearest) nearest = nb.index;
    mean += points[nb.index].cast<double>();
    ++count;
  }
  if (!nearest || static_cast<double>(count) < options.adopt_converged_fraction * want) {
    return std::nullopt;
  }
  mean /= static_cast<double>(count);
  const double offset =
      std::abs(normals[*nearest].cast<double>().dot(points[k].cast<double>() - mean));
  const double limit = options.max_offset_sigmas > 0.0 ? options.max_offset_sigmas : 4.0;
  if (offset > limit * sigma[*nearest]) return std::nullopt;
  // Its own neighbourhood at the neighbour's ε must be a surface too: along a scan line a few
  // points converge by chance, and their neighbours are no surface.
  if (!tree.RadiusAtMost(points[k], radius[*nearest], kMaxNeighborhood, within)) {
    return std::nullopt;
  }
  const internal::SurfaceTest test = SurfaceTestOf(options);
  if (!internal::IsSurfaceLike(internal::WeightedPca(points, points[k], within, radius[*nearest]),
                               test)) {
    return std::nullopt;
  }
  return nearest;
}

// Pass 3: Gaussian smoothing of the ε and σ fields of `in` over the inliers within 2 ε_k, into
// `radius` and `sigma`. `pyramid_level` is each point's level at convergence.
absl::Status SmoothFields(std::span<const Eigen::Vector3f> points,
                          const cloud::TreePyramid& pyramid,
                          const std::vector<uint8_t>& pyramid_level, const PointEstimates& in,
                          const EstimateOptions& options, RunContext& context,
                          std::vector<float>& radius, std::vector<float>& sigma) {
  const size_t n = points.size();
  radius.resize(n);
  sigma.resize(n);
  return ParallelFor(
      context, n, kGrain,
      [&](size_t begin, size_t end, size_t) {
        std::vector<Neighbor> hood;
        for (size_t k = begin; k < end; ++k) {
          radius[k] = in.radius[k];
          sigma[k] = in.sigma[k];
          if (in.outlier[k]) continue;
          const double eps = in.radius[k];
          // The smoothing radius takes in about four times the points of the noise fit's
          // neighbourhood, which usually means the next coarser level.
          if (pyramid.RadiusOnFinestLevel(pyramid_level[k], points[k],
                                          static_cast<float>(options.smoothing_radius_factor * eps),
                                          kMaxNeighborhood, hood) < 0) {
            continue;
          }
          const double inv = 1.0 / (2.0 * eps * eps);
          double w_sum = 0, r_sum = 0, s_sum = 0;
          for (const Neighbor& nb : hood) {
            if (in.outlier[nb.index]) continue;
            const double w = std::exp(static_cast<float>(-nb.squared_distance * inv));
            w_sum += w;
            r_sum += w * in.radius[nb.index];
            s_sum += w * in.sigma[nb.index];
          }
          if (w_sum == 0.0) continue;  // the level's points near it are all outliers
          radius[k] = static_cast<float>(r_sum / w_sum);
          sigma[k] = static_cast<float>(s_sum / w_sum);
        }
      },
      {.stage = "estimate", .from = 0.6, .to = 0.95});
}

// Estimate() on points already in a spatially coherent order, which `tree` indexes.
absl::StatusOr<PointEstimates> EstimateInOrder(const std::vector<Eigen::Vector3f>& points,
                                               const cloud::KdTree& tree,
                                               const std::optional<Eigen::Vector3d>& viewpoint,
                                               const EstimateOptions& options,
                                               RunContext& context) {
  const size_t n = points.size();
  PointEstimates out;
  out.radius.resize(n);
  out.sigma.resize(n);
  out.normals.resize(n);
  out.outlier.resize(n);
  out.level.resize(n);
  std::vector<uint32_t> graph(n * kGraphDegree);
  const cloud::TreePyramid pyramid(points, tree);
  std::vector<uint8_t> pyramid_level(n, 0);
  std::atomic<size_t> off_surface_count{0};
  std::vector<uint8_t> converged(n, 0);

  // Pass 1 (§2.1): the level iteration, the normal and the noise of every point.
  PRIMESH_RETURN_IF_ERROR(ParallelFor(
      context, n, kGrain,
      [&](size_t begin, size_t end, size_t) {
        // Neighbours in Morton order have similar spacing.
        double guess = 0.0;
        NeighborhoodBuffers buffers;
        for (size_t k = begin; k < end; ++k) {
          const PointResult r = EstimatePoint(pyramid, tree, k, options, guess, buffers);
          pyramid_level[k] = r.pyramid_level;
          guess = options.growth * options.growth * r.initial_radius;
          out.radius[k] = r.radius;
          out.sigma[k] = r.sigma;
          out.normals[k] = r.normal;
          out.level[k] = r.level;
          converged[k] = r.converged;
          if (r.converged && r.off_surface) off_surface_count.fetch_add(1);
          out.outlier[k] = r.converged && !r.off_surface ? 0 : 1;
          std::copy(std::begin(r.edges), std::end(r.edges), graph.begin() + k * kGraphDegree);
        }
      },
      {.stage = "estimate", .from = 0.0, .to = 0.6}));
  out.not_converged = static_cast<size_t>(std::count(out.outlier.begin(), out.outlier.end(), 1));
  out.off_surface = off_surface_count.load();
  out.not_converged -= out.off_surface;

  // Pass 1b: points that did not converge among points that did take their estimates.
  std::vector<uint8_t> adopted(n, 0);
  if (options.adopt_converged_fraction > 0.0) {
    PRIMESH_RETURN_IF_ERROR(ParallelFor(context, n, kGrain, [&](size_t begin, size_t end, size_t) {
      std::vector<Neighbor> hood, within;
      for (size_t k = begin; k < end; ++k) {
        if (converged[k]) continue;
        const std::optional<uint32_t> from =
            AdoptionSource(points, tree, k, out.outlier, out.normals, out.sigma, out.radius,
                           options, hood, within);
        if (!from) continue;
        adopted[k] = 1;
        out.radius[k] = out.radius[*from];
        out.sigma[k] = out.sigma[*from];
        out.normals[k] = out.normals[*from];
        out.level[k] = out.level[*from];
        pyramid_level[k] = pyramid_level[*from];
        size_t e = 0;
        for (const Neighbor& nb : hood) {
          if (nb.index != k && e < kGraphDegree) graph[k * kGraphDegree + e++] = nb.index;
        }
      }
    }));
    // Decided on pass 1's field alone, so the order of the points does not matter.
    for (size_t k = 0; k < n; ++k) {
      if (!adopted[k]) continue;
      out.outlier[k] = 0;
      ++out.adopted_count;
      --out.not_converged;
    }
  }

  // Pass 2: the reciprocity test, judged on the pass-1 field for every point alike.
  if (options.reciprocity_ratio > 0.0) {
    std::vector<uint8_t> pruned(n, 0);
    PRIMESH_RETURN_IF_ERROR(ParallelFor(context, n, kGrain, [&](size_t begin, size_t end, size_t) {
      for (size_t k = begin; k < end; ++k) {
        pruned[k] = !out.outlier[k] &&
                    FailsReciprocity(
                        k, std::span<const uint32_t>(graph).subspan(k * kGraphDegree, kGraphDegree),
                        out.radius, out.outlier, options.reciprocity_ratio);
      }
    }));
    for (size_t k = 0; k < n; ++k) {
      if (pruned[k]) {
        out.outlier[k] = 1;
        out.sigma[k] = 0.0f;
        ++out.pruned_by_reciprocity;
        if (adopted[k]) --out.adopted_count;
      }
    }
  }
  for (size_t k = 0; k < n; ++k) {
    if (out.outlier[k]) out.sigma[k] = 0.0f;
  }

  // Orientation: towards the scanner when it is known, else consistent over the graph.
  NormalOrientation how = options.orientation;
  if (how == NormalOrientation::kAuto) {
    how = viewpoint ? NormalOrientation::kTowardsViewpoint : NormalOrientation::kPropagate;
  }
  if (how == NormalOrientation::kTowardsViewpoint && !viewpoint) {
    return absl::InvalidArgumentError(
        "EstimateOptions.orientation = kTowardsViewpoint, but neither the options nor the cloud "
        "give a viewpoint");
  }
  auto orient = [&] {
    if (how == NormalOrientation::kTowardsViewpoint) {
      internal::OrientTowards(points, *viewpoint, out.normals);
    } else if (how == NormalOrientation::kPropagate) {
      out.oriented_parts =
          internal::OrientByPropagation(points, graph, kGraphDegree, out.outlier, out.normals);
    }
  };

  // Pass 3, the smoothing, beside the orientation: the orientation is serial, reads only the
  // graph, the outlier flags and the normals, and writes only the normals, which the smoothing
  // does not touch, so one thread orients while the others smooth.
  if (options.smoothing_radius_factor > 0.0) {
    std::vector<float> radius, sigma;
    absl::Status smoothing;
    ParallelInvoke(context, orient, [&] {
      smoothing =
          SmoothFields(points, pyramid, pyramid_level, out, options, context, radius, sigma);
    });
    PRIMESH_RETURN_IF_ERROR(smoothing);
    out.radius = std::move(radius);
    out.sigma = std::move(sigma);
  } else {
    orient();
  }
  out.orientation_used = how;
  return out;
}

// Moves every per-point array of `in` (in the order `order`) back to cloud order.
PointEstimates ToCloudOrder(PointEstimates in, const std::vector<uint32_t>& order) {
  PointEstimates out = in;
  for (size_t i = 0; i < order.size(); ++i) {
    const uint32_t k = order[i];
    out.radius[k] = in.radius[i];
    out.sigma[k] = in.sigma[i];
    out.normals[k] = in.normals[i];
    out.outlier[k] = in.outlier[i];
    out.level[k] = in.level[i];
  }
  return out;
}

}  // namespace

absl::StatusOr<PointEstimates> Estimate(const cloud::PointCloud& cloud,
                                        const EstimateOptions& options, RunContext& context) {
  PRIMESH_RETURN_IF_ERROR(options.Validate());
  PRIMESH_RETURN_IF_ERROR(cloud.Validate());
  // Every pass visits each point's neighbourhood; in Morton order those visits hit memory that
  // the previous point just brought into the cache, several times faster than in file order.
  std::vector<uint32_t> order;
  context.arena().execute([&] { order = cloud::MortonOrder(cloud.positions); });
  std::vector<Eigen::Vector3f> points(order.size());
  for (size_t i = 0; i < order.size(); ++i) points[i] = cloud.positions[order[i]];
  const cloud::KdTree tree(points);
  std::optional<Eigen::Vector3d> viewpoint = options.viewpoint;
  if (!viewpoint && cloud.viewpoint) viewpoint = cloud.viewpoint->origin;
  PRIMESH_ASSIGN_OR_RETURN(PointEstimates ordered,
                           EstimateInOrder(points, tree, viewpoint, options, context));
  PRIMESH_RETURN_IF_ERROR(context.Check());
  PointEstimates out = ToCloudOrder(std::move(ordered), order);
  context.ReportProgress("estimate", 1.0);
  return out;
}

}  // namespace primesh::estimate
