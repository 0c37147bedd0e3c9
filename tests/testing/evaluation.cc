#include "tests/testing/evaluation.h"

#include <algorithm>
#include <unordered_map>

namespace primesh::testing {
namespace {

// counts[t · (D + 1) + d]: the points of true shape t (T = outliers and unknown labels) in
// detected shape d (D = none).
struct Contingency {
  size_t true_count, detected_count;
  std::vector<size_t> counts;

  size_t& At(size_t t, size_t d) { return counts[t * (detected_count + 1) + d]; }
  size_t TrueTotal(size_t t) const {
    size_t sum = 0;
    for (size_t d = 0; d <= detected_count; ++d) sum += counts[t * (detected_count + 1) + d];
    return sum;
  }
  size_t DetectedTotal(size_t d) const {
    size_t sum = 0;
    for (size_t t = 0; t <= true_count; ++t) sum += counts[t * (detected_count + 1) + d];
    return sum;
  }
};

Contingency Count(std::span<const int> true_labels, std::span<const TrueShape> truth,
                  std::span<const int32_t> detected_labels, size_t detected_count) {
  std::unordered_map<int, size_t> index_of_label;
  for (size_t t = 0; t < truth.size(); ++t) index_of_label[truth[t].label] = t;
  Contingency c{truth.size(), detected_count,
                std::vector<size_t>((truth.size() + 1) * (detected_count + 1), 0)};
  for (size_t k = 0; k < true_labels.size(); ++k) {
    const auto it = index_of_label.find(true_labels[k]);
    const size_t t = it == index_of_label.end() ? truth.size() : it->second;
    const int32_t d = detected_labels[k];
    c.At(t, d < 0 || static_cast<size_t>(d) >= detected_count ? detected_count : d) += 1;
  }
  return c;
}

struct Candidate {
  double iou;
  size_t t, d;
};

}  // namespace

DetectionScore ScoreDetection(std::span<const int> true_labels, std::span<const TrueShape> truth,
                              std::span<const int32_t> detected_labels,
                              std::span<const detect::ShapeType> detected_types,
                              const ScoreOptions& options) {
  const size_t detected_count = detected_types.size();
  Contingency c = Count(true_labels, truth, detected_labels, detected_count);
  DetectionScore score;
  score.detected_shapes = detected_count;
  score.truth.resize(truth.size());
  score.detected.resize(detected_count);
  std::vector<size_t> detected_total(detected_count);
  for (size_t d = 0; d < detected_count; ++d) detected_total[d] = c.DetectedTotal(d);

  std::vector<Candidate> candidates;
  for (size_t t = 0; t < truth.size(); ++t) {
    TrueShapeReport& report = score.truth[t];
    report.label = truth[t].label;
    report.points = c.TrueTotal(t);
    report.evaluated = report.points > 0 && report.points >= options.min_true_points;
    for (size_t d = 0; d < detected_count; ++d) {
      const size_t both = c.At(t, d);
      if (both == 0) continue;
      const double iou =
          static_cast<double>(both) / static_cast<double>(report.points + detected_total[d] - both);
      if (iou > report.best_iou) {
        report.best_iou = iou;
        report.best_detected = static_cast<int>(d);
      }
      if (both >= options.piece_fraction * report.points) ++report.pieces;
      if (iou >= options.min_iou && TypeOfShape(truth[t].shape) == detected_types[d]) {
        candidates.push_back({iou, t, d});
      }
    }
    if (report.evaluated) {
      ++score.true_shapes;
    } else {
      ++score.ignored_true_shapes;
    }
  }

  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.iou > b.iou; });
  for (const Candidate& m : candidates) {
    if (score.truth[m.t].matched >= 0 || score.detected[m.d].matched_label >= 0) continue;
    score.truth[m.t].matched = static_cast<int>(m.d);
    score.detected[m.d].matched_label = truth[m.t].label;
    ++score.matched_detected;
    if (score.truth[m.t].evaluated) ++score.matched;
  }

  for (size_t d = 0; d < detected_count; ++d) {
    DetectedShapeReport& report = score.detected[d];
    report.points = detected_total[d];
    for (size_t t = 0; t <= truth.size(); ++t) {
      const double fraction =
          report.points == 0 ? 0.0
                             : static_cast<double>(c.At(t, d)) / static_cast<double>(report.points);
      if (fraction > report.dominant_fraction) {
        report.dominant_fraction = fraction;
        report.dominant_label = t < truth.size() ? truth[t].label : -1;
      }
    }
  }
  score.recall = score.true_shapes == 0
                     ? 0.0
                     : static_cast<double>(score.matched) / static_cast<double>(score.true_shapes);
  score.precision = detected_count == 0 ? 0.0
                                        : static_cast<double>(score.matched_detected) /
                                              static_cast<double>(detected_count);
  return score;
}

}  // namespace primesh::testing
