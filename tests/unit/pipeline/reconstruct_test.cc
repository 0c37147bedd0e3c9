// The pipeline end to end on a generated box: every stage runs, in order, with its timing; the
// artifacts are written; bad options name their stage.
#include "primesh/pipeline/reconstruct.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "primesh/pipeline/artifacts.h"
#include "tests/testing/benchmark_scenes.h"
#include "tests/testing/generators.h"

namespace primesh::pipeline {
namespace {

testing::LabeledCloud Box() {
  testing::LabeledCloud c;
  const Eigen::Vector3d x(1, 0, 0), y(0, 1, 0), z(0, 0, 1), o(0, 0, 0);
  const std::vector<std::tuple<Eigen::Vector3d, Eigen::Vector3d, Eigen::Vector3d>> faces = {
      {o, y, x}, {o + z, x, y}, {o, x, z}, {o + y, z, x}, {o, z, y}, {o + x, y, z}};
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto& [origin, u, v] = faces[f];
    c.Append(testing::SampleRectangle(origin, u, v, 3000, 40 + f), static_cast<int>(f));
  }
  testing::AddNormalNoise(c, 0.005, 50);
  return c;
}

TEST(ReconstructTest, RunsEveryStageAndWritesTheArtifacts) {
  const testing::LabeledCloud box = Box();
  std::vector<std::string> stages;
  RunContext context({.threads = 2, .progress = [&](std::string_view stage, double) {
                        if (stages.empty() || stages.back() != stage) stages.emplace_back(stage);
                      }});
  absl::StatusOr<Reconstruction> r = Reconstruct(box.cloud, ReconstructOptions{}, context);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->detection.primitives.size(), 6u);
  EXPECT_EQ(r->curves.curves.size(), 6u) << "one outer loop per face";
  ASSERT_EQ(r->timings.size(), 5u);
  const std::vector<std::string> order = {"estimate", "detect", "boundary", "optimize", "mesh"};
  for (size_t s = 0; s < order.size(); ++s) EXPECT_EQ(r->timings[s].stage, order[s]);
  EXPECT_EQ(stages, order);

  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "reconstruct";
  std::filesystem::create_directories(dir);
  const absl::Status written = WriteArtifacts(
      dir.string(),
      {.file = "box", .format = "ply", .encoding = "ascii", .points = box.size(), .dropped = 0},
      ReconstructOptions{}, 2, box.cloud, *r);
  ASSERT_TRUE(written.ok()) << written;
  for (std::string_view f : {kLabelsFile, kPrimitivesFile, kCurvesFile, kReportFile, kMeshPlyFile,
                             kMeshDrcFile, kMeshGlbFile}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / kMeshObjFile)) << "obj only when asked for";
  std::ifstream report(dir / kReportFile);
  const nlohmann::json j = nlohmann::json::parse(report);
  EXPECT_EQ(j["curves"], 6);
  ASSERT_GT(r->mesh.mesh.faces.size(), 0u);
  EXPECT_EQ(j["mesh"]["triangles"], r->mesh.mesh.faces.size());
  EXPECT_EQ(j["mesh"]["vertices"], r->mesh.mesh.vertices.size());
  EXPECT_EQ(j["mesh"]["regions"], 6);
  EXPECT_TRUE(j["mesh"]["checks"].contains("watertight"));
  EXPECT_TRUE(j["mesh"]["checks"].contains("crack_edges"));
  EXPECT_EQ(j["mesh"]["files"], nlohmann::json({"mesh.ply", "mesh.drc", "mesh.glb"}));
  EXPECT_TRUE(j["options"].contains("mesh"));

  const std::filesystem::path obj_dir = dir / "obj";
  std::filesystem::create_directories(obj_dir);
  absl::StatusOr<MeshOutputs> obj_only = ParseMeshFormats("obj");
  ASSERT_TRUE(obj_only.ok());
  ASSERT_TRUE(WriteArtifacts(obj_dir.string(), ReportInput{}, ReconstructOptions{}, 2, box.cloud,
                             *r, *obj_only)
                  .ok());
  EXPECT_TRUE(std::filesystem::exists(obj_dir / kMeshObjFile));
  EXPECT_FALSE(std::filesystem::exists(obj_dir / kMeshPlyFile));
  EXPECT_GT(j["timings_s"]["total"].get<double>(), 0.0);
}

// The CAD part at 0.5 % noise, detected: the fillet round the boss's foot is a torus tangent to
// the plate and the boss, and its curves run along the two tangent circles. Refitted on their
// final points the plate and the boss tilt against a fillet fitted before (0.3° on seed 1): it
// dipped through the plate on one side, where its foot loop zigzagged between the two circles it
// cut, and missed it on the other. Its surface goes on round the tube beyond its quarter and meets
// each through hole's wall just above the plate: the points there are the plate's, and the loop
// is not pulled across to the hole.
class CadPartTest : public ::testing::TestWithParam<uint64_t> {};

TEST_P(CadPartTest, TheFilletsCurvesRunAlongItsTangentCircles) {
  const testing::BenchmarkScene part = testing::CadPartScene(100'000, 0.005, GetParam());
  const double sigma = 0.005 * part.points.cloud.BoundingBox().diagonal().norm();
  RunContext context({.threads = 2});
  absl::StatusOr<Reconstruction> r = Reconstruct(part.points.cloud, ReconstructOptions{}, context);
  ASSERT_TRUE(r.ok()) << r.status();
  size_t fillet_points = 0, rim_points = 0;
  for (const optimize::Curve& c : r->curves.curves) {
    const detect::Shape& shape = r->detection.primitives[c.primitive].shape;
    const detect::Cylinder* hole = std::get_if<detect::Cylinder>(&shape);
    if (hole && hole->radius < 20) {
      // A through hole's rims, r 15 round x 25 and x 135, in the plate's faces (z 0 and 30).
      for (const Eigen::Vector3d& p : c.points) {
        ++rim_points;
        const double radial = std::hypot(p.x() - (p.x() < 80 ? 25 : 135), p.y() - 45);
        const double off =
            std::min(std::hypot(radial - 15, p.z()), std::hypot(radial - 15, p.z() - 30));
        EXPECT_LT(off, sigma) << "hole rim at " << p.transpose();
      }
    }
    if (!std::holds_alternative<detect::Torus>(shape)) continue;
    for (const Eigen::Vector3d& p : c.points) {
      ++fillet_points;
      const double radial = std::hypot(p.x() - 80, p.y() - 45);
      const double off =
          std::min(std::hypot(radial - 35, p.z() - 30), std::hypot(radial - 25, p.z() - 40));
      EXPECT_LT(off, sigma) << "fillet at " << p.transpose();
    }
  }
  EXPECT_GT(fillet_points, 100u);
  EXPECT_GT(rim_points, 100u);
}

INSTANTIATE_TEST_SUITE_P(Seeds, CadPartTest, ::testing::Values(1, 4));

TEST(ReconstructTest, BadOptionsNameTheirStage) {
  ReconstructOptions options;
  options.boundary.sectors = 1;
  RunContext context;
  const absl::StatusOr<Reconstruction> r = Reconstruct(Box().cloud, options, context);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("boundary: sectors"), std::string::npos) << r.status();
}

TEST(ReconstructTest, BadMeshOptionsNameTheMeshStage) {
  ReconstructOptions options;
  options.mesh.min_angle_degrees = 45;
  EXPECT_NE(options.Validate().message().find("mesh: min_angle_degrees"), std::string::npos)
      << options.Validate();
}

TEST(ReconstructTest, ParsesMeshFormats) {
  absl::StatusOr<MeshOutputs> f = ParseMeshFormats("glb,obj,glb");
  ASSERT_TRUE(f.ok());
  EXPECT_TRUE(f->glb && f->obj);
  EXPECT_FALSE(f->ply || f->drc);
  const absl::Status bad = ParseMeshFormats("ply,stl").status();
  EXPECT_EQ(bad.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find("'stl'"), std::string::npos) << bad;
  EXPECT_FALSE(ParseMeshFormats("").ok());
  EXPECT_FALSE(ParseMeshFormats("ply,").ok());
}

TEST(ReconstructTest, EmptyCloudIsInvalid) {
  RunContext context;
  EXPECT_EQ(Reconstruct(cloud::PointCloud{}, ReconstructOptions{}, context).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(ReconstructTest, OverallFractionRunsFromZeroToOne) {
  EXPECT_DOUBLE_EQ(OverallFraction("estimate", 0.0), 0.0);
  EXPECT_DOUBLE_EQ(OverallFraction("mesh", 1.0), 1.0);
  EXPECT_LT(OverallFraction("optimize", 1.0), OverallFraction("mesh", 0.5));
  EXPECT_LT(OverallFraction("estimate", 1.0), OverallFraction("detect", 0.5));
  EXPECT_DOUBLE_EQ(OverallFraction("unknown", 0.5), 0.0);
}

}  // namespace
}  // namespace primesh::pipeline
