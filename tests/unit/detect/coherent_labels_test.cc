// The coherent final assignment (lib/src/detect/coherent_labels.h) on labels speckled at random
// across a region that two shapes both claim.
#include "coherent_labels.h"

#include <array>
#include <cmath>
#include <random>

#include "gtest/gtest.h"

namespace primesh::detect::internal {
namespace {

constexpr double kSpacing = 0.01;

// A grid of points on the plane z = 0 over [0, 1]², sampling radius 2 spacings and tolerance 1,
// every point claimed by shapes 0 and 1.
struct Patch {
  WorkingSet points;
  std::vector<ClaimList> claims;
};

Patch FloorPatch() {
  Patch p;
  for (double x = 0; x < 1.0; x += kSpacing) {
    for (double y = 0; y < 1.0; y += kSpacing) {
      p.points.position.emplace_back(x, y, 0.0);
      p.points.normal.push_back(Eigen::Vector3d::UnitZ());
      p.points.radius.push_back(static_cast<float>(2.0 * kSpacing));
      p.points.tolerance.push_back(static_cast<float>(kSpacing));
      p.claims.push_back({0, 1, -1, -1});
    }
  }
  return p;
}

// Shape 0 is the floor, shape 1 a plane through the y axis tilted by `degrees` from it.
std::vector<Shape> FloorAndTilted(double degrees) {
  const double a = degrees * M_PI / 180.0;
  return {Plane{Eigen::Vector3d::UnitZ(), 0.0}, Plane{{-std::sin(a), 0.0, std::cos(a)}, 0.0}};
}

// Shape 0 is the floor, shape 1 a cylinder along y that crosses it at a right angle along the
// y axis: points claimed by a curved shape go to the vote.
std::vector<Shape> FloorAndCylinder() {
  return {Plane{Eigen::Vector3d::UnitZ(), 0.0},
          Cylinder{{-1.0, 0.0, 0.0}, Eigen::Vector3d::UnitY(), 1.0}};
}

// Labels 0, a fraction `flipped` of them set to 1 at random.
std::vector<int32_t> Speckled(size_t n, double flipped) {
  std::mt19937_64 rng(11);
  std::bernoulli_distribution flip(flipped);
  std::vector<int32_t> labels(n);
  for (int32_t& l : labels) l = flip(rng) ? 1 : 0;
  return labels;
}

double ShareOf(const std::vector<int32_t>& labels, int32_t shape) {
  return static_cast<double>(std::count(labels.begin(), labels.end(), shape)) /
         static_cast<double>(labels.size());
}

// Where the two shapes cross, a fifth of the points labelled with the wrong one go back to the
// one their neighbours hold: by the vote for a curved shape, by the faces for a plane at 30°.
TEST(MakeCoherentTest, SpeckleAcrossACreaseGoesToTheMajority) {
  const Patch p = FloorPatch();
  for (const std::vector<Shape>& shapes : {FloorAndCylinder(), FloorAndTilted(30)}) {
    std::vector<int32_t> labels = Speckled(p.points.size(), 0.2);
    ASSERT_GT(ShareOf(labels, 1), 0.15);
    RunContext context({.threads = 2});
    ASSERT_TRUE(MakeCoherent(p.points, shapes, p.claims, labels, context).ok());
    EXPECT_LT(ShareOf(labels, 1), 0.01) << ShapeTypeName(TypeOf(shapes[1]));
  }
}

// Nearly tangent shapes (2° apart, crossing along the y axis): where their distances differ by
// more than the noise (a third of the tolerance), neither is wrong and a vote would move whole
// regions, so the points stay; nearer the crossing the distances tie, and the neighbours decide.
TEST(MakeCoherentTest, NearlyTangentShapesTieOnlyWithinTheNoise) {
  const Patch p = FloorPatch();
  const std::vector<int32_t> before = Speckled(p.points.size(), 0.2);
  std::vector<int32_t> labels = before;
  RunContext context({.threads = 2});
  ASSERT_TRUE(MakeCoherent(p.points, FloorAndTilted(2), p.claims, labels, context).ok());
  const double tie_x =
      kSpacing / 3 / std::sin(2 * M_PI / 180);  // the distances differ by sin 2° · x
  size_t tied = 0, tilted = 0;
  for (size_t i = 0; i < labels.size(); ++i) {
    const double x = p.points.position[i].x();
    if (x > 1.05 * tie_x) {
      EXPECT_EQ(labels[i], before[i]) << i;
    } else if (x < 0.9 * tie_x) {
      ++tied;
      tilted += labels[i] == 1;
    }
  }
  ASSERT_GT(tied, 500u);
  EXPECT_LT(tilted, tied / 100);
}

// Points that one shape alone claims are never relabelled, and the result is the same with one
// thread and with two.
TEST(MakeCoherentTest, UncontestedPointsStayAndThreadsDoNotMatter) {
  Patch p = FloorPatch();
  for (size_t i = 0; i < p.claims.size(); i += 3) p.claims[i] = {0, -1, -1, -1};
  const std::vector<int32_t> before = Speckled(p.points.size(), 0.2);
  std::vector<int32_t> one = before, two = before;
  RunContext single({.threads = 1}), dual({.threads = 2});
  ASSERT_TRUE(MakeCoherent(p.points, FloorAndCylinder(), p.claims, one, single).ok());
  ASSERT_TRUE(MakeCoherent(p.points, FloorAndCylinder(), p.claims, two, dual).ok());
  EXPECT_EQ(one, two);
  for (size_t i = 0; i < p.claims.size(); i += 3) EXPECT_EQ(one[i], before[i]) << i;
  EXPECT_LT(ShareOf(one, 1), 0.1);
}

// A point's nearest shape may be a claim past the first kMaxClaims (here the floor, with four
// tilted planes listed before it): its choices are then itself and at most three others, and
// where its neighbours hold it, it stays.
TEST(MakeCoherentTest, NearestShapePastTheListedClaimsStays) {
  Patch p = FloorPatch();
  for (ClaimList& c : p.claims) c = {1, 2, 3, 4};
  std::vector<Shape> shapes = FloorAndTilted(30);
  for (double degrees : {40.0, 50.0, 60.0}) shapes.push_back(FloorAndTilted(degrees)[1]);
  std::vector<int32_t> labels(p.points.size(), 0);
  RunContext context({.threads = 2});
  ASSERT_TRUE(MakeCoherent(p.points, shapes, p.claims, labels, context).ok());
  EXPECT_EQ(ShareOf(labels, 0), 1.0);
}

// Two faces that meet along the y axis, y in [0, 1]: face f is the points s·across[f] + y·ŷ for
// s in [from[f], 1] on a grid of kSpacing (off the crease), moved by Gaussian noise of σ = kSpacing
// along its normal. Each point holds its nearest plane, and both planes claim it where both are
// within its tolerance of 3σ.
struct TwoFaces {
  Patch patch;
  std::vector<Shape> planes;
  std::vector<int32_t> truth, nearest;
  std::vector<double> offset;  // the noise along the true face's normal
};

TwoFaces MakeTwoFaces(const std::array<Eigen::Vector3d, 2>& normal,
                      const std::array<Eigen::Vector3d, 2>& across,
                      const std::array<double, 2>& from) {
  TwoFaces t;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, kSpacing);
  for (int f = 0; f < 2; ++f) t.planes.push_back(Plane{normal[f], 0.0});
  for (int f = 0; f < 2; ++f) {
    for (double s = from[f] + kSpacing / 2; s < 1.0; s += kSpacing) {
      for (double y = 0; y <= 1.0; y += kSpacing) {
        const double e = noise(rng);
        const Eigen::Vector3d x = s * across[f] + y * Eigen::Vector3d::UnitY() + e * normal[f];
        t.patch.points.position.push_back(x);
        t.patch.points.normal.push_back(normal[f]);
        t.patch.points.radius.push_back(static_cast<float>(5.0 * kSpacing));
        t.patch.points.tolerance.push_back(static_cast<float>(3.0 * kSpacing));
        const double h0 = std::abs(normal[0].dot(x)), h1 = std::abs(normal[1].dot(x));
        t.nearest.push_back(h0 <= h1 ? 0 : 1);
        t.patch.claims.push_back({t.nearest.back(), -1, -1, -1});
        if (std::max(h0, h1) < 3.0 * kSpacing) t.patch.claims.back()[1] = 1 - t.nearest.back();
        t.truth.push_back(f);
        t.offset.push_back(e);
      }
    }
  }
  return t;
}

// The points labelled with the face they do not come from, those moved outwards (offset > 0)
// and inwards.
std::pair<size_t, size_t> Wrong(const TwoFaces& t, const std::vector<int32_t>& labels) {
  size_t outwards = 0, inwards = 0;
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] == t.truth[i]) continue;
    (t.offset[i] > 0 ? outwards : inwards) += 1;
  }
  return {outwards, inwards};
}

// A box's edge: the top z = 0 over x ≤ 0 and the side x = 0 over z ≤ 0, normals outwards. A
// point that noise moved outwards off one face by more than its distance to the edge is nearer
// the other's plane, but its foot there lies beyond that face: it goes back to its own. Moved
// inwards, it is nearer the other face too, and there the nearest face is the likelier one.
TEST(MakeCoherentTest, AtABoxEdgeAPointGoesToTheFaceItsFootLiesOn) {
  const TwoFaces t = MakeTwoFaces({Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX()},
                                  {-Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitZ()}, {0, 0});
  const auto [outwards, inwards] = Wrong(t, t.nearest);
  ASSERT_GT(outwards, 40u);
  std::vector<int32_t> one = t.nearest, two = t.nearest;
  RunContext single({.threads = 1}), dual({.threads = 2});
  ASSERT_TRUE(MakeCoherent(t.patch.points, t.planes, t.patch.claims, one, single).ok());
  ASSERT_TRUE(MakeCoherent(t.patch.points, t.planes, t.patch.claims, two, dual).ok());
  EXPECT_EQ(one, two);
  const auto [outwards_after, inwards_after] = Wrong(t, one);
  EXPECT_LE(outwards_after, outwards / 10) << outwards;
  EXPECT_LE(inwards_after, inwards) << "the nearest face is the likelier one";
}

// A wall x = 0 over z ≥ 0 standing on a floor z = 0 that runs on under it, x in [−1, 1]. Floor
// points that noise moved below the floor are nearer the wall's plane near its foot, but their
// foot on it lies below the wall; the floor's points on both sides keep it as their face.
TEST(MakeCoherentTest, AFloorAWallStandsOnKeepsItsPointsOnBothSides) {
  const TwoFaces t = MakeTwoFaces({Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX()},
                                  {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ()}, {-1, 0});
  size_t below = 0;
  for (size_t i = 0; i < t.truth.size(); ++i) {
    below += t.truth[i] == 0 && t.offset[i] < 0 && t.nearest[i] == 1;
  }
  ASSERT_GT(below, 20u);
  const auto [outwards, inwards] = Wrong(t, t.nearest);
  std::vector<int32_t> labels = t.nearest;
  RunContext context({.threads = 2});
  ASSERT_TRUE(MakeCoherent(t.patch.points, t.planes, t.patch.claims, labels, context).ok());
  size_t below_after = 0;
  for (size_t i = 0; i < t.truth.size(); ++i) {
    below_after += t.truth[i] == 0 && t.offset[i] < 0 && labels[i] == 1;
  }
  EXPECT_LE(below_after, below / 10) << below;
  const auto [outwards_after, inwards_after] = Wrong(t, labels);
  EXPECT_LE(outwards_after + inwards_after, outwards + inwards - below + below_after);
}

}  // namespace
}  // namespace primesh::detect::internal
