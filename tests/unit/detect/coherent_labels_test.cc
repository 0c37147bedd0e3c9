// The coherent final assignment (lib/src/detect/coherent_labels.h) on labels speckled at random
// across a region that two shapes both claim.
#include "coherent_labels.h"

#include <cmath>
#include <random>

#include "gtest/gtest.h"

namespace primesh::detect::internal {
namespace {

constexpr double kSpacing = 0.01;

// A grid of points on the plane z = 0 over [0, 1]², sampling radius 2 spacings, every point
// claimed by shapes 0 and 1.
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

// Where the two shapes cross at 30°, a fifth of the points labelled with the wrong one go back
// to the one their neighbours hold.
TEST(MakeCoherentTest, SpeckleAcrossACreaseGoesToTheMajority) {
  const Patch p = FloorPatch();
  std::vector<int32_t> labels = Speckled(p.points.size(), 0.2);
  ASSERT_GT(ShareOf(labels, 1), 0.15);
  RunContext context({.threads = 2});
  ASSERT_TRUE(MakeCoherent(p.points, FloorAndTilted(30), p.claims, labels, context).ok());
  EXPECT_LT(ShareOf(labels, 1), 0.01);
}

// Nearly tangent shapes (2° apart) over the whole patch: neither is wrong there, and the
// assignment stays as it was.
TEST(MakeCoherentTest, NearlyTangentShapesKeepTheirPoints) {
  const Patch p = FloorPatch();
  const std::vector<int32_t> before = Speckled(p.points.size(), 0.2);
  std::vector<int32_t> labels = before;
  RunContext context({.threads = 2});
  ASSERT_TRUE(MakeCoherent(p.points, FloorAndTilted(2), p.claims, labels, context).ok());
  EXPECT_EQ(labels, before);
}

// Points that one shape alone claims are never relabelled, and the result is the same with one
// thread and with two.
TEST(MakeCoherentTest, UncontestedPointsStayAndThreadsDoNotMatter) {
  Patch p = FloorPatch();
  for (size_t i = 0; i < p.claims.size(); i += 3) p.claims[i] = {0, -1, -1, -1};
  const std::vector<int32_t> before = Speckled(p.points.size(), 0.2);
  std::vector<int32_t> one = before, two = before;
  RunContext single({.threads = 1}), dual({.threads = 2});
  ASSERT_TRUE(MakeCoherent(p.points, FloorAndTilted(30), p.claims, one, single).ok());
  ASSERT_TRUE(MakeCoherent(p.points, FloorAndTilted(30), p.claims, two, dual).ok());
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

}  // namespace
}  // namespace primesh::detect::internal
