#include "coherent_labels.h"

#include <algorithm>
#include <cmath>
#include <numbers>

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
constexpr int kSweeps = 3;

}  // namespace

absl::Status MakeCoherent(const WorkingSet& points, const std::vector<Shape>& shapes,
                          std::span<const ClaimList> claims, std::vector<int32_t>& labels,
                          RunContext& context) {
  const double crease_cos = std::cos(kMinCreaseDegrees * std::numbers::pi / 180.0);
  // Per contested point, the claims it may go to: its nearest shape and those at a crease with it.
  std::vector<uint32_t> contested;
  std::vector<ClaimList> options;
  for (uint32_t i = 0; i < points.size(); ++i) {
    if (claims[i][1] < 0 || labels[i] < 0) continue;
    const Eigen::Vector3d& x = points.position[i];
    const Eigen::Vector3d own = NormalAt(shapes[labels[i]], x);
    ClaimList choice;  // the nearest shape first
    choice.fill(-1);
    choice[0] = labels[i];
    int count = 1;
    for (int32_t c : claims[i]) {
      // The nearest shape may be a claim past the first kMaxClaims: then all of these are others.
      if (c < 0 || c == labels[i] || count == kMaxClaims) continue;
      if (std::abs(NormalAt(shapes[c], x).dot(own)) < crease_cos) choice[count++] = c;
    }
    if (count == 1) continue;
    contested.push_back(i);
    options.push_back(choice);
  }
  if (contested.empty()) return absl::OkStatus();
  std::vector<Eigen::Vector3f> position(points.size());
  for (size_t i = 0; i < points.size(); ++i) position[i] = points.position[i].cast<float>();
  const cloud::KdTree tree(position);
  const cloud::TreePyramid pyramid(position, tree,
                                   std::max<size_t>(1, points.size() / kCoarsestStride));
  for (int sweep = 0; sweep < kSweeps; ++sweep) {
    std::vector<int32_t> next = labels;
    PRIMESH_RETURN_IF_ERROR(
        ParallelFor(context, contested.size(), 256, [&](size_t begin, size_t end, size_t) {
          std::vector<cloud::Neighbor> hood;
          std::vector<uint32_t> votes(shapes.size(), 0);
          for (size_t c = begin; c < end; ++c) {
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
