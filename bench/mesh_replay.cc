// Runs the mesh stage (§2.5) alone on a reconstruction's saved shapes and curves, so that a change
// to lib/mesh is measured in seconds on a real scene's curves rather than after a whole
// reconstruction: reads DIR/primitives.json and DIR/curves.json (as `primesh reconstruct` writes
// them; their numbers round-trip exactly), prints the mesh checks and repairs as JSON and, with
// -o, writes the mesh as PLY. The scanner position is not in those files, so open meshes are
// oriented without it (the checks do not depend on it). Not run by ctest:
//   build/bin/mesh_replay DIR [-o mesh.ply]
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "nlohmann/json.hpp"
#include "primesh/core/run_context.h"
#include "primesh/export/mesh_ply.h"
#include "primesh/mesh/mesh.h"

namespace primesh::bench {
namespace {

using nlohmann::json;

Eigen::Vector3d Vec(const json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

json Read(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  return json::parse(in);
}

detect::Shape ShapeOf(const json& p) {
  const std::string type = p.at("type");
  if (type == "plane") return detect::Plane{Vec(p.at("normal")), p.at("d").get<double>()};
  if (type == "sphere") return detect::Sphere{Vec(p.at("center")), p.at("radius").get<double>()};
  if (type == "cylinder") {
    return detect::Cylinder{Vec(p.at("axis_point")), Vec(p.at("axis")),
                            p.at("radius").get<double>()};
  }
  if (type == "cone") {
    return detect::Cone{Vec(p.at("apex")), Vec(p.at("axis")), p.at("half_angle").get<double>()};
  }
  if (type == "torus") {
    return detect::Torus{Vec(p.at("center")), Vec(p.at("axis")), p.at("major_radius").get<double>(),
                         p.at("minor_radius").get<double>()};
  }
  throw std::runtime_error("unknown shape type " + type);
}

optimize::PointKind KindOf(const std::string& name) {
  for (optimize::PointKind k : {optimize::PointKind::kRegular, optimize::PointKind::kIntersection,
                                optimize::PointKind::kCorner}) {
    if (optimize::PointKindName(k) == name) return k;
  }
  throw std::runtime_error("unknown point kind " + name);
}

int Run(int argc, char** argv) {
  if (argc != 2 && !(argc == 4 && std::string(argv[2]) == "-o")) {
    std::cerr << "usage: mesh_replay DIR [-o mesh.ply]\n";
    return 2;
  }
  const std::string dir = argv[1];
  const json primitives = Read(dir + "/primitives.json"), saved = Read(dir + "/curves.json");
  detect::Detection detection;
  for (const json& p : primitives.at("primitives")) {
    detection.primitives.push_back({.shape = ShapeOf(p)});
  }
  optimize::OptimizedCurves curves;
  for (const json& c : saved.at("curves")) {
    optimize::Curve curve;
    curve.primitive = c.at("primitive");
    curve.outer = c.at("outer");
    for (const json& p : c.at("points")) curve.points.push_back(Vec(p));
    for (const json& k : c.at("kinds")) curve.kinds.push_back(KindOf(k));
    for (const json& a : c.at("adjacent")) curve.adjacent.push_back(a.get<std::vector<int>>());
    curves.curves.push_back(std::move(curve));
  }
  RunContext context({.threads = 1});
  absl::StatusOr<mesh::MeshResult> m =
      mesh::BuildMesh(detection, curves, mesh::MeshOptions{}, std::nullopt, context);
  if (!m.ok()) {
    std::cerr << m.status() << "\n";
    return 1;
  }
  const mesh::MeshChecks& c = m->checks;
  std::cout << json{{"vertices", m->mesh.vertices.size()},
                    {"faces", m->mesh.faces.size()},
                    {"regions", m->regions},
                    {"skipped_regions", m->skipped_regions},
                    {"boundary_edges", c.boundary_edges},
                    {"crack_edges", c.crack_edges},
                    {"non_manifold_edges", c.non_manifold_edges},
                    {"non_manifold_vertices", c.non_manifold_vertices},
                    {"degenerate_faces", c.degenerate_faces},
                    {"self_intersections", c.self_intersections},
                    {"inconsistent_edges", c.inconsistent_edges},
                    {"components", c.components},
                    {"removed_faces", m->removed_faces},
                    {"zipped_vertices", m->zipped_vertices},
                    {"split_edges", m->split_edges},
                    {"non_manifold_removed", m->non_manifold_removed},
                    {"cut_edges", m->cut_edges},
                    {"split_vertices", m->split_vertices}}
                   .dump()
            << "\n";
  if (argc == 4) {
    if (absl::Status s = exporter::WriteMeshPly(argv[3], m->mesh); !s.ok()) {
      std::cerr << s << "\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace
}  // namespace primesh::bench

int main(int argc, char** argv) {
  try {
    return primesh::bench::Run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "mesh_replay: " << e.what() << "\n";
    return 1;
  }
}
