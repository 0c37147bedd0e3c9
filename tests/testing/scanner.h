// Scanner simulators: rays cast into an analytic Scene (analytic_scene.h) the way real scanners
// sample, so that density falls with range and incidence, noise acts along the beam, depth
// discontinuities produce mixed pixels and mobile scans carry per-line registration error.
//
//   TerrestrialScanner tls{.position = {4, 3, 1.5}, .azimuth_step = 0.002,
//                          .elevation_step = 0.002};
//   tls.noise = {.sigma = 0.002, .sigma_per_range = 0.0002};
//   tls.mixed = {.probability = 0.5, .min_jump = 0.05};
//   LabeledCloud scan = ScanTerrestrial(scene, tls, /*seed=*/1);
//
//   MobileScanner mls{.trajectory = {{0, 0, 2}, {30, 0, 2}}, .line_spacing = 0.05};
//   mls.registration = {.translation_sigma = 0.01, .rotation_sigma = 0.0005};
//   LabeledCloud drive = ScanMobile(scene, mls, /*seed=*/2);   // attribute "line" per point
//
// Every output point carries its surface's label, the true normal facing the scanner, and as true
// σ the range noise's component along that normal (σ(r)·|cos incidence|). Mixed pixels get label
// −1, is_outlier 1, a zero normal and σ 0. Everything is deterministic in the seed: each scan line
// draws from its own RandomStream(seed, stage, line), and noise comes from RandomStream::Normal.
// Units are the scene's (metres in the benchmark scenes); angles are radians.
#ifndef PRIMESH_TESTS_TESTING_SCANNER_H_
#define PRIMESH_TESTS_TESTING_SCANNER_H_

#include <cstdint>
#include <numbers>
#include <vector>

#include "Eigen/Core"
#include "tests/testing/analytic_scene.h"
#include "tests/testing/generators.h"

namespace primesh::testing {

// Gaussian noise along the beam, σ(r) = sigma + sigma_per_range · r at range r.
struct RangeNoise {
  double sigma = 0.0;            // scene units
  double sigma_per_range = 0.0;  // scene units per unit of range
};

// Where two neighbouring beams (next in the scan line, or the same angle of the next line) hit
// different surfaces at ranges that differ by more than min_jump, the beam's footprint straddles
// a depth discontinuity:
// with `probability` its return is replaced by a mixed pixel at a range uniform between its own
// and its neighbour's. Returns with no neighbour hit (sky) are never mixed.
struct MixedPixels {
  double probability = 0.0;
  double min_jump = 0.05;  // scene units
};

// A pan-tilt scanner at `position`: azimuth about +z from +x, elevation from the horizontal plane
// (+z up), one vertical scan line per azimuth step. Returns beyond max_range are dropped.
struct TerrestrialScanner {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double azimuth_begin = 0.0;
  double azimuth_end = 2.0 * std::numbers::pi;
  double elevation_begin = -std::numbers::pi / 3.0;
  double elevation_end = std::numbers::pi / 3.0;
  double azimuth_step = 0.002;
  double elevation_step = 0.002;
  double max_range = 100.0;
  RangeNoise noise = {};
  MixedPixels mixed = {};
};

// Each scan line's pose is perturbed by an independent rigid transform about the sensor: a
// translation with this σ per axis and a rotation by a vector with this σ per axis (radians). The
// points of one line move together; different lines disagree.
struct RegistrationError {
  double translation_sigma = 0.0;  // scene units
  double rotation_sigma = 0.0;     // radians
};

// A profile scanner carried along `trajectory` (a polyline of at least two sensor positions),
// sweeping one profile every line_spacing of travel in the plane perpendicular to the horizontal
// travel direction. The profile angle is 0 straight up (+z) and grows towards the left of the
// travel direction; profiles span [profile_begin, profile_end] in steps of profile_step. The
// output cloud has a scalar attribute "line" with each point's profile index.
struct MobileScanner {
  std::vector<Eigen::Vector3d> trajectory = {};
  double line_spacing = 0.05;  // scene units
  double profile_begin = -std::numbers::pi;
  double profile_end = std::numbers::pi;
  double profile_step = 0.005;
  double max_range = 100.0;
  RangeNoise noise = {};
  MixedPixels mixed = {};
  RegistrationError registration = {};
};

// The terrestrial scan; the cloud's viewpoint is the scanner position.
LabeledCloud ScanTerrestrial(const Scene& scene, const TerrestrialScanner& scanner, uint64_t seed);

// The mobile scan, with attribute "line"; no viewpoint.
LabeledCloud ScanMobile(const Scene& scene, const MobileScanner& scanner, uint64_t seed);

}  // namespace primesh::testing

#endif  // PRIMESH_TESTS_TESTING_SCANNER_H_
