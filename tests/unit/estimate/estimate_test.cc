// §2.1 against generated ground truth: the paper's Figure 1, normals on curved surfaces, outliers,
// scan lines, degenerate clouds, determinism.
#include "primesh/estimate/estimate.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/testing/generators.h"

namespace primesh::estimate {
namespace {

using testing::LabeledCloud;

PointEstimates EstimateAll(const cloud::PointCloud& cloud, const EstimateOptions& options = {},
                           int threads = 2) {
  RunContext context({.threads = threads});
  absl::StatusOr<PointEstimates> e = Estimate(cloud, options, context);
  EXPECT_TRUE(e.ok()) << e.status();
  return e.ok() ? *std::move(e) : PointEstimates{};
}

std::vector<double> Ranks(const std::vector<double>& v) {
  std::vector<size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  std::vector<double> rank(v.size());
  for (size_t i = 0; i < order.size(); ++i) rank[order[i]] = static_cast<double>(i);
  return rank;
}

double Spearman(const std::vector<double>& a, const std::vector<double>& b) {
  const std::vector<double> ra = Ranks(a), rb = Ranks(b);
  const double n = static_cast<double>(a.size());
  const double mean = (n - 1) / 2;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (ra[i] - mean) * (rb[i] - mean);
    saa += (ra[i] - mean) * (ra[i] - mean);
    sbb += (rb[i] - mean) * (rb[i] - mean);
  }
  return sab / std::sqrt(saa * sbb);
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double AngleDegrees(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const double c = std::min(1.0, std::abs(static_cast<double>(a.normalized().dot(b.normalized()))));
  return std::acos(c) * 180.0 / M_PI;
}

class Figure1Test : public ::testing::TestWithParam<uint64_t> {};

// The paper's Figure 1: ε follows the sampling (x), σ follows the noise (y) and only the noise.
TEST_P(Figure1Test, RadiusFollowsSamplingAndSigmaFollowsNoise) {
  const LabeledCloud surface = testing::Figure1Surface(40000, 0.002, 0.02, GetParam());
  const PointEstimates e = EstimateAll(surface.cloud);
  std::vector<double> x, y, radius, sigma;
  for (size_t k = 0; k < surface.size(); ++k) {
    if (e.outlier[k]) continue;
    x.push_back(surface.cloud.positions[k].x());
    y.push_back(surface.cloud.positions[k].y());
    radius.push_back(e.radius[k]);
    sigma.push_back(e.sigma[k]);
  }
  ASSERT_GT(x.size(), surface.size() * 95 / 100) << "few outliers on a clean surface";
  EXPECT_GT(Spearman(radius, x), 0.5) << "ε grows with the sampling distance along x";
  EXPECT_GT(Spearman(sigma, y), 0.8) << "σ grows with the noise along y";
  EXPECT_LT(std::abs(Spearman(sigma, x)), 0.2) << "σ does not follow the sampling";

  // σ within 25 % of the truth in every band of y.
  constexpr int kBands = 5;
  for (int band = 0; band < kBands; ++band) {
    std::vector<double> estimated, truth;
    for (size_t k = 0; k < surface.size(); ++k) {
      const double py = surface.cloud.positions[k].y();
      if (e.outlier[k] || py < band || py >= band + 1) continue;
      estimated.push_back(e.sigma[k]);
      truth.push_back(surface.true_sigma[k]);
    }
    const double est = Median(estimated), tru = Median(truth);
    EXPECT_NEAR(est / tru, 1.0, 0.25) << "band " << band << ": σ " << est << " for " << tru;
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, Figure1Test, ::testing::Values(1, 2, 3));

struct NormalCase {
  const char* name;
  LabeledCloud (*make)(uint64_t seed);
};

LabeledCloud NoisySphere(uint64_t seed) {
  LabeledCloud c = testing::SampleSphere({0.3, -0.2, 1.0}, 1.0, 30000, seed);
  testing::AddNormalNoise(c, 0.005, seed + 100);
  return c;
}

LabeledCloud NoisyCylinder(uint64_t seed) {
  LabeledCloud c = testing::SampleCylinder({0, 0, 0}, Eigen::Vector3d(1, 1, 2).normalized(), 0.5,
                                           3.0, 30000, seed);
  testing::AddNormalNoise(c, 0.004, seed + 100);
  return c;
}

class NormalTest : public ::testing::TestWithParam<std::tuple<NormalCase, uint64_t>> {};

TEST_P(NormalTest, NormalsWithinAFewDegreesAndConsistentlyOriented) {
  const auto& [shape, seed] = GetParam();
  const LabeledCloud c = shape.make(seed);
  const PointEstimates e = EstimateAll(c.cloud);
  std::vector<double> angles;
  size_t outward = 0;
  for (size_t k = 0; k < c.size(); ++k) {
    if (e.outlier[k]) continue;
    angles.push_back(AngleDegrees(e.normals[k], c.true_normals[k]));
    outward += e.normals[k].dot(c.true_normals[k]) > 0;
  }
  ASSERT_GT(angles.size(), c.size() * 97 / 100);
  std::sort(angles.begin(), angles.end());
  EXPECT_LT(angles[angles.size() / 2], 2.0) << shape.name << ": median angle";
  EXPECT_LT(angles[angles.size() * 95 / 100], 5.0) << shape.name << ": 95th percentile angle";
  // A closed surface seeded at its top with the normal away from the centroid: outward.
  EXPECT_GT(outward, angles.size() * 995 / 1000) << shape.name << ": orientation";
  EXPECT_EQ(e.orientation_used, NormalOrientation::kPropagate);
}

INSTANTIATE_TEST_SUITE_P(Shapes, NormalTest,
                         ::testing::Combine(::testing::Values(NormalCase{"sphere", NoisySphere},
                                                              NormalCase{"cylinder",
                                                                         NoisyCylinder}),
                                            ::testing::Values(11, 12)),
                         [](const auto& info) {
                           return std::string(std::get<0>(info.param).name) + "_seed" +
                                  std::to_string(std::get<1>(info.param));
                         });

TEST(EstimateTest, UniformOutliersAreFlaggedAndSurfacePointsKept) {
  for (uint64_t seed : {21, 22, 23}) {
    LabeledCloud c = testing::SampleRectangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 20000, seed);
    testing::AddNormalNoise(c, 0.001, seed + 1);
    testing::AddUniformOutliers(
        c, 2000, Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, -0.5), Eigen::Vector3d(1, 1, 0.5)),
        seed + 2);
    const PointEstimates e = EstimateAll(c.cloud);
    size_t flagged_outliers = 0, flagged_surface = 0, outliers = 0;
    for (size_t k = 0; k < c.size(); ++k) {
      if (c.is_outlier[k]) {
        ++outliers;
        flagged_outliers += e.outlier[k];
      } else {
        flagged_surface += e.outlier[k];
      }
    }
    EXPECT_GT(flagged_outliers, outliers * 80 / 100) << "seed " << seed;
    EXPECT_LT(flagged_surface, (c.size() - outliers) * 2 / 100) << "seed " << seed;
  }
}

// A torus whose tube is four σ in radius (the detection tests' torus at 2 % of the diagonal):
// levels wide enough to average the noise soon see the tube's curvature, and a fifth of its points
// found no two adjacent levels that agree. Most take their converged neighbours' estimates; the
// uniform outliers around the tube stay outliers.
TEST(EstimateTest, PointsOfAThinNoisyTubeAreKeptAndOutliersAroundItAreNot) {
  for (uint64_t seed : {61, 62, 63}) {
    LabeledCloud c = testing::SampleTorus({0, 0, 0}, {0, 0, 1}, 1.0, 0.3, 20000, seed);
    testing::AddNormalNoise(c, 0.074, seed + 1);
    testing::AddUniformOutliers(
        c, 2000, Eigen::AlignedBox3d(Eigen::Vector3d(-2, -2, -1), Eigen::Vector3d(2, 2, 1)),
        seed + 2);
    size_t kept = 0, kept_without = 0, outliers = 0, flagged_outliers = 0;
    const PointEstimates e = EstimateAll(c.cloud);
    EstimateOptions no_adoption;
    no_adoption.adopt_converged_fraction = 0.0;
    const PointEstimates without = EstimateAll(c.cloud, no_adoption);
    for (size_t k = 0; k < c.size(); ++k) {
      if (c.is_outlier[k]) {
        ++outliers;
        flagged_outliers += e.outlier[k];
      } else {
        kept += !e.outlier[k];
        kept_without += !without.outlier[k];
      }
    }
    const size_t surface = c.size() - outliers;
    EXPECT_LT(kept_without, surface * 83 / 100) << "seed " << seed << ": the case needs adoption";
    EXPECT_GT(kept, kept_without + surface / 20) << "seed " << seed;
    EXPECT_GT(kept, surface * 84 / 100) << "seed " << seed;
    EXPECT_GT(e.adopted_count, surface / 20) << "seed " << seed;
    EXPECT_GT(flagged_outliers, outliers * 50 / 100) << "seed " << seed;
  }
}

TEST(EstimateTest, ASingleScanLineIsNotASurface) {
  const LabeledCloud line = testing::SampleLine({0, 0, 0}, {3, 1, 0.5}, 3000, 0.001, 31);
  const PointEstimates e = EstimateAll(line.cloud);
  const size_t outliers = std::count(e.outlier.begin(), e.outlier.end(), 1);
  EXPECT_GT(outliers, line.size() * 95 / 100);
}

TEST(EstimateTest, SameOutputForOneAndTwoThreads) {
  LabeledCloud c = NoisySphere(41);
  testing::AddUniformOutliers(
      c, 1000, Eigen::AlignedBox3d(Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(2, 1, 2)), 42);
  const PointEstimates one = EstimateAll(c.cloud, {}, 1);
  const PointEstimates two = EstimateAll(c.cloud, {}, 2);
  EXPECT_EQ(one.radius, two.radius);
  EXPECT_EQ(one.sigma, two.sigma);
  EXPECT_EQ(one.outlier, two.outlier);
  EXPECT_EQ(one.level, two.level);
  ASSERT_EQ(one.normals.size(), two.normals.size());
  for (size_t k = 0; k < one.normals.size(); ++k) ASSERT_EQ(one.normals[k], two.normals[k]) << k;
}

TEST(EstimateTest, NormalsFaceTheViewpoint) {
  LabeledCloud c = testing::SampleRectangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 5000, 51);
  c.cloud.viewpoint = cloud::Viewpoint{.origin = {0.5, 0.5, -3.0}};
  const PointEstimates e = EstimateAll(c.cloud);
  EXPECT_EQ(e.orientation_used, NormalOrientation::kTowardsViewpoint);
  for (size_t k = 0; k < c.size(); ++k) {
    if (!e.outlier[k]) {
      ASSERT_LT(e.normals[k].z(), -0.99f) << k;
    }
  }
}

TEST(EstimateTest, DegenerateCloudsGiveOutliersNotErrors) {
  std::vector<cloud::PointCloud> clouds(5);
  clouds[1].positions = {{1, 2, 3}};
  for (int i = 0; i < 5; ++i) clouds[2].positions.emplace_back(i, 0, 0);
  clouds[3].positions.assign(200, Eigen::Vector3f(1, 1, 1));
  for (int i = 0; i < 500; ++i) clouds[4].positions.emplace_back(0.01f * i, 0.02f * i, 0.0f);
  for (const cloud::PointCloud& c : clouds) {
    const PointEstimates e = EstimateAll(c);
    ASSERT_EQ(e.outlier.size(), c.size());
    EXPECT_EQ(static_cast<size_t>(std::count(e.outlier.begin(), e.outlier.end(), 1)), c.size());
    for (size_t k = 0; k < c.size(); ++k) {
      EXPECT_TRUE(std::isfinite(e.radius[k]) && std::isfinite(e.sigma[k])) << k;
    }
  }
}

TEST(EstimateTest, CancelledContextStops) {
  const LabeledCloud c = NoisySphere(61);
  RunContext context;
  context.Cancel();
  EXPECT_EQ(Estimate(c.cloud, {}, context).status().code(), absl::StatusCode::kCancelled);
}

TEST(EstimateTest, BadOptionsAndInvalidCloudsAreRejected) {
  const LabeledCloud c = NoisySphere(71);
  RunContext context;
  EstimateOptions options;
  options.growth = 1.0;
  absl::Status s = Estimate(c.cloud, options, context).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()), ::testing::HasSubstr("growth"));
  cloud::PointCloud broken = c.cloud;
  broken.normals.resize(3);  // fewer normals than points
  EXPECT_EQ(Estimate(broken, {}, context).status().code(), absl::StatusCode::kInvalidArgument);
  options = {};
  options.orientation = NormalOrientation::kTowardsViewpoint;
  EXPECT_EQ(Estimate(c.cloud, options, context).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace primesh::estimate
