// The benchmark scenes of issue 3, built from analytic surfaces (analytic_scene.h) and scanned with
// the simulators of scanner.h: a room with furniture (terrestrial scan), a street facade with
// windows (mobile scan with registration error), a machined part at the paper's 2 % noise (sampled
// by area) and a pipe rack with elbows and reducers (terrestrial scan). Each returns the points,
// the true shapes (one per label) and the analytic scene itself.
//
//   BenchmarkScene room = IndoorRoomScene(/*points=*/600'000, /*seed=*/1);
//   Detect(room.points.cloud, …);  ScoreDetection(room.points.label, room.shapes, …);
//
// `points` is a target: the scanners' angular steps are scaled from a pilot scan so that the scan
// has about that many points (within a few per cent); any count from about 50k to 2M works. Units
// are metres, except for the CAD part (millimetres). NoiseFreeReference casts the same sensor again
// without noise and denser, for scoring a surface against what the sensor could see:
//
//   LabeledCloud truth = NoiseFreeReference(room, /*density=*/2.0, /*seed=*/1);  // ~4× the rays
#ifndef PRIMESH_TESTS_TESTING_BENCHMARK_SCENES_H_
#define PRIMESH_TESTS_TESTING_BENCHMARK_SCENES_H_

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "tests/testing/analytic_scene.h"
#include "tests/testing/evaluation.h"
#include "tests/testing/generators.h"
#include "tests/testing/scanner.h"

namespace primesh::testing {

// A scene sampled uniformly by area on every surface (hidden ones too), then noised.
struct AreaSampling {
  size_t points = 0;
};

// The sensor that made a scene's points, with the steps it finally used.
using Sensor = std::variant<AreaSampling, TerrestrialScanner, MobileScanner>;

struct BenchmarkScene {
  std::string name;
  LabeledCloud points;
  std::vector<TrueShape> shapes;  // shapes[i].label == i
  Scene scene;
  Sensor sensor = AreaSampling{};
};

// A 10 × 8 × 3 m room (floor, ceiling, four walls, one with a window and one with a door opening),
// two columns (cylinders, r 0.3 m), a table block and a cabinet (boxes), a ball on the table
// (sphere, r 0.35 m) and a lamp shade (cone frustum), scanned from one terrestrial station at
// (4.2, 3.6, 1.4) m: range noise 1 mm + 0.2 mm/m, mixed pixels with probability 0.3.
BenchmarkScene IndoorRoomScene(size_t points, uint64_t seed);

// A street: a 30 × 12 m facade with 2 × 4 window openings (recessed panes 0.2 m behind it with
// their reveals), the plain facade opposite, the road, and a lamp post (cylinder) with a globe
// (sphere), scanned by a mobile profiler driving along the street at 2.2 m height: range noise
// 5 mm, per-line registration error 1 cm and 0.5 mrad, mixed pixels with probability 0.3.
BenchmarkScene StreetFacadeScene(size_t points, uint64_t seed);

// A machined part in millimetres: a 160 × 90 × 30 plate with two through holes (cylinders, r 15),
// a central boss (cylinder, r 25) joined to the plate by a fillet (a quarter of a torus tube, r 10)
// and ending in a 45° chamfer (cone frustum) and a flat top. Every face is sampled by area
// (hidden ones too) and moved along its normal by Gaussian noise of noise_fraction × the bounding
// box diagonal (the paper: 0.02).
BenchmarkScene CadPartScene(size_t points, double noise_fraction, uint64_t seed);

// A pipe rack: straight pipes (cylinders), a reducer (cone frustum), two 90° elbows (partial tori,
// one bending down, one turning in the horizontal plane), a spherical tank, box-section supports
// and the ground, scanned from one terrestrial station at 7 m: range noise 2 mm + 0.1 mm/m, mixed
// pixels with probability 0.3.
BenchmarkScene PipeRackScene(size_t points, uint64_t seed);

// What the scene's sensor could see, without noise: the same station or trajectory cast again
// with `density` (≥ 1) times the rays per unit of angle and of travel in each direction (about
// density² × the points, more where the scan lost returns to mixed pixels), with no noise, no
// mixed pixels and no registration error; for an area-sampled scene, density² × the points
// sampled on every face. Labels and true normals as in a scan, true σ 0, no outliers.
LabeledCloud NoiseFreeReference(const BenchmarkScene& scene, double density, uint64_t seed);

}  // namespace primesh::testing

#endif  // PRIMESH_TESTS_TESTING_BENCHMARK_SCENES_H_
