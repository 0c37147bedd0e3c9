// primesh's estimation + detection on the simulated scenes of tests/testing/benchmark_scenes.h:
// primitive recall and precision (issue 3's rule: same type, point IoU ≥ 0.5, one to one) and
// times, as a Markdown table, followed by what was missed or detected in excess. Not run by ctest:
//   build/bin/scenes_bench [--threads=N] [--seed=N] [--quick] [--only=SCENE] [--points=N]
// --quick runs every scene at 50k points only; --only keeps one scene (room, facade, cad_part,
// pipe_rack); --points sets every kept case's size.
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
  using primesh::testing::CadPartScene;
  using primesh::testing::IndoorRoomScene;
  using primesh::testing::PipeRackScene;
  using primesh::testing::StreetFacadeScene;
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
  std::string only;
  size_t points = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg.starts_with("--threads=")) {
      threads = std::atoi(argv[i] + 10);
    } else if (arg.starts_with("--seed=")) {
      seed = std::strtoull(argv[i] + 7, nullptr, 10);
    } else if (arg == "--quick") {
      quick = true;
    } else if (arg.starts_with("--only=")) {
      only = std::string(arg.substr(7));
    } else if (arg.starts_with("--points=")) {
      points = std::strtoull(argv[i] + 9, nullptr, 10);
    } else {
      std::cerr << "usage: scenes_bench [--threads=N] [--seed=N] [--quick] [--only=SCENE] "
                   "[--points=N]\n";
      return 2;
    }
  }
  std::string details;
  std::cout << primesh::bench::MarkdownHeader();
  for (Case c : Cases(quick)) {
    if (!only.empty() && c.name != only) continue;
    if (points > 0) c.points = points;
    const primesh::testing::BenchmarkScene scene = c.make(c.points, seed);
    const primesh::bench::SceneRun run = primesh::bench::RunPrimesh(scene, threads, seed);
    std::cout << primesh::bench::MarkdownRow(scene, run) << std::flush;
    details += "\n" + scene.name + " " + std::to_string(scene.points.size()) + ", primesh:\n" +
               primesh::bench::Diagnose(scene, run);
  }
  std::cout << details;
  return 0;
}
