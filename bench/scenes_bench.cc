// primesh's estimation + detection on the simulated scenes of tests/testing/benchmark_scenes.h:
// primitive recall and precision (issue 3's rule: same type, point IoU ≥ 0.5, one to one) and
// times, as a Markdown table, followed by what was missed or detected in excess. Not run by ctest:
//   build/bin/scenes_bench [--threads=N] [--seed=N] [--quick]
// --quick runs every scene at 50k points only.
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "bench/scene_runs.h"
#include "tests/testing/benchmark_scenes.h"

namespace {

struct Case {
  std::string name;
  size_t points;
  std::function<primesh::testing::BenchmarkScene(size_t, uint64_t)> make;
};

std::vector<Case> Cases(bool quick) {
  using namespace primesh::testing;
  auto cad = [](size_t n, uint64_t s) { return CadPartScene(n, 0.02, s); };
  if (quick) {
    return {{"room", 50'000, IndoorRoomScene},
            {"facade", 50'000, StreetFacadeScene},
            {"cad_part", 50'000, cad},
            {"pipe_rack", 50'000, PipeRackScene}};
  }
  return {{"room", 200'000, IndoorRoomScene},   {"room", 600'000, IndoorRoomScene},
          {"room", 1'000'000, IndoorRoomScene}, {"facade", 200'000, StreetFacadeScene},
          {"cad_part", 200'000, cad},           {"pipe_rack", 200'000, PipeRackScene}};
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 2;
  uint64_t seed = 1;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg.starts_with("--threads=")) {
      threads = std::atoi(argv[i] + 10);
    } else if (arg.starts_with("--seed=")) {
      seed = std::strtoull(argv[i] + 7, nullptr, 10);
    } else if (arg == "--quick") {
      quick = true;
    } else {
      std::cerr << "usage: scenes_bench [--threads=N] [--seed=N] [--quick]\n";
      return 2;
    }
  }
  std::string details;
  std::cout << primesh::bench::MarkdownHeader();
  for (const Case& c : Cases(quick)) {
    const primesh::testing::BenchmarkScene scene = c.make(c.points, seed);
    const primesh::bench::SceneRun run = primesh::bench::RunPrimesh(scene, threads, seed);
    std::cout << primesh::bench::MarkdownRow(scene, run) << std::flush;
    details += "\n" + scene.name + " " + std::to_string(scene.points.size()) + ", primesh:\n" +
               primesh::bench::Diagnose(scene, run);
  }
  std::cout << details;
  return 0;
}
