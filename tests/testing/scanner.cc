#include "tests/testing/scanner.h"

#include <cmath>
#include <optional>

#include "Eigen/Geometry"
#include "primesh/core/random.h"

namespace primesh::testing {
namespace {

// One scan line: a common sensor origin and one unit direction per beam.
struct Line {
  Eigen::Vector3d origin;
  std::vector<Eigen::Vector3d> directions;
};

// What a beam returned before noise.
struct Return {
  bool hit = false;
  double range = 0.0;
  int surface = -1;
  int label = -1;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // facing the sensor
};

// Where a line's points are finally registered: identity for a terrestrial scan, the line's
// perturbed pose for a mobile one (about the sensor origin).
struct Registration {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

// begin, begin + step, … up to end; a full turn leaves out the angle that repeats the first.
std::vector<double> AngleSteps(double begin, double end, double step) {
  const bool full_turn = end - begin >= 2.0 * std::numbers::pi - 1e-12;
  const auto count = static_cast<size_t>(std::floor((end - begin) / step + 1e-9)) + 1;
  std::vector<double> angles;
  for (size_t i = 0; i < count; ++i) {
    if (full_turn && i > 0 && i * step >= 2.0 * std::numbers::pi - 1e-12) break;
    angles.push_back(begin + i * step);
  }
  return angles;
}

std::vector<Return> CastLine(const Scene& scene, const Line& line, double max_range) {
  std::vector<Return> returns(line.directions.size());
  for (size_t j = 0; j < returns.size(); ++j) {
    const Eigen::Vector3d& d = line.directions[j];
    const std::optional<Hit> hit = scene.Cast(line.origin, d, 0.0, max_range);
    if (!hit) continue;
    const Eigen::Vector3d n =
        hit->normal.dot(d) > 0.0 ? Eigen::Vector3d(-hit->normal) : hit->normal;
    returns[j] = {true, hit->t, hit->surface, scene.surfaces()[hit->surface].label, n};
  }
  return returns;
}

// Whether the neighbour b lies across a depth discontinuity from a: another surface, and a range
// jump (grazing beams on one surface and creases between surfaces produce no mixed pixels).
bool Discontinuous(const Return& a, const Return& b, double min_jump) {
  return b.hit && b.surface != a.surface && std::abs(b.range - a.range) > min_jump;
}

// The range of a neighbour across a depth discontinuity from beam j, if any: the next beam of the
// line first, then the same beam of the next line.
std::optional<double> DiscontinuityNeighbour(const std::vector<Return>& line,
                                             const std::vector<Return>& next_line, size_t j,
                                             double min_jump) {
  if (j + 1 < line.size() && Discontinuous(line[j], line[j + 1], min_jump)) {
    return line[j + 1].range;
  }
  if (j < next_line.size() && Discontinuous(line[j], next_line[j], min_jump)) {
    return next_line[j].range;
  }
  return std::nullopt;
}

void PushPoint(LabeledCloud& out, const Eigen::Vector3d& p, const Eigen::Vector3d& n, double sigma,
               int label) {
  out.cloud.positions.push_back(p.cast<float>());
  out.true_normals.push_back(n.cast<float>());
  out.true_sigma.push_back(static_cast<float>(sigma));
  out.label.push_back(label);
  out.is_outlier.push_back(label < 0 ? 1 : 0);
}

// Turns the returns of one line into points: mixed pixels at discontinuities, range noise, and the
// line's registration.
void EmitLine(const Line& line, const std::vector<Return>& returns,
              const std::vector<Return>& next_returns, const RangeNoise& noise,
              const MixedPixels& mixed, const Registration& registration, RandomStream& rng,
              LabeledCloud& out) {
  for (size_t j = 0; j < returns.size(); ++j) {
    const Return& ret = returns[j];
    if (!ret.hit) continue;
    const Eigen::Vector3d& d = line.directions[j];
    double range = ret.range;
    bool is_mixed = false;
    if (mixed.probability > 0.0) {
      const std::optional<double> other =
          DiscontinuityNeighbour(returns, next_returns, j, mixed.min_jump);
      if (other && rng.UniformDouble() < mixed.probability) {
        range += rng.UniformDouble() * (*other - range);
        is_mixed = true;
      }
    }
    const double sigma = noise.sigma + noise.sigma_per_range * range;
    range += sigma * rng.Normal();
    const Eigen::Vector3d p = line.origin + range * d;
    const Eigen::Vector3d registered =
        registration.rotation * (p - line.origin) + line.origin + registration.translation;
    if (is_mixed) {
      PushPoint(out, registered, Eigen::Vector3d::Zero(), 0.0, -1);
    } else {
      PushPoint(out, registered, registration.rotation * ret.normal,
                sigma * std::abs(ret.normal.dot(d)), ret.label);
    }
  }
}

// Casts and emits lines 0 … count−1 in order, casting one line ahead for the mixed-pixel test.
// make_line(i) gives line i; registration_of(rng) its registration, drawn from the line's
// stream before its noise; line_index collects each point's line.
template <typename MakeLine, typename RegistrationOf>
LabeledCloud ScanLines(const Scene& scene, size_t count, double max_range, const RangeNoise& noise,
                       const MixedPixels& mixed, uint64_t seed, std::string_view stage,
                       MakeLine make_line, RegistrationOf registration_of,
                       std::vector<double>* line_index) {
  LabeledCloud out;
  if (count == 0) return out;
  Line line = make_line(0);
  std::vector<Return> returns = CastLine(scene, line, max_range);
  for (size_t i = 0; i < count; ++i) {
    Line next_line;
    std::vector<Return> next_returns;
    if (i + 1 < count) {
      next_line = make_line(i + 1);
      next_returns = CastLine(scene, next_line, max_range);
    }
    RandomStream rng(seed, stage, i);
    const Registration registration = registration_of(rng);
    EmitLine(line, returns, next_returns, noise, mixed, registration, rng, out);
    if (line_index != nullptr) line_index->resize(out.size(), static_cast<double>(i));
    line = std::move(next_line);
    returns = std::move(next_returns);
  }
  return out;
}

Registration DrawRegistration(const RegistrationError& error, RandomStream& rng) {
  Registration r;
  const Eigen::Vector3d omega =
      error.rotation_sigma * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
  const Eigen::Vector3d t =
      error.translation_sigma * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
  if (omega.norm() > 0.0) {
    r.rotation = Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix();
  }
  r.translation = t;
  return r;
}

// The sensor position and horizontal travel direction at arc length s along the polyline.
std::pair<Eigen::Vector3d, Eigen::Vector3d> PoseAt(const std::vector<Eigen::Vector3d>& polyline,
                                                   double s) {
  for (size_t k = 0; k + 1 < polyline.size(); ++k) {
    const Eigen::Vector3d segment = polyline[k + 1] - polyline[k];
    const double length = segment.norm();
    if (s <= length || k + 2 == polyline.size()) {
      Eigen::Vector3d forward(segment.x(), segment.y(), 0.0);
      return {polyline[k] + std::min(s, length) / length * segment, forward.normalized()};
    }
    s -= length;
  }
  return {polyline.front(), Eigen::Vector3d::UnitX()};
}

double PolylineLength(const std::vector<Eigen::Vector3d>& polyline) {
  double length = 0.0;
  for (size_t k = 0; k + 1 < polyline.size(); ++k) length += (polyline[k + 1] - polyline[k]).norm();
  return length;
}

}  // namespace

LabeledCloud ScanTerrestrial(const Scene& scene, const TerrestrialScanner& scanner, uint64_t seed) {
  const std::vector<double> azimuths =
      AngleSteps(scanner.azimuth_begin, scanner.azimuth_end, scanner.azimuth_step);
  const std::vector<double> elevations =
      AngleSteps(scanner.elevation_begin, scanner.elevation_end, scanner.elevation_step);
  auto make_line = [&](size_t i) {
    Line line{scanner.position, {}};
    const double az = azimuths[i];
    for (double el : elevations) {
      line.directions.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                   std::sin(el));
    }
    return line;
  };
  LabeledCloud out = ScanLines(
      scene, azimuths.size(), scanner.max_range, scanner.noise, scanner.mixed, seed,
      "testing.terrestrial", make_line, [](RandomStream&) { return Registration{}; }, nullptr);
  out.cloud.viewpoint =
      cloud::Viewpoint{.origin = scanner.position, .orientation = Eigen::Quaterniond::Identity()};
  return out;
}

LabeledCloud ScanMobile(const Scene& scene, const MobileScanner& scanner, uint64_t seed) {
  if (scanner.trajectory.size() < 2) return {};
  const std::vector<double> angles =
      AngleSteps(scanner.profile_begin, scanner.profile_end, scanner.profile_step);
  const auto count =
      static_cast<size_t>(std::floor(PolylineLength(scanner.trajectory) / scanner.line_spacing)) +
      1;
  auto make_line = [&](size_t i) {
    const auto [position, forward] = PoseAt(scanner.trajectory, i * scanner.line_spacing);
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d left = up.cross(forward);
    Line line{position, {}};
    for (double phi : angles) line.directions.push_back(std::cos(phi) * up + std::sin(phi) * left);
    return line;
  };
  std::vector<double> line_index;
  LabeledCloud out = ScanLines(
      scene, count, scanner.max_range, scanner.noise, scanner.mixed, seed, "testing.mobile",
      make_line, [&](RandomStream& rng) { return DrawRegistration(scanner.registration, rng); },
      &line_index);
  out.cloud.attributes.push_back({"line", std::move(line_index)});
  return out;
}

}  // namespace primesh::testing
