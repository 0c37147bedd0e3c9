// Scoring a detection against ground truth, by point sets: a true shape is found when a detected
// shape of the same type has point IoU ≥ 0.5 with its true points, pairs matched one to one
// greedily by descending IoU (issue 3's benchmark rule). recall = matched / true shapes,
// precision = matched detected shapes / detected shapes.
//
//   DetectionScore s = ScoreDetection(scene.points.label, scene.shapes, detection.labels,
//                                     DetectedTypes(detection), {.min_true_points = nu});
//   std::cout << s.recall << " " << s.precision;
//   for (const TrueShapeReport& t : s.truth) if (t.matched < 0) Explain(t.best_iou, t.pieces);
#ifndef PRIMESH_TESTS_TESTING_EVALUATION_H_
#define PRIMESH_TESTS_TESTING_EVALUATION_H_

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "primesh/detect/shapes.h"

namespace primesh::testing {

// A true shape of a generated scene: the label its points carry (LabeledCloud::label), its exact
// parameters and a name for reports.
struct TrueShape {
  int label = 0;
  detect::Shape shape = detect::Plane{Eigen::Vector3d::UnitZ(), 0.0};
  std::string name = {};
};

// The type of a shape without linking the detect library (the variant's alternatives are in
// ShapeType's order).
inline detect::ShapeType TypeOfShape(const detect::Shape& s) {
  return static_cast<detect::ShapeType>(s.index());
}

struct ScoreOptions {
  // A same-type pair counts as a match from this point IoU on.
  double min_iou = 0.5;
  // True shapes with fewer points are left out of recall (counted in ignored_true_shapes), e.g.
  // the detector's ν: a shape the scanner barely saw cannot be asked for. 0 = every true shape
  // with at least one point.
  size_t min_true_points = 0;
  // A detected shape counts as a piece of a true shape when it holds at least this fraction of
  // the true shape's points (for diagnosing over-splitting).
  double piece_fraction = 0.1;
};

struct TrueShapeReport {
  int label = 0;
  size_t points = 0;       // the points carrying the label
  bool evaluated = false;  // points ≥ min_true_points
  int matched = -1;        // the detected shape matched to it, −1 = missed
  int best_detected = -1;  // the detected shape of any type with the highest IoU
  double best_iou = 0.0;
  int pieces = 0;  // detected shapes holding ≥ piece_fraction of its points
};

struct DetectedShapeReport {
  size_t points = 0;
  int matched_label = -1;   // the true label it was matched to, −1 = unmatched
  int dominant_label = -1;  // the true label (−1 = outliers) most of its points carry
  double dominant_fraction = 0.0;
};

struct DetectionScore {
  size_t true_shapes = 0;          // evaluated true shapes
  size_t ignored_true_shapes = 0;  // true shapes with fewer than min_true_points points
  size_t detected_shapes = 0;
  size_t matched = 0;           // evaluated true shapes matched
  size_t matched_detected = 0;  // detected shapes matched (also to an ignored, small true shape)
  double recall = 0.0;          // matched / true_shapes (0 without true shapes)
  double precision = 0.0;       // matched_detected / detected_shapes (0 without detections)
  std::vector<TrueShapeReport> truth;  // in the order of the true shapes given
  std::vector<DetectedShapeReport> detected;
};

// true_labels: per point its true label (−1 = outlier or mixed pixel); detected_labels: per point
// the index of its detected shape (−1 = none), detected_types[i] the type of detected shape i.
// Both label arrays must have one entry per point.
DetectionScore ScoreDetection(std::span<const int> true_labels, std::span<const TrueShape> truth,
                              std::span<const int32_t> detected_labels,
                              std::span<const detect::ShapeType> detected_types,
                              const ScoreOptions& options = {});

}  // namespace primesh::testing

#endif  // PRIMESH_TESTS_TESTING_EVALUATION_H_
