// §2.5 against generated ground truth (the true detection, see tests/unit/boundary/true_scenes.h).
#include "primesh/mesh/mesh.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>

#include "gtest/gtest.h"
#include "lib/src/mesh/repair.h"
#include "lib/src/mesh/untangle.h"
#include "tests/unit/boundary/true_scenes.h"

namespace primesh::mesh {
namespace {

using boundary_test::Truth;

MeshResult Mesh(const Truth& t, const std::optional<cloud::Viewpoint>& viewpoint = std::nullopt) {
  RunContext context({.threads = 2});
  absl::StatusOr<boundary::BoundaryCurves> loops = boundary::FindBoundaries(
      t.cloud.cloud, t.estimates, t.detection, boundary::BoundaryOptions{}, context);
  EXPECT_TRUE(loops.ok()) << loops.status();
  absl::StatusOr<optimize::OptimizedCurves> curves = optimize::OptimizeBoundaries(
      t.cloud.cloud, t.estimates, t.detection, *loops, optimize::OptimizeOptions{}, context);
  EXPECT_TRUE(curves.ok()) << curves.status();
  const auto start = std::chrono::steady_clock::now();
  absl::StatusOr<MeshResult> m = BuildMesh(t.detection, *curves, MeshOptions{}, viewpoint, context);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE(m.ok()) << m.status();
  if (!m.ok()) return {};
  std::printf("mesh: %zu vertices, %zu triangles, %zu regions, %zu skipped, %.3f s\n",
              m->mesh.vertices.size(), m->mesh.faces.size(), m->regions, m->skipped_regions,
              seconds);
  for (const std::string& w : m->warnings) std::printf("  warning: %s\n", w.c_str());
  const MeshChecks& c = m->checks;
  std::printf(
      "  boundary %zu, cracks %zu, non-manifold edges %zu vertices %zu, degenerate %zu, "
      "self-intersections %zu, inconsistent %zu, components %zu\n",
      c.boundary_edges, c.crack_edges, c.non_manifold_edges, c.non_manifold_vertices,
      c.degenerate_faces, c.self_intersections, c.inconsistent_edges, c.components);
  return *m;
}

double SignedVolume(const TriangleMesh& m) {
  double v = 0;
  for (const auto& f : m.faces) {
    v += m.vertices[f[0]].dot(m.vertices[f[1]].cross(m.vertices[f[2]])) / 6.0;
  }
  return v;
}

// Distance from p to the surface of the unit box.
double BoxDistance(const Eigen::Vector3d& p) {
  const Eigen::Vector3d q =
      (p - Eigen::Vector3d::Constant(0.5)).cwiseAbs() - Eigen::Vector3d::Constant(0.5);
  const double outside = q.cwiseMax(0.0).norm();
  return outside > 0 ? outside : -q.maxCoeff();
}

class BoxTest : public ::testing::TestWithParam<double> {};

TEST_P(BoxTest, ClosedWatertightManifoldAndOutward) {
  const double noise = GetParam();
  std::vector<detect::Shape> shapes;
  testing::LabeledCloud box = boundary_test::UnitBox(3, &shapes);
  const Truth t = boundary_test::Prepare(std::move(box), shapes, noise, 4);
  const MeshResult m = Mesh(t);
  const MeshChecks& c = m.checks;
  EXPECT_EQ(m.regions, 6u);
  EXPECT_EQ(m.skipped_regions, 0u);
  EXPECT_TRUE(c.closed) << c.boundary_edges << " boundary edges";
  EXPECT_TRUE(c.edge_manifold) << c.non_manifold_edges;
  EXPECT_TRUE(c.vertex_manifold) << c.non_manifold_vertices;
  EXPECT_TRUE(c.consistently_oriented) << c.inconsistent_edges;
  EXPECT_EQ(c.self_intersections, 0u);
  EXPECT_EQ(c.degenerate_faces, 0u);
  EXPECT_TRUE(c.watertight);
  EXPECT_EQ(c.components, 1u);
  EXPECT_GT(SignedVolume(m.mesh), 0.9) << "outward, and about the unit volume";
  EXPECT_LT(SignedVolume(m.mesh), 1.1);
  const double sigma = noise * std::sqrt(3.0);
  double worst = 0;
  for (const Eigen::Vector3d& v : m.mesh.vertices)
    worst = std::max(worst, std::abs(BoxDistance(v)));
  EXPECT_LT(worst, 3.0 * sigma) << "every vertex near the true box";
  // Every face's primitive is the face of the box it lies on.
  for (size_t f = 0; f < m.mesh.faces.size(); ++f) {
    const Eigen::Vector3d centre =
        (m.mesh.vertices[m.mesh.faces[f][0]] + m.mesh.vertices[m.mesh.faces[f][1]] +
         m.mesh.vertices[m.mesh.faces[f][2]]) /
        3.0;
    EXPECT_LT(detect::Distance(shapes[m.mesh.face_primitive[f]], centre), 3.0 * sigma);
  }
}

// Passes since §2.4 merges each pair of matching intersection runs into one sequence held by both
// sides of the edge (before, about 40 edges stayed open along the box's edges).
INSTANTIATE_TEST_SUITE_P(Noise, BoxTest, ::testing::Values(0.005, 0.02));

TEST(MeshTest, CylinderOnAPlaneHasNoCracksAtItsFoot) {
  const Truth t = boundary_test::Prepare(
      boundary_test::CylinderOnPlane(11),
      {detect::Plane{{0, 0, 1}, 0}, detect::Cylinder{{0, 0, 0}, {0, 0, 1}, 0.3}}, 0.003, 12);
  cloud::Viewpoint eye;
  eye.origin = Eigen::Vector3d(2, 1, 3);
  const MeshResult m = Mesh(t, eye);
  const MeshChecks& c = m.checks;
  EXPECT_GE(m.regions, 2u);
  EXPECT_EQ(c.crack_edges, 0u);
  EXPECT_TRUE(c.edge_manifold);
  EXPECT_TRUE(c.consistently_oriented);
  EXPECT_EQ(c.self_intersections, 0u);
  // Every edge on the foot (both ends within the chordal tolerance of the foot circle) is used
  // by one plane face and one cylinder face.
  std::map<std::pair<int, int>, std::vector<int>> edges;
  for (size_t f = 0; f < m.mesh.faces.size(); ++f) {
    for (int i = 0; i < 3; ++i) {
      const int a = m.mesh.faces[f][i], b = m.mesh.faces[f][(i + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}].push_back(m.mesh.face_primitive[f]);
    }
  }
  auto on_foot = [&](int v) {
    const Eigen::Vector3d& p = m.mesh.vertices[v];
    return std::abs(p.z()) < 1e-6 && std::abs(p.head<2>().norm() - 0.3) < 0.01;
  };
  size_t foot = 0;
  for (const auto& [e, prims] : edges) {
    if (!on_foot(e.first) || !on_foot(e.second)) continue;
    ++foot;
    std::vector<int> sorted = prims;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(sorted, (std::vector<int>{0, 1})) << "edge " << e.first << "-" << e.second;
  }
  EXPECT_GT(foot, 20u);
  // The cylinder's vertices are on it.
  for (size_t f = 0; f < m.mesh.faces.size(); ++f) {
    if (m.mesh.face_primitive[f] != 1) continue;
    for (int v : m.mesh.faces[f]) {
      EXPECT_LT(std::abs(m.mesh.vertices[v].head<2>().norm() - 0.3), 0.02);
    }
  }
}

// A window pane recessed behind a wall's opening, its reveals unseen: the opening's loop and the
// pane's are free boundaries (the planes are parallel and share no edge), so their open edges
// are not cracks (before: 4 crack edges and a non-manifold vertex, the two loops labelled as
// lying on each other and pulled halfway between the planes), and both regions stay flat on
// their planes.
TEST(MeshTest, PaneRecessedBehindAnOpeningIsNoNeighbour) {
  constexpr double kDepth = 0.02;
  const Truth t = boundary_test::Prepare(
      boundary_test::WallWithRecessedPane(kDepth, 21),
      {detect::Plane{{0, 0, 1}, 0}, detect::Plane{{0, 0, 1}, kDepth}}, 0.0, 22);
  const MeshResult m = Mesh(t);
  const MeshChecks& c = m.checks;
  EXPECT_EQ(m.regions, 2u);
  EXPECT_GT(c.boundary_edges, 0u);
  EXPECT_EQ(c.crack_edges, 0u);
  EXPECT_TRUE(c.edge_manifold) << c.non_manifold_edges;
  EXPECT_TRUE(c.vertex_manifold) << c.non_manifold_vertices;
  EXPECT_EQ(c.self_intersections, 0u);
  for (size_t f = 0; f < m.mesh.faces.size(); ++f) {
    const double z = m.mesh.face_primitive[f] == 0 ? 0.0 : -kDepth;
    for (int v : m.mesh.faces[f]) EXPECT_NEAR(m.mesh.vertices[v].z(), z, 0.1 * kDepth);
  }
}

// One region, meshed into one clean piece: manifold, oriented, no degenerate or crossing
// triangles.
void ExpectOneCleanRegion(const MeshResult& m) {
  EXPECT_EQ(m.regions, 1u);
  EXPECT_EQ(m.skipped_regions, 0u);
  EXPECT_GT(m.mesh.faces.size(), 50u);
  const MeshChecks& c = m.checks;
  EXPECT_TRUE(c.edge_manifold);
  EXPECT_TRUE(c.vertex_manifold);
  EXPECT_TRUE(c.consistently_oriented);
  EXPECT_EQ(c.self_intersections, 0u);
  EXPECT_EQ(c.degenerate_faces, 0u);
  EXPECT_EQ(c.components, 1u);
}

// The points of `full` that `keep` keeps, all labelled 0.
template <class Keep>
testing::LabeledCloud PartOf(const testing::LabeledCloud& full, Keep keep) {
  testing::LabeledCloud part;
  for (size_t k = 0; k < full.size(); ++k) {
    if (!keep(full.cloud.positions[k].cast<double>())) continue;
    part.cloud.positions.push_back(full.cloud.positions[k]);
    part.true_normals.push_back(full.true_normals[k]);
    part.true_sigma.push_back(full.true_sigma[k]);
    part.label.push_back(0);
    part.is_outlier.push_back(0);
  }
  return part;
}

// The tube angle ψ of p on the torus round the z axis through the origin, in (−π, π]: 0
// outward, π/2 up.
double TubeAngle(const Eigen::Vector3d& p, double major) {
  return std::atan2(p.z(), p.head<2>().norm() - major);
}

// A torus region about the origin and the z axis, meshed: one clean piece on its surface, its
// vertices within 0.01 and its triangles' centroids within the chordal tolerance (0.02), its area
// between `area_floor` × `area` (the bands the loops leave) and 1.02 × `area`. Returns the
// triangles' centroids.
std::vector<Eigen::Vector3d> ExpectTorusRegion(testing::LabeledCloud part, double major,
                                               double minor, double area, double area_floor,
                                               uint64_t seed) {
  const Truth t = boundary_test::Prepare(
      std::move(part), {detect::Torus{{0, 0, 0}, {0, 0, 1}, major, minor}}, 0.002, seed);
  const MeshResult m = Mesh(t);
  ExpectOneCleanRegion(m);
  auto torus_distance = [&](const Eigen::Vector3d& p) {
    return std::abs(std::hypot(p.head<2>().norm() - major, p.z()) - minor);
  };
  double worst_vertex = 0.0, worst_centroid = 0.0, total = 0.0;
  std::vector<Eigen::Vector3d> centroids;
  for (const auto& f : m.mesh.faces) {
    const Eigen::Vector3d& a = m.mesh.vertices[f[0]];
    const Eigen::Vector3d& b = m.mesh.vertices[f[1]];
    const Eigen::Vector3d& d = m.mesh.vertices[f[2]];
    for (const Eigen::Vector3d* v : {&a, &b, &d})
      worst_vertex = std::max(worst_vertex, torus_distance(*v));
    centroids.push_back((a + b + d) / 3.0);
    worst_centroid = std::max(worst_centroid, torus_distance(centroids.back()));
    total += 0.5 * (b - a).cross(d - a).norm();
  }
  EXPECT_LT(worst_vertex, 0.01);
  EXPECT_LT(worst_centroid, 0.02);
  EXPECT_GT(total, area_floor * area);
  EXPECT_LT(total, 1.02 * area);
  return centroids;
}

// A quarter elbow: the torus of major radius 0.9 and minor 0.3 between the angles 0 and π/2
// about its axis, a band with two loops round the tube. Its area is π² R r (a quarter of
// 4π² R r).
TEST(MeshTest, ElbowTorusBandIsMeshedOnItsSurface) {
  const double major = 0.9, minor = 0.3;
  const testing::LabeledCloud elbow =
      PartOf(testing::SampleTorus({0, 0, 0}, {0, 0, 1}, major, minor, 40000, 5),
             [](const Eigen::Vector3d& p) {
               const double theta = std::atan2(p.y(), p.x());
               return theta >= 0.0 && theta <= M_PI / 2;
             });
  ExpectTorusRegion(elbow, major, minor, M_PI * M_PI * major * minor, 0.8, 6);
}

// A fillet: the inner lower quarter of the torus's tube (ψ from π to 3π/2, where a boss of radius
// R − r meets a plate at height −r) all the way round its axis, a band with two loops round the
// axis. Its area is 2π r ∫ (R + r cos ψ) dψ = 2π r (R π/2 − r).
TEST(MeshTest, FilletTorusBandRoundItsAxisIsMeshedOnItsSurface) {
  const double major = 0.9, minor = 0.3;
  const testing::LabeledCloud fillet =
      PartOf(testing::SampleTorus({0, 0, 0}, {0, 0, 1}, major, minor, 60000, 7),
             [&](const Eigen::Vector3d& p) { return TubeAngle(p, major) <= -M_PI / 2; });
  const double area = 2 * M_PI * minor * (major * M_PI / 2 - minor);
  for (const Eigen::Vector3d& g : ExpectTorusRegion(fillet, major, minor, area, 0.8, 8)) {
    // On the fillet's quarter of the tube: inside the tube circle and below its plane.
    EXPECT_LT(g.head<2>().norm(), major + 0.05 * minor);
    EXPECT_LT(g.z(), 0.05 * minor);
  }
}

// A dome: the part of a spindle torus (minor radius above the major) above its equator, closing
// over the point where the tube meets the axis (tube angle `pole`), a cap with one loop round the
// axis. Its area is 2π r ∫ (R + r cos ψ) dψ over [0, pole].
TEST(MeshTest, SpindleTorusCapIsClosedOverItsPole) {
  const double major = 0.3, minor = 0.6;
  const double pole = std::atan2(std::sqrt(minor * minor - major * major), -major);
  const testing::LabeledCloud dome =
      PartOf(testing::SampleTorus({0, 0, 0}, {0, 0, 1}, major, minor, 60000, 9),
             [&](const Eigen::Vector3d& p) {
               const double psi = TubeAngle(p, major);
               return psi >= 0.0 && psi < pole;
             });
  const double area = 2 * M_PI * minor * (major * pole + minor * std::sin(pole));
  for (const Eigen::Vector3d& g : ExpectTorusRegion(dome, major, minor, area, 0.85, 10)) {
    EXPECT_GT(g.z(), -0.05 * minor);  // above the equator
  }
}

// A cone's tip, closed over its apex: a sharp one in its development (a sector), a flat one in
// polar coordinates about the apex.
class ConeTipTest : public ::testing::TestWithParam<double /*half-angle, degrees*/> {};

TEST_P(ConeTipTest, IsClosedOverItsApex) {
  const double alpha = GetParam() * M_PI / 180.0;
  const Eigen::Vector3d apex(0, 0, 1), axis(0, 0, -1);
  const double slant = 1.0;  // the generators' length from the apex
  const Truth t =
      boundary_test::Prepare(testing::SampleCone(apex, axis, alpha, 0.0, slant, 30000, 11),
                             {detect::Cone{apex, axis, alpha}}, 0.002, 12);
  const MeshResult m = Mesh(t);
  ExpectOneCleanRegion(m);
  // On the cone, its apex a vertex; open only along the base.
  auto cone_distance = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p - apex;
    const double h = q.dot(axis), r = (q - h * axis).norm();
    return std::abs(r * std::cos(alpha) - h * std::sin(alpha));
  };
  double worst_vertex = 0.0, nearest_apex = 1.0, area = 0.0, lowest_open = 1.0;
  for (const Eigen::Vector3d& v : m.mesh.vertices) {
    worst_vertex = std::max(worst_vertex, cone_distance(v));
    nearest_apex = std::min(nearest_apex, (v - apex).norm());
  }
  std::map<std::pair<int, int>, int> edges;
  for (const auto& f : m.mesh.faces) {
    const Eigen::Vector3d& a = m.mesh.vertices[f[0]];
    area += 0.5 * (m.mesh.vertices[f[1]] - a).cross(m.mesh.vertices[f[2]] - a).norm();
    for (int e = 0; e < 3; ++e) {
      ++edges[std::minmax(f[e], f[(e + 1) % 3])];
    }
  }
  for (const auto& [e, n] : edges) {
    if (n != 1) continue;
    for (int v : {e.first, e.second}) {
      lowest_open = std::min(lowest_open, (m.mesh.vertices[v] - apex).norm());
    }
  }
  EXPECT_LT(worst_vertex, 0.01);
  EXPECT_LT(nearest_apex, 1e-9);
  EXPECT_GT(lowest_open, 0.8 * slant);
  // π r L of the whole cone (r = L sin α), less the band the loop leaves at its base.
  const double lateral = M_PI * slant * slant * std::sin(alpha);
  EXPECT_GT(area, 0.85 * lateral);
  EXPECT_LT(area, 1.02 * lateral);
}

INSTANTIATE_TEST_SUITE_P(SharpAndFlat, ConeTipTest, ::testing::Values(20.0, 70.0));

// Two unit squares meeting at a right angle along the y axis: the floor z = 0 (x ≥ 0) and the
// wall x = 0 (z ≥ 0), with closed curves whose run along the shared edge is given (from y = 1 to
// y = 0 as the floor holds it; the wall holds it reversed, as ShareRuns leaves them).
struct TwoPlanes {
  detect::Detection detection;
  optimize::OptimizedCurves curves;
};

TwoPlanes FloorAndWall(const std::vector<Eigen::Vector3d>& shared) {
  TwoPlanes t;
  t.detection.primitives.push_back({detect::Plane{{0, 0, 1}, 0}, 0, 0.0});
  t.detection.primitives.push_back({detect::Plane{{1, 0, 0}, 0}, 0, 0.0});
  auto add = [&](int primitive, const std::vector<Eigen::Vector3d>& free_part,
                 const std::vector<Eigen::Vector3d>& run) {
    optimize::Curve c{
        .primitive = primitive, .outer = true, .points = {}, .kinds = {}, .adjacent = {}};
    for (const Eigen::Vector3d& p : free_part) {
      c.points.push_back(p);
      c.kinds.push_back(optimize::PointKind::kRegular);
      c.adjacent.push_back({});
    }
    for (const Eigen::Vector3d& p : run) {
      c.points.push_back(p);
      c.kinds.push_back(optimize::PointKind::kIntersection);
      c.adjacent.push_back({1 - primitive});
    }
    t.curves.curves.push_back(std::move(c));
  };
  std::vector<Eigen::Vector3d> reversed(shared.rbegin(), shared.rend());
  add(0, {{1, 0, 0}, {1, 1, 0}}, shared);
  add(1, {{0, 1, 1}, {0, 0, 1}}, reversed);
  return t;
}

MeshResult MeshOf(const TwoPlanes& t, const MeshOptions& options = {}) {
  RunContext context;
  absl::StatusOr<MeshResult> m = BuildMesh(t.detection, t.curves, options, std::nullopt, context);
  EXPECT_TRUE(m.ok()) << m.status();
  return m.ok() ? *m : MeshResult{};
}

double Area(const TriangleMesh& m, int primitive) {
  double area = 0.0;
  for (size_t f = 0; f < m.faces.size(); ++f) {
    if (m.face_primitive[f] != primitive) continue;
    const Eigen::Vector3d& a = m.vertices[m.faces[f][0]];
    area += 0.5 * (m.vertices[m.faces[f][1]] - a).cross(m.vertices[m.faces[f][2]] - a).norm();
  }
  return area;
}

// Two regions stitched into one clean piece: no crack, manifold, no degenerate or crossing
// triangle, one orientation.
// Two regions, stitched: no crack, manifold, consistently oriented.
void ExpectTwoStitchedRegions(const MeshResult& m) {
  const MeshChecks& c = m.checks;
  EXPECT_EQ(m.regions, 2u);
  EXPECT_EQ(c.crack_edges, 0u);
  EXPECT_TRUE(c.edge_manifold) << c.non_manifold_edges;
  EXPECT_TRUE(c.vertex_manifold) << c.non_manifold_vertices;
  EXPECT_TRUE(c.consistently_oriented) << c.inconsistent_edges;
}

void ExpectOneCleanPiece(const MeshResult& m) {
  ExpectTwoStitchedRegions(m);
  const MeshChecks& c = m.checks;
  EXPECT_EQ(c.degenerate_faces, 0u);
  EXPECT_EQ(c.self_intersections, 0u);
  EXPECT_EQ(c.components, 1u);
}

// Every other point of the shared run lies off the edge, outside both squares (x < 0 and
// z < 0), as noise leaves a merged run: in each side's chart it bulges out of the region, so
// each side's triangulation keeps the triangle between it and its two neighbours, and the weld
// glued the two copies into flaps (before: 9 edges with four faces).
TEST(MeshStitchTest, ZigZagSharedCurveLeavesNoDoubledFlaps) {
  std::vector<Eigen::Vector3d> run;
  constexpr int kPoints = 19;
  for (int k = 0; k < kPoints; ++k) {
    const double y = 1.0 - static_cast<double>(k) / (kPoints - 1);
    const double off = k % 2 == 1 ? 0.05 : 0.0;
    run.push_back({-off, y, -off});
  }
  const MeshResult m = MeshOf(FloorAndWall(run));
  ExpectOneCleanPiece(m);
  // Each side still covers its square, give or take the bulges of its curve (9 triangles of
  // base 1/9 and height 0.05·√2: 0.035).
  EXPECT_NEAR(Area(m.mesh, 0), 1.0, 0.04);
  EXPECT_NEAR(Area(m.mesh, 1), 1.0, 0.04);
}

// A shared run that folds back over itself, as ShareRuns leaves it where a side's loop ran out
// along its neighbour and back: from y = 1 down to the corner y = 0 and back up to y = 0.5, where
// both loops leave the edge. Both sides hold the same zero-width spike on [0, 0.5], each side's
// triangulation filled it with slivers (before: 6 degenerate triangles, 2 cracks, and each
// side's area 1 instead of 3/4). Without the spike each side is a trapezoid of area 3/4.
TEST(MeshStitchTest, FoldedSharedRunLeavesNoSlivers) {
  std::vector<Eigen::Vector3d> run;
  for (int k = 10; k >= 0; --k) run.push_back({0, k / 10.0, 0});
  for (int k = 1; k <= 5; ++k) run.push_back({0, k / 10.0, 0});
  const MeshResult m = MeshOf(FloorAndWall(run));
  const MeshChecks& c = m.checks;
  EXPECT_EQ(m.regions, 2u);
  EXPECT_TRUE(c.edge_manifold) << c.non_manifold_edges << " non-manifold edges";
  EXPECT_TRUE(c.vertex_manifold) << c.non_manifold_vertices;
  EXPECT_EQ(c.degenerate_faces, 0u);
  EXPECT_EQ(c.crack_edges, 0u);
  EXPECT_TRUE(c.consistently_oriented) << c.inconsistent_edges;
  EXPECT_EQ(m.non_manifold_removed, 0u) << "fixed where it arose, not by removing faces";
  EXPECT_NEAR(Area(m.mesh, 0), 0.75, 1e-6);
  EXPECT_NEAR(Area(m.mesh, 1), 0.75, 1e-6);
}

// A shared run that, at y = 0.5, runs back 0.15 along itself 3 mm below the floor (in the wall, off
// its square; in the floor's chart, on the edge) and returns to 1 mm from where it left, before
// going on to y = 0: as noise carries a floor's loop round a column's foot past the silhouette
// and straight back, with ShareRuns giving both sides the same points. Each side's region had a
// lens there the other's did not match (before: cracks). Dropped, each side is its square again.
TEST(MeshStitchTest, ShortExcursionOfASharedRunIsDropped) {
  std::vector<Eigen::Vector3d> run;
  for (int k = 10; k >= 5; --k) run.push_back({0, k / 10.0, 0});
  for (double y : {0.55, 0.6, 0.65}) run.push_back({0, y, -0.003});
  run.push_back({0, 0.499, 0});
  for (int k = 4; k >= 0; --k) run.push_back({0, k / 10.0, 0});
  const MeshResult m = MeshOf(FloorAndWall(run));
  ExpectOneCleanPiece(m);
  EXPECT_NEAR(Area(m.mesh, 0), 1.0, 1e-3);
  EXPECT_NEAR(Area(m.mesh, 1), 1.0, 1e-3);
}

// The two sides of the edge sampled apart, as when ShareRuns finds no partner for a run (an
// outline loop along its neighbour, or corners each side placed on its own): the floor's run
// has 11 points, the wall's 8, a little off the floor's line. Unzipped, every edge along it is
// open (a crack) on both sides.
TEST(MeshStitchTest, SidesSampledApartAreZippedAlongTheirEdge) {
  std::vector<Eigen::Vector3d> floor_run, wall_run;
  for (int k = 0; k <= 10; ++k) floor_run.push_back({0, 1.0 - k / 10.0, 0});
  for (int k = 0; k <= 7; ++k) {
    const double y = 1.0 - k / 7.0;
    // The ends coincide with the floor's but for a rounding-sized gap; inner points sit 1e-4 off.
    const double off = (k == 0 || k == 7) ? 1e-9 : 1e-4;
    wall_run.push_back({-off, y, off});
  }
  TwoPlanes t = FloorAndWall(floor_run);
  {
    // The wall's curve with its own run (FloorAndWall gave it the floor's, reversed).
    const TwoPlanes w = FloorAndWall(wall_run);
    t.curves.curves[1] = w.curves.curves[1];
  }
  MeshOptions unzipped;
  unzipped.zip_tolerance_fraction = 0;
  EXPECT_GE(MeshOf(t, unzipped).checks.crack_edges, 17u) << "the sides' edges, all open";
  const MeshResult m = MeshOf(t);
  const MeshChecks& c = m.checks;
  EXPECT_EQ(m.regions, 2u);
  EXPECT_EQ(c.crack_edges, 0u);
  EXPECT_TRUE(c.edge_manifold) << c.non_manifold_edges;
  EXPECT_TRUE(c.vertex_manifold) << c.non_manifold_vertices;
  EXPECT_EQ(c.degenerate_faces, 0u);
  EXPECT_TRUE(c.consistently_oriented) << c.inconsistent_edges;
  EXPECT_EQ(c.components, 1u);
  EXPECT_GT(m.split_edges + m.zipped_vertices, 0u);
  // Along the shared edge every mesh edge has one floor face and one wall face.
  std::map<std::pair<int, int>, std::vector<int>> edges;
  for (size_t f = 0; f < m.mesh.faces.size(); ++f) {
    for (int i = 0; i < 3; ++i) {
      const int a = m.mesh.faces[f][i], b = m.mesh.faces[f][(i + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}].push_back(m.mesh.face_primitive[f]);
    }
  }
  auto on_edge = [&](int v) {
    return std::abs(m.mesh.vertices[v].x()) < 1e-3 && std::abs(m.mesh.vertices[v].z()) < 1e-3;
  };
  size_t along = 0;
  for (const auto& [e, prims] : edges) {
    if (!on_edge(e.first) || !on_edge(e.second)) continue;
    ++along;
    std::vector<int> sorted = prims;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(sorted, (std::vector<int>{0, 1})) << "edge " << e.first << "-" << e.second;
  }
  EXPECT_GE(along, 10u);
  EXPECT_NEAR(Area(m.mesh, 0), 1.0, 1e-3);
  EXPECT_NEAR(Area(m.mesh, 1), 1.0, 1e-3);
}

// Appends points of one kind, on the given neighbours, to a curve.
void Append(optimize::Curve& c, const std::vector<Eigen::Vector3d>& points,
            const std::vector<int>& adjacent) {
  for (const Eigen::Vector3d& p : points) {
    c.points.push_back(p);
    c.kinds.push_back(adjacent.empty() ? optimize::PointKind::kRegular
                                       : optimize::PointKind::kIntersection);
    c.adjacent.push_back(adjacent);
  }
}

// The floor's loop runs along the wall (y = 1 → 0, answered by the wall's curve), away, and back
// along part of the same edge (y = 0.52 … 0.68, in the other direction) before it leaves again,
// as noise leaves a ceiling's loop round a column's head and its shadow. That second pass is
// answered by nobody: the floor's region got a notch reaching the edge, and the wall's faces along
// it had none across (before: cracks on both sides there). Dropped, the floor is the whole square.
TEST(MeshStitchTest, RetraceOfAnAnsweredRunIsDropped) {
  TwoPlanes t;
  t.detection.primitives.push_back({detect::Plane{{0, 0, 1}, 0}, 0, 0.0});
  t.detection.primitives.push_back({detect::Plane{{1, 0, 0}, 0}, 0, 0.0});
  std::vector<Eigen::Vector3d> run;
  for (int k = 10; k >= 0; --k) run.push_back({0, k / 10.0, 0});
  optimize::Curve floor{.primitive = 0, .outer = true, .points = {}, .kinds = {}, .adjacent = {}};
  Append(floor, run, {1});
  Append(floor, {{1, 0, 0}, {1, 0.45, 0}}, {});
  Append(floor, {{0, 0.52, 0}, {0, 0.56, 0}, {0, 0.6, 0}, {0, 0.64, 0}, {0, 0.68, 0}}, {1});
  Append(floor, {{1, 0.8, 0}, {1, 1, 0}}, {});
  optimize::Curve wall{.primitive = 1, .outer = true, .points = {}, .kinds = {}, .adjacent = {}};
  Append(wall, {{0, 1, 1}, {0, 0, 1}}, {});
  Append(wall, std::vector<Eigen::Vector3d>(run.rbegin(), run.rend()), {0});
  t.curves.curves = {floor, wall};
  const MeshResult m = MeshOf(t);
  ExpectOneCleanPiece(m);
  EXPECT_NEAR(Area(m.mesh, 0), 1.0, 1e-6);
  EXPECT_NEAR(Area(m.mesh, 1), 1.0, 1e-6);
}

// Both sides' loops leave their shared edge between y = 0.6 and 0.4, each a few millimetres into
// its own square and back (the floor's by two points, the wall's by one), as noise leaves a pipe's
// loop and a reducer's at their rim: a hole in the mesh there, which the triangulation of a curved
// shape may cross. Dropped, both loops run straight from y = 0.6 to 0.4 and the edge is closed.
TEST(MeshStitchTest, DentsBetweenTwoAnsweredRunsAreClosed) {
  TwoPlanes t;
  t.detection.primitives.push_back({detect::Plane{{0, 0, 1}, 0}, 0, 0.0});
  t.detection.primitives.push_back({detect::Plane{{1, 0, 0}, 0}, 0, 0.0});
  std::vector<Eigen::Vector3d> upper, lower;
  for (int k = 10; k >= 6; --k) upper.push_back({0, k / 10.0, 0});
  for (int k = 4; k >= 0; --k) lower.push_back({0, k / 10.0, 0});
  optimize::Curve floor{.primitive = 0, .outer = true, .points = {}, .kinds = {}, .adjacent = {}};
  Append(floor, upper, {1});
  Append(floor, {{0.005, 0.55, 0}, {0.005, 0.45, 0}}, {});
  Append(floor, lower, {1});
  Append(floor, {{1, 0, 0}, {1, 1, 0}}, {});
  optimize::Curve wall{.primitive = 1, .outer = true, .points = {}, .kinds = {}, .adjacent = {}};
  Append(wall, {{0, 1, 1}, {0, 0, 1}}, {});
  Append(wall, std::vector<Eigen::Vector3d>(lower.rbegin(), lower.rend()), {0});
  Append(wall, {{0, 0.5, 0.006}}, {});
  Append(wall, std::vector<Eigen::Vector3d>(upper.rbegin(), upper.rend()), {0});
  t.curves.curves = {floor, wall};
  const MeshResult m = MeshOf(t);
  ExpectTwoStitchedRegions(m);
  EXPECT_EQ(m.checks.components, 1u);
  // No open edge along the shared one (the dents' edges lie within 6 mm of it).
  std::map<std::pair<int, int>, int> uses;
  for (const auto& f : m.mesh.faces) {
    for (int i = 0; i < 3; ++i) {
      ++uses[{std::min(f[i], f[(i + 1) % 3]), std::max(f[i], f[(i + 1) % 3])}];
    }
  }
  for (const auto& [e, count] : uses) {
    if (count != 1) continue;
    const Eigen::Vector3d mid = 0.5 * (m.mesh.vertices[e.first] + m.mesh.vertices[e.second]);
    EXPECT_GT(std::hypot(mid.x(), mid.z()), 0.01) << "open edge at " << mid.transpose();
  }
  EXPECT_NEAR(Area(m.mesh, 0), 1.0, 1e-6);
  EXPECT_NEAR(Area(m.mesh, 1), 1.0, 1e-6);
}

// A wall with a door (y from 0.3 to 0.6, 0.5 high) standing on the floor: the floor's run along
// the wall goes straight across the doorway, its points there on both planes (so labelled on the
// wall), while the wall's loop turns up the jambs. The floor's edges across the door have no wall
// edge alongside (before: 3 cracks); they are its free boundary. Both regions are whole.
TEST(MeshStitchTest, RunAcrossANeighboursDoorIsFreeBoundary) {
  TwoPlanes t;
  t.detection.primitives.push_back({detect::Plane{{0, 0, 1}, 0}, 0, 0.0});
  t.detection.primitives.push_back({detect::Plane{{1, 0, 0}, 0}, 0, 0.0});
  std::vector<Eigen::Vector3d> run, left, right;
  for (int k = 10; k >= 0; --k) run.push_back({0, k / 10.0, 0});
  for (int k = 0; k <= 3; ++k) left.push_back({0, k / 10.0, 0});
  for (int k = 6; k <= 10; ++k) right.push_back({0, k / 10.0, 0});
  optimize::Curve floor{.primitive = 0, .outer = true, .points = {}, .kinds = {}, .adjacent = {}};
  Append(floor, run, {1});
  Append(floor, {{1, 0, 0}, {1, 1, 0}}, {});
  optimize::Curve wall{.primitive = 1, .outer = true, .points = {}, .kinds = {}, .adjacent = {}};
  Append(wall, {{0, 1, 1}, {0, 0, 1}}, {});
  Append(wall, left, {0});
  Append(wall, {{0, 0.3, 0.5}, {0, 0.6, 0.5}}, {});
  Append(wall, right, {0});
  t.curves.curves = {floor, wall};
  const MeshResult m = MeshOf(t);
  ExpectTwoStitchedRegions(m);
  EXPECT_GE(m.checks.boundary_edges, 3u + 3u) << "the door's sill and its jambs and lintel";
  EXPECT_NEAR(Area(m.mesh, 0), 1.0, 1e-6);
  EXPECT_NEAR(Area(m.mesh, 1), 1.0 - 0.15, 1e-6);
}

// The wall stands on the floor's far half only (y ≥ 0.5). The floor's loop runs along it there
// (answered) and on along x = 0 free, but two of its points (y = 0.3, 0.2) came within reach of
// the wall's plane and were labelled as on it. No wall edge meets them (before: a crack between
// them); they are the floor's free boundary.
TEST(MeshStitchTest, UnansweredStubIsFreeBoundary) {
  TwoPlanes t;
  t.detection.primitives.push_back({detect::Plane{{0, 0, 1}, 0}, 0, 0.0});
  t.detection.primitives.push_back({detect::Plane{{1, 0, 0}, 0}, 0, 0.0});
  std::vector<Eigen::Vector3d> run;
  for (int k = 10; k >= 5; --k) run.push_back({0, k / 10.0, 0});
  optimize::Curve floor{.primitive = 0, .outer = true, .points = {}, .kinds = {}, .adjacent = {}};
  Append(floor, run, {1});
  Append(floor, {{0, 0.4, 0}}, {});
  Append(floor, {{0, 0.3, 0}, {0, 0.2, 0}}, {1});
  Append(floor, {{0, 0.1, 0}, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}}, {});
  optimize::Curve wall{.primitive = 1, .outer = true, .points = {}, .kinds = {}, .adjacent = {}};
  Append(wall, {{0, 1, 1}, {0, 0.5, 1}}, {});
  Append(wall, std::vector<Eigen::Vector3d>(run.rbegin(), run.rend()), {0});
  t.curves.curves = {floor, wall};
  const MeshResult m = MeshOf(t);
  const MeshChecks& c = m.checks;
  EXPECT_EQ(m.regions, 2u);
  EXPECT_GT(c.boundary_edges, 0u);
  EXPECT_EQ(c.crack_edges, 0u);
  EXPECT_TRUE(c.edge_manifold) << c.non_manifold_edges;
  EXPECT_TRUE(c.vertex_manifold) << c.non_manifold_vertices;
  EXPECT_TRUE(c.consistently_oriented) << c.inconsistent_edges;
  EXPECT_NEAR(Area(m.mesh, 0), 1.0, 1e-6);
  EXPECT_NEAR(Area(m.mesh, 1), 0.5, 1e-6);
}

// A cap (a vertex a millionth of its long edge off it) and the triangle across that edge: the
// flip leaves two proper triangles over the same quad, the cap's short edges kept.
TEST(MeshStitchTest, CapIsFlippedAcrossItsLongEdge) {
  const std::vector<Eigen::Vector3d> v = {{0, 0, 0}, {2, 0, 0}, {1, 1e-6, 0}, {1, -1, 0}};
  std::vector<std::array<int, 3>> t = {{0, 1, 2}, {0, 3, 1}};
  EXPECT_EQ(internal::FlipCaps(v, t), 1u);
  ASSERT_EQ(t.size(), 2u);
  double area = 0.0;
  for (const auto& f : t) {
    const Eigen::Vector3d n = (v[f[1]] - v[f[0]]).cross(v[f[2]] - v[f[0]]);
    EXPECT_GT(n.z(), 0.0) << "facing as before";
    area += 0.5 * n.norm();
    std::array<int, 3> sorted = f;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_TRUE(sorted == (std::array<int, 3>{0, 2, 3}) || sorted == (std::array<int, 3>{1, 2, 3}));
  }
  EXPECT_NEAR(area, 1.0 + 1e-6, 1e-9);
}

// A bow tie (the edges 0 → 1 and 2 → 3 cross): one 2-opt move joins 0 to 2 and 1 to 3.
TEST(MeshStitchTest, UntangledOrderUndoesACrossing) {
  const std::vector<Eigen::Vector2d> bow_tie = {{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  size_t crossings = 0;
  const std::vector<int> order = internal::UntangledOrder(bow_tie, &crossings);
  EXPECT_EQ(crossings, 1u);
  EXPECT_TRUE(order == (std::vector<int>{0, 2, 1, 3}) || order == (std::vector<int>{1, 3, 0, 2}) ||
              order == (std::vector<int>{0, 3, 1, 2}))
      << order[0] << order[1] << order[2] << order[3];
  const std::vector<Eigen::Vector2d> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_EQ(internal::UntangledOrder(square, &crossings), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(crossings, 0u);
}

// A floor's free outline with a twist, two consecutive points swapped as noise leaves them: the
// edges (0.3, 0) → (0.5, 0.01) and (0.4, 0.01) → (0.6, 0) cross. The triangulation split them at
// a new point and left the twist's lobe out (before: 4 crack edges round the new point, which lies
// on no curve). Untangled, every open edge is the curve's, and the floor covers the square less
// a dent within the strip 0.3 ≤ x ≤ 0.6, y ≤ 0.01 (area below 0.003).
TEST(MeshStitchTest, TwistedOutlineIsUntangled) {
  TwoPlanes t;
  t.detection.primitives.push_back({detect::Plane{{0, 0, 1}, 0}, 0, 0.0});
  optimize::Curve c{.primitive = 0, .outer = true, .points = {}, .kinds = {}, .adjacent = {}};
  std::vector<Eigen::Vector3d> outline;
  for (int k = 0; k <= 10; ++k) outline.push_back({k / 10.0, 0, 0});
  outline[4] = {0.5, 0.01, 0};
  outline[5] = {0.4, 0.01, 0};
  outline.push_back({1, 1, 0});
  outline.push_back({0, 1, 0});
  for (const Eigen::Vector3d& p : outline) {
    c.points.push_back(p);
    c.kinds.push_back(optimize::PointKind::kRegular);
    c.adjacent.push_back({});
  }
  t.curves.curves.push_back(c);
  const MeshResult m = MeshOf(t);
  const MeshChecks& ch = m.checks;
  EXPECT_EQ(m.regions, 1u);
  EXPECT_EQ(ch.crack_edges, 0u);
  EXPECT_TRUE(ch.vertex_manifold) << ch.non_manifold_vertices;
  EXPECT_EQ(ch.degenerate_faces, 0u);
  EXPECT_EQ(ch.components, 1u);
  EXPECT_LT(Area(m.mesh, 0), 1.0);
  EXPECT_GT(Area(m.mesh, 0), 1.0 - 0.003);
}

// A wall standing on the middle of a floor, welded along the line where they meet (as when
// both sides hold a merged run): the floor's interior edges along it get the wall's faces too,
// three per edge. The wall, which merely ends there, gives its faces up.
TEST(MeshStitchTest, ThirdFacesOnAnEdgeAreRemovedFromTheRegionThatEndsThere) {
  TriangleMesh m;
  std::vector<int> region;
  // Vertices: the line x = z = 0 at y = 0..4, the floor's far sides x = ±1, the wall's top z = 1.
  auto add = [&](double x, double y, double z) {
    m.vertices.push_back({x, y, z});
    return static_cast<int32_t>(m.vertices.size() - 1);
  };
  std::vector<int32_t> line, left, right, top;
  for (int k = 0; k <= 4; ++k) {
    line.push_back(add(0, k, 0));
    left.push_back(add(-1, k, 0));
    right.push_back(add(1, k, 0));
    top.push_back(add(0, k, 1));
  }
  auto strip = [&](const std::vector<int32_t>& a, const std::vector<int32_t>& b, int r) {
    for (int k = 0; k < 4; ++k) {
      m.faces.push_back({a[k], b[k], b[k + 1]});
      m.faces.push_back({a[k], b[k + 1], a[k + 1]});
      for (int i = 0; i < 2; ++i) m.face_primitive.push_back(r), region.push_back(r);
    }
  };
  strip(left, line, 0);   // the floor, x < 0
  strip(line, right, 0);  // the floor, x > 0
  strip(top, line, 1);    // the wall
  ASSERT_EQ(CheckMesh(m).non_manifold_edges, 4u);
  const size_t removed = internal::RemoveNonManifoldFaces(m, region);
  EXPECT_EQ(removed, 4u) << "one wall face per edge along the line";
  const MeshChecks c = CheckMesh(m);
  EXPECT_TRUE(c.edge_manifold) << c.non_manifold_edges;
  size_t floor_faces = 0;
  for (int32_t p : m.face_primitive) floor_faces += p == 0;
  EXPECT_EQ(floor_faces, 16u) << "the floor keeps every face";
  // The wall's faces along the line are gone: no wall face has two vertices on it.
  for (size_t f = 0; f < m.faces.size(); ++f) {
    if (m.face_primitive[f] != 1) continue;
    int on_line = 0;
    for (int32_t v : m.faces[f]) on_line += m.vertices[v].z() == 0.0;
    EXPECT_LT(on_line, 2);
  }
}

// A wall's open edge a → b along the ceiling, whose side of it has a vertex v 3 mm (0.3 %) from
// the corner a: a curve point next to the corner that the ceiling placed on its own. The weld of
// v onto a is refused (both are the ceiling's), and the split of a → b at v was refused too, as
// too near an end (before: the three edges along the line open, cracks). The split closes the
// ceiling's open edges a → v and v → b.
TEST(MeshStitchTest, EdgeIsSplitNearItsEndWhereTheOtherSideHasAnEdgeThere) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0.003, 0, 0}, {0.5, 0, 1}, {0.5, 1, 0}};
  const int32_t a = 0, b = 1, v = 2, w = 3, c = 4;
  m.faces = {{a, b, w}, {v, a, c}, {b, v, c}};
  m.face_primitive = {0, 1, 1};
  std::vector<int> region = {0, 1, 1};
  std::vector<std::array<int32_t, 2>> free_edges = {{a, w}, {b, w}, {a, c}, {b, c}};
  std::sort(free_edges.begin(), free_edges.end());
  ASSERT_EQ(CheckMesh(m, &free_edges).crack_edges, 3u);
  const internal::ZipStats zip = internal::ZipCracks(m, region, free_edges, 0.01);
  EXPECT_EQ(zip.split_edges, 1u);
  const MeshChecks checks = CheckMesh(m, &free_edges);
  EXPECT_EQ(checks.crack_edges, 0u);
  EXPECT_TRUE(checks.edge_manifold);
  EXPECT_TRUE(checks.vertex_manifold);
  EXPECT_EQ(checks.degenerate_faces, 0u);
  EXPECT_EQ(m.faces.size(), 4u);
}

// Two regions that touch at one vertex (a bow tie): its faces form two fans. The second fan gets
// its own copy of the vertex, and the free edges through it follow the copy.
TEST(MeshStitchTest, VertexWithTwoFansGetsACopyPerFan) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0.5, 0}, {1, -0.5, 0}, {-1, 0.5, 0}, {-1, -0.5, 0}};
  m.faces = {{0, 2, 1}, {0, 3, 4}};
  m.face_primitive = {0, 1};
  std::vector<std::array<int32_t, 2>> free_edges = {{0, 1}, {0, 2}, {1, 2}, {0, 3}, {0, 4}, {3, 4}};
  ASSERT_EQ(CheckMesh(m, &free_edges).non_manifold_vertices, 1u);
  const internal::SeparateStats s = internal::SeparateFans(m, free_edges);
  EXPECT_EQ(s.split_vertices, 1u);
  EXPECT_EQ(s.cut_edges, 0u);
  const MeshChecks c = CheckMesh(m, &free_edges);
  EXPECT_TRUE(c.vertex_manifold);
  EXPECT_EQ(c.crack_edges, 0u) << "the free edges name the copy";
  ASSERT_EQ(m.vertices.size(), 6u);
  EXPECT_EQ(m.vertices[5], m.vertices[0]) << "the copy stays where the vertex is";
}

// Two regions on either side of an edge that both run it the same way (as where two crossing
// regions share a curve that no flip of either can orient): the edge is cut, each end gets a copy
// for its second fan, and the mesh is consistently oriented, with the cut edge open (a crack).
TEST(MeshStitchTest, EdgeBothFacesRunTheSameWayIsCut) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}};
  m.faces = {{0, 1, 2}, {0, 1, 3}};
  m.face_primitive = {0, 1};
  std::vector<std::array<int32_t, 2>> free_edges = {{0, 2}, {0, 3}, {1, 2}, {1, 3}};
  ASSERT_EQ(CheckMesh(m, &free_edges).inconsistent_edges, 1u);
  const internal::SeparateStats s = internal::SeparateFans(m, free_edges);
  EXPECT_EQ(s.cut_edges, 1u);
  EXPECT_EQ(s.split_vertices, 2u);
  const MeshChecks c = CheckMesh(m, &free_edges);
  EXPECT_TRUE(c.consistently_oriented);
  EXPECT_TRUE(c.vertex_manifold);
  EXPECT_EQ(c.crack_edges, 2u) << "the cut edge, once per side";
  EXPECT_EQ(c.boundary_edges, 6u);
}

// A disc of eight faces round a vertex, two neighbouring faces of it the other way round: the
// two spokes on either side of the pair are cut, the centre gets a copy for the pair, and every
// other edge stays shared.
TEST(MeshStitchTest, WrongWayPatchInsideADiscIsCutOffAtBothItsSpokes) {
  TriangleMesh m;
  m.vertices.push_back({0, 0, 0});
  for (int k = 0; k < 8; ++k) {
    const double a = k * std::numbers::pi / 4;
    m.vertices.push_back({std::cos(a), std::sin(a), 0});
  }
  for (int k = 0; k < 8; ++k) {
    std::array<int32_t, 3> f = {0, 1 + k, 1 + (k + 1) % 8};
    if (k == 2 || k == 3) std::swap(f[1], f[2]);
    m.faces.push_back(f);
    m.face_primitive.push_back(k < 2 || k > 3 ? 0 : 1);
  }
  std::vector<std::array<int32_t, 2>> free_edges;
  for (int k = 0; k < 8; ++k) {
    free_edges.push_back({std::min(1 + k, 1 + (k + 1) % 8), std::max(1 + k, 1 + (k + 1) % 8)});
  }
  std::sort(free_edges.begin(), free_edges.end());
  ASSERT_EQ(CheckMesh(m, &free_edges).inconsistent_edges, 2u);
  const internal::SeparateStats s = internal::SeparateFans(m, free_edges);
  EXPECT_EQ(s.cut_edges, 2u);
  EXPECT_EQ(s.split_vertices, 3u) << "the centre once, each cut spoke's rim end once";
  const MeshChecks c = CheckMesh(m, &free_edges);
  EXPECT_TRUE(c.consistently_oriented);
  EXPECT_TRUE(c.vertex_manifold);
  EXPECT_EQ(c.crack_edges, 4u);
  EXPECT_EQ(m.faces.size(), 8u);
}

// Two regions of one plane are meshed in one chart, so their triangles lie in one plane to
// rounding, where a test of each edge against the other triangle sees nothing: overlapping ones
// count, and so do crossing ones; triangles that meet at copies of one vertex (split per fan) or
// along an edge between such copies do not.
TEST(MeshTest, ChecksCountOverlapsInOnePlaneAndNotTrianglesMeetingAtCopies) {
  TriangleMesh overlap;
  overlap.vertices = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0.5, 0.5, 0}, {3, 0.5, 0}, {0.5, 3, 0}};
  overlap.faces = {{0, 1, 2}, {3, 4, 5}};
  overlap.face_primitive = {0, 0};
  EXPECT_EQ(CheckMesh(overlap).self_intersections, 1u);
  TriangleMesh inside = overlap;
  inside.vertices[4] = {1, 0.5, 0};
  inside.vertices[5] = {0.5, 1, 0};
  EXPECT_EQ(CheckMesh(inside).self_intersections, 1u) << "one within the other";
  TriangleMesh apart = overlap;
  for (int v : {3, 4, 5}) apart.vertices[v].x() += 5;
  EXPECT_EQ(CheckMesh(apart).self_intersections, 0u);
  // Side by side across the edge (1, 0, 0)–(0, 1, 0), whose ends are copies.
  TriangleMesh copies;
  copies.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  copies.faces = {{0, 1, 2}, {3, 5, 4}};
  copies.face_primitive = {0, 1};
  EXPECT_EQ(CheckMesh(copies).self_intersections, 0u);
}

TEST(MeshTest, RejectsBadOptionsAndForeignCurves) {
  MeshOptions bad;
  bad.min_angle_degrees = 40;
  EXPECT_EQ(bad.Validate().code(), absl::StatusCode::kInvalidArgument);
  detect::Detection detection;
  optimize::OptimizedCurves curves;
  curves.curves.push_back(
      {.primitive = 3, .outer = true, .points = {}, .kinds = {}, .adjacent = {}});
  RunContext context;
  EXPECT_EQ(BuildMesh(detection, curves, MeshOptions{}, std::nullopt, context).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(MeshTest, ChecksFindOpenAndNonManifoldMeshes) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, -1, 0}};
  m.faces = {{0, 1, 2}, {0, 1, 3}, {1, 0, 4}};
  m.face_primitive = {0, 0, 0};
  const MeshChecks c = CheckMesh(m);
  EXPECT_FALSE(c.closed);
  EXPECT_FALSE(c.edge_manifold);
  EXPECT_FALSE(c.watertight);
}

}  // namespace
}  // namespace primesh::mesh
