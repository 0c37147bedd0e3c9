// Internal to detect: the final assignment made spatially coherent. Each point goes to the shape
// it is nearest to among those that claim it, and where two shapes cross at an angle, noise puts
// the points of a band on either side of their intersection at random: a dome fitted over a
// boss's top takes boss points down its side wherever they happen to lie nearer to it, and
// their labels come out speckled, so that each shape's boundary curves wander into the other's
// region and the two meshes overlap. A point that several shapes claim goes instead to the claim
// most of its neighbours hold; among planes, to the face it is nearest to.
#ifndef PRIMESH_DETECT_COHERENT_LABELS_H_
#define PRIMESH_DETECT_COHERENT_LABELS_H_

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "absl/status/status.h"
#include "primesh/core/run_context.h"
#include "primesh/detect/shapes.h"
#include "working_set.h"

namespace primesh::detect::internal {

// The first kMaxClaims shapes that claim a point (Detector::Claims), in shape order; −1 pads.
inline constexpr int kMaxClaims = 4;
using ClaimList = std::array<int32_t, kMaxClaims>;

// Relabels, in place, the working-set points with two or more claims: a point goes to the
// claim that most of its labelled neighbours within kVoteRadius · ε_k hold, when that shape's
// normal at the point is at least kMinCreaseDegrees from its present shape's. Where the claims
// are all planes, a vote over that radius is a coin toss in the band of a few σ along their
// crease: there the point goes, once, to the plane whose face it is nearest to, a face ending at
// a crease on the side that its labelled neighbours leave empty. On a box of 4 000 points a face
// at 2 % noise with 10 % outliers, the vote gave 370 points per face to a neighbour, the nearest
// plane 300 (80 of them moved outwards off their face), the nearest face 220 (4 outwards).
// Where two shapes are nearly tangent over a wide zone (a ceiling that a scanner's range bias
// splits into a plane and a flat cone) neither is wrong, and a vote would move whole regions:
// those points keep their nearest shape, except where the two distances differ by less than the
// noise (kTieBand). There the nearest shape alternates from one scan line to the next, and both
// regions' outlines would take in the whole zone and their meshes overlap: the neighbours decide
// (on room_scan1 this takes the mesh's self-intersections from 57 to 23). A few Jacobi sweeps
// (every point from the previous labels), so the result does not depend on the thread count.
// `labels` indexes `shapes`; −1 = none.
absl::Status MakeCoherent(const WorkingSet& points, const std::vector<Shape>& shapes,
                          std::span<const ClaimList> claims, std::vector<int32_t>& labels,
                          RunContext& context);

}  // namespace primesh::detect::internal

#endif  // PRIMESH_DETECT_COHERENT_LABELS_H_
