#include "coherent_labels.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "primesh/cloud/kd_tree.h"
#include "primesh/core/parallel.h"
#include "primesh/core/status_macros.h"

namespace primesh::detect::internal {
namespace {

// Neighbours vote within this multiple of ε_k: the sampling radius spans the gaps between a
// scanner's lines, where the nearest neighbours would all lie on the point's own line.
constexpr double kVoteRadius = 2.0;
// Votes are counted on the finest of the strided subsets (every point, every 4th, every 16th, …
// in Morton order: spatially even) that holds at most this many points within the radius.
constexpr size_t kMaxVoters = 96;
constexpr int kStrideLevels = 4;
constexpr size_t kStrideFactor = 4;
// Below this angle between two claims' normals at a point, the shapes are nearly tangent there.
constexpr double kMinCreaseDegrees = 5.0;
constexpr int kSweeps = 3;

struct Level {
  size_t stride;
  std::vector<Eigen::Vector3f> position;
  std::unique_ptr<cloud::KdTree> tree;
};

}  // namespace

absl::Status MakeCoherent(const WorkingSet& points, const std::vector<Shape>& shapes,
                          std::span<const Claims> claims, std::vector<int32_t>& labels,
                          RunContext& context) {
  const double crease_cos = std::cos(kMinCreaseDegrees * std::numbers::pi / 180.0);
  // Per contested point, the claims it may go to: its nearest shape and those at a crease with it.
  std::vector<uint32_t> contested;
  std::vector<Claims> options;
  for (uint32_t i = 0; i < points.size(); ++i) {
    if (claims[i][1] < 0 || labels[i] < 0) continue;
    const Eigen::Vector3d& x = points.position[i];
    const Eigen::Vector3d own = NormalAt(shapes[labels[i]], x);
    Claims choice;  // the nearest shape first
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
  std::vector<Level> levels;
  for (size_t stride = 1; levels.size() < kStrideLevels && stride < points.size();
       stride *= kStrideFactor) {
    Level& level = levels.emplace_back();
    level.stride = stride;
    for (size_t i = 0; i < points.size(); i += stride) {
      level.position.push_back(points.position[i].cast<float>());
    }
    level.tree = std::make_unique<cloud::KdTree>(level.position);
  }
  for (int sweep = 0; sweep < kSweeps; ++sweep) {
    std::vector<int32_t> next = labels;
    PRIMESH_RETURN_IF_ERROR(
        ParallelFor(context, contested.size(), 256, [&](size_t begin, size_t end, size_t) {
          std::vector<cloud::Neighbor> hood;
          std::vector<uint32_t> votes(shapes.size(), 0);
          for (size_t c = begin; c < end; ++c) {
            const uint32_t i = contested[c];
            const Eigen::Vector3f x = points.position[i].cast<float>();
            const auto radius = static_cast<float>(kVoteRadius * points.radius[i]);
            const Level* level = nullptr;
            for (const Level& l : levels) {
              if (l.tree->RadiusAtMost(x, radius, kMaxVoters, hood)) {
                level = &l;
                break;
              }
            }
            if (level == nullptr) continue;  // denser than every level bounds: keep the nearest
            for (const cloud::Neighbor& n : hood) {
              const int32_t l = labels[n.index * level->stride];
              if (l >= 0) ++votes[l];
            }
            int32_t best = labels[i];  // a tie keeps it
            for (int32_t o : options[c]) {
              if (o >= 0 && votes[o] > votes[best]) best = o;
            }
            next[i] = best;
            for (const cloud::Neighbor& n : hood) {
              const int32_t l = labels[n.index * level->stride];
              if (l >= 0) votes[l] = 0;
            }
          }
        }));
    labels = std::move(next);
  }
  return absl::OkStatus();
}

}  // namespace primesh::detect::internal
