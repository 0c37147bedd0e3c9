// curves.json of `primesh reconstruct`: {"curves": [ … ]}, one object per closed boundary loop
// with `id`, `primitive` (its shape's id in primitives.json), `closed` (true), `outer` (false for
// a hole), `points` ([[x, y, z], …] in loop order, input units), `kinds` (per point "regular",
// "intersection" or "corner") and `adjacent` (per point, the other shapes' ids it lies on).
//
//   PRIMESH_RETURN_IF_ERROR(WriteCurvesJson("out/curves.json", optimized.curves));
#ifndef PRIMESH_EXPORT_CURVES_JSON_H_
#define PRIMESH_EXPORT_CURVES_JSON_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "primesh/optimize/optimize.h"

namespace primesh::exporter {

// The JSON text; points as JSON numbers with the shortest round-trip representation.
std::string CurvesJson(const std::vector<optimize::Curve>& curves);

// Writes CurvesJson to `path` (a temporary file renamed into place).
absl::Status WriteCurvesJson(const std::string& path, const std::vector<optimize::Curve>& curves);

}  // namespace primesh::exporter

#endif  // PRIMESH_EXPORT_CURVES_JSON_H_
