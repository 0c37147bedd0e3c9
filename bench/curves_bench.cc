// Boundary curves (§2.3–2.4) through the whole pipeline on generated parts with known edges:
// stage times, loops per shape against the true count, curve-to-true-edge distances as a
// fraction of the bounding-box diagonal, and corner errors. Prints a Markdown table.
//
//   build/bin/curves_bench [--threads=N] [--points=N]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "primesh/pipeline/reconstruct.h"
#include "tests/testing/generators.h"

namespace {

using primesh::testing::LabeledCloud;

LabeledCloud Box(double size, size_t points, double noise_fraction, uint64_t seed) {
  LabeledCloud c;
  const Eigen::Vector3d x(size, 0, 0), y(0, size, 0), z(0, 0, size), o(0, 0, 0);
  const std::vector<std::tuple<Eigen::Vector3d, Eigen::Vector3d, Eigen::Vector3d>> faces = {
      {o, y, x}, {o + z, x, y}, {o, x, z}, {o + y, z, x}, {o, z, y}, {o + x, y, z}};
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto& [origin, u, v] = faces[f];
    c.Append(primesh::testing::SampleRectangle(origin, u, v, points / 6, seed * 10 + f),
             static_cast<int>(f));
  }
  primesh::testing::AddNormalNoise(c, noise_fraction * std::sqrt(3.0) * size, seed + 7);
  return c;
}

double BoxEdgeDistance(const Eigen::Vector3d& p, double size) {
  double best = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    for (double ea : {0.0, size}) {
      for (double eb : {0.0, size}) {
        const double along = std::clamp(p[axis], 0.0, size);
        best = std::min(best, std::sqrt(std::pow(p[a] - ea, 2) + std::pow(p[b] - eb, 2) +
                                        std::pow(p[axis] - along, 2)));
      }
    }
  }
  return best;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

void Run(const char* name, size_t points, double noise, int threads) {
  const double size = 2.0;
  const LabeledCloud box = Box(size, points, noise, 3);
  const double diagonal = std::sqrt(3.0) * size, sigma = noise * diagonal;
  primesh::RunContext context({.threads = threads});
  absl::StatusOr<primesh::pipeline::Reconstruction> r =
      primesh::pipeline::Reconstruct(box.cloud, primesh::pipeline::ReconstructOptions{}, context);
  if (!r.ok()) {
    std::printf("| %s | failed: %s |\n", name, std::string(r.status().message()).c_str());
    return;
  }
  const size_t shapes = r->detection.primitives.size();
  std::vector<int> loops(shapes, 0);
  std::vector<double> raw, optimized, corner_error;
  for (const auto& loop : r->loops.loops) {
    for (const Eigen::Vector3d& p : loop.points) raw.push_back(BoxEdgeDistance(p, size));
  }
  for (const auto& curve : r->curves.curves) {
    ++loops[curve.primitive];
    for (size_t k = 0; k < curve.points.size(); ++k) {
      const Eigen::Vector3d& p = curve.points[k];
      optimized.push_back(BoxEdgeDistance(p, size));
      if (curve.kinds[k] != primesh::optimize::PointKind::kCorner) continue;
      double e = std::numeric_limits<double>::infinity();
      for (int m = 0; m < 8; ++m) {
        const Eigen::Vector3d corner(size * (m & 1), size * ((m >> 1) & 1), size * ((m >> 2) & 1));
        e = std::min(e, (p - corner).norm());
      }
      corner_error.push_back(e);
    }
  }
  const int right = static_cast<int>(std::count(loops.begin(), loops.end(), 1));
  double mean = 0;
  for (double d : optimized) mean += d;
  mean /= std::max<size_t>(1, optimized.size());
  auto seconds = [&](std::string_view stage) {
    for (const auto& t : r->timings) {
      if (t.stage == stage) return t.seconds;
    }
    return 0.0;
  };
  std::printf(
      "| %s | %zu | %zu | %d/%zu | %.2e | %.2e | %.2e | %.2e | %.2f σ | %.2f | %.2f | %.3f | "
      "%.3f |\n",
      name, box.size(), shapes, right, shapes, mean / diagonal,
      Percentile(optimized, 0.95) / diagonal, Percentile(raw, 0.95) / diagonal, sigma / diagonal,
      Percentile(corner_error, 1.0) / sigma, seconds("estimate"), seconds("detect"),
      seconds("boundary"), seconds("optimize"));
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 2;
  size_t points = 120000;
  for (int a = 1; a < argc; ++a) {
    if (std::strncmp(argv[a], "--threads=", 10) == 0) threads = std::atoi(argv[a] + 10);
    if (std::strncmp(argv[a], "--points=", 9) == 0)
      points = std::strtoull(argv[a] + 9, nullptr, 10);
  }
  std::printf(
      "| scene | points | shapes | loops right | mean edge dist / diag | p95 | p95 raw loops | σ / "
      "diag | worst corner | estimate s | detect s | boundary s | optimize s |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  Run("box, 0.5 % noise", points, 0.005, threads);
  Run("box, 1 % noise", points, 0.01, threads);
  Run("box, 2 % noise", points, 0.02, threads);
  return 0;
}
