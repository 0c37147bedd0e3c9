#include "coherent_labels.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "Eigen/LU"
#include "primesh/cloud/kd_tree.h"
#include "primesh/cloud/tree_pyramid.h"
#include "primesh/core/parallel.h"
#include "primesh/core/status_macros.h"

namespace primesh::detect::internal {
namespace {

// Neighbours vote within this multiple of ε_k: the sampling radius spans the gaps between a
// scanner's lines, where the nearest neighbours would all lie on the point's own line.
constexpr double kVoteRadius = 2.0;
// Votes are counted on the finest level of a cloud::TreePyramid (every point, every 4th, every
// 16th or every 64th, in Morton order: spatially even) that holds at most this many points within
// the radius. Where even every 64th is too dense, the point keeps its nearest shape.
constexpr size_t kMaxVoters = 96;
constexpr size_t kCoarsestStride = 64;
// Below this angle between two claims' normals at a point, the shapes are nearly tangent there.
constexpr double kMinCreaseDegrees = 5.0;
// Nearly tangent shapes whose distances from a point differ by less than this share of its
// tolerance (about σ_k) tie there: the neighbours decide.
constexpr double kTieBand = 1.0 / 3.0;
constexpr int kSweeps = 3;
// A plane's points near a crease lie on one side of it (an edge of the face) unless at least this
// share of those clear of the crease lie on the other (a floor that a wall stands on). Points
// within a tolerance of the crease do not count: noise puts the other face's points there.
constexpr double kTwoSidedShare = 0.2;
// Fewer labelled neighbours clear of a crease than this leave the face's side unknown.
constexpr int kMinSideVoters = 4;

// The line where two planes meet: a point on it and its unit direction; nullopt when parallel.
struct Crease {
  Eigen::Vector3d point, direction;
};
std::optional<Crease> CreaseOf(const Plane& a, const Plane& b) {
  Eigen::Vector3d direction = a.normal.cross(b.normal);
  const double sine = direction.norm();
  if (sine < 1e-9) return std::nullopt;
  direction /= sine;
  // The point of the line nearest to the origin: on both planes and on direction · x = 0.
  Eigen::Matrix3d rows;
  rows << a.normal.transpose(), b.normal.transpose(), direction.transpose();
  return Crease{rows.partialPivLu().solve(Eigen::Vector3d(-a.d, -b.d, 0.0)), direction};
}

// The signed distance of x from the crease within plane a, across it.
double Across(const Plane& a, const Crease& crease, const Eigen::Vector3d& x) {
  return a.normal.cross(crease.direction).dot(x - crease.point);
}

// Of a contested point's options, all planes, the one whose face (not plane) it is nearest to: a
// face ends at its crease with another, and a point that noise moved off one face further than
// its distance to the edge is nearer the other face's plane, but its foot there lies beyond that
// face's edge (Across on the wrong side). Which side of a crease a face lies on is read from its
// labelled neighbours `hood`. Returns the option, or −1 when a side is unknown.
int32_t NearestFace(const WorkingSet& points, const std::vector<Shape>& shapes,
                    const ClaimList& options, uint32_t i, std::span<const cloud::Neighbor> hood,
                    std::span<const int32_t> labels) {
  const Eigen::Vector3d& x = points.position[i];
  const double margin = points.tolerance[i];
  int32_t best = -1;
  double best_squared = std::numeric_limits<double>::infinity();
  for (int32_t a : options) {
    if (a < 0) continue;
    const Plane& face = std::get<Plane>(shapes[a]);
    const double height = face.normal.dot(x) + face.d;
    double squared = height * height;
    for (int32_t b : options) {
      if (b < 0 || b == a) continue;
      const std::optional<Crease> crease = CreaseOf(face, std::get<Plane>(shapes[b]));
      if (!crease) continue;
      int below = 0, above = 0;
      for (const cloud::Neighbor& n : hood) {
        if (labels[n.index] != a) continue;
        const double u = Across(face, *crease, points.position[n.index]);
        below += u < -margin;
        above += u > margin;
      }
      if (below + above < kMinSideVoters) return -1;
      if (std::min(below, above) >= kTwoSidedShare * (below + above)) continue;
      const double u = Across(face, *crease, x);
      const double beyond = above > below ? std::max(0.0, -u) : std::max(0.0, u);
      squared += beyond * beyond;
    }
    if (squared < best_squared) {
      best_squared = squared;
      best = a;
    }
  }
  return best;
}

}  // namespace

absl::Status MakeCoherent(const WorkingSet& points, const std::vector<Shape>& shapes,
                          std::span<const ClaimList> claims, std::vector<int32_t>& labels,
                          RunContext& context) {
  const double crease_cos = std::cos(kMinCreaseDegrees * std::numbers::pi / 180.0);
  // Per contested point, the claims it may go to: its nearest shape, those at a crease with it,
  // and those nearly tangent to it that lie as near within the noise (`tied`).
  std::vector<uint32_t> contested;
  std::vector<ClaimList> options;
  std::vector<uint8_t> tied;
  for (uint32_t i = 0; i < points.size(); ++i) {
    if (claims[i][1] < 0 || labels[i] < 0) continue;
    const Eigen::Vector3d& x = points.position[i];
    const Eigen::Vector3d own = NormalAt(shapes[labels[i]], x);
    const double own_distance = Distance(shapes[labels[i]], x);
    const double tie_band = kTieBand * points.tolerance[i];
    ClaimList choice;  // the nearest shape first
    choice.fill(-1);
    choice[0] = labels[i];
    int count = 1;
    bool tie = false;
    for (int32_t c : claims[i]) {
      // The nearest shape may be a claim past the first kMaxClaims: then all of these are others.
      if (c < 0 || c == labels[i] || count == kMaxClaims) continue;
      if (std::abs(NormalAt(shapes[c], x).dot(own)) < crease_cos) {
        choice[count++] = c;
      } else if (std::abs(Distance(shapes[c], x) - own_distance) < tie_band) {
        choice[count++] = c;
        tie = true;
      }
    }
    if (count == 1) continue;
    contested.push_back(i);
    options.push_back(choice);
    tied.push_back(tie ? 1 : 0);
  }
  if (contested.empty()) return absl::OkStatus();
  std::vector<Eigen::Vector3f> position(points.size());
  for (size_t i = 0; i < points.size(); ++i) position[i] = points.position[i].cast<float>();
  const cloud::KdTree tree(position);
  const cloud::TreePyramid pyramid(position, tree,
                                   std::max<size_t>(1, points.size() / kCoarsestStride));
  // Points among planes only go to their nearest face, once, from the nearest-shape labels; the
  // others, and those whose faces' sides are unknown, to the vote of the sweeps below.
  std::vector<uint8_t> settled(contested.size(), 0);
  {
    std::vector<int32_t> next = labels;
    PRIMESH_RETURN_IF_ERROR(
        ParallelFor(context, contested.size(), 256, [&](size_t begin, size_t end, size_t) {
          std::vector<cloud::Neighbor> hood;
          for (size_t c = begin; c < end; ++c) {
            const uint32_t i = contested[c];
            if (tied[c] || !std::all_of(options[c].begin(), options[c].end(), [&](int32_t o) {
                  return o < 0 || std::holds_alternative<Plane>(shapes[o]);
                })) {
              continue;
            }
            const auto radius = static_cast<float>(kVoteRadius * points.radius[i]);
            if (pyramid.RadiusOnFinestLevel(0, position[i], radius, kMaxVoters, hood) < 0) {
              continue;
            }
            const int32_t face = NearestFace(points, shapes, options[c], i, hood, labels);
            if (face < 0) continue;
            next[i] = face;
            settled[c] = 1;
          }
        }));
    labels = std::move(next);
  }
  for (int sweep = 0; sweep < kSweeps; ++sweep) {
    std::vector<int32_t> next = labels;
    PRIMESH_RETURN_IF_ERROR(
        ParallelFor(context, contested.size(), 256, [&](size_t begin, size_t end, size_t) {
          std::vector<cloud::Neighbor> hood;
          std::vector<uint32_t> votes(shapes.size(), 0);
          for (size_t c = begin; c < end; ++c) {
            if (settled[c]) continue;
            const uint32_t i = contested[c];
            const auto radius = static_cast<float>(kVoteRadius * points.radius[i]);
            if (pyramid.RadiusOnFinestLevel(0, position[i], radius, kMaxVoters, hood) < 0) {
              continue;  // denser than every level bounds: keep the nearest
            }
            for (const cloud::Neighbor& n : hood) {
              if (labels[n.index] >= 0) ++votes[labels[n.index]];
            }
            int32_t best = labels[i];  // a tie keeps it
            for (int32_t o : options[c]) {
              if (o >= 0 && votes[o] > votes[best]) best = o;
            }
            next[i] = best;
            for (const cloud::Neighbor& n : hood) {
              if (labels[n.index] >= 0) votes[labels[n.index]] = 0;
            }
          }
        }));
    labels = std::move(next);
  }
  return absl::OkStatus();
}

}  // namespace primesh::detect::internal
