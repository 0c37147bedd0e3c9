// Efficient RANSAC (Schnabel, Wahl, Klein 2007) with the noise-adaptive support of Jenke et al.
// 2008 §2.2. Section references are to Schnabel et al.
#include "primesh/detect/efficient_ransac.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <optional>
#include <tuple>
#include <type_traits>
#include <utility>
#include <variant>

#include "Eigen/Eigenvalues"
#include "bitmap.h"
#include "coherent_labels.h"
#include "competition.h"
#include "fillets.h"
#include "octree.h"
#include "point_blocks.h"
#include "primesh/cloud/spatial_order.h"
#include "primesh/core/parallel.h"
#include "primesh/core/random.h"
#include "primesh/core/status_macros.h"
#include "working_set.h"

namespace primesh::detect {
namespace {

using internal::WorkingSet;

// Octree levels drawn from for local sampling (§4.3): 1 (eighths of the box) to kLevels.
constexpr int kLevels = 10;
// The smallest scoring subset (§4.4); each further one doubles the points evaluated.
constexpr size_t kFirstSubset = 512;
// Tries at drawing an unassigned point before a draw gives up.
constexpr int kDrawTries = 16;
// Scores are summed support weights (WorkingSet::SupportWeight), below the point count: a
// candidate whose score stays under this fraction of ν cannot have ν supporting points worth
// keeping. Its use is conservative: Extract() checks the true count.
constexpr double kMinMeanWeight = 0.25;
// A bound on minimal sets drawn, for data where the stopping rule would take very long.
constexpr size_t kMaxDraws = 200'000;
// Extraction attempts per round, and failed ones in all. Candidates that qualify by their subset
// score but whose connected support falls short go back with their exact score; on clutter they
// can pile up and be retried round after round, each attempt a pass over every point.
constexpr int kAttemptsPerRound = 64;
constexpr size_t kMaxFailedExtractions = 2'000;
// The local-bias test (Detector::Unbiased): neighbours on each side of a point in Morton order,
// and the allowance for the mean signed residual of m points, in units of their σ:
// kBiasZ / √m (the spread of a true shape's mean) plus kBiasFloor (real surfaces bow, and
// registration leaves passes offset by a fraction of σ, without the shape being wrong). A floor of
// σ/4 cut the walls of the simulated facade scan apart; σ/2 keeps them whole and still stops the
// wrapping shapes of a box at 2 % noise.
constexpr int kBiasWindow = 24;
constexpr double kBiasZ = 3.0;
constexpr double kBiasFloor = 0.5;

// Bounds of the per-point normal deviations (radians): the noise-adaptive angle stays well below
// the 90° between the faces of a box, and the final assignment's looser one at the 60° it always
// had.
constexpr double kMaxNormalDeviation = 50.0 * std::numbers::pi / 180.0;
constexpr double kMaxLooseDeviation = 60.0 * std::numbers::pi / 180.0;

// A curved shape is rejected at extraction when up to six planes support 80 % of its points and
// fit them about as closely (internal::ExplainingPlanes): a cylinder wrapped round a box holds
// four faces, a sphere round one all six. Measured with each point against its nearest plane, at
// 2 % noise: the planes' squared distances sum 0.8–0.95 times the shape's over the unit box's fakes
// and 1.0–1.1 over the CAD part's (cylinders round the plate's edges, cones over two faces), but
// also 0.87–1.8 over the unit scenes' real cylinders and cones of radius 5σ; their squared normal
// sines 0.7–1.5 and 1.8–3.4 times the shape's over the fakes, 5–45 times over the real shapes,
// whose normals turn with the surface. The CAD part's cone over its front and right faces, whose
// apex sits at their corner, matches the faces' blended normals along the edge: 4.6 times, but
// the two planes fit its points 0.75 times as closely. A real shape is the least-squares fit of
// its points, which planes beat by a fifth only where it is no surface of its own: then normals up
// to 6 times the shape's pass.
constexpr internal::PlanesTest kEdgePlanes{.max_planes = 6,
                                           .ratio = 0.8,
                                           .fit_margin = 1.25,
                                           .normal_margin = 4.0,
                                           .close_fit_margin = 0.8,
                                           .close_normal_margin = 6.0,
                                           .trials = 24};
// The scanner's near field (Detector::InSensorNearField): within this fraction of the scene's
// diagonal of the sensor.
constexpr double kNearFieldFraction = 0.05;
// A shape gives way to a more complex one fitted inside its support (Detector::ComplexContender)
// when that one's connected support is kComplexGain times larger. Per more complex type,
// kComplexTrials minimal sets, each drawn within kComplexWindow support points (in Morton order) of
// its first point — far enough apart to condition a cone's fit, near enough that a shape wrapped
// round a box's edges does not pair points of opposite faces — refitted on at most
// kComplexRefitPoints of the support's points that support it (at least kComplexMinSupport of
// the whole support), then scored on about kComplexScorePoints points of the scoring subsets
// before the best is checked exactly.
constexpr double kComplexGain = 1.1;
constexpr int kComplexTrials = 16;
constexpr size_t kComplexMinSupport = 64;
constexpr size_t kComplexWindow = 1024;
constexpr size_t kComplexRefitPoints = 1024;
// A candidate is refitted on at most this many points of its minimal set's octree cell (strided)
// that support it, when there are at least kMinLocalRefitPoints: a minimal set's shape is a few σ
// off, which on a curved shape of ν or so (an elbow's torus next to its pipes) leaves its score
// too low ever to be extracted.
constexpr size_t kLocalRefitPoints = 256;
constexpr size_t kMinLocalRefitPoints = 16;
constexpr uint32_t kComplexScorePoints = 16'384;
// Detector::BossUnderSphere's bounds: the cylinder is refitted kBossSteps times on the points
// whose normals follow it better, which must be kBossShare of the sphere's support (the CAD
// part's boss at 1 %: 0.49–0.54 over four seeds), their squared distances within kBossFitMargin of
// the sphere's (0.96–1.03 there) and their normals kBossNormalGain times closer (17–20 there; over
// a real sphere those points are the band where a cylinder touches it, whose normals follow the
// cylinder about as well as the sphere).
constexpr int kBossSteps = 3;
constexpr double kBossShare = 0.4;
constexpr double kBossNormalGain = 4.0;
constexpr double kBossFitMargin = 1.1;
// The band, in units of a point's tolerance, within which a larger shape explains a smaller
// one's points (Detector::Finish).
constexpr double kRedundantBand = 2.0;
// A new shape and an extracted one are one shape when a joint refit explains this fraction of
// each one's points as one connected piece.
constexpr double kSamePieceRatio = 0.9;
// The least mean number of points per occupied bitmap cell of a shape's support (cells of
// bitmap_cell_factor × ε): scanned surfaces show 6–60 (room_scan1's sparsest shape 5.7), shells
// of scattered outliers 1.3–1.5.
constexpr double kMinPointsPerCell = 3.0;

size_t DerivedMinSupport(size_t inliers) { return std::clamp<size_t>(inliers / 100, 50, 10'000); }

// The inliers of the estimate, in Morton order.
WorkingSet MakeWorkingSet(const cloud::PointCloud& cloud, const estimate::PointEstimates& e,
                          const DetectOptions& options) {
  std::vector<Eigen::Vector3f> inlier_positions;
  std::vector<uint32_t> inliers;
  for (uint32_t k = 0; k < cloud.size(); ++k) {
    if (e.outlier[k]) continue;
    inliers.push_back(k);
    inlier_positions.push_back(cloud.positions[k]);
  }
  const std::vector<uint32_t> order = cloud::MortonOrder(inlier_positions);
  WorkingSet ws;
  const double min_angle = options.max_normal_deviation_degrees * std::numbers::pi / 180.0;
  for (uint32_t o : order) {
    const uint32_t k = inliers[o];
    ws.cloud_index.push_back(k);
    ws.position.push_back(cloud.positions[k].cast<double>());
    ws.normal.push_back(e.normals[k].cast<double>().normalized());
    ws.radius.push_back(e.radius[k]);
    const double sigma =
        std::max<double>(e.sigma[k], options.min_sigma_fraction_of_radius * e.radius[k]);
    ws.tolerance.push_back(static_cast<float>(options.sigma_factor * sigma));
    // A PCA normal over radius ε_k tilts by about σ_k / ε_k; the same n as for the distance.
    const double angle = std::clamp(std::atan(options.sigma_factor * sigma / e.radius[k]),
                                    min_angle, std::max(min_angle, kMaxNormalDeviation));
    ws.min_normal_cos.push_back(static_cast<float>(std::cos(angle)));
    ws.loose_normal_cos.push_back(static_cast<float>(std::cos(
        std::clamp(2.0 * angle, std::min(angle, kMaxLooseDeviation), kMaxLooseDeviation))));
  }
  return ws;
}

// A candidate shape and its score estimated on the first `subsets` scoring subsets (§4.4).
struct Candidate {
  Shape shape;
  int level = 0;
  uint32_t subsets = 0;
  double hits = 0;      // summed support weight of the unassigned points evaluated
  uint32_t tested = 0;  // unassigned points evaluated
};

class Detector {
 public:
  // `sensor`: where the scan was taken from, when known.
  Detector(WorkingSet ws, const DetectOptions& options, size_t min_support,
           const std::optional<Eigen::Vector3d>& sensor, RunContext& context)
      : ws_(std::move(ws)),
        options_(options),
        min_support_(min_support),
        sensor_(sensor),
        context_(context),
        octree_(SortedCodes()),
        blocks_(ws_),
        assigned_(ws_.size(), 0),
        label_(ws_.size(), -1),
        remaining_(ws_.size()) {
    Eigen::AlignedBox3d box;
    for (const Eigen::Vector3d& p : ws_.position) box.extend(p);
    scene_diagonal_ = box.isEmpty() ? 0.0 : box.diagonal().norm();
    enabled_[0] = options.planes;
    enabled_[1] = options.spheres;
    enabled_[2] = options.cylinders;
    enabled_[3] = options.cones;
    enabled_[4] = options.tori;
    for (int t = 0; t < kShapeTypeCount; ++t) {
      if (enabled_[t]) max_minimal_ = std::max(max_minimal_, MinimalSetSize(ShapeType(t)));
    }
    MakeSubsets();
    std::fill(std::begin(level_weight_), std::end(level_weight_), 1.0);
  }

  absl::Status Run(Detection& out);

 private:
  // A shape that lies wholly in the scanner's near field is its own returns, not a surface of the
  // scene: room_scan1 holds 18 % of its points 0.10–0.20 m from the sensor, at eleven distinct
  // ranges, which made spheres, cones and planes round it. The near field is small against the
  // scene, so that a default viewpoint (PCL writes VIEWPOINT 0 0 0 into every PCD file, scanned or
  // not) costs a model at most the shapes within that distance of its origin.
  bool InSensorNearField(std::span<const uint32_t> support) const {
    if (!sensor_ || support.empty()) return false;
    const double reach = kNearFieldFraction * scene_diagonal_;
    for (uint32_t i : support) {
      if ((ws_.position[i] - *sensor_).squaredNorm() >= reach * reach) return false;
    }
    return true;
  }

  std::vector<uint64_t> SortedCodes() const {
    std::vector<Eigen::Vector3f> p(ws_.size());
    for (size_t i = 0; i < ws_.size(); ++i) p[i] = ws_.position[i].cast<float>();
    return cloud::MortonCodes(p);  // the working set is in Morton order: already sorted
  }

  // A random permutation cut into subsets of kFirstSubset, kFirstSubset, 2·kFirstSubset, ….
  void MakeSubsets() {
    permutation_.resize(ws_.size());
    for (uint32_t i = 0; i < ws_.size(); ++i) permutation_[i] = i;
    RandomStream rng(options_.seed, "detect.subsets");
    for (size_t i = ws_.size(); i > 1; --i) {
      std::swap(permutation_[i - 1], permutation_[rng.UniformIndex(i)]);
    }
    // The scoring reads the points in this order: a copy in it reads memory in sequence, not at
    // random over the whole working set (scoring is most of the search on a large scan).
    shuffled_at_.resize(ws_.size());
    shuffled_assigned_.assign(ws_.size(), 0);
    for (uint32_t j = 0; j < ws_.size(); ++j) shuffled_at_[permutation_[j]] = j;
    for (uint32_t i : permutation_) {
      shuffled_.position.push_back(ws_.position[i]);
      shuffled_.normal.push_back(ws_.normal[i]);
      shuffled_.tolerance.push_back(ws_.tolerance[i]);
      shuffled_.min_normal_cos.push_back(ws_.min_normal_cos[i]);
    }
    subset_begin_ = {0};
    size_t size = kFirstSubset;
    while (subset_begin_.back() < ws_.size()) {
      subset_begin_.push_back(std::min(ws_.size(), subset_begin_.back() + size));
      if (subset_begin_.size() > 2) size *= 2;
    }
  }
  uint32_t subset_count() const { return static_cast<uint32_t>(subset_begin_.size() - 1); }

  void EvaluateNextSubset(Candidate& c) const {
    // One dispatch on the shape's type per subset rather than per point.
    std::visit(
        [&](const auto& shape) {
          const internal::Probe<std::decay_t<decltype(shape)>> probe(shape);
          for (size_t j = subset_begin_[c.subsets]; j < subset_begin_[c.subsets + 1]; ++j) {
            if (shuffled_assigned_[j]) continue;
            ++c.tested;
            c.hits += shuffled_.SupportWeight(probe, static_cast<uint32_t>(j));
          }
        },
        c.shape);
    ++c.subsets;
  }

  // The expected support among the remaining points and its ~95 % interval (§4.4: the
  // hypergeometric spread of the subset score, here by its normal approximation).
  double Expected(const Candidate& c) const {
    return c.tested == 0 ? 0.0 : c.hits * remaining_ / c.tested;
  }
  double Spread(const Candidate& c) const {
    if (c.tested == 0) return static_cast<double>(remaining_);
    const double p = (c.hits + 0.5) / (c.tested + 1.0);
    const double fpc = std::max(0.0, 1.0 - static_cast<double>(c.tested) / remaining_);
    return 2.0 * remaining_ * std::sqrt(p * (1.0 - p) * fpc / c.tested);
  }
  bool Better(const Candidate& a, const Candidate& b) const {
    const double ea = Expected(a), eb = Expected(b);
    if (ea != eb) return ea > eb;
    return DegreesOfFreedom(TypeOf(a.shape)) < DegreesOfFreedom(TypeOf(b.shape));
  }

  // §4.3: the probability that one local draw yields a minimal set of a given shape of n points.
  double DrawProbability(double n, int minimal) const {
    return n / (static_cast<double>(remaining_) * kLevels * std::ldexp(1.0, minimal - 1));
  }

  absl::Status DrawRound();
  absl::Status Refine();
  absl::Status EvaluateAll(std::vector<size_t> which);
  std::vector<uint32_t> Support(const Shape& shape) const;
  std::vector<uint32_t> Unbiased(const Shape& shape, std::span<const uint32_t> support) const;
  std::vector<uint32_t> ConnectedSupport(const Shape& shape) const;
  // Up to two least-squares refits of `shape` on its connected `support`, each kept while the
  // refitted shape's connected support is no smaller; both updated in place.
  void RefitOnConnectedSupport(Shape& shape, std::vector<uint32_t>& support) const;
  bool ReachesMinSupport(const Shape& shape, std::span<const uint32_t> support) const;
  internal::CellGrid GridFor(const Shape& shape, std::span<const uint32_t> members) const;
  std::vector<Eigen::Vector2d> DomainCoordinates(const Shape& shape,
                                                 std::span<const uint32_t> members) const;
  // `distance` gets the point's distance to the shape when it supports it.
  bool LooselySupports(const internal::Probe<Shape>& probe, uint32_t i, double* distance) const;
  // Whether the final assignment may give point i to the shape whose support occupies `cells`:
  // it supports it loosely, next to that support's bitmap; then `distance` is its distance to
  // the shape. `probe` probes `shape`.
  bool Claims(const Shape& shape, const internal::Probe<Shape>& probe,
              const internal::OccupiedCells& cells, uint32_t i, double* distance) const {
    return LooselySupports(probe, i, distance) && cells.Near(Parameterize(shape, ws_.position[i]));
  }
  // Whether a shape was added, or points taken out of the search as the scanner's own returns
  // (the candidate may go back re-scored, or fall below ν). `known_best`: the candidate's connected
  // score was already found the best known one; skip the comparison with the runner-up.
  absl::StatusOr<bool> Extract(size_t best, bool known_best = false);
  // Takes `points` out of the search and rescores the candidates.
  absl::Status Take(std::span<const uint32_t> points);
  // Refit(shape) by least squares on the working-set points `members`.
  std::optional<Shape> RefitOn(const Shape& shape, std::span<const uint32_t> members) const {
    std::vector<Eigen::Vector3d> p, n;
    p.reserve(members.size());
    n.reserve(members.size());
    for (uint32_t i : members) {
      p.push_back(ws_.position[i]);
      n.push_back(ws_.normal[i]);
    }
    return Refit(shape, p, n);
  }
  // The summed support weight of the points `support` (a candidate's exact score on them).
  double Score(const Shape& shape, std::span<const uint32_t> support) const {
    const internal::Probe<Shape> probe(shape);
    double score = 0.0;
    for (uint32_t i : support) score += ws_.SupportWeight(probe, i);
    return score;
  }
  // `shape` refitted on the unassigned points it supports among (strided) positions [lo, hi) —
  // the octree cell its minimal set came from — when that gives it more of them.
  Shape LocallyRefitted(const Shape& shape, uint32_t lo, uint32_t hi) const;
  // A more complex shape than `shape` (more degrees of freedom) whose connected support exceeds
  // kComplexGain × `support`, with that support, or nullopt. The search scores the simplest shape
  // that covers a part of a surface as well as the true one would (two sphere zones on one cone,
  // a cylinder along a torus's outer side); the true shape's minimal sets, noisier, may score less
  // than the part's. Fitted on the part's own points, the true shape shows itself.
  std::optional<std::pair<Shape, std::vector<uint32_t>>> ComplexContender(
      const Shape& shape, std::span<const uint32_t> support) const;
  // The cylinder of a boss whose end the sphere covers, with its connected support, or nullopt.
  // At high noise a sphere laid over a boss, its chamfer and its top (the CAD part at 1 %: r 26.9
  // round a boss of r 25) outscores the boss's cylinder, whose points it holds with normals tilted
  // by up to 30°. The cylinder's axis is the direction the support's normals turn least in; it is
  // refitted on the support points whose normals it follows better than the sphere's, and taken
  // when those are at least kBossShare of the support, it fits them about as closely as the
  // sphere, and their normals kBossNormalGain times closer.
  std::optional<std::pair<Shape, std::vector<uint32_t>>> BossUnderSphere(
      const Sphere& sphere, std::span<const uint32_t> support) const;
  // The bounding box of the working-set points `members`, grown by twice their largest sampling
  // radius: boxes of supports that touch intersect.
  Eigen::AlignedBox3d BoxOf(std::span<const uint32_t> members) const {
    Eigen::AlignedBox3d box;
    float reach = 0.0f;
    for (uint32_t i : members) {
      box.extend(ws_.position[i]);
      reach = std::max(reach, ws_.radius[i]);
    }
    const Eigen::Vector3d grow = Eigen::Vector3d::Constant(2.0 * reach);
    return box.isEmpty() ? box : Eigen::AlignedBox3d(box.min() - grow, box.max() + grow);
  }
  // The candidate whose exact (connected) score, computed by a failed Extract(), is highest.
  std::optional<size_t> BestExact() const;
  // The best candidate when §4.1's rule says it is time to extract it.
  std::optional<size_t> Extractable() const;
  // kCancelled / kDeadlineExceeded when the context stops it: its passes would leave labels unset.
  absl::Status Finish(Detection& out);

  WorkingSet ws_;
  const DetectOptions& options_;
  size_t min_support_;
  std::optional<Eigen::Vector3d> sensor_;
  double scene_diagonal_ = 0.0;  // of the working set
  RunContext& context_;
  internal::MortonOctree octree_;
  internal::PointBlocks blocks_;
  bool enabled_[kShapeTypeCount] = {};
  int max_minimal_ = 0;
  std::vector<uint32_t> permutation_;
  std::vector<uint32_t> shuffled_at_;  // the inverse of permutation_
  // The working set's position, normal, tolerance and min_normal_cos in permutation_'s order.
  internal::WorkingSet shuffled_;
  std::vector<size_t> subset_begin_;
  std::vector<uint8_t> assigned_;
  std::vector<uint8_t> shuffled_assigned_;  // assigned_ in permutation_'s order
  std::vector<int32_t> label_;
  size_t remaining_;
  double level_weight_[kLevels + 1];
  std::vector<Candidate> candidates_;
  std::vector<Shape> shapes_;
  std::vector<std::vector<uint32_t>> members_;  // per shape: its working-set points
  std::vector<Eigen::AlignedBox3d> boxes_;      // per shape: BoxOf(members)
  size_t draws_ = 0;
  size_t replaced_at_extraction_ = 0;
  size_t rejected_as_planes_ = 0;
  size_t replaced_by_complex_ = 0;
  size_t rejected_as_sparse_ = 0;
  size_t rejected_in_near_field_ = 0;
  size_t failed_extractions_ = 0;
};

absl::Status Detector::DrawRound() {
  const int round = options_.candidates_per_round;
  double total = 0;
  for (int l = 1; l <= kLevels; ++l) total += level_weight_[l];
  std::vector<std::vector<Candidate>> drawn(round);
  PRIMESH_RETURN_IF_ERROR(ParallelFor(context_, round, 1, [&](size_t b, size_t, size_t) {
    RandomStream rng(options_.seed, "detect.draw", draws_ + b);
    // §4.3's adaptive level distribution: levels that yielded shapes are drawn more often.
    double u = rng.UniformDouble() * total;
    int level = 1;
    while (level < kLevels && u >= level_weight_[level]) u -= level_weight_[level++];
    uint32_t first = 0;
    bool found = false;
    for (int t = 0; t < kDrawTries && !found; ++t) {
      first = static_cast<uint32_t>(rng.UniformIndex(ws_.size()));
      found = !assigned_[first];
    }
    if (!found) return;
    const auto [lo, hi] = octree_.Cell(first, level);
    if (hi - lo < static_cast<uint32_t>(max_minimal_)) return;
    std::vector<uint32_t> set = {first};
    for (int t = 0; t < kDrawTries * max_minimal_ && static_cast<int>(set.size()) < max_minimal_;
         ++t) {
      const uint32_t j = lo + static_cast<uint32_t>(rng.UniformIndex(hi - lo));
      if (!assigned_[j] && std::find(set.begin(), set.end(), j) == set.end()) set.push_back(j);
    }
    if (static_cast<int>(set.size()) < max_minimal_) return;
    Eigen::Vector3d p[4], n[4];
    for (size_t i = 0; i < set.size(); ++i) {
      p[i] = ws_.position[set[i]];
      n[i] = ws_.normal[set[i]];
    }
    for (int t = 0; t < kShapeTypeCount; ++t) {
      if (!enabled_[t]) continue;
      const int m = MinimalSetSize(ShapeType(t));
      std::optional<Shape> shape = FitMinimal(ShapeType(t), {p, size_t(m)}, {n, size_t(m)});
      if (!shape) continue;
      // The minimal set must support its own shape (§4.2's verification).
      bool valid = true;
      for (int i = 0; i < m && valid; ++i) valid = ws_.Supports(*shape, set[i]);
      if (!valid) continue;
      *shape = LocallyRefitted(*shape, lo, hi);
      drawn[b].push_back({*shape, level});
    }
  }));
  draws_ += round;
  const size_t before = candidates_.size();
  for (auto& d : drawn) candidates_.insert(candidates_.end(), d.begin(), d.end());
  std::vector<size_t> fresh;
  for (size_t c = before; c < candidates_.size(); ++c) fresh.push_back(c);
  return EvaluateAll(std::move(fresh));
}

absl::Status Detector::EvaluateAll(std::vector<size_t> which) {
  return ParallelFor(context_, which.size(), 4, [&](size_t begin, size_t end, size_t) {
    for (size_t w = begin; w < end; ++w) EvaluateNextSubset(candidates_[which[w]]);
  });
}

// §4.4: evaluate more subsets for the best candidate and for every candidate whose interval
// still overlaps it, until the best is clear or everything has been evaluated.
absl::Status Detector::Refine() {
  while (!candidates_.empty()) {
    size_t best = 0;
    for (size_t c = 1; c < candidates_.size(); ++c) {
      if (Better(candidates_[c], candidates_[best])) best = c;
    }
    const double lower = Expected(candidates_[best]) - Spread(candidates_[best]);
    std::vector<size_t> overlap;
    for (size_t c = 0; c < candidates_.size(); ++c) {
      if (c == best || candidates_[c].subsets >= subset_count()) continue;
      if (Expected(candidates_[c]) + Spread(candidates_[c]) > lower) overlap.push_back(c);
    }
    if (overlap.empty()) return absl::OkStatus();
    if (candidates_[best].subsets < subset_count()) overlap.push_back(best);
    PRIMESH_RETURN_IF_ERROR(EvaluateAll(std::move(overlap)));
  }
  return absl::OkStatus();
}

Shape Detector::LocallyRefitted(const Shape& shape, uint32_t lo, uint32_t hi) const {
  const size_t stride = std::max<size_t>(1, (hi - lo) / kLocalRefitPoints);
  auto local = [&](const Shape& s) {
    const internal::Probe<Shape> probe(s);
    std::vector<uint32_t> in;
    for (uint32_t j = lo; j < hi; j += static_cast<uint32_t>(stride)) {
      if (!assigned_[j] && ws_.Supports(probe, j)) in.push_back(j);
    }
    return in;
  };
  const std::vector<uint32_t> in = local(shape);
  if (in.size() < kMinLocalRefitPoints) return shape;
  const std::optional<Shape> refit = RefitOn(shape, in);
  if (!refit || local(*refit).size() < in.size()) return shape;
  return *refit;
}

std::vector<uint32_t> Detector::Support(const Shape& shape) const {
  std::vector<uint8_t> supports(ws_.size(), 0);
  std::vector<uint8_t> reached(blocks_.size(), 0);
  std::visit(
      [&](const auto& typed) {
        const internal::Probe<std::decay_t<decltype(typed)>> probe(typed);
        (void)ParallelFor(context_, blocks_.size(), 64, [&](size_t first, size_t last, size_t) {
          for (size_t b = first; b < last; ++b) {
            if (!blocks_.MayReach(probe, b)) continue;
            reached[b] = 1;
            for (uint32_t i = blocks_.begin(b); i < blocks_.end(b); ++i) {
              supports[i] = !assigned_[i] && ws_.Supports(probe, i);
            }
          }
        });
      },
      shape);
  std::vector<uint32_t> out;
  for (size_t b = 0; b < blocks_.size(); ++b) {
    if (!reached[b]) continue;
    for (uint32_t i = blocks_.begin(b); i < blocks_.end(b); ++i) {
      if (supports[i]) out.push_back(i);
    }
  }
  return out;
}

// The bitmap over `shape`'s parameter domain for the points `members`: cells of
// bitmap_cell_factor × their median sampling radius.
internal::CellGrid Detector::GridFor(const Shape& shape, std::span<const uint32_t> members) const {
  std::vector<float> radii;
  for (uint32_t i : members) radii.push_back(ws_.radius[i]);
  double median = 0.0;
  if (!radii.empty()) {
    std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
    median = radii[radii.size() / 2];
  }
  return internal::CellGrid(std::max(1e-12, options_.bitmap_cell_factor * median),
                            DomainPeriods(shape));
}

std::vector<Eigen::Vector2d> Detector::DomainCoordinates(const Shape& shape,
                                                         std::span<const uint32_t> members) const {
  std::vector<Eigen::Vector2d> uv;
  uv.reserve(members.size());
  for (uint32_t i : members) uv.push_back(Parameterize(shape, ws_.position[i]));
  return uv;
}

// The points of `support` (ascending, so in Morton order) around which the shape runs through
// the points rather than beside them. §2.2's test is per point, and at the paper's 2 % noise its
// band is wide enough for a wrong shape — a cylinder wrapped round a box, a sphere round a
// corner — to hold a good part of several faces and outscore each face's plane. Such a shape
// lies off the points' local mean: the signed residuals of a neighbourhood are biased, where a
// true shape's average out to zero within σ/√m.
std::vector<uint32_t> Detector::Unbiased(const Shape& shape,
                                         std::span<const uint32_t> support) const {
  // A plane cannot wrap round anything; real walls bow and carry registration offsets of about
  // σ, which the test would cut out of them.
  if (TypeOf(shape) == ShapeType::kPlane) return {support.begin(), support.end()};
  std::vector<double> residual(support.size());
  (void)ParallelFor(context_, support.size(), 8192, [&](size_t begin, size_t end, size_t) {
    for (size_t j = begin; j < end; ++j) {
      residual[j] = SignedDistance(shape, ws_.position[support[j]]);
    }
  });
  std::vector<uint8_t> keep(support.size(), 0);
  (void)ParallelFor(context_, support.size(), 8192, [&](size_t begin, size_t end, size_t) {
    for (size_t j = begin; j < end; ++j) {
      const uint32_t i = support[j];
      const double reach = 2.0 * ws_.radius[i];
      double sum = 0.0, sigma = 0.0;
      int m = 0;
      const size_t lo = j >= kBiasWindow ? j - kBiasWindow : 0;
      const size_t hi = std::min(support.size(), j + kBiasWindow + 1);
      for (size_t q = lo; q < hi; ++q) {
        if ((ws_.position[support[q]] - ws_.position[i]).squaredNorm() > reach * reach) continue;
        sum += residual[q];
        sigma += ws_.tolerance[support[q]] / options_.sigma_factor;
        ++m;
      }
      sigma /= m;
      keep[j] = std::abs(sum / m) <= (kBiasZ / std::sqrt(m) + kBiasFloor) * sigma;
    }
  });
  std::vector<uint32_t> out;
  for (size_t j = 0; j < support.size(); ++j) {
    if (keep[j]) out.push_back(support[j]);
  }
  return out;
}

// The unbiased support reduced to its largest connected component in the parameter domain
// (§4.5).
std::vector<uint32_t> Detector::ConnectedSupport(const Shape& shape) const {
  std::vector<uint32_t> support = Unbiased(shape, Support(shape));
  if (support.empty()) return support;
  std::vector<uint32_t> out;
  for (uint32_t j :
       internal::LargestComponent(DomainCoordinates(shape, support), GridFor(shape, support))) {
    out.push_back(support[j]);
  }
  return out;
}

void Detector::RefitOnConnectedSupport(Shape& shape, std::vector<uint32_t>& support) const {
  for (int pass = 0; pass < 2 && !support.empty(); ++pass) {
    const std::optional<Shape> refit = RefitOn(shape, support);
    if (!refit) return;
    std::vector<uint32_t> refit_support = ConnectedSupport(*refit);
    if (refit_support.size() < support.size()) return;
    shape = *refit;
    support = std::move(refit_support);
  }
}

// Whether the shape holds ν points: its connected `support`, or, short of ν, the points the final
// assignment would give it (Finish's looser normal test, next to the support's bitmap, nearer to
// it than to the shape that holds them now). ν bounds the shapes reported, and a shape is reported
// with the latter: the strict test leaves out the band along each edge, where estimated normals
// blend across it, and a neighbour found first took its side of the band — a table's side of
// 2 146 points at ν 1 996 holds 1 930 strictly.
bool Detector::ReachesMinSupport(const Shape& shape, std::span<const uint32_t> support) const {
  if (support.size() >= min_support_) return true;
  if (support.empty()) return false;
  const internal::OccupiedCells occupied(DomainCoordinates(shape, support),
                                         GridFor(shape, support));
  std::vector<uint8_t> claimed(ws_.size(), 0);
  const internal::Probe<Shape> probe(shape);
  (void)ParallelFor(context_, blocks_.size(), 64, [&](size_t first, size_t last, size_t) {
    for (size_t b = first; b < last; ++b) {
      if (!blocks_.MayReach(probe, b)) continue;  // Claims tests the distance first
      for (uint32_t i = blocks_.begin(b); i < blocks_.end(b); ++i) {
        if (assigned_[i] && label_[i] < 0) continue;  // the scanner's own returns
        double distance;
        if (!Claims(shape, probe, occupied, i, &distance)) continue;
        claimed[i] = !assigned_[i] || distance < Distance(shapes_[label_[i]], ws_.position[i]);
      }
    }
  });
  return static_cast<size_t>(std::count(claimed.begin(), claimed.end(), 1)) >= min_support_;
}

absl::StatusOr<bool> Detector::Extract(size_t best, bool known_best) {
  Shape shape = candidates_[best].shape;
  const int level = candidates_[best].level;
  std::vector<uint32_t> support = ConnectedSupport(shape);
  // The subset score counted every supporting point; the connected support may be far smaller
  // (a corner's cone touches three faces along three lines). When another candidate may still be
  // better, this one goes back with its exact score (as CGAL's implementation does).
  double runner_up = 0.0;
  for (size_t c = 0; c < candidates_.size(); ++c) {
    if (c != best) runner_up = std::max(runner_up, Expected(candidates_[c]));
  }
  const double score = Score(shape, support);
  const bool goes_back = !known_best && score < runner_up;
  // Refit on the connected support, then take the support of the refitted shape (§4.5). Also
  // when the candidate goes back, which it does refitted, with the refitted shape's score: a
  // minimal set's shape is a few σ off, and a shape barely above ν (a column of 1.2 ν) whose
  // unrefitted candidates keep losing to inflated estimates would never be taken.
  RefitOnConnectedSupport(shape, support);
  if (goes_back) {
    Candidate& c = candidates_[best];
    c.shape = shape;
    c.subsets = subset_count();
    c.tested = static_cast<uint32_t>(remaining_);
    c.hits = Score(shape, support);
    return false;
  }
  candidates_.erase(candidates_.begin() + static_cast<std::ptrdiff_t>(best));
  if (!ReachesMinSupport(shape, support)) return false;
  if (TypeOf(shape) != ShapeType::kPlane) {
    if (auto complex = ComplexContender(shape, support)) {
      std::tie(shape, support) = *std::move(complex);
      ++replaced_by_complex_;
    }
  }
  if (const Sphere* sphere = std::get_if<Sphere>(&shape);
      sphere && enabled_[static_cast<int>(ShapeType::kCylinder)]) {
    if (auto boss = BossUnderSphere(*sphere, support)) {
      std::tie(shape, support) = *std::move(boss);
      ++replaced_by_complex_;
    }
  }
  // A near-flat sphere or cylinder that is really a plane scores like the plane: the simpler
  // shape takes over when its own connected support is about as large. Its own, not its share of
  // the detected shape's: at high noise the curved shape also takes in the blurred edge points
  // of neighbouring faces, which the plane rightly leaves.
  for (Shape simpler : internal::SimplerContenders(shape, support, ws_, enabled_)) {
    std::vector<uint32_t> simpler_support = ConnectedSupport(simpler);
    // Fitted to all of the curved shape's points, the simpler one also leans towards the points
    // only the extra freedom took in (the bands of a near-flat torus's neighbouring faces; the
    // fillet below a boss that a cone of 2° bends into): it competes refitted on its own support.
    RefitOnConnectedSupport(simpler, simpler_support);
    if (simpler_support.size() >= options_.simpler_shape_support_ratio * support.size()) {
      shape = simpler;
      support = std::move(simpler_support);
      ++replaced_at_extraction_;
      break;
    }
  }
  if (!ReachesMinSupport(shape, support)) return false;
  // A curved shape made of faces gives way to its best face at once: the faces score below it
  // (each holds part of its points), so left to the search they would lose again to the next such
  // shape rebuilt on the same bands.
  if (TypeOf(shape) != ShapeType::kPlane && enabled_[0]) {
    const std::vector<Plane> planes =
        internal::ExplainingPlanes(shape, support, ws_, kEdgePlanes, options_.seed ^ draws_);
    if (!planes.empty()) {
      ++rejected_as_planes_;
      candidates_.push_back({planes.front(), level});
      return Extract(candidates_.size() - 1, /*known_best=*/true);
    }
  }
  // A surface sampled at its own sampling radius puts about ten points in each cell of the bitmap;
  // a scatter of outliers that happens to lie in a shape's band (a shell inside a sphere, in a
  // cloud with 10 % uniform outliers) puts one or two.
  if (internal::PointsPerOccupiedCell(DomainCoordinates(shape, support), GridFor(shape, support)) <
      kMinPointsPerCell) {
    ++rejected_as_sparse_;
    return false;
  }
  if (InSensorNearField(support)) {  // out of the search, unlabelled, so it stops winning
    ++rejected_in_near_field_;
    PRIMESH_RETURN_IF_ERROR(Take(support));
    return true;
  }
  // A piece of a shape already found — the two supports cut apart by the bitmap or the bias test
  // because the first fit was off, or a zone of a cone taken first by a sphere or a cylinder that
  // fits it as well — joins it: when the more complex of the two shapes, refitted on both
  // supports, explains them as one connected piece, it replaces the earlier shape.
  const Eigen::AlignedBox3d box = BoxOf(support);
  int32_t id = static_cast<int32_t>(shapes_.size());
  for (size_t s = 0; s < shapes_.size(); ++s) {
    if (!boxes_[s].intersects(box)) continue;
    // A plane joins only planes: the curved shape refitted on a plane and its neighbour flattens
    // into it (a cone of 88° over a floor), or wraps the edge between them.
    const bool plane = TypeOf(shape) == ShapeType::kPlane;
    if ((TypeOf(shapes_[s]) == ShapeType::kPlane) != plane) continue;
    const bool simpler = DegreesOfFreedom(TypeOf(shapes_[s])) < DegreesOfFreedom(TypeOf(shape));
    std::vector<uint32_t> both = support;
    both.insert(both.end(), members_[s].begin(), members_[s].end());
    const std::optional<Shape> joint = RefitOn(simpler ? shape : shapes_[s], both);
    if (!joint) continue;
    const internal::Probe<Shape> probe(*joint);
    std::vector<uint32_t> supported;
    size_t supported_new = 0;  // the first ones, from `support`
    for (size_t j = 0; j < both.size(); ++j) {
      if (!ws_.Supports(probe, both[j])) continue;
      supported.push_back(both[j]);
      if (j < support.size()) ++supported_new;
    }
    // One connected piece holding most of each part, not only of the two together: coplanar
    // panes of a row of windows stay apart, and a pane 20 cm behind a wall of thirty times its
    // points does not join the wall just because the wall alone is 97 % of both.
    size_t connected_new = 0, connected_old = 0;
    for (uint32_t j : internal::LargestComponent(DomainCoordinates(*joint, supported),
                                                 GridFor(*joint, supported))) {
      ++(j < supported_new ? connected_new : connected_old);
    }
    if (connected_new < kSamePieceRatio * static_cast<double>(support.size()) ||
        connected_old < kSamePieceRatio * static_cast<double>(members_[s].size())) {
      continue;
    }
    // A curved joint must pass the test each curved shape passed alone: two pieces round a box's
    // edges, of one type or of two, may make one wrapping shape.
    if (TypeOf(*joint) != ShapeType::kPlane) {
      std::sort(both.begin(), both.end());
      if (!internal::ExplainingPlanes(*joint, both, ws_, kEdgePlanes, options_.seed ^ draws_)
               .empty()) {
        continue;
      }
    }
    shapes_[s] = *joint;
    id = static_cast<int32_t>(s);
    break;
  }
  if (id == static_cast<int32_t>(shapes_.size())) {
    shapes_.push_back(shape);
    members_.emplace_back();
    boxes_.emplace_back();
  }
  for (uint32_t i : support) label_[i] = id;
  members_[id].insert(members_[id].end(), support.begin(), support.end());
  boxes_[id].extend(box);
  level_weight_[level] += static_cast<double>(support.size()) / min_support_;
  PRIMESH_RETURN_IF_ERROR(Take(support));
  return true;
}

absl::Status Detector::Take(std::span<const uint32_t> points) {
  for (uint32_t i : points) assigned_[i] = shuffled_assigned_[shuffled_at_[i]] = 1;
  remaining_ -= points.size();
  // Scores of the other candidates counted points that are now taken: evaluate them afresh.
  for (Candidate& c : candidates_) c.subsets = c.hits = c.tested = 0;
  std::vector<size_t> all(candidates_.size());
  for (size_t c = 0; c < all.size(); ++c) all[c] = c;
  return EvaluateAll(std::move(all));
}

std::optional<std::pair<Shape, std::vector<uint32_t>>> Detector::ComplexContender(
    const Shape& shape, std::span<const uint32_t> support) const {
  if (support.size() < kComplexMinSupport) return std::nullopt;
  // The minimal sets are drawn in sequence (the same stream whatever the thread count), then
  // fitted and scored in parallel; the best is taken in drawing order.
  RandomStream rng(options_.seed, "detect.complex", shapes_.size());
  struct Trial {
    ShapeType type;
    Eigen::Vector3d p[4], n[4];
  };
  std::vector<Trial> trials;
  for (int t = 0; t < kShapeTypeCount; ++t) {
    const ShapeType type = ShapeType(t);
    if (!enabled_[t] || DegreesOfFreedom(type) <= DegreesOfFreedom(TypeOf(shape))) continue;
    for (int trial = 0; trial < kComplexTrials; ++trial) {
      Trial& draw = trials.emplace_back();
      draw.type = type;
      const size_t first = rng.UniformIndex(support.size());
      const size_t lo = first >= kComplexWindow ? first - kComplexWindow : 0;
      const size_t hi = std::min(support.size(), first + kComplexWindow);
      for (int i = 0; i < MinimalSetSize(type); ++i) {
        const uint32_t j = support[i == 0 ? first : lo + rng.UniformIndex(hi - lo)];
        draw.p[i] = ws_.position[j];
        draw.n[i] = ws_.normal[j];
      }
    }
  }
  std::vector<std::optional<Candidate>> scored(trials.size());
  (void)ParallelFor(context_, trials.size(), 1, [&](size_t begin, size_t end, size_t) {
    for (size_t k = begin; k < end; ++k) {
      const Trial& draw = trials[k];
      const size_t m = static_cast<size_t>(MinimalSetSize(draw.type));
      std::optional<Shape> fit = FitMinimal(draw.type, {draw.p, m}, {draw.n, m});
      if (!fit) continue;
      // Supporting points strided over the support: enough for a first refit, cheap on a shape
      // of a hundred thousand points.
      const size_t stride = std::max<size_t>(1, support.size() / kComplexRefitPoints);
      const internal::Probe<Shape> probe(*fit);
      std::vector<uint32_t> in;
      for (size_t j = 0; j < support.size(); j += stride) {
        if (ws_.Supports(probe, support[j])) in.push_back(support[j]);
      }
      if (in.size() < std::max<size_t>(16, kComplexMinSupport / stride)) continue;
      if (std::optional<Shape> refit = RefitOn(*fit, in)) fit = refit;
      Candidate c{*fit, 0};
      while (c.subsets < subset_count() && c.tested < kComplexScorePoints) EvaluateNextSubset(c);
      scored[k] = c;
    }
  });
  std::optional<Candidate> best;
  for (const std::optional<Candidate>& c : scored) {
    if (c && (!best || Expected(*c) > Expected(*best))) best = c;
  }
  if (!best || Expected(*best) < kComplexGain * static_cast<double>(support.size())) {
    return std::nullopt;
  }
  Shape contender = best->shape;
  std::vector<uint32_t> contender_support = ConnectedSupport(contender);
  if (const std::optional<Shape> refit = RefitOn(contender, contender_support)) {
    std::vector<uint32_t> refit_support = ConnectedSupport(*refit);
    if (refit_support.size() >= contender_support.size()) {
      contender = *refit;
      contender_support = std::move(refit_support);
    }
  }
  if (static_cast<double>(contender_support.size()) <
      kComplexGain * static_cast<double>(support.size())) {
    return std::nullopt;
  }
  return std::make_pair(contender, std::move(contender_support));
}

std::optional<std::pair<Shape, std::vector<uint32_t>>> Detector::BossUnderSphere(
    const Sphere& sphere, std::span<const uint32_t> support) const {
  if (support.size() < kComplexMinSupport) return std::nullopt;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (uint32_t i : support) scatter += ws_.normal[i] * ws_.normal[i].transpose();
  const Eigen::Vector3d axis =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(0);
  double radius = 0.0;
  for (uint32_t i : support) {
    const Eigen::Vector3d d = ws_.position[i] - sphere.center;
    radius += (d - d.dot(axis) * axis).norm();
  }
  Shape boss = Cylinder{sphere.center, axis, radius / static_cast<double>(support.size())};
  std::vector<uint32_t> own;  // the support points whose normals follow the cylinder better
  for (int step = 0; step < kBossSteps; ++step) {
    const internal::Probe<Shape> probe(boss);
    own.clear();
    for (uint32_t i : support) {
      const Eigen::Vector3d& x = ws_.position[i];
      if (ws_.Supports(probe, i) && std::abs(ws_.normal[i].dot(probe.NormalAt(x))) >
                                        std::abs(ws_.normal[i].dot(NormalAt(sphere, x)))) {
        own.push_back(i);
      }
    }
    if (own.size() < kComplexMinSupport) return std::nullopt;
    if (std::optional<Shape> refit = RefitOn(boss, own)) boss = *refit;
  }
  if (own.size() < min_support_ ||
      static_cast<double>(own.size()) < kBossShare * static_cast<double>(support.size())) {
    return std::nullopt;
  }
  double squared = 0.0, sphere_squared = 0.0, sine = 0.0, sphere_sine = 0.0;
  for (uint32_t i : own) {
    const Eigen::Vector3d& x = ws_.position[i];
    const double d = Distance(boss, x), ds = Distance(sphere, x);
    const double c = ws_.normal[i].dot(NormalAt(boss, x)),
                 cs = ws_.normal[i].dot(NormalAt(sphere, x));
    squared += d * d;
    sphere_squared += ds * ds;
    sine += 1.0 - c * c;
    sphere_sine += 1.0 - cs * cs;
  }
  if (squared > kBossFitMargin * sphere_squared || sphere_sine < kBossNormalGain * sine) {
    return std::nullopt;
  }
  std::vector<uint32_t> boss_support = ConnectedSupport(boss);
  RefitOnConnectedSupport(boss, boss_support);
  return std::make_pair(boss, std::move(boss_support));
}

std::optional<size_t> Detector::BestExact() const {
  std::optional<size_t> best;
  for (size_t c = 0; c < candidates_.size(); ++c) {
    const Candidate& k = candidates_[c];
    if (k.subsets != subset_count() || k.tested != remaining_ || k.hits < min_support_) continue;
    if (!best || k.hits > candidates_[*best].hits) best = c;
  }
  return best;
}

std::optional<size_t> Detector::Extractable() const {
  if (candidates_.empty()) return std::nullopt;
  size_t best = 0;
  for (size_t c = 1; c < candidates_.size(); ++c) {
    if (Better(candidates_[c], candidates_[best])) best = c;
  }
  const Candidate& b = candidates_[best];
  const double n = Expected(b);
  const double p = DrawProbability(n, MinimalSetSize(TypeOf(b.shape)));
  // §4.1: extract once a better candidate would have been drawn by now with probability p.
  if (n >= kMinMeanWeight * min_support_ &&
      std::pow(1.0 - std::min(p, 1.0), static_cast<double>(draws_)) < 1.0 - options_.probability) {
    return best;
  }
  return std::nullopt;
}

absl::Status Detector::Run(Detection& out) {
  const double miss = 1.0 - options_.probability;
  while (remaining_ >= min_support_ && draws_ < kMaxDraws) {
    PRIMESH_RETURN_IF_ERROR(context_.Check());
    ++out.rounds;
    PRIMESH_RETURN_IF_ERROR(DrawRound());
    // Candidates that cannot reach ν are of no further use.
    std::erase_if(candidates_, [&](const Candidate& c) {
      return c.subsets > 0 && Expected(c) + Spread(c) < kMinMeanWeight * min_support_;
    });
    PRIMESH_RETURN_IF_ERROR(Refine());
    // Extraction may fail (the connected support falls below ν, or the candidate goes back with
    // its exact score): then the next one is tried, and the stopping rule below still applies —
    // else clutter, whose candidates keep qualifying and keep failing, would run to kMaxDraws.
    bool added = false;
    for (int attempt = 0; attempt < kAttemptsPerRound && !added; ++attempt) {
      const std::optional<size_t> best = Extractable();
      if (!best) break;
      PRIMESH_ASSIGN_OR_RETURN(added, Extract(*best));
      if (!added) ++failed_extractions_;
    }
    // Every attempt lost to a runner-up's estimate: when the estimates count points of other
    // components — the coplanar panes of a facade's windows make hundreds of candidates of one
    // plane, each expecting all panes while its connected support is one pane — they stay
    // inflated however often they are tried. The best connected candidate found is then taken.
    if (!added) {
      if (const std::optional<size_t> exact = BestExact()) {
        PRIMESH_ASSIGN_OR_RETURN(added, Extract(*exact, /*known_best=*/true));
        if (!added) ++failed_extractions_;
      }
    }
    if (added) continue;
    if (failed_extractions_ >= kMaxFailedExtractions) break;
    // §4.1's stopping rule: a shape of ν points would have been drawn with probability p.
    const double p_min = DrawProbability(static_cast<double>(min_support_), max_minimal_);
    const double missed = std::pow(1.0 - std::min(p_min, 1.0), static_cast<double>(draws_));
    context_.ReportProgress("detect", std::min(0.95, std::log(missed) / std::log(miss) * 0.95));
    if (missed < miss) break;
  }
  out.candidates_drawn = draws_;
  out.replaced_by_simpler += replaced_at_extraction_;
  out.rejected_as_planes = rejected_as_planes_;
  out.rejected_as_sparse = rejected_as_sparse_;
  out.rejected_in_near_field = rejected_in_near_field_;
  out.replaced_by_complex = replaced_by_complex_;
  return Finish(out);
}

// The final assignment's looser test: the point's own distance tolerance, but twice the normal
// deviation (at most 60°), since estimated normals blend across sharp edges within about one
// sampling radius while the points themselves lie on their face.
bool Detector::LooselySupports(const internal::Probe<Shape>& probe, uint32_t i,
                               double* distance) const {
  Eigen::Vector3d normal;
  return probe.Near(ws_.position[i], ws_.tolerance[i], distance, &normal) &&
         std::abs(normal.dot(ws_.normal[i])) >= ws_.loose_normal_cos[i];
}

// After the search: shape competition; shapes whose points other, larger shapes already explain
// are dropped; then every inlier goes to the shape it supports best among those whose bitmap
// holds it or its neighbour cell (so the result does not depend on the extraction order and no
// disjoint patch is annexed); finally shapes left below ν are dropped.
absl::Status Detector::Finish(Detection& out) {
  size_t shapes = shapes_.size();
  std::vector<std::vector<uint32_t>> members(shapes);
  for (uint32_t i = 0; i < ws_.size(); ++i) {
    if (label_[i] >= 0) members[label_[i]].push_back(i);
  }
  // Shape s's bitmap of its members, in its current parameters' domain.
  auto cells_of = [&](const Shape& shape, std::span<const uint32_t> points) {
    return internal::OccupiedCells(DomainCoordinates(shape, points), GridFor(shape, points));
  };
  std::vector<internal::OccupiedCells> occupied;
  occupied.reserve(shapes);
  for (size_t s = 0; s < shapes; ++s) occupied.push_back(cells_of(shapes_[s], members[s]));
  // Whether shape s explains point i: within twice its band, its normal within the loose bound,
  // next to its points in its bitmap.
  auto explains = [&](size_t s, uint32_t i) {
    const Eigen::Vector3d& x = ws_.position[i];
    return Distance(shapes_[s], x) < kRedundantBand * ws_.tolerance[i] &&
           std::abs(NormalAt(shapes_[s], x).dot(ws_.normal[i])) >= ws_.loose_normal_cos[i] &&
           occupied[s].Near(Parameterize(shapes_[s], x));
  };
  // A simpler shape that explains the points no other shape does takes the shape's place: a
  // hole's wall at 1 % noise made a torus whose barrel also held the rims of the plate's faces
  // round it, which those faces explain; without them a cylinder holds the rest. A shell of the
  // shape (a shape it explains in turn, about to give way below) explains nothing here.
  auto explained_share = [&](size_t s, size_t q) {
    size_t n = 0;
    for (uint32_t i : members[q]) n += explains(s, i);
    return static_cast<double>(n) / static_cast<double>(std::max<size_t>(1, members[q].size()));
  };
  auto simpler_than = [&](const Shape& shape, std::span<const uint32_t> support) {
    return internal::SimplerShape(shape, support, ws_, options_.simpler_shape_support_ratio,
                                  enabled_);
  };
  // The cylinder round a torus's axis, where it supports the torus's `own` points as a simpler
  // shape must.
  auto wall_round = [&](const Torus& torus, std::span<const uint32_t> own) -> std::optional<Shape> {
    std::optional<Shape> wall = internal::CylinderRoundAxis(torus, own, ws_);
    if (wall && internal::SupportsShare(*wall, own, ws_, options_.simpler_shape_support_ratio)) {
      return wall;
    }
    return std::nullopt;
  };
  for (size_t s = 0; s < shapes; ++s) {
    PRIMESH_RETURN_IF_ERROR(context_.Check());
    std::optional<Shape> simpler = simpler_than(shapes_[s], members[s]);
    if (!simpler && TypeOf(shapes_[s]) != ShapeType::kPlane) {
      std::vector<size_t> others;
      for (size_t q = 0; q < shapes; ++q) {
        if (q != s && explained_share(s, q) < options_.redundant_support_ratio) others.push_back(q);
      }
      std::vector<uint32_t> own;
      for (uint32_t i : members[s]) {
        if (std::none_of(others.begin(), others.end(), [&](size_t q) { return explains(q, i); })) {
          own.push_back(i);
        }
      }
      if (own.size() < members[s].size() && own.size() >= min_support_) {
        // Fitted from the simpler shape in turn, the next simpler one may hold them too (a cone
        // of a fifth of a degree from the torus, then the cylinder it is).
        for (std::optional<Shape> next = simpler_than(shapes_[s], own); next;
             next = simpler_than(*next, own)) {
          simpler = next;
        }
        const Torus* torus = std::get_if<Torus>(&shapes_[s]);
        if (!simpler && torus && enabled_[static_cast<int>(ShapeType::kCylinder)]) {
          simpler = wall_round(*torus, own);
        }
      }
    }
    if (simpler) {
      shapes_[s] = *simpler;
      occupied[s] = cells_of(shapes_[s], members[s]);
      ++out.replaced_by_simpler;
    }
  }
  // Smallest first: a shape gives way when larger kept shapes explain most of its points (a cone
  // fitted into the corner of a box, a thin cylinder along one of its edges), within twice their
  // band: what a large shape's support leaves behind is the tails of its noise beyond 3σ, and at
  // high noise with outliers those tails and the outliers beside them make a shell round it (a
  // spindle torus round a sphere, a cylinder through a cone) that is no surface of its own.
  std::vector<size_t> by_size(shapes);
  std::iota(by_size.begin(), by_size.end(), 0);
  std::stable_sort(by_size.begin(), by_size.end(),
                   [&](size_t a, size_t b) { return members[a].size() < members[b].size(); });
  std::vector<uint8_t> kept(shapes, 1);
  for (size_t r = 0; r < shapes; ++r) {
    const size_t s = by_size[r];
    size_t explained = 0;
    for (uint32_t i : members[s]) {
      for (size_t q = r + 1; q < shapes; ++q) {
        if (kept[by_size[q]] && explains(by_size[q], i)) {
          ++explained;
          break;
        }
      }
    }
    if (explained >= options_.redundant_support_ratio * members[s].size()) {
      kept[s] = 0;
      ++out.redundant_removed;
    }
  }
  // Fillets round the feet of the kept cylinders on the kept planes (fillets.h), before the
  // final assignment, which gives them the corner's points they explain best.
  const size_t first_fillet = shapes;
  std::vector<std::pair<size_t, size_t>> joined;  // per fillet: its plane and its cylinder
  if (enabled_[static_cast<int>(ShapeType::kTorus)]) {
    std::vector<internal::Fillet> fillets;
    for (size_t s = 0; s < shapes; ++s) {
      if (!kept[s] || !std::holds_alternative<Plane>(shapes_[s])) continue;
      PRIMESH_RETURN_IF_ERROR(context_.Check());
      for (size_t q = 0; q < shapes; ++q) {
        const Cylinder* cylinder = std::get_if<Cylinder>(&shapes_[q]);
        if (!cylinder || !kept[q]) continue;
        std::optional<internal::Fillet> fillet =
            internal::FilletBetween(std::get<Plane>(shapes_[s]), static_cast<int32_t>(s), *cylinder,
                                    static_cast<int32_t>(q), label_, ws_, min_support_);
        if (!fillet) continue;
        // The torus is tangent to the two shapes as refitted without its points.
        shapes_[s] = fillet->plane;
        shapes_[q] = fillet->cylinder;
        occupied[s] = cells_of(shapes_[s], members[s]);
        occupied[q] = cells_of(shapes_[q], members[q]);
        fillets.push_back(std::move(*fillet));
        joined.emplace_back(s, q);
      }
    }
    for (internal::Fillet& fillet : fillets) {
      shapes_.push_back(fillet.torus);
      kept.push_back(1);
      occupied.push_back(cells_of(fillet.torus, fillet.support));
      members.push_back(std::move(fillet.support));
      ++out.fillets_added;
    }
    shapes = shapes_.size();
  }
  std::vector<int32_t> relabel(ws_.size(), -1);
  std::vector<internal::ClaimList> claims(ws_.size());
  std::vector<internal::Probe<Shape>> probes;
  for (const Shape& shape : shapes_) probes.emplace_back(shape);
  PRIMESH_RETURN_IF_ERROR(
      ParallelFor(context_, blocks_.size(), 32, [&](size_t first, size_t last, size_t) {
        std::vector<size_t> reaching;  // the kept shapes that may claim a point of the run
        for (size_t b = first; b < last; ++b) {
          reaching.clear();
          for (size_t s = 0; s < shapes; ++s) {
            if (kept[s] && blocks_.MayReach(probes[s], b)) reaching.push_back(s);
          }
          for (uint32_t i = blocks_.begin(b); i < blocks_.end(b); ++i) {
            claims[i].fill(-1);
            int count = 0;
            double best = std::numeric_limits<double>::infinity();
            for (size_t s : reaching) {
              double distance;
              if (!Claims(shapes_[s], probes[s], occupied[s], i, &distance)) continue;
              if (count < internal::kMaxClaims) claims[i][count++] = static_cast<int32_t>(s);
              const double d = distance / ws_.tolerance[i];
              if (d < best) {
                best = d;
                relabel[i] = static_cast<int32_t>(s);
              }
            }
          }
        }
      }));
  PRIMESH_RETURN_IF_ERROR(internal::MakeCoherent(ws_, shapes_, claims, relabel, context_));
  // A fillet's points past its tangent lines go to the neighbour there, where it claims them.
  for (uint32_t i = 0; i < ws_.size(); ++i) {
    if (relabel[i] < static_cast<int32_t>(first_fillet)) continue;
    const auto [s, q] = joined[relabel[i] - first_fillet];
    const int beyond =
        internal::BeyondQuarter(std::get<Torus>(shapes_[relabel[i]]), std::get<Plane>(shapes_[s]),
                                std::get<Cylinder>(shapes_[q]), ws_.position[i]);
    const int32_t neighbour = beyond == 1 ? s : beyond == 2 ? q : -1;
    if (neighbour >= 0 &&
        std::find(claims[i].begin(), claims[i].end(), neighbour) != claims[i].end()) {
      relabel[i] = neighbour;
    }
  }
  // Tori judged again on their final points, as above on their members: at 1 % noise the CAD
  // part's hole at x 25 (seed 4) was extracted as a torus (R 35, r 21) with 1 655 points, too few
  // of them its own for that step, and the final assignment gave it the hole's wall (5 041
  // points) and the plate's rims round it (1 883). With the rims left to the faces, which explain
  // them, a cylinder round its axis holds the rest.
  if (enabled_[static_cast<int>(ShapeType::kCylinder)]) {
    for (size_t s = 0; s < first_fillet; ++s) {
      const Torus* torus = std::get_if<Torus>(&shapes_[s]);
      if (!kept[s] || !torus) continue;
      std::vector<uint32_t> own, others;
      for (uint32_t i = 0; i < ws_.size(); ++i) {
        if (relabel[i] != static_cast<int32_t>(s)) continue;
        bool explained = false;
        for (size_t q = 0; q < shapes && !explained; ++q)
          explained = q != s && kept[q] && explains(q, i);
        (explained ? others : own).push_back(i);
      }
      if (own.size() < min_support_ || others.empty()) continue;
      const std::optional<Shape> wall = wall_round(*torus, own);
      if (!wall) continue;
      shapes_[s] = *wall;
      ++out.replaced_by_simpler;
      // Each to the nearest of the others that claim it.
      for (uint32_t i : others) {
        relabel[i] = -1;
        double best = std::numeric_limits<double>::infinity();
        for (int32_t c : claims[i]) {
          if (c < 0 || c == static_cast<int32_t>(s) || !kept[c]) continue;
          const double d = Distance(shapes_[c], ws_.position[i]);
          if (d < best) best = d, relabel[i] = c;
        }
      }
    }
  }
  std::vector<size_t> count(shapes, 0);
  for (uint32_t i = 0; i < ws_.size(); ++i) {
    if (relabel[i] != label_[i]) ++out.reassigned_points;
    if (relabel[i] >= 0) ++count[relabel[i]];
  }
  // A last least-squares fit on each shape's final points: the points its neighbours claim
  // better (the blurred band along a shared edge) no longer pull it off, which at 2 % noise moves
  // a box face by a third of σ.
  std::vector<std::vector<Eigen::Vector3d>> final_points(shapes), final_normals(shapes);
  for (uint32_t i = 0; i < ws_.size(); ++i) {
    if (relabel[i] < 0) continue;
    final_points[relabel[i]].push_back(ws_.position[i]);
    final_normals[relabel[i]].push_back(ws_.normal[i]);
  }
  std::vector<int32_t> new_id(shapes, -1);
  for (size_t s = 0; s < shapes; ++s) {
    if (count[s] < min_support_) continue;
    new_id[s] = static_cast<int32_t>(out.primitives.size());
    // Not a fillet: on the narrow band its final points make at 1 % noise, a free torus trades
    // its minor radius against its major one (r 10 became 3.4); it stays tangent to both shapes.
    const std::optional<Shape> refit =
        s < first_fillet ? Refit(shapes_[s], final_points[s], final_normals[s]) : std::nullopt;
    out.primitives.push_back({refit ? *refit : shapes_[s], 0, 0.0});
  }
  // The fillets made tangent to their neighbours as refitted (fillets.h); a cylinder with
  // fillets on two faces stands square on the first.
  std::vector<uint8_t> axis_held(shapes, 0);
  for (size_t f = 0; f < joined.size(); ++f) {
    const auto [s, q] = joined[f];
    const int32_t t = new_id[first_fillet + f];
    if (t < 0 || new_id[s] < 0 || new_id[q] < 0) continue;
    const Plane* plane = std::get_if<Plane>(&out.primitives[new_id[s]].shape);
    Cylinder* cylinder = std::get_if<Cylinder>(&out.primitives[new_id[q]].shape);
    Torus* torus = std::get_if<Torus>(&out.primitives[t].shape);
    if (!plane || !cylinder || !torus) continue;
    if (!axis_held[q]) {
      axis_held[q] = 1;
      if (auto along = internal::RefitAlong(*cylinder, plane->normal, final_points[q])) {
        *cylinder = *along;
      }
    }
    *torus = internal::TangentFillet(*torus, *plane, *cylinder);
  }
  std::vector<double> squared(out.primitives.size(), 0.0);
  for (uint32_t i = 0; i < ws_.size(); ++i) {
    const int32_t id = relabel[i] >= 0 ? new_id[relabel[i]] : -1;
    out.labels[ws_.cloud_index[i]] = id;
    if (id < 0) continue;
    const double d = Distance(out.primitives[id].shape, ws_.position[i]);
    squared[id] += d * d;
    ++out.primitives[id].point_count;
  }
  for (size_t s = 0; s < out.primitives.size(); ++s) {
    out.primitives[s].rms = std::sqrt(
        squared[s] / static_cast<double>(std::max<size_t>(1, out.primitives[s].point_count)));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<Detection> Detect(const cloud::PointCloud& cloud,
                                 const estimate::PointEstimates& estimates,
                                 const DetectOptions& options, RunContext& context) {
  PRIMESH_RETURN_IF_ERROR(options.Validate());
  const size_t n = cloud.size();
  if (estimates.radius.size() != n || estimates.sigma.size() != n ||
      estimates.normals.size() != n || estimates.outlier.size() != n) {
    return absl::InvalidArgumentError("Detect: the estimates are not of this cloud's points");
  }
  Detection out;
  out.labels.assign(n, -1);
  WorkingSet ws;
  context.arena().execute([&] { ws = MakeWorkingSet(cloud, estimates, options); });
  out.min_support = options.min_support > 0 ? options.min_support : DerivedMinSupport(ws.size());
  if (ws.size() < std::max<size_t>(out.min_support, 4)) {
    context.ReportProgress("detect", 1.0);
    return out;
  }
  std::optional<Eigen::Vector3d> sensor;
  if (cloud.viewpoint) sensor = cloud.viewpoint->origin;
  Detector detector(std::move(ws), options, out.min_support, sensor, context);
  PRIMESH_RETURN_IF_ERROR(detector.Run(out));
  context.ReportProgress("detect", 1.0);
  return out;
}

}  // namespace primesh::detect
